"""What the knowledge base hands out besides the plan's own facts: plain, immutable values.

Positions as in :mod:`cognitive_map`: ``px`` pixels ``(col, row)`` (origin top-left),
``m`` map metres ``(x, y)`` (y up). Standard library only, like every reading module.
"""

from __future__ import annotations

from dataclasses import dataclass

import cognitive_map as pm


@dataclass(frozen=True)
class PlanInfo:
    """A plan in the knowledge base (without its graph). ``shape`` is ``(rows, cols)`` in
    pixels; ``built_at`` the build's UTC time to the microsecond (ISO 8601), which tells a
    rebuild from the plan it replaced (SQLite reuses ids); ``build_seconds`` how long the
    build took."""
    id: int
    name: str
    level: str | None
    source: str | None
    image_path: str | None
    shape: tuple[int, int]
    scale: pm.Scale
    robot_radius_m: float
    rules_hash: str | None
    built_at: str
    build_seconds: float | None
    profile: str = ""
    #: the building this plan is a level of (None: a plan on its own) and its elevation
    building: str | None = None
    elevation_m: float | None = None


def plan_name(plan: str | PlanInfo) -> str:
    """The name of ``plan`` (a name already, or a :class:`PlanInfo`)."""
    return plan.name if isinstance(plan, PlanInfo) else plan


@dataclass(frozen=True)
class Place:
    """A named place of a plan matched by :meth:`Store.find_places`.

    ``kind``: room, corridor, entrance, door or node; ``key`` its id in the plan; ``node``
    the graph node routes start or end at (None when it has none); ``px``/``m`` its
    position; ``match``: ``exact`` (name or alias), ``id``, ``partial`` (the words asked
    for are part of the name) or ``close`` (a spelling suggestion only, never used
    without asking); ``matched`` the name or alias that matched."""
    kind: str
    key: str
    name: str
    node: str | None
    px: pm.Point | None
    m: pm.Point | None
    match: str
    matched: str


@dataclass(frozen=True)
class GraphNode:
    """A node's position (pixels and metres), kind and space, for nearest-node queries."""
    key: str
    kind: str
    px: pm.Point
    m: pm.Point
    space: str | None
