"""OpenCV drawing primitives in sub-pixel precision, straight into one ``uint8`` image.

Coordinates are pixels ``(col, row)`` floats (pixel centre at integer coordinates); they are
passed to OpenCV as fixed-point integers with ``SHIFT`` fractional bits, so a polygon edge
lands within half a pixel of its true place at any rotation. Nothing here allocates an array
of the image's size: big plans hold only the image.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

SHIFT = 4
ONE = 1 << SHIFT


def fixed(pts) -> np.ndarray:
    return np.round(np.asarray(pts, dtype=np.float64) * ONE).astype(np.int32)


def fill(img: np.ndarray, pts, value: int) -> None:
    """Fill the polygon ``pts`` (pixels) with ``value``."""
    cv2.fillPoly(img, [fixed(pts)], int(value), lineType=cv2.LINE_8, shift=SHIFT)


def line(img: np.ndarray, a, b, value: int, thickness: int = 1) -> None:
    cv2.line(img, tuple(int(v) for v in fixed(a)), tuple(int(v) for v in fixed(b)),
             int(value), thickness, cv2.LINE_8, SHIFT)


def arc(img: np.ndarray, centre, radius: float, start_deg: float, end_deg: float, value: int,
        thickness: int = 1) -> None:
    """A circular arc from ``start_deg`` to ``end_deg`` (image angles: 0 = +col, 90 = +row)."""
    c = tuple(int(v) for v in fixed(centre))
    r = int(round(radius * ONE))
    cv2.ellipse(img, c, (r, r), 0.0, float(start_deg), float(end_deg), int(value), thickness,
                cv2.LINE_8, SHIFT)


def angle_deg(v) -> float:
    """Image angle of direction ``v`` (col, row), degrees in [0, 360)."""
    return math.degrees(math.atan2(v[1], v[0])) % 360.0
