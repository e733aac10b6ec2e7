"""The generated ``suite`` plans as the direction tests read them (perceived as the benchmark
does, ``perception.pipeline.perceive_array``), and the rule base's word for a truth angle."""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=4)
def suite_plan(seed: int):
    """``(plan model, truth)`` of ``generate("suite", seed=seed)``, perceived once per seed."""
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate("suite", seed=seed)
    tr = plan.truth
    return perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="test"), tr


def band_word(rules, angle: float) -> str:
    """The band word ``rules`` give a turn of ``angle`` degrees (positive right)."""
    b = rules.band_for(abs(angle))
    return b.left if angle < 0 else b.right
