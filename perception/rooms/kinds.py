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
#: the distance transform of a space measured again with its islands filled in: the 5 x 5
#: chamfer mask (within 2 % of the Euclidean distance; the precise one takes 2.5 times as
#: long, and the space's width only decides whether area / width² is over 5)
REFILL_MASK = cv2.DIST_MASK_5


def _classify(labels, dist, m_per_px, doorways, elongation, area=None, clutter=None):
    """``{space: "corridor" | "room"}`` of ``labels`` (int, rows x cols, 0 = no space) with
    ``dist`` the clearance (px, float) of the free space: area / width² at least
    ``elongation`` (or 0.6 of it with three doorways or more) is a corridor, width four
    times the mean clearance of the space with its islands filled in (:func:`_refilled`).
    ``area``: the spaces' pixel counts. ``clutter`` (bool, the same grid, or None): the
    not-free pixels of obstacles standing apart from every wall
    (:func:`perception.wall_lines.clutter_mask`), when the caller has them: only the spaces
    they touch can have islands (a plan with no clutter is measured once)."""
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
    n_doors = np.zeros(n + 1, np.int64)
    for d in doorways:
        for s_ in set(d.spaces):
            if 0 < s_ <= n:
                n_doors[s_] += 1
    # the spaces that would be corridors are measured again with their islands (furniture,
    # pillars standing free in them) filled in: a furnished room's tables lower its mean
    # clearance, a hall's pillars its too, but neither makes it narrower (filling can only
    # widen a space far more than it adds to its area, so a room stays a room and needs no
    # second look)
    el = area / np.maximum(width * width, 1.0)
    maybe = (el >= 0.6 * elongation) & (area > 0)
    maybe[0] = False
    if clutter is not None and maybe.any():
        maybe &= _touched(labels, clutter, n)
    if maybe.any():
        got = _refilled(labels, m_per_px, np.flatnonzero(maybe), within=clutter)
        if got is not None:
            ks, f_area, f_width = got
            area = area.copy()
            area[ks], width[ks] = f_area, f_width
    kinds = {}
    for k in range(1, n + 1):
        if area[k] == 0:
            continue
        el = area[k] / max(width[k] * width[k], 1.0)
        corridor = el >= elongation or (el >= 0.6 * elongation and n_doors[k] >= 3)
        kinds[k] = "corridor" if corridor else "room"
    for k in _wide_both_ways(labels, dist, [k for k, v in kinds.items() if v == "corridor"], m_per_px):
        kinds[k] = "room"
    return kinds


#: A corridor is long even for its widest part: a space whose walked length (its geodesic
#: diameter) is under this many times the widest disc it holds is wide in both directions,
#: a hall or lobby with arms, however its area compares with its mean width. A strip has
#: length / widest disc = length / width, which is over 5 for any strip the area test calls
#: a corridor; the hotel's Lobby (L1 of hotel.building.yaml: a 19 x 12 m hall with the
#: entrance, arms to the restaurant door and the stair) has 33.9 m / 13.6 m = 2.5; the
#: hotel's L2 corridor 12.9, the test halls 6 m x 40 m and 10 m x 90 m 6.7 and 9.
HALL_LENGTH_FACTOR = 3.0
#: ... and only a space wider than any passage is measured so: one holding a disc at least
#: this across (metres). Corridors and hallways are 1-4 m wide (the hotel's L2 corridor
#: holds a disc of 3.4 m); a flat's hallway with three doors, 2 m by 5 m, is short for its
#: width too, but it is a hallway (the doors clause), and so is 889_05's 9 m² space with
#: three doors (a disc of 2.2 m). The wide halls that are corridors are long (above).
HALL_MIN_DISC_M = 6.0


def _wide_both_ways(labels: np.ndarray, dist: np.ndarray, spaces: list[int],
                    m_per_px: float) -> list[int]:
    """The spaces among ``spaces`` (labels of ``labels``, int rows x cols) that are wide in
    both directions: the widest disc in the space (twice its largest clearance ``dist``, px)
    at least :data:`HALL_MIN_DISC_M` across, and its geodesic diameter under
    :data:`HALL_LENGTH_FACTOR` times that disc. The diameter by two sweeps of Dijkstra
    (8-neighbours) on a grid of cells an eighth of that disc across; a space whose bounding
    box is already that long is not measured."""
    from scipy import ndimage as ndi

    if not spaces:
        return []
    objs = ndi.find_objects(labels)
    wide = ndi.maximum(dist, labels, index=spaces)
    out = []
    for k, r in zip(spaces, np.atleast_1d(wide)):
        sl = objs[k - 1] if k - 1 < len(objs) else None
        d = 2.0 * float(r)
        if sl is None or d * m_per_px < HALL_MIN_DISC_M:
            continue
        h, w = sl[0].stop - sl[0].start, sl[1].stop - sl[1].start
        if max(h, w) >= HALL_LENGTH_FACTOR * d:
            continue
        if _geodesic_length(labels[sl] == k, max(1, int(d / 8))) < HALL_LENGTH_FACTOR * d:
            out.append(k)
    return out


