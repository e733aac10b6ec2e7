"""Cuts wider than a door: a saddle wider than the widest door only behind a clear
narrowing (the Voronoi critical-point test, step 5a), and the gaps of straight wall lines
(:mod:`perception.wall_lines`) unless they cap a corridor (step 5b)."""

from __future__ import annotations

import math

import numpy as np


def _clear_openings(chords, free, dist, door_px, contrast, reach_px, m_per_px=None,
                    door_contrast=1.25):
    """Chords wider than a door (``door_px``) kept only where the free space is clearly
    wider on both sides along the passage itself: walking from the chord's middle along
    its normal (up to ``reach_px``, stopping at the first wall), the largest clearance on
    each side must be at least ``contrast`` times the chord's half width. (The saddle test
    looks along one of four grid directions, which on a plan drawn at an angle can look
    through a wall; a corridor of about the chord's width is never clearly wider.)
    ``m_per_px``: when given, door-wide chords are dropped too where they cross a corridor
    (:func:`perception.rooms.continuation.across_corridor`: both ends on side walls that go
    on) that is not ``door_contrast`` times wider on both sides along itself (on a plan
    drawn at an angle, the saddle test sees the rooms beside a narrow corridor through its
    walls; docs/rooms.md, step 5)."""
    if m_per_px is not None:
        # door-wide chords across a corridor whose side walls go on past both ends, where
        # the corridor is no wider along it on one side (perception.rooms.continuation)
        from perception.rooms.continuation import across_corridor

        narrow = [i for i, (_, _, w) in enumerate(chords) if w <= door_px]
        cross = across_corridor([chords[i] for i in narrow], free, m_per_px)
        cand = [i for i, k in zip(narrow, cross.tolist()) if k]
        wider = _wider_both_sides([chords[i] for i in cand], free, dist, door_contrast, reach_px)
        gone = {i for i, k in zip(cand, wider.tolist()) if not k}
        chords = [c for i, c in enumerate(chords) if i not in gone]
    wide = [i for i, (_, _, w) in enumerate(chords) if w > door_px]
    if not wide:
        return chords
    ok = _wider_both_sides([chords[i] for i in wide], free, dist, contrast, reach_px)
    drop = {i for i, k in zip(wide, ok.tolist()) if not k}
    return [c for i, c in enumerate(chords) if i not in drop]


def _wider_both_sides(chords, free, dist, contrast, reach_px):
    """Whether the free space is ``contrast`` times wider than each chord on both sides,
    along the passage itself (bool, one per chord): walking from the chord's middle along
    its normal (up to ``reach_px``, stopping at the first wall), the largest clearance
    ``dist`` on each side is at least ``contrast`` times the chord's half width."""
    if not chords:
        return np.zeros(0, bool)
    rows, cols = free.shape
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    w = np.array([c[2] for c in chords], np.float64)
    mid = (a + b) / 2
    v = b - a
    nrm = np.stack([-v[:, 1], v[:, 0]], 1) / np.maximum(np.hypot(v[:, 0], v[:, 1]), 1e-9)[:, None]
    t = np.arange(1.0, reach_px + 1.0)
    ok = np.ones(len(chords), bool)
    for sign in (1.0, -1.0):
        pc = np.rint(mid[:, None, 0] + sign * t[None, :] * nrm[:, None, 0]).astype(np.int64)
        pr = np.rint(mid[:, None, 1] + sign * t[None, :] * nrm[:, None, 1]).astype(np.int64)
        inside = (pc >= 0) & (pc < cols) & (pr >= 0) & (pr < rows)
        pc, pr = np.clip(pc, 0, cols - 1), np.clip(pr, 0, rows - 1)
        open_ = np.cumprod(inside & free[pr, pc], axis=1).astype(bool)  # up to the first wall
        best = np.where(open_, dist[pr, pc], 0.0).max(axis=1)
        ok &= best >= contrast * (w + 1.0) / 2.0
    return ok


def _free_run(free, p, u, reach):
    """Free pixels from points ``p`` (n, 2) (col, row) along unit directions ``u`` (n, 2)
    up to the first wall, at most ``reach`` px."""
    rows, cols = free.shape
    t = np.arange(1.0, float(int(reach)) + 1.0)
    pc = np.rint(p[:, None, 0] + t[None, :] * u[:, None, 0]).astype(np.int64)
    pr = np.rint(p[:, None, 1] + t[None, :] * u[:, None, 1]).astype(np.int64)
    inside = (pc >= 0) & (pc < cols) & (pr >= 0) & (pr < rows)
    ok = inside & free[np.clip(pr, 0, rows - 1), np.clip(pc, 0, cols - 1)]
    # the index of the first wall sample (all free: the whole reach)
    first = np.argmin(ok, axis=1)
    return np.where(ok.all(axis=1), float(t.size), first.astype(np.float64))


