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
