"""Doorways detected: saddles of the clearance between wider spaces (steps 1-7 of
docs/rooms.md, "Doors detected"), their narrowest chords, the cuts, labelling and
merging of the fragments."""

from __future__ import annotations

import math

import cv2
import numpy as np

from perception.rooms.chords import _Rays, _best_chord, _chord, _ipt, _sides_of
from perception.rooms.fill import _edt, _fill_through_holes
from perception.rooms.merging import _merge_small
from perception.rooms.openings import (_clear_openings, _closed_plan, _line_chords,
                                       _narrowing_once_closed, _within_corridor)
from perception.rooms.spaces import Doorway


# Ridge directions (d_row, d_col) and the perpendicular of each: a doorway's centre is a
# maximum of clearance across the passage and a minimum along it.
_DIRS = [((0, 1), (1, 0)), ((1, 0), (0, 1)), ((1, 1), (1, -1)), ((1, -1), (1, 1))]


_REACH = 2


def _doorway_candidates(free, dist, m, door_width_m, contrast, rise_m, gap_min_m,
                        opening=None):
    """Centre points of narrow passages between wider spaces.

    A candidate pixel is a saddle of the clearance: not lower than its two neighbours
    across some direction and not higher than its two neighbours along the perpendicular
    (strictly lower than one of them, so a plateau counts once at each end). Its passage is
    accepted when its clear width (2 * clearance - 1 px) is within [gap_min_m, door max] and
    the largest clearance near each side, one window away along the passage, is at least
    ``contrast`` times and ``rise_m`` above its own. Returns (rows, cols, clearance_px,
    ridge direction index) of one point per passage (the narrowest of each cluster).
    """
    s_lo = (gap_min_m / m + 1.0) / 2.0
    s_hi = ((opening[0] if opening else door_width_m[1]) / m + 1.0) / 2.0
    k = 2 if m < 0.04 else 1  # compare over ~5-10 cm so pixel noise is not a saddle
    tol_across, tol_along = np.float32(0.5), np.float32(0.25)
    # shifted views of a padded copy (pad 0 = wall, so nothing at the border is a saddle),
    # a band of rows at a time so the temporaries stay in cache
    rows, cols = dist.shape
    padded = cv2.copyMakeBorder(dist, k, k, k, k, cv2.BORDER_CONSTANT, value=0)
    cand = [[] for _ in _DIRS]
    step = 32
    for r0 in range(0, rows, step):
        r1 = min(rows, r0 + step)
        d = dist[r0:r1]
        band = free[r0:r1] & (d >= s_lo) & (d <= s_hi)
        if not band.any():
            continue

        def nb(dr, dc):
            return padded[k + dr * k + r0:k + dr * k + r1, k + dc * k:k + dc * k + cols]

        # the tolerances added to the pixel's own clearance once, not to every neighbour's
        # (the same test up to float32 rounding at the tolerance's edge)
        d_up, d_down = d + tol_across, d - tol_along
        for i, (u, v) in enumerate(_DIRS):
            # u: along the passage (ridge); v: across it; the tolerances absorb the EDT's
            # sub-pixel ripple on digitised (scanned) walls
            sad = (band & (d_up >= np.maximum(nb(*v), nb(-v[0], -v[1])))
                   & (d_down <= np.minimum(nb(*u), nb(-u[0], -u[1]))))
            j = np.flatnonzero(sad)
            if j.size:
                cand[i].append(j + r0 * cols)
    cand = [(np.concatenate(c) if c else np.zeros(0, np.int64)) for c in cand]
    cand = [(c, np.full(c.size, i)) for i, c in enumerate(cand)]
    j = np.concatenate([c[0] for c in cand])
    kk = np.concatenate([c[1] for c in cand])
    rr, cc = np.divmod(j, cols)
    if rr.size == 0:
        return rr, cc, np.zeros(0), kk
    s = dist[rr, cc].astype(np.float64)

    # the widest clearance near each side of the passage, in windows beyond it
    rho = max(2, int(round(0.5 / m)))
    peak = cv2.dilate(dist, np.ones((2 * rho + 1, 2 * rho + 1), np.uint8))
    dirs = np.array([d[0] for d in _DIRS], np.float64)
    norm = np.hypot(dirs[:, 0], dirs[:, 1])
    ur, uc = dirs[kk, 0] / norm[kk], dirs[kk, 1] / norm[kk]
    off = s + rho + 1

    def side(sign):
        best = np.zeros(rr.size)
        for extra in range(_REACH):  # windows one after the other along the passage
            o = off + 2 * rho * extra
            r2 = np.rint(rr + sign * ur * o).astype(np.int64)
            c2 = np.rint(cc + sign * uc * o).astype(np.int64)
            inside = (r2 >= 0) & (r2 < rows) & (c2 >= 0) & (c2 < cols)  # outside: no space
            v = peak[np.clip(r2, 0, rows - 1), np.clip(c2, 0, cols - 1)]
            best = np.maximum(best, np.where(inside, v, 0.0))
        return best

    lower = np.minimum(side(1), side(-1))
    if opening:
        # wider than a door: an opening, a room of its own only behind a clear narrowing
        wide = (2 * s - 1) * m > door_width_m[1]
        ok = (lower >= np.where(wide, opening[1], contrast) * s) & (lower - s >= rise_m / m)
    else:
        ok = (lower >= contrast * s) & (lower - s >= rise_m / m)
    rr, cc, s, kk = rr[ok], cc[ok], s[ok], kk[ok]
    if rr.size == 0:
        return rr, cc, s, kk
    # one point per passage: narrowest first, each suppresses the candidates within its
    # half width (so a slit beside a door does not hide the door)
    taken = np.zeros(dist.shape, np.uint8)
    pick = []
    floor_px = 0.15 / m
    rl, cl, sl = rr.tolist(), cc.tolist(), s.tolist()  # plain numbers: thousands of looks
    for i in np.argsort(s, kind="stable").tolist():
        if taken[rl[i], cl[i]]:
            continue
        pick.append(i)
        cv2.circle(taken, (cl[i], rl[i]), int(math.ceil(max(sl[i], floor_px))), 1, -1)
    pick = np.asarray(pick, np.int64)
    return rr[pick], cc[pick], s[pick], kk[pick]


