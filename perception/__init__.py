"""Image processing: from a floor plan to the facts the rule engine reasons about.

Never imports ``kbs`` or experta. The public entry point is :func:`perception.pipeline.perceive`
(re-exported here lazily, so importing :mod:`perception.errors` stays free of OpenCV and
scipy). What it produces, the plan's facts, is the neutral package :mod:`cognitive_map`.
"""

from __future__ import annotations


def __getattr__(name: str):
    if name == "perceive":
        from perception.pipeline import perceive
        return perceive
    raise AttributeError(f"module 'perception' has no attribute {name!r}")