def _geodesic_length(mask: np.ndarray, cell: int) -> float:
    """The geodesic diameter (px) of ``mask`` (bool rows x cols) on cells of ``cell`` px
    (a cell holding any pixel of the mask is in it): two sweeps of Dijkstra, steps 1 and
    √2 cells, plus one cell."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    r, c = np.nonzero(mask)
    if r.size == 0:
        return 0.0
    rr, cc = (r - r.min()) // cell, (c - c.min()) // cell
    h, w = int(rr.max()) + 1, int(cc.max()) + 1
    idx = np.full((h, w), -1, np.int64)
    idx[rr, cc] = 0
    gr, gc = np.nonzero(idx == 0)
    idx[gr, gc] = np.arange(gr.size)
    src, dst, wt = [], [], []
    for dr, dc, step in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        a = idx[:h - dr, max(0, -dc):w - max(0, dc)]
        b = idx[dr:, max(0, dc):w - max(0, -dc)]
        ok = (a >= 0) & (b >= 0)
        src.append(a[ok])
        dst.append(b[ok])
        wt.append(np.full(int(ok.sum()), step))
    n = gr.size
    g = coo_matrix((np.concatenate(wt), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)).tocsr()
    d0 = dijkstra(g, directed=False, indices=0)
    d0[~np.isfinite(d0)] = -1.0
    d1 = dijkstra(g, directed=False, indices=int(np.argmax(d0)))
    d1[~np.isfinite(d1)] = -1.0
    return (float(d1.max()) + 1.0) * cell


def _touched(labels: np.ndarray, clutter: np.ndarray, n: int) -> np.ndarray:
    """bool (n + 1): the spaces of ``labels`` a pixel of ``clutter`` (bool, the same grid)
    touches (3 x 3); the work is done on the box of the clutter."""
    out = np.zeros(n + 1, bool)
    u8 = np.ascontiguousarray(clutter).view(np.uint8)
    x, y, w, h = cv2.boundingRect(u8)
    if w == 0 or h == 0:
        return out
    r0, c0 = max(0, y - 1), max(0, x - 1)
    r1, c1 = min(labels.shape[0], y + h + 1), min(labels.shape[1], x + w + 1)
    near = cv2.dilate(u8[r0:r1, c0:c1], np.ones((3, 3), np.uint8)).view(bool)
    got = np.bincount(labels[r0:r1, c0:c1][near], minlength=n + 1)[:n + 1] > 0
    out |= got
    out[0] = False
    return out


def _refilled(labels: np.ndarray, m_per_px: float, spaces: np.ndarray, *,
              within: np.ndarray | None = None, island_max_m: float = ISLAND_MAX_M):
    """``(spaces with islands, their areas px, their widths px)`` among ``spaces`` of
    ``labels`` (int, rows x cols, 0 = no space), with the islands filled in, or None when
    none has one. An island of space k: a component (8-connected) of the pixels of no space,
    off the grid's edge and under ``island_max_m`` across, whose every 8-neighbour outside it
    is a pixel of k (a table, a pillar standing in a room; not a piece between two spaces,
    nor a wall). Islands are looked for in the box of ``within`` (bool, the same grid: the
    clutter; None: everywhere). Width: four times the mean clearance to the pixels of no
    space with the islands free (:data:`REFILL_MASK`), on the box of the spaces with islands
    and 2 m around (a clearance is measured within 2 m of a wall, or it is exact), from
    every other row and column as :func:`_classify` measures it (every pixel when a space
    has under 100 such samples)."""
    rows, cols = labels.shape
    if within is not None:
        x, y, w, h = cv2.boundingRect(np.ascontiguousarray(within).view(np.uint8))
        if w == 0 or h == 0:
            return None
        # a pixel of margin: a piece cut by the box's edge is no island
        r0, c0 = max(0, y - 2), max(0, x - 2)
        r1, c1 = min(rows, y + h + 2), min(cols, x + w + 2)
    else:
        r0, c0, r1, c1 = 0, 0, rows, cols
    lab = labels[r0:r1, c0:c1]
    hh, ww = lab.shape
    # (components without their stats: a tenth of the time; the few candidates' boxes are
    # measured from their own pixels below)
    m, cl = cv2.connectedComponents((lab == 0).view(np.uint8), connectivity=8, ltype=cv2.CV_32S)
    if m <= 2:
        return None
    cand = np.ones(m, bool)
    cand[0] = False
    for edge_px in (cl[0], cl[-1], cl[:, 0], cl[:, -1]):   # off the box's edge
        cand[edge_px] = False
    lim = island_max_m / m_per_px
    cand &= np.bincount(cl.ravel(), minlength=m) < lim * lim
    if not cand.any():
        return None
    rr, cc = np.nonzero(cand.view(np.uint8).take(cl))
    ids = cl[rr, cc]
    # each candidate's box: rows are in order, columns sorted within each piece
    order = np.lexsort((cc, ids))
    si, sr, sc = ids[order], rr[order], cc[order]
    first = np.r_[0, np.flatnonzero(np.diff(si)) + 1]
    last = np.r_[first[1:] - 1, si.size - 1]
    span = np.zeros(m, np.int64)
    span[si[first]] = np.maximum(np.maximum.reduceat(sr, first) - np.minimum.reduceat(sr, first),
                                 sc[last] - sc[first]) + 1
    cand &= span < lim
    # the labels around each candidate pixel (8 neighbours, off the piece): an island of k
    # has k and only k there (at its edge), or only its own pixels (inside it)
    n = int(labels.max())
    lo = np.full(rr.size, n + 1, np.int64)
    hi = np.zeros(rr.size, np.int64)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == dc == 0:
                continue
            r2, c2 = rr + dr, cc + dc              # inside the box: no candidate is on its edge
            same = cl[r2, c2] == ids
            v = lab[r2, c2].astype(np.int64)
            hi = np.maximum(hi, np.where(same, 0, v))
            lo = np.minimum(lo, np.where(same, n + 1, v))
    edge = (hi == lo) & (hi > 0)
    inside = (hi == 0) & (lo == n + 1)
    n_bad = np.bincount(ids, weights=~(edge | inside), minlength=m)
    n_edge = np.bincount(ids, weights=edge, minlength=m)
    k_sum = np.bincount(ids, weights=np.where(edge, hi, 0).astype(np.float64), minlength=m)
    ok = cand & (n_bad == 0) & (n_edge > 0)
    own = np.zeros(m, np.int64)
    own[ok] = np.rint(k_sum[ok] / np.maximum(n_edge[ok], 1)).astype(np.int64)
    want = np.zeros(n + 2, bool)
    want[spaces] = True
    own[~want[own]] = 0
    if not own.any():
        return None
    ks = np.unique(own[own > 0])
    fill = own[ids]
    keep = fill > 0
    fr, fc, fk = rr[keep] + r0, cc[keep] + c0, fill[keep]
    # the box of the spaces with islands, 2 m around
    sel = np.zeros(n + 2, bool)
    sel[ks] = True
    bx, by, bw, bh = cv2.boundingRect(sel.view(np.uint8).take(labels))
    pad = int(math.ceil(2.0 / m_per_px))
    y0, x0 = max(0, by - pad), max(0, bx - pad)
    flab = labels[y0:by + bh + pad, x0:bx + bw + pad].copy()
    flab[fr - y0, fc - x0] = fk.astype(flab.dtype)
    fd = cv2.distanceTransform((flab > 0).view(np.uint8), cv2.DIST_L2, REFILL_MASK)
    nl = n + 1
    f_area = np.bincount(flab.ravel(), minlength=nl)[ks].astype(np.float64)
    fs = flab[::2, ::2]
    f_n = np.bincount(fs.ravel(), minlength=nl)[ks]
    if f_n.min() >= 100:
        f_mean = np.bincount(fs.ravel(), weights=fd[::2, ::2].ravel().astype(np.float64),
                             minlength=nl)[ks] / f_n
    else:
        f_mean = np.bincount(flab.ravel(), weights=fd.ravel().astype(np.float64),
                             minlength=nl)[ks] / np.maximum(f_area, 1.0)
    return ks, f_area, 4.0 * f_mean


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
    filled in (:func:`_filled`), as :func:`_classify` measures it (there by the 5 x 5
    chamfer distance, :data:`REFILL_MASK`; here exact, for one space); 0 for an empty space."""
    a, w = _filled(labels, free, k, m_per_px)
    return a / max(w * w, 1.0) if a > 0 else 0.0
