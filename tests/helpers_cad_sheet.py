"""Colour CAD sheets drawn from the generator's ground truth (``perception.synth``), for the
drawing tests: the plan redrawn ``K`` times finer, its walls as 1-px outlines of their
thickness, its doors as a leaf and a quarter swing. Pixels ``(col, row)`` of the sheet;
``s`` is its metres per pixel (the plan's ``m_per_px / K``).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

K = 2  # the CAD sheet is K times finer than the synth's plan (0.025 m/px)


def sheet_px(p, k=K):
    """A plan pixel ``(col, row)`` on the sheet ``k`` times finer (pixel centres kept)."""
    return ((p[0] + 0.5) * k - 0.5, (p[1] + 0.5) * k - 0.5)


def label_at(labels, px, k=K) -> int:
    """The value of the plan-grid image ``labels`` (the generator's, e.g. ``space_labels``)
    under the sheet pixel ``px`` ``(col, row)``."""
    r, c = int(round((px[1] + 0.5) / k - 0.5)), int(round((px[0] + 0.5) / k - 0.5))
    return int(labels[r, c])


def sheet_poly(pts, k=K):
    return np.array([sheet_px(p, k) for p in pts], np.float64)


def fill(mask, pts):
    """``pts`` (sheet px, float) filled into ``mask`` with 1, at sub-pixel precision."""
    cv2.fillPoly(mask, [np.rint(pts * 16).astype(np.int32)], 1, cv2.LINE_8, 4)


def floor_and_walls(t, k=K):
    """``(s, free, edge)`` of the truth ``t`` on the sheet: metres per pixel, the floor
    (rooms, corridors, door and entrance openings; uint8 0/1) and the walls drawn as the
    outline of their thickness (the floor grown by a wall's thickness, less the floor; its
    1-px edge each side; bool)."""
    s = t["m_per_px"] / k
    h, w = t["shape"][0] * k, t["shape"][1] * k
    free = np.zeros((h, w), np.uint8)
    for r in t["rooms"]:
        fill(free, sheet_poly(r["polygon_px"], k))
    for c in t["corridors"]:
        fill(free, sheet_poly(c["space_polygon_px"], k))
    for d in t["doors"] + t["entrances"]:
        fill(free, sheet_poly(d["opening_px"], k))
    wt = int(round(t["wall_m"] / s))
    wall = cv2.dilate(free, np.ones((2 * wt + 1, 2 * wt + 1), np.uint8)) & (1 - free)
    edge = (wall > 0) & (cv2.erode(wall, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_CONSTANT) == 0)
    return s, free, edge


def door_swings(t, shape, k=K) -> np.ndarray:
    """Each door of ``t``: its leaf standing into its room from the hinge and its quarter
    swing, 1 px lines (uint8 0/1 of ``shape``, the sheet's)."""
    s = t["m_per_px"] / k
    rooms = {r["id"]: r for r in t["rooms"]}
    doors = np.zeros(shape, np.uint8)
    for d in t["doors"]:
        q = sheet_poly(d["opening_px"], k)
        c = q.mean(axis=0)
        # the opening's long axis runs along the wall; the leaf stands into the room
        e0, e1 = q[1] - q[0], q[2] - q[1]
        along = e0 if np.hypot(*e0) > np.hypot(*e1) else e1
        along = along / np.hypot(*along)
        n = np.array([-along[1], along[0]])
        if (np.array(sheet_px(rooms[d["room"]]["label_px"], k)) - c) @ n < 0:
            n = -n
        half_t = min(np.hypot(*e0), np.hypot(*e1)) / 2
        width = d["width_m"] / s
        hinge = c - along * width / 2 + n * half_t
        tip = hinge + n * width
        cv2.line(doors, tuple(np.rint(hinge).astype(int)), tuple(np.rint(tip).astype(int)), 1, 1)
        a0, a1 = math.degrees(math.atan2(n[1], n[0])), math.degrees(math.atan2(along[1], along[0]))
        lo, hi = sorted((a0, a1))
        if hi - lo > 180:
            lo, hi = hi, lo + 360
        cv2.ellipse(doors, tuple(np.rint(hinge).astype(int)), (int(round(width)),) * 2, 0, lo, hi, 1, 1)
    return doors
