"""Is a perceived drawing a plausible map of a building? (never a silent nonsense map)

A drawing's cognitive map is implausible when it has no room at all, when the walkable
region perception kept is a small part of the building's footprint (the rest lost behind a
wall that is no wall, or the robot too wide for its doors), or when a large plan is one
single space (no wall found). Occupancy maps are not judged: a warehouse or a SLAM map of a
hall legitimately has no room.

Thresholds (``docs/plan-formats.md``, "Never a silent nonsense map"): ``min_share`` 0.25 --
walls, furniture-free rooms and corridors of a real floor leave 60-85 % of the footprint
inside the outer walls free; under a quarter, most of the building was not reached.
``one_space_m2`` 150 m² -- a drawing of that size with walls drawn always has more than one
space (a single hall would be a rare exception, built with ``--style occupancy``).
"""

from __future__ import annotations

__all__ = ["implausible"]


def implausible(model, report: dict, *, min_share: float = 0.25,
                one_space_m2: float = 150.0) -> str | None:
    """What is implausible about ``model`` (a :class:`cognitive_map.PlanModel`) given the
    ``report`` of :func:`perception.pipeline.perceive_array`, as one clause ending in what
    to try, or None when it is plausible (or no drawing)."""
    kind = report.get("kind")
    if kind is None or kind.kind == "occupancy map":
        return None
    interior = report.get("interior")
    rooms = len(model.rooms())
    spaces = len(model.spaces)
    free_m2 = float(report.get("free_main_m2", 0.0))
    read = f"read as {kind.line()}"
    other = _other_styles(kind.kind)
    if interior is not None and not interior.open and interior.footprint_m2 > 0:
        share = free_m2 / interior.footprint_m2
        if share < min_share:
            return (f"implausible map: the walkable region is {free_m2:.0f} m², only "
                    f"{100 * share:.0f} % of the building's {interior.footprint_m2:.0f} m² "
                    f"({read}); try {other}, a smaller --robot-radius, or annotate the doors")
    if rooms == 0:
        return (f"implausible map: no room found ({spaces} space{'s' if spaces != 1 else ''}, "
                f"{free_m2:.0f} m² walkable; {read}); try {other}, a smaller --robot-radius, "
                f"or annotate the rooms and doors")
    if spaces == 1 and free_m2 >= one_space_m2:
        return (f"implausible map: all {free_m2:.0f} m² is one space ({read}); try {other}, "
                f"or annotate the doors")
    return None


def _other_styles(kind: str) -> str:
    styles = {"line drawing": "lines", "filled plan": "blueprint", "wall raster": "lines"}
    mine = styles.get(kind)
    return "--style " + " or ".join(s for s in ("lines", "blueprint", "occupancy") if s != mine)
