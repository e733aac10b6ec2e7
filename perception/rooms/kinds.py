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
