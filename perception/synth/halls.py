"""Wide halls drawn over a generated straight plan: rows of square pillars, or a concourse
with blocks of seating staggered along it. The pillars and seating are obstacles in the
image only (walls to perception); the truth is the straight plan's, since every walk along
the hall still follows its centre line and passes the same doors in the same order.

Pixels are ``(col, row)``; sizes in metres, at ``m_per_px`` (default 0.05).
"""

from __future__ import annotations

import numpy as np

from perception.synth import SynthPlan, generate


def _axis(plan: SynthPlan) -> tuple[float, float, float]:
    """``(x0, x1, y)`` of the straight plan's corridor centre line (pixels)."""
    line = plan.truth["corridors"][0]["centerline_px"]
    return float(line[0][0]), float(line[-1][0]), float(line[0][1])


def pillared_hall(seed: int, width_m: float, rows: int, *, pitch_m: float = 4.0,
                  pillar_m: float = 0.8, rooms_per_side: int = 10,
                  m_per_px: float = 0.05) -> tuple[np.ndarray, SynthPlan]:
    """A straight hall ``width_m`` wide with rooms on both walls and ``rows`` rows of square
    pillars ``pillar_m`` across every ``pitch_m`` from 4 m in (0: none; 1: down its middle;
    2: at a third and two thirds of its width). Returns ``(image, plan)``."""
    plan = generate(layout="straight", seed=seed, corridor_width_m=width_m,
                    rooms_per_side=rooms_per_side, m_per_px=m_per_px)
    img = plan.image.copy()
    x0, x1, y0 = _axis(plan)
    h = pillar_m / m_per_px / 2
    offs = {0: [], 1: [0.0], 2: [-width_m / 6, width_m / 6]}[rows]
    for off in offs:
        yc = y0 + off / m_per_px
        for x in np.arange(x0 + 4 / m_per_px, x1 - 2 / m_per_px, pitch_m / m_per_px):
            img[int(yc - h):int(yc + h), int(x - h):int(x + h)] = 0
    return img, plan


def seated_concourse(seed: int, rooms_per_side: int, *, width_m: float = 10.0,
                     open_m: float = 15.0, m_per_px: float = 0.05) -> tuple[np.ndarray, SynthPlan]:
    """A straight concourse ``width_m`` wide, ``rooms_per_side`` rooms on each wall (50: over
    200 m long), open for its first ``open_m`` and then with blocks of seating (2-4 m by
    1-1.6 m, seeded) every 9 m, 2.2 m either side of its middle in turn. Returns
    ``(image, plan)``."""
    plan = generate(layout="straight", seed=seed, corridor_width_m=width_m,
                    rooms_per_side=rooms_per_side, m_per_px=m_per_px)
    img = plan.image.copy()
    x0, x1, y0 = _axis(plan)
    rng = np.random.default_rng(seed)
    for k, x in enumerate(np.arange(x0 + open_m / m_per_px, x1 - 10 / m_per_px, 9 / m_per_px)):
        off = (2.2 if k % 2 else -2.2) / m_per_px + rng.uniform(-0.5, 0.5) / m_per_px
        w, h = rng.uniform(2, 4) / m_per_px, rng.uniform(1.0, 1.6) / m_per_px
        r0, c0 = int(y0 + off - h / 2), int(x - w / 2)
        img[r0:int(r0 + h), c0:int(c0 + w)] = 0
    return img, plan
