"""Hand-made centre lines and walked paths for the direction tests: the turn at each inner
point and the stations along a polyline. Points are ``(x, y)`` with y growing downwards
(pixels, or metres laid out the same way), so a positive turn is a right turn."""

from __future__ import annotations

import math

import numpy as np

from cognitive_map import turn_angle_deg


def turn_angles(pts) -> np.ndarray:
    """Signed turn (degrees, (-180, 180], right positive) at each inner point of ``pts``."""
    return np.array([turn_angle_deg(a, b, c) for a, b, c in zip(pts, pts[1:], pts[2:])])


def stations(pts) -> list[float]:
    """Distance along ``pts`` from its first point to each point (the units of ``pts``)."""
    return [0.0] + np.cumsum([math.dist(a, b) for a, b in zip(pts, pts[1:])]).tolist()


def station_of(pts, q) -> float:
    """Distance along ``pts`` to the foot of point ``q`` on it (the nearest point of it)."""
    cum = stations(pts)
    best = (math.inf, 0.0)
    for k, (a, b) in enumerate(zip(pts, pts[1:])):
        d = np.subtract(b, a)
        t = min(max(float(np.subtract(q, a) @ d) / float(d @ d), 0.0), 1.0)
        foot = np.add(a, t * d)
        best = min(best, (math.dist(foot, q), cum[k] + t * math.dist(a, b)))
    return best[1]


def plan_on_walk(rules, line, walk, gap_m: float, settle_m: float, walked_m_given=True):
    """``kbs.directions.plan_instructions`` on the hand-made centre line ``line`` (metres,
    1 m per "pixel", each point a node ``N0, N1, ...``, corridor width ``gap_m`` at every
    one) with the walked veto on the hand-made walked path ``walk`` (each node at its foot
    on it, kept in walking order): ``(instructions, dropped, node_m, cum)``; ``node_m`` the
    nodes' walked metres, ``cum`` the centre line's."""
    from kbs.directions import plan_instructions
    from kbs.walked import Walked, heading_change

    nodes = [f"N{i}" for i in range(len(line))]
    cum = stations(line)
    node_m = np.maximum.accumulate([station_of(walk, q) for q in line])
    w = Walked(px=np.asarray(walk, float), length_m=stations(walk)[-1], node_m=node_m,
               node_px=np.asarray(line, float))
    end = len(line) - 1

    def walked_turn(a, b, away, chord_m=settle_m):
        return heading_change(w, 1.0, float(node_m[a]), float(node_m[b]), away, chord_m,
                              0.0, float(node_m[end]))

    out, dropped = plan_instructions(
        nodes, cum, np.round(turn_angles(line), 2), 0, end, {}, [gap_m] * len(line),
        rules.turning_threshold_deg, lambda a: rules.band_for(a).merge, walked_turn,
        (lambda i: float(node_m[i])) if walked_m_given else None, settle_m=settle_m)
    return out, dropped, node_m, cum
