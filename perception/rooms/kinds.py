"""Corridor or room: a space is a corridor when it is long for its width
(docs/rooms.md, "Corridor or room")."""

from __future__ import annotations

import numpy as np


def _classify(labels, dist, m_per_px, doorways, elongation, area=None):
    lab = labels.ravel()
    if area is None:
        area = np.bincount(lab)
    n = area.size - 1
    if n == 0:
        return {}
    area = area.astype(np.float64)
    # the mean clearance of a space from every other row and column: a quarter of the
    # work, and within a fraction of a pixel for any space with a hundred samples or more;
    # when some space has fewer, every pixel is measured
    sub, sd = labels[::2, ::2], dist[::2, ::2]
    on = sub > 0
    sv = sub[on]
    n_sub = np.bincount(sv, minlength=n + 1)
    if n_sub[1:][area[1:] > 0].min(initial=1 << 30) >= 100:
        # float64 weights given: bincount's own conversion of float32 is twice as slow
        sum_d = np.bincount(sv, weights=sd[on].astype(np.float64), minlength=n + 1)
        mean_d = sum_d / np.maximum(n_sub, 1)
    else:
        on = lab > 0
        sum_d = np.bincount(lab[on], weights=dist.ravel()[on].astype(np.float64), minlength=n + 1)
        mean_d = sum_d / np.maximum(area, 1.0)
    n_doors = np.zeros(n + 1, np.int64)
    for d in doorways:
        for s_ in set(d.spaces):
            if 0 < s_ <= n:
                n_doors[s_] += 1
    kinds = {}
    for k in range(1, n + 1):
        if area[k] == 0:
            continue
        width = 4.0 * mean_d[k]  # exact for a strip: mean clearance = width / 4
        el = area[k] / max(width * width, 1.0)
        corridor = el >= elongation or (el >= 0.6 * elongation and n_doors[k] >= 3)
        kinds[k] = "corridor" if corridor else "room"
    return kinds


def elongation(labels: np.ndarray, free: np.ndarray, k: int, m_per_px: float) -> float:
    """``area / width²`` of space ``k`` of ``labels`` (int, rows x cols), width four times
    its mean clearance to the walls of ``free`` (bool, the same grid), as :func:`_classify`
    measures it; 0 for an empty space."""
    import math

    import cv2

    sel = labels == k
    if not sel.any():
        return 0.0
    x0, y0, ww, hh = cv2.boundingRect(sel.view(np.uint8))
    pad = int(math.ceil(2.0 / m_per_px))
    r0, c0 = max(0, y0 - pad), max(0, x0 - pad)
    r1, c1 = min(labels.shape[0], y0 + hh + pad), min(labels.shape[1], x0 + ww + pad)
    dist = cv2.distanceTransform(np.ascontiguousarray(free[r0:r1, c0:c1]).view(np.uint8),
                                 cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    m = sel[r0:r1, c0:c1]
    width = 4.0 * float(dist[m].mean())
    return float(np.count_nonzero(m)) / max(width * width, 1.0)
