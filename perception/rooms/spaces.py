"""What stage 3 returns: the doorways and spaces of a plan (:class:`Doorway`,
:class:`Segmentation`). Pixels ``(col, row)``, origin top-left."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


Point = tuple[float, float]


@dataclass(frozen=True)
class Doorway:
    """A doorway between two spaces.

    ``centre_px`` is the middle of the opening ``(col, row)``; ``ends_px`` the two jamb
    points (the first wall pixel on each side along the narrowest chord); ``width_px`` the
    clear width of the opening in pixels (free run between the jambs); ``spaces`` the labels
    of the two spaces it joins (equal only for a given door that does not separate).
    ``wall_line``: the opening was closed along a wall line that goes on beyond it
    (:mod:`perception.rooms.continuation`): the chord is the wall gap itself.
    """

    centre_px: Point
    width_px: float
    ends_px: tuple[Point, Point]
    spaces: tuple[int, int]
    wall_line: bool = False

    def __post_init__(self):
        # plain Python numbers, so a doorway serialises (JSON, SQL) as it is
        f = object.__setattr__
        f(self, "centre_px", (float(self.centre_px[0]), float(self.centre_px[1])))
        f(self, "width_px", float(self.width_px))
        f(self, "ends_px", tuple((float(p[0]), float(p[1])) for p in self.ends_px))
        f(self, "spaces", (int(self.spaces[0]), int(self.spaces[1])))


@dataclass
class Segmentation:
    """The spaces of a plan.

    ``labels`` int32 (rows, cols): 0 where not free, k in 1..n for space k (every free pixel
    is labelled). ``kinds`` maps each label to ``"room"`` or ``"corridor"``. ``doorways``
    lists the doorways found (or given). ``names`` maps labels to the names of the room
    seeds that fell in them (empty without named seeds).
    """

    labels: np.ndarray
    kinds: dict[int, str]
    doorways: list[Doorway]
    names: dict[int, str] = field(default_factory=dict)
    #: bool (rows, cols) or None: obstacle pixels that are no structure (furniture, specks
    #: standing apart from every wall; perception.wall_lines.clutter_mask), when known
    clutter: np.ndarray | None = None

    @property
    def n_spaces(self) -> int:
        """Number of spaces (labels 1..n)."""
        return len(self.kinds)
