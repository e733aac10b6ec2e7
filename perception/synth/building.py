"""The abstract building a synthetic plan is drawn from, and its placement on the image.

Everything here is in **building metres** ``(u, v)``: u to the right, v *down* (the same
handedness as pixels, so angles and sides carry over unchanged), before the plan's rotation.
:class:`Placement` maps building metres to pixels ``(col, row)`` (pixel centre at integer
coordinates, origin top-left) after rotating the whole building counter-clockwise on screen.

A corridor is a centre-line polyline with a width; its free space is the polyline offset by
half the width with mitre joins. A room is a free polygon (a rectangle beside a corridor);
walls are every space grown by the wall thickness, so neighbouring spaces share one wall.
A door is an opening in the wall between a corridor and a room.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

Vec = tuple[float, float]


def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1])


def add(a: Vec, b: Vec, k: float = 1.0) -> Vec:
    return (a[0] + k * b[0], a[1] + k * b[1])


def norm(a: Vec) -> float:
    return math.hypot(a[0], a[1])


def unit(a: Vec) -> Vec:
    n = norm(a)
    return (a[0] / n, a[1] / n)


def right_normal(d: Vec) -> Vec:
    """Unit normal to the right of heading ``d`` (v grows downwards, like pixel rows)."""
    return (-d[1], d[0])


@dataclass
class Corridor:
    id: str
    name: str
    points: list[Vec]
    width: float

    def length(self) -> float:
        return sum(norm(sub(b, a)) for a, b in zip(self.points, self.points[1:]))

    def segment(self, i: int) -> tuple[Vec, Vec]:
        return self.points[i], self.points[i + 1]


@dataclass
class Room:
    id: str
    name: str
    polygon: list[Vec]
    label: Vec
    aliases: list[str] = field(default_factory=list)

    def area(self) -> float:
        p = self.polygon
        return abs(sum(p[i][0] * p[i - 1][1] - p[i - 1][0] * p[i][1] for i in range(len(p)))) / 2


@dataclass
class Door:
    """``along`` is the unit vector along the wall, ``normal`` the unit vector from the corridor
    into the room; ``hinge`` (+1/-1) says at which jamb (centre + hinge*along*width/2) the leaf
    turns. A door between two corridors (a suite's front door into its small hall) has
    ``room`` None and ``into`` the corridor it leads into (``normal`` points into it)."""

    id: str
    corridor: str
    room: str | None
    centre: Vec
    width: float
    along: Vec
    normal: Vec
    hinge: int = 1
    tags: list[str] = field(default_factory=list)
    into: str | None = None


@dataclass
class Entrance:
    """A building entrance at one end (0 = first point, 1 = last) of a corridor."""

    id: str
    name: str
    corridor: str
    end: int
    width: float


@dataclass
class Building:
    corridors: list[Corridor]
    rooms: list[Room] = field(default_factory=list)
    doors: list[Door] = field(default_factory=list)
    entrances: list[Entrance] = field(default_factory=list)
    wall: float = 0.2
    angle_deg: float = 0.0            # the layout's own rotation (oblique), added to the user's
    room_pairs: list[tuple[str, str]] = field(default_factory=list)  # room -> room routes to record

    def corridor(self, cid: str) -> Corridor:
        idx = self.__dict__.get("_cidx")
        if idx is None or len(idx) != len(self.corridors):
            idx = self.__dict__["_cidx"] = {c.id: c for c in self.corridors}
        return idx[cid]

    def room(self, rid: str) -> Room:
        return next(r for r in self.rooms if r.id == rid)


# --- corridor geometry ---------------------------------------------------------------------

def _on_polyline(p: Vec, pts: list[Vec], eps: float = 1e-6) -> bool:
    for a, b in zip(pts, pts[1:]):
        ab = sub(b, a)
        L = norm(ab)
        t = ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (L * L)
        if -eps <= t <= 1 + eps:
            q = add(a, ab, t)
            if norm(sub(p, q)) < eps:
                return True
    return False


def end_kinds(b: Building) -> dict[str, list[str]]:
    """For every corridor, what each end touches: ``dead_end``, ``entrance``, ``corner`` (the
    end of another corridor) or ``junction`` (the inside of another corridor's centre line)."""
    out: dict[str, list[str]] = {}
    ent = {(e.corridor, e.end) for e in b.entrances}
    for c in b.corridors:
        kinds = []
        for end, p in ((0, c.points[0]), (1, c.points[-1])):
            kind = "entrance" if (c.id, end) in ent else "dead_end"
            for o in b.corridors:
                if o is c:
                    continue
                if norm(sub(p, o.points[0])) < 1e-6 or norm(sub(p, o.points[-1])) < 1e-6:
                    kind = "corner" if kind != "junction" else kind
                elif _on_polyline(p, o.points):
                    kind = "junction"
            kinds.append(kind)
        out[c.id] = kinds
    return out


def _end_extension(b: Building, c: Corridor, end: int, kind: str, grow: float) -> float:
    """How far the space (grown by ``grow``) reaches past a centre-line end. At a corner the
    other corridor's half width fills the square corner; at a T the crossing corridor covers
    the end; a dead end stops at the centre-line end (its wall cap is ``grow`` thick)."""
    if kind == "corner":
        p = c.points[0] if end == 0 else c.points[-1]
        others = [o.width for o in b.corridors if o is not c and
                  (norm(sub(p, o.points[0])) < 1e-6 or norm(sub(p, o.points[-1])) < 1e-6)]
        return max(others) / 2 + grow
    if kind == "junction":
        return 0.0
    return grow


def offset_polygon(points: list[Vec], half: float, ext0: float, ext1: float) -> list[Vec]:
    """The polyline ``points`` thickened to ``half`` each side with mitre joins, its first and
    last points pushed out by ``ext0``/``ext1`` along their segments."""
    pts = list(points)
    d0 = unit(sub(pts[1], pts[0]))
    d1 = unit(sub(pts[-1], pts[-2]))
    pts[0] = add(pts[0], d0, -ext0)
    pts[-1] = add(pts[-1], d1, ext1)
    right, left = [], []
    for i, p in enumerate(pts):
        if i == 0:
            m, k = right_normal(d0), 1.0
        elif i == len(pts) - 1:
            m, k = right_normal(d1), 1.0
        else:
            na = right_normal(unit(sub(p, pts[i - 1])))
            nb = right_normal(unit(sub(pts[i + 1], p)))
            m = unit(add(na, nb))
            k = 1.0 / max(1e-6, m[0] * na[0] + m[1] * na[1])
        right.append(add(p, m, half * k))
        left.append(add(p, m, -half * k))
    return right + left[::-1]


def corridor_polygons(b: Building, c: Corridor, kinds: list[str], grow: float = 0.0) -> list[Vec]:
    """The corridor's free space (``grow`` = 0) or its wall mass (``grow`` = wall thickness)."""
    ext0 = _end_extension(b, c, 0, kinds[0], grow)
    ext1 = _end_extension(b, c, 1, kinds[1], grow)
    if grow == 0.0:
        ext0 = ext0 if kinds[0] == "corner" else 0.0
        ext1 = ext1 if kinds[1] == "corner" else 0.0
    return offset_polygon(c.points, c.width / 2 + grow, ext0, ext1)


def grow_convex(poly: list[Vec], d: float) -> list[Vec]:
    """A convex polygon (a room rectangle) pushed out by ``d`` on every side (mitre corners)."""
    n = len(poly)
    cx = sum(p[0] for p in poly) / n
    cy = sum(p[1] for p in poly) / n

    def outward(a: Vec, b: Vec) -> Vec:
        nr = right_normal(unit(sub(b, a)))
        mid = ((a[0] + b[0]) / 2 - cx, (a[1] + b[1]) / 2 - cy)
        return nr if nr[0] * mid[0] + nr[1] * mid[1] > 0 else (-nr[0], -nr[1])

    out = []
    for i in range(n):
        a, p, c = poly[i - 1], poly[i], poly[(i + 1) % n]
        na, nb = outward(a, p), outward(p, c)
        m = unit(add(na, nb))
        k = 1.0 / max(1e-6, m[0] * na[0] + m[1] * na[1])
        out.append(add(p, m, d * k))
    return out


def door_opening(d: Door, wall: float, extra: float) -> list[Vec]:
    """The wall cut of a door: ``width`` along the wall, the wall thickness plus ``extra`` on
    each side across it."""
    h = d.width / 2
    c0 = add(d.centre, d.normal, -(wall / 2 + extra))
    c1 = add(d.centre, d.normal, wall / 2 + extra)
    return [add(c0, d.along, -h), add(c0, d.along, h), add(c1, d.along, h), add(c1, d.along, -h)]


def entrance_frame(b: Building, e: Entrance) -> tuple[Vec, Vec, Vec]:
    """(end point, outward heading, across unit) of an entrance's corridor end."""
    c = b.corridor(e.corridor)
    if e.end == 0:
        p, d = c.points[0], unit(sub(c.points[0], c.points[1]))
    else:
        p, d = c.points[-1], unit(sub(c.points[-1], c.points[-2]))
    return p, d, right_normal(d)


def entrance_opening(b: Building, e: Entrance, extra: float, extra_out: float = 0.0) -> list[Vec]:
    """The cut through the outer wall at an entrance: ``extra`` into the corridor, ``extra_out``
    past the outer face (0: the free space ends exactly at the building's outline)."""
    p, d, n = entrance_frame(b, e)
    c0 = add(p, d, -extra)
    c1 = add(p, d, b.wall + extra_out)
    h = e.width / 2
    return [add(c0, n, -h), add(c0, n, h), add(c1, n, h), add(c1, n, -h)]


# --- placement on the image ---------------------------------------------------------------

@dataclass(frozen=True)
class Placement:
    """Building metres -> pixels: rotate by ``angle_deg`` counter-clockwise on screen about
    the building origin, shift by ``shift`` metres, divide by ``m_per_px``."""

    angle_deg: float
    shift: Vec
    m_per_px: float
    shape: tuple[int, int]  # rows, cols

    def rot(self, p: Vec) -> Vec:
        a = math.radians(self.angle_deg)
        ca, sa = math.cos(a), math.sin(a)
        return (p[0] * ca + p[1] * sa, -p[0] * sa + p[1] * ca)

    def px(self, p: Vec) -> Vec:
        q = self.rot(p)
        return ((q[0] + self.shift[0]) / self.m_per_px - 0.5,
                (q[1] + self.shift[1]) / self.m_per_px - 0.5)

    def pxs(self, pts: list[Vec]) -> list[Vec]:
        return [self.px(p) for p in pts]


def place(outlines: list[list[Vec]], angle_deg: float, m_per_px: float, margin_m: float,
          size_px: int | None) -> Placement:
    """Fit the rotated ``outlines`` (building metres) on a canvas with ``margin_m`` around.
    With ``size_px`` the longer image side is exactly that many pixels and the scale follows
    from it; otherwise the scale is ``m_per_px``."""
    probe = Placement(angle_deg, (0.0, 0.0), 1.0, (0, 0))
    pts = [probe.rot(p) for poly in outlines for p in poly]
    x0 = min(p[0] for p in pts) - margin_m
    y0 = min(p[1] for p in pts) - margin_m
    w = max(p[0] for p in pts) + margin_m - x0
    h = max(p[1] for p in pts) + margin_m - y0
    if size_px:
        m_per_px = max(w, h) / size_px
        cols, rows = (size_px, max(1, round(h / m_per_px))) if w >= h else \
            (max(1, round(w / m_per_px)), size_px)
    else:
        cols, rows = math.ceil(w / m_per_px), math.ceil(h / m_per_px)
    # centre the building on the (rounded) canvas
    sx = -x0 + (cols * m_per_px - w) / 2
    sy = -y0 + (rows * m_per_px - h) / 2
    return Placement(angle_deg, (sx, sy), m_per_px, (rows, cols))
