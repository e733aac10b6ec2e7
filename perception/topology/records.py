"""What the topology stage takes in and gives back: the doorways and rooms to place and the
graph built (:class:`Topology`). Pixels are ``(col, row)`` floats.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cognitive_map import Corridor, Door, Edge, Junction, Node, Turning


Point = tuple[float, float]


@dataclass
class DoorIn:
    """A doorway to place: centre pixel, clear width (m), the labels of its two spaces."""

    centre_px: Point
    width_m: float
    labels: tuple[int, int]
    name: str | None = None
    tags: frozenset[str] = frozenset()


@dataclass
class RoomIn:
    """A room space to give a node: its label, id, name and label point."""

    label: int
    space_id: str
    name: str
    label_px: Point


@dataclass
class Topology:
    nodes: dict[str, Node] = field(default_factory=dict)
    edges: dict[str, Edge] = field(default_factory=dict)
    doors: dict[str, Door] = field(default_factory=dict)
    turnings: dict[str, Turning] = field(default_factory=dict)
    junctions: dict[str, Junction] = field(default_factory=dict)
    corridors: dict[str, Corridor] = field(default_factory=dict)
    room_nodes: dict[int, str] = field(default_factory=dict)
    entrance_nodes: dict[str, str] = field(default_factory=dict)
