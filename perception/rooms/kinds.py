"""Corridor or room: a space is a corridor when it is long for its width
(docs/rooms.md, "Corridor or room")."""

from __future__ import annotations

import math

import cv2
import numpy as np

#: an island of a space (a hole of its mask holding no free pixel: a table, a pillar, a
#: block of seats) is filled in for the width when it is under this across, as
#: :func:`perception.wall_lines.structure` tells clutter from structure (a wall network
#: spans a room; furniture is smaller); a courtyard or a block of rooms is larger
ISLAND_MAX_M = 4.0


def _classify(labels, dist, m_per_px, doorways, elongation, area=None, clutter=None):
    """``{space: "corridor" | "room"}`` of ``labels`` (int, rows x cols, 0 = no space) with
    ``dist`` the clearance (px, float) of the free space: area / width² at least
    ``elongation`` (or 0.6 of it with three doorways or more) is a corridor, width four
    times the mean clearance of the space with its islands filled in (:func:`_filled`;
    ``clutter``, bool like ``labels``: the not-free pixels of free-standing obstacles, when
    the caller has them, else found here). ``area``: the spaces' pixel counts."""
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
    width = 4.0 * mean_d  # exact for a strip: mean clearance = width / 4
    area = area.copy()
    # spaces with islands (furniture, pillars standing free in them) are measured again with
    # the islands filled in: a furnished room's tables lower its mean clearance, a hall's
    # pillars its too, but neither makes it narrower
    for k in _with_islands(labels, m_per_px, clutter, n):
        a, w = _filled(labels, labels > 0, int(k), m_per_px)
        if a > 0:
            area[k], width[k] = a, w
    n_doors = np.zeros(n + 1, np.int64)
    for d in doorways:
        for s_ in set(d.spaces):
            if 0 < s_ <= n:
                n_doors[s_] += 1
    kinds = {}
    for k in range(1, n + 1):
        if area[k] == 0:
            continue
        el = area[k] / max(width[k] * width[k], 1.0)
        corridor = el >= elongation or (el >= 0.6 * elongation and n_doors[k] >= 3)
        kinds[k] = "corridor" if corridor else "room"
    return kinds


def _with_islands(labels: np.ndarray, m_per_px: float, clutter, n: int) -> np.ndarray:
    """The spaces of ``labels`` that some piece of ``clutter`` (bool, the same grid; None:
    :func:`perception.wall_lines.clutter_mask` of the labels' free space) touches (3 x 3):
    those that may have islands."""
    if clutter is None:
        from perception.wall_lines import clutter_mask, structure

        free = labels > 0
        clutter = clutter_mask(free, structure(free, m_per_px, ISLAND_MAX_M))
    if clutter is None or not clutter.any():
        return np.zeros(0, np.int64)
    u8 = np.ascontiguousarray(clutter).view(np.uint8)
    x, y, w, h = cv2.boundingRect(u8)
    r0, c0 = max(0, y - 1), max(0, x - 1)
    r1, c1 = min(labels.shape[0], y + h + 1), min(labels.shape[1], x + w + 1)
    near = cv2.dilate(u8[r0:r1, c0:c1], np.ones((3, 3), np.uint8)) > 0
    got = np.bincount(labels[r0:r1, c0:c1][near], minlength=n + 1)
    got[0] = 0
    return np.flatnonzero(got)


def _filled(labels: np.ndarray, free: np.ndarray, k: int, m_per_px: float,
            island_max_m: float = ISLAND_MAX_M) -> tuple[float, float]:
    """``(area px, width px)`` of space ``k`` of ``labels`` (int, rows x cols) with its
    islands filled in: the holes of its mask (8-connected components of what is not the
    space, off the edge of its box) that hold no pixel of ``free`` (bool, the same grid) and
    are under ``island_max_m`` across (a table, a pillar, seats; not a courtyard, not a
    room inside it). Width = four times the mean clearance to the walls of ``free`` with the
    islands free. ``(0, 0)`` for an empty space."""
    sel = labels == k
    if not sel.any():
        return 0.0, 0.0
    x0, y0, ww, hh = cv2.boundingRect(sel.view(np.uint8))
    pad = int(math.ceil(2.0 / m_per_px))
    r0, c0 = max(0, y0 - pad), max(0, x0 - pad)
    r1, c1 = min(labels.shape[0], y0 + hh + pad), min(labels.shape[1], x0 + ww + pad)
    m = sel[r0:r1, c0:c1]
    fr = np.ascontiguousarray(free[r0:r1, c0:c1])
    # the holes: components of the rest of the box off its edge (the box is the space's
    # own, padded: its edge is outside the space)
    rest = (~m).view(np.uint8)
    nh, hl, st, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
    if nh > 2:
        x, y, w, h = (st[:, i] for i in range(4))
        rh, rw = m.shape
        hole = (x > 0) & (y > 0) & (x + w < rw) & (y + h < rh)
        hole &= np.maximum(w, h) * m_per_px < island_max_m
        hole[0] = False
        if hole.any():
            hole &= np.bincount(hl[fr], minlength=nh) == 0   # no free pixel: no space in it
        if hole.any():
            isl = hole.view(np.uint8).take(hl).view(bool)
            m = m | isl
            fr = fr | isl
    dist = cv2.distanceTransform(fr.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return float(np.count_nonzero(m)), 4.0 * float(dist[m].mean())


def elongation(labels: np.ndarray, free: np.ndarray, k: int, m_per_px: float) -> float:
    """``area / width²`` of space ``k`` of ``labels`` (int, rows x cols), width four times
    its mean clearance to the walls of ``free`` (bool, the same grid) with its islands
    filled in (:func:`_filled`), as :func:`_classify` measures it; 0 for an empty space."""
    a, w = _filled(labels, free, k, m_per_px)
    return a / max(w * w, 1.0) if a > 0 else 0.0