def _not_capping(lines, free, depth=3.0, narrow=1.3):
    """Wall-line chords that do not cap a corridor: a chord across the end of a passage
    about as wide as the chord itself (the free space behind it runs on for ``depth``
    times the chord's width or more and stays within ``narrow`` times its width at a
    quarter, half and three quarters of that) is where a corridor goes on, not the mouth
    of a room (a corridor that passes between two rooms whose walls line up, a branch at
    a T junction). A room behind its opening is wider than the opening, or shallow."""
    if not lines:
        return lines
    a = np.array([c[0] for c in lines], np.float64)
    b = np.array([c[1] for c in lines], np.float64)
    w = np.array([c[2] for c in lines], np.float64) + 1.0
    mid = (a + b) / 2
    v = (b - a) / np.maximum(np.hypot(*(b - a).T), 1e-9)[:, None]
    nrm = np.stack([-v[:, 1], v[:, 0]], 1)
    caps = np.zeros(len(lines), bool)
    reach = float(depth * w.max()) + 2.0
    for sign in (1.0, -1.0):
        run = _free_run(free, mid, sign * nrm, reach)
        n_narrow = np.zeros(len(lines), np.int64)
        for f in (0.25, 0.5, 0.75):
            q = mid + sign * nrm * (f * np.minimum(run, depth * w))[:, None]
            # (each side need only reach as far as the narrow width itself)
            side_reach = narrow * float(w.max()) + 2.0
            across = _free_run(free, q, v, side_reach) + _free_run(free, q, -v, side_reach) + 1
            n_narrow += across <= narrow * w
        caps |= (run >= depth * w) & (n_narrow >= 2)  # the median width is narrow
    return [c for c, k in zip(lines, caps.tolist()) if not k]


def _line_chords(free, m_per_px, chords, width_m, struct=None):
    """Chords closing gaps ``width_m`` (min, max) wide in straight wall lines
    (:func:`perception.wall_lines.wall_gap_chords`), but none within 0.5 m of a saddle's
    chord (the same opening, found already)."""
    from perception.wall_lines import wall_gap_chords

    lines = _not_capping(wall_gap_chords(free, m_per_px, width_m=width_m, struct=struct), free)
    if not lines or not chords:
        return lines
    have = np.array([((a[0] + b[0]) / 2, (a[1] + b[1]) / 2) for a, b, _ in chords])
    lim = 0.5 / m_per_px
    out = []
    for a, b, w in lines:
        c = np.array([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2])
        if np.min(np.hypot(*(have - c).T)) > lim:
            out.append((a, b, w))
    return out


def _closed_plan(free, lines):
    """``free`` (bool) with the chords ``lines`` ``((col, row), (col, row), width_px)``
    drawn as wall (8-connected lines, as the labelling cuts them): the plan as segmented."""
    import cv2

    from perception.rooms.chords import _ipt

    if not lines:
        return free
    closed = free.astype(np.uint8)
    for a, b, _ in lines:
        cv2.line(closed, _ipt(a), _ipt(b), 0, 1, cv2.LINE_8)
    return closed.view(bool)


def _narrowing_once_closed(saddles, lines, free, dist, door_px, contrast, reach_px,
                           opening_contrast=None):
    """Which saddle chords (bool, one per chord) are still narrowings once the wall-line
    chords ``lines`` of step 5b (the mouths of bays, cubicles, open offices) beside the way
    through them are drawn in.

    A saddle is found on the free space as scanned, where a corridor between two rows of
    bays open along it widens into every bay; the wall-line step then closes the bays'
    mouths, and the corridor between the mouths is as wide as the gap between the
    partitions' ends (lab_a_scan: 1.2 m everywhere, and each partition line was a
    "doorway" that made the corridor a chain of rooms, audit F8). So the saddle test's own
    criterion, a doorway is an opening ``contrast`` (1.25) times narrower than the free
    space on both sides, is asked again with the mouths closed: walking from the chord's
    middle along its normal (up to ``reach_px``, to the first wall), the largest clearance
    on each side must be ``contrast`` times the chord's half width (``opening_contrast``
    for chords wider than ``door_px``, as step 5a). Only the wall-line chords that run
    along the way through (within 45 degrees of the chord's normal) are drawn in: they
    close what opened *beside* the passage; one across the way ahead (a room's opening
    on the far side of the corridor a door opens onto) is another space's doorway, not a
    side of this passage. Only a chord that passes the same walk on the open plan
    (``free``, ``dist``) and fails it on the closed one is False: a chord the walk cannot
    confirm on the open plan either (a door off a corridor no wider than itself, found by
    the saddle test's windows) is not judged here. Pixels (col, row); ``dist`` the EDT of
    ``free`` in px."""
    from perception.rooms.fill import _edt

    ok = np.ones(len(saddles), bool)
    if not saddles or not lines:
        return ok

    def angle(p, q):  # direction of p -> q, degrees in [0, 180)
        return math.degrees(math.atan2(q[1] - p[1], q[0] - p[0])) % 180.0

    ref = angle(*lines[0][:2])

    def family(ang):  # 0: within 45 degrees of the first line's direction, 1: across it
        return int(round(((ang - ref) % 180.0) / 90.0)) % 2

    fam_line = [family(angle(a, b)) for a, b, _ in lines]
    # a saddle's way through is its normal: the chord's direction + 90 degrees
    fam_saddle = np.array([family(angle(a, b) + 90.0) for a, b, _ in saddles])
    w = np.array([c[2] for c in saddles], np.float64)
    ratio = np.where(w > door_px, opening_contrast or contrast, contrast)
    for fam in (0, 1):
        beside = [c for c, f in zip(lines, fam_line) if f == fam]
        if not beside:
            continue
        closed = _closed_plan(free, beside)
        cdist = _edt(closed)
        for r in np.unique(ratio).tolist():
            idx = np.flatnonzero((ratio == r) & (fam_saddle == fam))
            if idx.size == 0:
                continue
            part = [saddles[i] for i in idx.tolist()]
            before = _wider_both_sides(part, free, dist, r, reach_px)
            after = _wider_both_sides(part, closed, cdist, r, reach_px)
            ok[idx] = ~before | after
    return ok


