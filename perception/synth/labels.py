"""Raster ground truth: the spaces of a truth file as a label image, for scoring room
segmentation (ipa-style recall/precision) against perception's ``PlanModel.labels``."""

from __future__ import annotations

import cv2
import numpy as np


def space_labels(truth: dict, corridors: bool = True) -> np.ndarray:
    """``int32`` array of ``truth["shape"]``: 0 = not a space (walls, outside), ``i + 1`` =
    room ``truth["rooms"][i]``, then (with ``corridors``) ``len(rooms) + j + 1`` = corridor
    ``truth["corridors"][j]``. Door openings belong to no space. Polygons are filled with
    OpenCV at 1/16 px precision; the result is as exact as the drawing."""
    out = np.zeros(tuple(truth["shape"]), np.int32)
    polys = [r["polygon_px"] for r in truth["rooms"]]
    if corridors:
        polys += [c["space_polygon_px"] for c in truth["corridors"]]
    n_rooms = len(truth["rooms"])
    # corridors first so room interiors win where a corridor's mitre touches a room's wall
    order = list(range(n_rooms, len(polys))) + list(range(n_rooms))
    for i in order:
        pts = np.round(np.asarray(polys[i], np.float64) * 16).astype(np.int32)
        cv2.fillPoly(out, [pts], int(i + 1), lineType=cv2.LINE_8, shift=4)
    return out
