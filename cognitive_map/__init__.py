"""The cognitive map of a plan: the facts every layer shares, as plain, immutable dataclasses.

This package is the contract between ``perception/`` (which produces a :class:`PlanModel`),
the rule engine in ``kbs/`` (which asserts its parts as facts and reasons over them) and the
knowledge base ``kbs/store/`` (which stores and loads it). It belongs to none of them and
imports nothing but the standard library, so each side depends on it and on nothing of the
other (``docs/architecture.md``; ``tests/test_layout.py`` checks it).

Coordinate conventions (``docs/conventions.md``):

* **Pixels** are ``(col, row)`` floats, origin at the top-left of the image, the centre of
  pixel ``(c, r)`` at ``(c, r)``; rows grow downwards. Every ``*_px`` field uses this.
* **Metres** are map coordinates ``(x, y)``: x to the right, y *up*, as in ROS map_server,
  whose ``origin`` is the lower-left corner of the lower-left pixel. Every ``*_m`` field uses
  this; :class:`Scale` converts between the two.
* A **side** (``"left"``/``"right"``) is seen by someone walking in the stated direction.
* A **turn angle** is the signed change of heading in degrees, in (-180, 180], positive to
  the right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

Point = tuple[float, float]

NodeKind = Literal["junction", "turning", "dead_end", "door", "room", "entrance", "waypoint", "lift"]
SpaceKind = Literal["room", "corridor"]
Side = Literal["left", "right"]


@dataclass(frozen=True)
class Scale:
    """Pixel <-> metre conversion of one plan.

    ``m_per_px`` is the side of one pixel in metres; ``origin_m`` the map position (metres)
    of the lower-left corner of the lower-left pixel; ``height_px`` the image height, needed
    because rows grow downwards while y grows upwards.
    """

    m_per_px: float
    height_px: int
    origin_m: Point = (0.0, 0.0)

    def to_m(self, p: Point) -> Point:
        """Pixel ``(col, row)`` -> map metres ``(x, y)``."""
        col, row = p
        return (
            self.origin_m[0] + (col + 0.5) * self.m_per_px,
            self.origin_m[1] + (self.height_px - row - 0.5) * self.m_per_px,
        )

    def to_px(self, p: Point) -> Point:
        """Map metres ``(x, y)`` -> pixel ``(col, row)``."""
        x, y = p
        return (
            (x - self.origin_m[0]) / self.m_per_px - 0.5,
            self.height_px - (y - self.origin_m[1]) / self.m_per_px - 0.5,
        )


@dataclass(frozen=True)
class Node:
    """A place on the centre-line graph.

    ``kind`` is one of junction (three or more ways), turning (a corner of the simplified
    centre line), dead_end, door (a doorway projected onto the corridor centre line), room
    (a room's centre), entrance (a start place), waypoint (any other vertex kept for shape),
    lift (a lift cabin at its door on this level; ``name`` is the lift).
    ``clearance_m`` is the distance from the node to the nearest wall. ``name`` is the room,
    door or entrance name where there is one; ``space`` the id of the space the node lies in.
    """

    id: str
    kind: NodeKind
    px: Point
    m: Point
    clearance_m: float
    name: str | None = None
    space: str | None = None


@dataclass(frozen=True)
class Edge:
    """An undirected stretch of centre line between two nodes.

    ``polyline_px`` runs from ``u`` to ``v`` (both ends included) in pixels. ``length_m`` is
    the polyline's length in metres, ``min_clearance_m`` the smallest wall distance along it
    (a robot of radius r may use the edge only if r <= min_clearance_m). ``kind`` is
    ``corridor`` (along a corridor), ``doorway`` (through a door, from a corridor node into a
    room), ``room`` (inside a room), or ``lift``/``stairs`` (between two levels of a building:
    no walking length, its cost comes from the rule base; ``kbs/building.py``). ``tags`` are free words a rule file can act on
    (``staff-only``, ``stairs``, ``one-way``...).
    """

    id: str
    u: str
    v: str
    length_m: float
    min_clearance_m: float
    polyline_px: tuple[Point, ...]
    kind: Literal["corridor", "doorway", "room", "lift", "stairs"] = "corridor"
    corridor: str | None = None
    tags: frozenset[str] = field(default_factory=frozenset)


@dataclass(frozen=True)
class Door:
    """A doorway between two spaces.

    ``centre_px`` is the middle of the opening, ``width_m`` its clear width. ``spaces`` are
    the ids of the two spaces it joins (corridor first when one of them is a corridor).
    ``node`` is the door node on the corridor centre line (the doorway projected onto it);
    ``edge`` the corridor edge that node was inserted into and ``offset_m`` the node's
    distance from that edge's ``u`` end before the split. ``side`` is the door's side for
    someone walking that corridor edge from ``u`` to ``v``; walking it the other way flips it.
    ``names``: its name with the name's source (:class:`NameSource`), when it has one.
    """

    id: str
    centre_px: Point
    centre_m: Point
    width_m: float
    spaces: tuple[str, str]
    node: str | None = None
    edge: str | None = None
    offset_m: float | None = None
    side: Side | None = None
    name: str | None = None
    tags: frozenset[str] = field(default_factory=frozenset)
    names: tuple["NameSource", ...] = ()


@dataclass(frozen=True)
class NameSource:
    """One name a place was given and where it came from: ``source`` ``annotation`` (an
    annotation file), ``yaml`` (a map or Open-RMF building YAML: its rooms, named vertices,
    doors), ``ocr`` (printed on the plan; ``confidence`` 0..1) or ``generated`` (nobody
    named it: ``unnamed room A``)."""

    name: str
    source: str
    confidence: float | None = None


#: Which source's name a place is called by when several give it its own name (first wins).
#: A named place that only stands in a room or at its door (an Open-RMF vertex) comes after
#: the room's own and printed names (docs/plan-formats.md, "Names").
NAME_PRECEDENCE = ("annotation", "yaml", "ocr", "generated")


@dataclass(frozen=True)
class Space:
    """A room or a corridor: one labelled region of the plan.

    ``label`` is its value in :attr:`PlanModel.labels`; ``label_px`` a point inside it
    (a printed label's position or the pole of inaccessibility); ``area_m2`` its free area;
    ``polygon_px`` its outer boundary. ``node`` is the room-centre node (rooms only).
    ``names``: every name it was given with its source, the one it is called by first
    (``names[0].name == name``; empty for models made before names had sources).
    """

    id: str
    kind: SpaceKind
    name: str
    label: int
    label_px: Point
    area_m2: float
    polygon_px: tuple[Point, ...] = ()
    aliases: tuple[str, ...] = ()
    node: str | None = None
    names: tuple[NameSource, ...] = ()


@dataclass(frozen=True)
class Corridor:
    """A named run of corridor edges (the paper's main path), with its typical width."""

    id: str
    edges: tuple[str, ...]
    length_m: float
    width_m: float
    space: str | None = None


@dataclass(frozen=True)
class Turning:
    """A corner of the simplified centre line at ``node``; ``angle_deg`` is the turn for
    someone walking from the first neighbouring node to the second (positive right)."""

    node: str
    angle_deg: float
    between: tuple[str, str]


@dataclass(frozen=True)
class Junction:
    """A node where three or more centre-line branches meet."""

    node: str
    degree: int


@dataclass(frozen=True)
class Entrance:
    """A start place: a building entrance, a lift, a named spot. ``tags`` are free words
    (``charger``, ``lift``, ``stairs``...); ``link`` is the id a lift or stairs shares
    across the levels it joins (None for other places). ``names``: its name with the
    name's source (:class:`NameSource`), when known."""

    id: str
    name: str
    px: Point
    node: str | None = None
    tags: frozenset[str] = field(default_factory=frozenset)
    link: str | None = None
    names: tuple["NameSource", ...] = ()


@dataclass
class PlanModel:
    """Everything perception found in one plan.

    ``labels`` is an ``int32`` array of the image's shape (rows, cols): 0 = not free space,
    ``k`` = the space whose :attr:`Space.label` is ``k``. ``robot_radius_m`` is the radius
    the walkable region was computed for. ``source`` is the plan file perception read.
    ``level`` and ``elevation_m`` are the building level the plan shows (None for a plan
    that is no level of a building).
    """

    name: str
    source: str
    shape: tuple[int, int]
    scale: Scale
    robot_radius_m: float
    nodes: dict[str, Node]
    edges: dict[str, Edge]
    doors: dict[str, Door] = field(default_factory=dict)
    spaces: dict[str, Space] = field(default_factory=dict)
    corridors: dict[str, Corridor] = field(default_factory=dict)
    turnings: dict[str, Turning] = field(default_factory=dict)
    junctions: dict[str, Junction] = field(default_factory=dict)
    entrances: dict[str, Entrance] = field(default_factory=dict)
    labels: object = None  # numpy.ndarray; typed loosely so this module needs no numpy
    level: str | None = None
    elevation_m: float | None = None
    #: bool (rows, cols) or None: pixels a space's label covers that nobody walks through
    #: (furniture, a free-standing partition or pillar given to the room it stands in, as
    #: rooms are drawn whole); the walked path keeps out of them
    obstacles: object = None

    def rooms(self) -> list[Space]:
        """The spaces of kind ``room``, in id order."""
        return [s for _, s in sorted(self.spaces.items()) if s.kind == "room"]


def turn_angle_deg(a: Point, b: Point, c: Point) -> float:
    """Signed turn at ``b`` walking a -> b -> c, in degrees, (-180, 180], positive right.

    Points are pixels ``(col, row)`` (rows grow downwards, so a clockwise turn on screen is
    a right turn). For metres (y up) pass ``(x, -y)`` or negate the result.
    """
    d1 = (b[0] - a[0], b[1] - a[1])
    d2 = (c[0] - b[0], c[1] - b[1])
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    dot = d1[0] * d2[0] + d1[1] * d2[1]
    ang = math.degrees(math.atan2(cross, dot))
    return 180.0 if ang <= -180.0 else ang


def side_of(walk_from: Point, walk_to: Point, p: Point) -> Side:
    """Which side of someone walking ``walk_from -> walk_to`` the point ``p`` lies on.

    All three in pixels ``(col, row)``; a point exactly ahead counts as ``right``.
    """
    d = (walk_to[0] - walk_from[0], walk_to[1] - walk_from[1])
    v = (p[0] - walk_from[0], p[1] - walk_from[1])
    return "left" if d[0] * v[1] - d[1] * v[0] < 0 else "right"