def _within_corridor(chords, free, contrast, rise_px, piece_px, depth=3.0):
    """Which chords (bool, one per chord) lie *within* a corridor: a narrowing of one
    corridor that goes on, about as wide as the chord, on both sides, not a doorway
    between two spaces.

    On each side, walking from the chord's middle along the corridor (of the directions
    within 30 degrees of the chord's normal, the one with the longest free run: jambs
    scanned a pixel or two apart along the corridor tilt the chord by up to 15-20
    degrees), the width across the way (the free run at right angles, both ways) is
    measured at every pixel up to ``depth`` (3, step 5b's corridor-cap test) chord widths
    on; the side is a *corridor piece* when somewhere along it the width stays under
    ``contrast`` times and ``2 * rise_px`` above the chord's width for ``piece_px`` or
    more in a row (the caller: the larger of the chord's width and 1 m, a person's few
    steps; a door in a wall, even a 0.45 m thick one, is narrow for the wall's depth only).
    That is the saddle test's own criterion (a doorway is an opening ``door_contrast``
    (1.25) times and ``door_rise_m`` narrower than the spaces it joins) asked of the
    corridor beyond the chord instead of the widest clearance in a window beside it: a
    corridor's side is interrupted by openings, and two office doors side by side either
    side of a partition's end, or the bays between partitions, make the partition's end a
    saddle of the clearance though the corridor is as wide on both sides (lab_a_scan's
    south corridor: 1.3 m, with a 1.3 m "doorway" at every partition between two door
    gaps, audit F8). A room behind a door is wider than the door all across its depth, and
    a door in a wall across a corridor is much narrower than the corridor. ``free``: the
    plan as segmented (the wall-line chords drawn in); pixels (col, row)."""
    if not chords:
        return np.zeros(0, bool)
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    w = np.array([c[2] for c in chords], np.float64) + 1.0
    piece = np.maximum(np.asarray(piece_px, np.float64), w)
    mid = (a + b) / 2
    v = (b - a) / np.maximum(np.hypot(*(b - a).T), 1e-9)[:, None]
    nrm = np.stack([-v[:, 1], v[:, 0]], 1)
    wide_at = np.maximum(contrast * w, w + 2.0 * rise_px)
    reach = float(depth * w.max()) + 2.0
    side_reach = float(wide_at.max()) + 2.0
    steps = np.arange(1.0, math.floor(reach) + 1.0)
    inside = np.ones(len(chords), bool)
    # the normal first, then ever further from it: a tie (runs are followed only as far
    # as they are measured) keeps the direction nearer the normal, so a run through a
    # door gap into a room beside the corridor does not beat the corridor's own
    turns = np.deg2rad([0.0, 7.5, -7.5, 15.0, -15.0, 22.5, -22.5, 30.0, -30.0])
    for sign in (1.0, -1.0):
        best = np.full(len(chords), -1.0)
        u = sign * nrm
        way = u.copy()
        for t in turns.tolist():
            ct, st = math.cos(t), math.sin(t)
            d = np.stack([u[:, 0] * ct - u[:, 1] * st, u[:, 0] * st + u[:, 1] * ct], 1)
            r = _free_run(free, mid, d, reach)
            better = r > best
            best[better] = r[better]
            way[better] = d[better]
        across = np.stack([-way[:, 1], way[:, 0]], 1)
        n, k = len(chords), steps.size
        q = (mid[:, None, :] + way[:, None, :] * steps[None, :, None]).reshape(-1, 2)
        acr = np.repeat(across, k, axis=0)
        width = (_free_run(free, q, acr, side_reach) + _free_run(free, q, -acr, side_reach)
                 + 1).reshape(n, k)
        # only along the free run itself, up to depth chord widths
        along = (steps[None, :] <= best[:, None]) & (steps[None, :] <= depth * w[:, None])
        narrow = along & (width < wide_at[:, None])
        # the longest stretch of consecutive narrow pixels
        runs = np.zeros(n)
        cur = np.zeros(n)
        for j in range(k):
            cur = np.where(narrow[:, j], cur + 1.0, 0.0)
            runs = np.maximum(runs, cur)
        inside &= runs >= piece
    return inside
