"""A short free-standing partition drawn as its closed outline is wall (issue 9: floor848's
partition, about 0.26 x 2 m, stands free in a hall).

A generated line drawing (perception.synth, style ``lines``, a straight corridor 3 m wide)
gets, down the corridor's centre line, closed rectangle outlines (1 px pen) standing free:
partitions 0.1-0.4 m thick and at least 2.5 times as long (0.55-1.5 m, square to the
sheet or turned 30 degrees), and symbols that are no wall: a table 1.2 x 0.8 m, a desk
1.0 x 0.5 m, a cabinet 0.8 x 0.4 m (2:1), a square 0.7 m, a partition-sized outline
crossed corner to corner (a void or a shaft: a stroke inside it, no wall's outline). perception.drawing.line_walls
must make every partition wall (its outline and its hollow) and leave every symbol paper
inside. Before the fix, partitions under about 0.9 m were dropped as furniture symbols (the
spread of their pixels under 3:1) or as glyphs (under 0.6 m).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np
import pytest

from perception.drawing import line_walls
from perception.synth import generate

# (name, length m, thickness m, turn deg, stroke inside, wall?)
SHAPES = [
    ("partition 0.55 x 0.15", 0.55, 0.15, 0.0, False, True),
    ("partition 0.6 x 0.2", 0.6, 0.2, 0.0, False, True),
    ("partition 0.7 x 0.2 turned", 0.7, 0.2, 30.0, False, True),
    ("partition 1.0 x 0.1", 1.0, 0.1, 0.0, False, True),
    ("partition 1.5 x 0.2", 1.5, 0.2, 0.0, False, True),
    ("partition 1.2 x 0.4 turned", 1.2, 0.4, 30.0, False, True),
    ("table 1.2 x 0.8", 1.2, 0.8, 0.0, False, False),
    ("desk 1.0 x 0.5", 1.0, 0.5, 0.0, False, False),
    ("cabinet 0.8 x 0.4", 0.8, 0.4, 0.0, False, False),
    ("square 0.7", 0.7, 0.7, 0.0, False, False),
    ("crossed outline 0.8 x 0.3", 0.8, 0.3, 0.0, True, False),
]


@lru_cache(maxsize=None)
def drawing(m_per_px: float):
    """(walls, {name: (hollow mask, wall?)}) of the corridor drawing with the shapes."""
    p = generate(layout="straight", style="lines", seed=0, m_per_px=m_per_px,
                 corridor_width_m=3.0, rooms_per_side=8)
    img = p.image.copy()
    line = p.truth["corridors"][0]["centerline_px"]
    (x0, y0), (x1, _) = line[0], line[-1]
    x = x0 + 2.0 / m_per_px
    inside = {}
    for name, length, thick, turn, stroke, wall in SHAPES:
        cx = x + 0.75 / m_per_px
        box = ((cx, y0), (length / m_per_px, thick / m_per_px), turn)
        pts = np.round(cv2.boxPoints(box)).astype(np.int32)
        cv2.polylines(img, [pts], True, 0, 1)
        if stroke:  # corner to corner
            cv2.line(img, tuple(int(v) for v in pts[0]), tuple(int(v) for v in pts[2]), 0, 1)
        # the hollow: the rectangle shrunk by two pixels a side
        inner = ((cx, y0), (length / m_per_px - 4, thick / m_per_px - 4), turn)
        m = np.zeros(img.shape, np.uint8)
        cv2.fillPoly(m, [np.round(cv2.boxPoints(inner)).astype(np.int32)], 1)
        inside[name] = (m.view(bool), wall)
        x += 1.5 / m_per_px + 1.0 / m_per_px
    assert x < x1 - 1.0 / m_per_px, "the corridor is too short for the shapes"
    walls = line_walls(img < 128, m_per_px)
    return walls, inside


@pytest.mark.parametrize("m_per_px", [0.01, 0.02])
@pytest.mark.parametrize("name", [s[0] for s in SHAPES])
def test_partition_outlines_are_walls_symbols_are_not(name, m_per_px):
    walls, inside = drawing(m_per_px)
    hollow, wall = inside[name]
    share = float(walls[hollow].mean())
    if wall:
        assert share > 0.95, f"{name} at {m_per_px} m/px: {share:.0%} of its inside is wall"
    else:
        assert share < 0.05, f"{name} at {m_per_px} m/px: {share:.0%} of its inside is wall"