def _across_walls(chords, free: np.ndarray, m_per_px: float, depth_m: float) -> list[bool]:
    """Which chords ``((col, row), (col, row), width_px)`` are openings in a wall: both
    ends (the jambs) on wall (a non-free pixel within 1 px), and free space on both sides
    of the chord's middle, along its normal, for ``depth_m`` (the caller gives half the
    narrowest door: a person passing an opening walks through it, so a cut with a wall
    closer than that on one side runs along the wall's face, not across its line). This
    drops the cuts a wall-line search along the wrong direction gives a pixel or two
    beside a closed wall (a plan drawn at a few degrees read as axis-aligned)."""
    if not chords:
        return []
    h, w = free.shape
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    mid = (a + b) / 2
    d = b - a
    ln = np.hypot(d[:, 0], d[:, 1])
    ln[ln == 0] = 1.0
    nx, ny = -d[:, 1] / ln, d[:, 0] / ln  # the chord's normal, (col, row)
    t = np.arange(1.0, max(1.0, depth_m / m_per_px) + 0.25, 0.5)
    t = np.concatenate([t, -t])
    cx = mid[:, 0:1] + nx[:, None] * t[None]
    cy = mid[:, 1:2] + ny[:, None] * t[None]
    inside = (cx >= -0.5) & (cx < w - 0.5) & (cy >= -0.5) & (cy < h - 0.5)
    r = np.clip(np.rint(cy).astype(np.int64), 0, h - 1)
    c = np.clip(np.rint(cx).astype(np.int64), 0, w - 1)
    sides = (free[r, c] & inside).all(axis=1)

    def on_wall(p):
        # a wall pixel (or the image's edge) among the 3 x 3 pixels round the point (the
        # look-ups only: no whole-image temporary on a 16k x 16k plan)
        rr = np.rint(p[:, 1]).astype(np.int64)[:, None] + np.repeat([-1, 0, 1], 3)[None]
        cc = np.rint(p[:, 0]).astype(np.int64)[:, None] + np.tile([-1, 0, 1], 3)[None]
        off = (rr < 0) | (rr >= h) | (cc < 0) | (cc >= w)
        return (off | ~free[np.clip(rr, 0, h - 1), np.clip(cc, 0, w - 1)]).any(axis=1)

    return (sides & on_wall(a) & on_wall(b)).tolist()


def _detect(free, free_dist, m_per_px, seeds, door_width_m, contrast, rise_m, min_space_m2, work_m,
            gap_min_m, open_frac, opening=None, wall_lines=False, elongation=5.0):
    factor = max(1, int(round(work_m / m_per_px))) if m_per_px < work_m / 1.5 else 1
    if factor > 1:
        # find passages on a coarser copy (a pixel is free when most of its block is)
        rows, cols = free.shape
        padded = np.pad(free, ((0, (-rows) % factor), (0, (-cols) % factor)))
        blocks = padded.reshape(padded.shape[0] // factor, factor, padded.shape[1] // factor, factor)
        work = blocks.mean(axis=(1, 3), dtype=np.float32) >= 0.5
        m = m_per_px * factor
    else:
        work, m = free, m_per_px
    dist = free_dist if factor == 1 else _edt(work)

    def chords_of(cands, max_m, where=None):
        rr, cc, s, kk = cands
        slide = np.array([0.0, -0.1, 0.1, -0.2, 0.2, -0.3, 0.3]) / m_per_px  # along the passage
        cs, rs = (cc + 0.5) * factor - 0.5, (rr + 0.5) * factor - 0.5
        if where is not None and cs.size:
            inside = where[np.round(rs).astype(np.int64), np.round(cs).astype(np.int64)]
            cs, rs, s, kk = cs[inside], rs[inside], s[inside], kk[inside]
        if cs.size == 0:
            return []
        w_px = (2 * s - 1) * m / m_per_px + 1.0
        # the saddle may sit at one end of a deep doorway: the narrowest chord near it, on
        # points slid along the passage (unit direction of each candidate's ridge)
        d = np.array([_DIRS[k][0] for k in range(4)], np.float64)
        un = np.hypot(d[:, 0], d[:, 1])
        ur, uc = (d[:, 0] / un)[kk], (d[:, 1] / un)[kk]
        ring = np.stack([cs[:, None] + slide[None, :] * uc[:, None],
                         rs[:, None] + slide[None, :] * ur[:, None]], axis=2)  # (n, 7, 2)
        # a run longer than max_m is no doorway: no ray needs to reach further
        reach = max_m / m_per_px + 2.0
        rays = _Rays(free, reach)
        out = []
        first = ring[:, 0]
        fwd, back, ang = rays.runs(first, reach, 24)
        run = fwd + back
        kbest = np.argmin(run, axis=1)
        rbest = run[np.arange(run.shape[0]), kbest]
        # not yet the saddle's width: try the whole ring (its first point included)
        again = ~(np.isfinite(rbest) & (np.maximum(rbest - 1.0, 0.0) <= w_px))
        redo = {}
        idx = np.flatnonzero(again)
        for lo in range(0, idx.size, 64):  # bounded memory: 64 rings of 7 points at a time
            part = idx[lo:lo + 64]
            # the first point's rays are known already
            f2, b2, _ = rays.runs(ring[part, 1:].reshape(-1, 2), reach, 24)
            f2 = np.concatenate([fwd[part][:, None], f2.reshape(part.size, 6, -1)], axis=1)
            b2 = np.concatenate([back[part][:, None], b2.reshape(part.size, 6, -1)], axis=1)
            for j, i in enumerate(part.tolist()):
                redo[i] = _best_chord(ring[i], f2[j], b2[j], ang)
        # the others' chord is the narrowest through their first point, known already
        # (what _best_chord gives for one point, in plain numbers)
        kb, rb = kbest.tolist(), rbest.tolist()
        fl, bl, pl = fwd.tolist(), back.tolist(), first.tolist()
        for i in range(cs.size):
            if i in redo:
                ch = redo[i]
            else:
                k, (cx, cy) = kb[i], pl[i]
                ch = _chord(cx, cy, ang[k], fl[i][k], bl[i][k], rb[i])
            if ch is not None and ch[2] * m_per_px <= max_m + m_per_px:
                out.append(ch)
        return out

    # slits narrower than gap_min_m (holes in scanned walls) are wall, or rooms leak
    # through them: label an opened copy and give the slits to their neighbours after
    rad = max(1, int(round(gap_min_m / (2 * m_per_px))))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * rad + 1, 2 * rad + 1))
    opened = cv2.morphologyEx(free.view(np.uint8), cv2.MORPH_OPEN, kernel)

    def label(chords):
        cut = opened.copy()
        for a, b, _ in chords:
            cv2.line(cut, _ipt(a), _ipt(b), 0, 1, cv2.LINE_8)
        # 4-connectivity: an 8-connected cut line blocks every 4-connected path across it
        _, lab, st, _ = cv2.connectedComponentsWithStats(cut, connectivity=4, ltype=cv2.CV_32S)
        area = st[:, cv2.CC_STAT_AREA].astype(np.int64)
        return _fill_through_holes(lab, free, area), area

    max_m = opening[0] if opening else door_width_m[1]
    cands = _doorway_candidates(work, dist, m, door_width_m, contrast, rise_m, gap_min_m, opening)
    if opening:
        # the doors' rays need not reach as far as the openings'
        wide = (2 * cands[2] - 1) * m > door_width_m[1]
        chords = (chords_of(tuple(c[~wide] for c in cands), door_width_m[1])
                  + chords_of(tuple(c[wide] for c in cands), max_m))
    else:
        chords = chords_of(cands, max_m)
    if opening:
        chords = _clear_openings(chords, free, free_dist, door_width_m[1] / m_per_px,
                                 opening[1], 2.5 / m_per_px, m_per_px=m_per_px, door_contrast=contrast)
    n_saddle = len(chords)
    clutter = None
    if wall_lines:
        from perception.wall_lines import clutter_mask, structure

        # wall networks and clutter (what is no structure) from one component analysis
        struct = structure(free, m_per_px)
        clutter = clutter_mask(free, struct)
        # (the widest by two pixels more: a 3 m gap drawn or scanned is 60-62 px at 5 cm)
        lines = _line_chords(free, m_per_px, chords,
                             (door_width_m[1] / 2, max_m + 2 * m_per_px), struct)
    else:
        lines = []
    if chords:
        # a saddle is a doorway only when it is a narrowing of the plan as segmented (the
        # bays' mouths closed): not where the narrowing was only the bays open beside it,
        # nor a narrowing within one corridor that goes on as wide both ways (the door
        # gaps and bays along it are a minority of its length; audit F8)
        closed = _closed_plan(free, lines)
        still = _narrowing_once_closed(chords, lines, free, free_dist,
                                       door_width_m[1] / m_per_px, contrast, 2.5 / m_per_px,
                                       opening[1] if opening else None)
        still &= ~_within_corridor(chords, closed, contrast, rise_m / m_per_px, 1.0 / m_per_px)
        chords = [c for c, k in zip(chords, still.tolist()) if k]
    n_saddle = len(chords)
    chords += lines
    # wall-line chords close a straight wall: no furniture gap, never merged for width
    structural = [False] * n_saddle + [True] * (len(chords) - n_saddle)
    # a cut is an opening in a wall: it crosses the wall's line with free space on both
    # sides, never runs along a wall's face
    keep = _across_walls(chords, free, m_per_px, door_width_m[0] / 2)
    chords = [c for c, k in zip(chords, keep) if k]
    structural = [s for s, k in zip(structural, keep) if k]
    labels, area = label(chords)
    depth = max(3.0, 0.25 / m_per_px)
    min_area = min_space_m2 / m_per_px**2
    if len(seeds) > 1:
        # two seeds in one space: that space also splits at its wider, shallower narrowings
        merged = _merge_small(labels, chords, _sides_of(labels, chords, depth), min_area, seeds,
                              open_frac, area=area, structural=structural)
        at = [int(merged[int(round(r)), int(round(c))]) if 0 <= round(r) < free.shape[0]
              and 0 <= round(c) < free.shape[1] else 0 for c, r in seeds]
        shared = {k for k in at if k and at.count(k) > 1}
        if shared:
            where = np.isin(merged, list(shared))
            wide = (door_width_m[0], 2 * door_width_m[1])
            more = chords_of(_doorway_candidates(work, dist, m, wide, 1.0, 0.0, gap_min_m),
                             wide[1], where)
            chords += more
            structural += [False] * len(more)
            labels, area = label(chords)

    depth = max(3.0, 0.25 / m_per_px)
    sides = _sides_of(labels, chords, depth)
    roots = _merge_small(labels, chords, sides, min_space_m2 / m_per_px**2, seeds, open_frac,
                         apply=False, area=area, structural=structural)
    # renumber the merged spaces 1..n (the caller relabels the image once)
    present = area[:roots.size] > 0
    present[0] = False
    used = np.unique(roots[present])
    final = np.zeros(roots.size, np.int32)
    final[present] = np.searchsorted(used, roots[present]) + 1
    final_area = np.bincount(final[present], weights=area[:roots.size][present],
                             minlength=used.size + 1).astype(np.int64)
    doorways = []
    seen = set()
    for (a, b, wpx), (sa, sb) in zip(chords, sides):
        if wpx * m_per_px < door_width_m[0]:
            continue  # a gap, too narrow for a door: it separates spaces but is no doorway
        la, lb = int(final[sa]), int(final[sb])
        if not la or not lb or la == lb:
            continue
        centre = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        key = (round(centre[0]), round(centre[1]))
        if key in seen:
            continue
        seen.add(key)
        doorways.append(Doorway(centre, wpx, (a, b), (la, lb)))
    return labels, final, final_area, doorways, clutter
