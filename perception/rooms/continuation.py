"""Wall-line continuation: a door in a straight wall that goes on beyond it (docs/rooms.md,
step 0, "Wall-line continuation").

A door off a corridor no wider than the door (a 0.9 m door off a 0.8 m passage) is no
narrowing of the free space: the clearance saddles of :mod:`perception.rooms.doorways`
cannot see it, and worse, the room behind it widens the corridor there, so a saddle may be
found across the corridor beside it. The corridor's side wall can see it: a thin straight
wall, interrupted by a gap no wider than the widest door, that goes on beyond the gap in
the same line. The gap is closed along that line before anything else is detected (the
wall is made whole), the rest of stage 3 runs on the closed free space, and the closed
lines are given back as doorways between the spaces either side (or, when one side is
too small to be a space, that side joins the other).

:func:`continuation_chords` finds the gaps; :func:`close_continuations` and
:func:`reopen_continuations` are the two halves of the hook in
:func:`perception.rooms.segment.segment_spaces`.

Pixels ``(col, row)``, origin top-left; masks are bool ``[row, col]``; every length is in
metres and converted with ``m_per_px``. Walls are searched along the plan's two wall
directions (:func:`perception.wall_lines.dominant_angle_deg`; a plan drawn at an angle is
turned so that they are the rows and columns, and the chords are turned back).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from perception.rooms.chords import _sides_of
from perception.rooms.fill import _fill_from_neighbours
from perception.rooms.spaces import Doorway

Chord = tuple[tuple[float, float], tuple[float, float], float]

#: A wall going on beyond a door is at least this long on each side (a hand's breadth, as
#: for the stub of :mod:`perception.wall_lines`: scan ragging and a wall's corner are
#: shorter; a jamb 0.3 m from a partition, common in offices, still passes).
STUB_M = 0.25
#: A wall line is at most this thick across (the thickest interior wall, as in
#: :mod:`perception.wall_lines`): where a corridor turns or a side corridor leaves, the
#: jamb is a corner, and the wall through it runs away from the line for metres.
THICK_M = 0.45
#: The two pieces of wall either side of the gap are one line when a face of each (the
#: corridor's face, say) lies on the same line within this: a wall face drawn or scanned
#: at an angle and turned back to the grid is true to a pixel or two at 5 cm (0.1 m);
#: a jog of the wall (a pillar, a recess, another wall) is a wall's thickness, 0.2 m or more.
FACE_TOL_M = 0.1
#: Free on both sides of the line beyond the wall's faces at the gap's middle, at least
#: this far (nobody passes less: the narrowest slit that is no wall, ``gap_min_m``): the
#: line separates two places.
SIDE_M = 0.25
#: Both pieces belong to a wall network at least this wide (a room's side: furniture,
#: chairs and scan specks are smaller), as for :mod:`perception.wall_lines`.
STRUCTURE_M = 4.0


def _row_continuations(runs, across, lo: int, hi: int, stub: int, thick: int, tol: int):
    """Gaps along rows: ``(row, c_first_free, c_last_free, top, bottom)`` for every free run
    of ``lo``..``hi`` px between two wall runs on the row that both go on along the row for
    ``stub`` px or more, no thicker than ``thick`` px across all along those ``stub`` px
    (a thin wall on both sides, not a corner), with a face of each on one line within
    ``tol`` px (``top`` / ``bottom``: the rows of the wall's two faces, the outermost of
    the two pieces'). ``runs``: :class:`perception.wall_lines._Runs` of the rows,
    ``across``: of the columns (the transposed mask)."""
    n = runs.n
    ws_r, ws_c = np.divmod(runs.start, n)
    we_c = runs.end - ws_r * n
    if ws_r.size < 2:
        return np.zeros((0, 5), np.int64)
    length = we_c - ws_c
    gap = ws_c[1:] - we_c[:-1]
    i = np.flatnonzero((ws_r[1:] == ws_r[:-1]) & (gap >= lo) & (gap <= hi)
                       & (length[:-1] >= stub) & (length[1:] >= stub))
    if i.size == 0:
        return np.zeros((0, 5), np.int64)
    r = ws_r[i]
    ta, tb = we_c[i] - 1, ws_c[i + 1]            # the wall pixels at the gap, each side
    cols = n - 1
    ok = np.ones(i.size, bool)
    faces = {}
    for side, tip, sign in (("a", ta, 1), ("b", tb, -1)):
        # thin at 5 samples from the tip back along the line (the last at stub - 1 px)
        for k in np.linspace(0, stub - 1, 5).round().astype(int).tolist():
            at = np.flatnonzero(ok)
            if at.size == 0:
                return np.zeros((0, 5), np.int64)
            c = np.clip(tip[at] - sign * k, 0, cols - 1)
            u, d = across.extent(c, r[at])
            ok[at] = u + d + 1 <= thick
        # the faces where the wall is a line (stub - 1 px back from the tip)
        c = np.clip(tip - sign * (stub - 1), 0, cols - 1)
        u, d = across.extent(c, r)
        faces[side] = (r - u, r + d)
    (top_a, bot_a), (top_b, bot_b) = faces["a"], faces["b"]
    top_on, bot_on = np.abs(top_a - top_b) <= tol, np.abs(bot_a - bot_b) <= tol
    ok &= top_on | bot_on
    i, r = i[ok], r[ok]
    # a face on one line is the outermost of the two pieces'; on the side where the faces
    # are off one line, the piece reaching farther is a wall end running away there (the
    # jamb of a side door just below the line, 0.4 m long): the wall's face is the
    # nearer one, else the box closed through the wall takes in a strip of the space
    # beyond it, wider than its refill reaches (reopen_continuations), and the door's
    # side there read no space
    top = np.where(top_on, np.minimum(top_a, top_b), np.maximum(top_a, top_b))[ok]
    bot = np.where(bot_on, np.maximum(bot_a, bot_b), np.minimum(bot_a, bot_b))[ok]
    return np.stack([r, we_c[i], ws_c[i + 1] - 1, top, bot], axis=1)


def _axis_aligned(free: np.ndarray, m_per_px: float, width_m, struct) -> list[Chord]:
    """:func:`continuation_chords` on a plan whose walls run along rows and columns."""
    from perception.wall_lines import _Runs, same_gap_rows, structure

    wall = ~free
    comp2, big = struct if struct is not None else structure(free, m_per_px, STRUCTURE_M)
    lo = max(1, int(math.floor(width_m[0] / m_per_px)))
    hi = int(math.ceil(width_m[1] / m_per_px))
    stub = max(2, int(round(STUB_M / m_per_px)))
    thick = max(1, int(round(THICK_M / m_per_px)))
    tol = max(1, int(round(FACE_TOL_M / m_per_px)))
    side = max(1, int(round(SIDE_M / m_per_px)))
    runs = {False: _Runs(wall), True: _Runs(cv2.transpose(wall.view(np.uint8)).view(bool))}
    out: list[Chord] = []
    for transpose in (False, True):
        f = free.T if transpose else free
        g = _row_continuations(runs[transpose], runs[not transpose], lo, hi, stub, thick, tol)
        if g.size == 0:
            continue
        rr, ca, cb = g[:, 0], g[:, 1], g[:, 2]
        at_big = (lambda r_, c_: big[comp2[c_ // 2, r_ // 2]]) if transpose else \
            (lambda r_, c_: big[comp2[r_ // 2, c_ // 2]])
        g = g[at_big(rr, ca - 1) & at_big(rr, cb + 1)]
        if g.size == 0:
            continue
        # free beyond the wall's faces on both sides at the gap's middle, SIDE_M deep
        mid = (g[:, 1] + g[:, 2]) // 2
        R = f.shape[0]
        ok = np.ones(len(g), bool)
        for k in (1, side):
            up, dn = g[:, 3] - k, g[:, 4] + k
            inside = (up >= 0) & (dn < R)
            ok &= inside
            ok[inside] &= f[up[inside], mid[inside]] & f[dn[inside], mid[inside]]
        # ... and free through the wall's whole thickness there: a door's gap is no wall
        # from face to face (on a plan drawn at an angle and turned to the grid, a face row
        # alone can look gapped where the staircase of the wall steps a pixel)
        for j in np.flatnonzero(ok):
            ok[j] = bool(f[max(g[j, 3], 0):min(g[j, 4], R - 1) + 1, mid[j]].all())
        g = g[ok]
        # one chord per wall: the rows of its thickness give the same gap; the middle one
        order = np.lexsort((g[:, 1], g[:, 0]))
        gl = g[order].tolist()
        for grp in same_gap_rows(gl):
            r, a, b = gl[grp[len(grp) // 2]][:3]
            if len(grp) > thick + 2:
                continue  # thicker than a wall
            a0, b0 = a - 1, b + 1
            # the wall's thickness across the gap: its faces' rows (the outermost of the rows'
            # pieces), where the wall is made whole
            top = float(min(gl[j][3] for j in grp))
            bot = float(max(gl[j][4] for j in grp))
            quad = [(a0, top), (b0, top), (b0, bot), (a0, bot)]
            if transpose:
                out.append((((float(r), float(a0)), (float(r), float(b0)), float(b - a + 1)),
                            [(float(y), float(x)) for x, y in quad]))
            else:
                out.append((((float(a0), float(r)), (float(b0), float(r)), float(b - a + 1)),
                            [(float(x), float(y)) for x, y in quad]))
    return out


def continuation_chords(free: np.ndarray, m_per_px: float, width_m=(0.6, 2.0),
                        angle_deg: float | None = None, struct=None) -> list[Chord]:
    """Chords across the gaps of thin straight walls that go on beyond them: a free run
    ``width_m`` (min, max; a door's clear width, up to the widest door) long along a wall
    direction between two wall pieces, each at least :data:`STUB_M` long on the line and
    at most :data:`THICK_M` thick all along that stretch, a face of each on one line
    within :data:`FACE_TOL_M`, free space :data:`SIDE_M` beyond the faces on both sides at
    the gap's middle, both on a wall network :data:`STRUCTURE_M` across, and not capping a
    corridor (:func:`perception.rooms.openings._not_capping`: a corridor going on through
    the gap is a junction). ``free``: bool (rows, cols). Returns ``[((col, row), (col, row),
    width_px)]``, the ends the first wall pixel on each side, through the wall's middle."""
    return [c for c, _ in _continuations(free, m_per_px, width_m, angle_deg, struct)]


def _continuations(free, m_per_px, width_m, angle_deg=None, struct=None):
    """``[(chord, quad)]``: :func:`continuation_chords` and, for each, the gap's box through
    the wall's thickness (four ``(col, row)`` corners), where the wall is made whole."""
    from perception.rooms.openings import _not_capping
    from perception.wall_lines import dominant_angle_deg, turning_to_walls

    def not_capping(found, f):
        if not found:
            return found
        # the capping test on the plan with its wider wall-line gaps closed (bays' and
        # rooms' open sides, 1-3 m: perception.wall_lines): a passage between two rows of
        # bays open along their side is a corridor only once their mouths are drawn (the
        # gaps of step 5b: half the widest door up to opening_m's 3 m, and 2 px of drawing)
        from perception.wall_lines import wall_gap_chords

        walled = f.view(np.uint8).copy()
        for p, q, _ in wall_gap_chords(f, m_per_px, width_m=(width_m[1] / 2, 3.0 + 2 * m_per_px),
                                       angle_deg=0.0):
            cv2.line(walled, (int(round(p[0])), int(round(p[1]))),
                     (int(round(q[0])), int(round(q[1]))), 0, 1, cv2.LINE_8)
        keep = {id(c) for c in _not_capping([c for c, _ in found], walled.view(bool))}
        return [(c, q) for c, q in found if id(c) in keep]

    free = np.ascontiguousarray(np.asarray(free, bool))
    a = dominant_angle_deg(free) if angle_deg is None else float(angle_deg)
    if abs(a) < 3.0:  # (as perception.wall_lines: rows do)
        return not_capping(_axis_aligned(free, m_per_px, width_m, struct), free)
    M, (nw, nh) = turning_to_walls(free.shape, a)
    turned = cv2.warpAffine(free.view(np.uint8), M, (nw, nh), flags=cv2.INTER_NEAREST,
                            borderValue=0).astype(bool)
    inv = cv2.invertAffineTransform(M)
    out = []
    for (p, q, w), quad in not_capping(_axis_aligned(turned, m_per_px, width_m, None), turned):
        pts = np.array([[x, y, 1.0] for x, y in [p, q] + quad]) @ inv.T
        pts = [(float(x), float(y)) for x, y in pts]
        out.append(((pts[0], pts[1], w), pts[2:]))
    return out


def close_continuations(free: np.ndarray, m_per_px: float, door_width_m=(0.6, 2.0)):
    """``(closed, chords)``: ``free`` with the gap of every :func:`continuation_chords` line
    made wall through the wall's thickness (its box, and its outline one pixel wide, so a
    box turned back from a tilted grid still meets its jambs), and the chords. ``closed``
    is ``free`` itself when there is none."""
    found = _continuations(free, m_per_px, door_width_m)
    if not found:
        return free, []
    return _closed(free, found), [c for c, _ in found]


def close_given(free: np.ndarray, m_per_px: float, doors, door_width_m=(0.6, 2.0),
                search_m: float = 0.3):
    """``(closed, chords, at)`` for doors given: the :func:`continuation_chords` gaps that
    hold a given door (its centre within ``search_m`` of the chord's middle, as for a
    given door's chord, and the chord 0.5-1.5 x the door's ``width_m``), made wall in
    ``closed``; ``at`` maps a door's index to its chord's. Such a door's opening is the gap
    in the wall line, not the narrowest chord through its centre (across a corridor no
    wider than the door, beside it)."""
    found = _continuations(free, m_per_px, door_width_m)
    if not found or not doors:
        return free, [], {}
    mids = np.array([_mid(c) for c, _ in found])
    at: dict[int, int] = {}
    chosen: list = []
    used: set[int] = set()
    for i, d in enumerate(doors):
        c = np.asarray(d["centre_px"], np.float64)
        dist = np.hypot(*(mids - c).T)
        j = int(np.argmin(dist))
        w = float(d.get("width_m") or 1.0) / m_per_px
        if (dist[j] * m_per_px <= search_m and 0.5 * w <= found[j][0][2] <= 1.5 * w
                and j not in used):
            at[i] = len(chosen)
            chosen.append(found[j])
            used.add(j)
    if not at:
        return free, [], {}
    return _closed(free, chosen), [c for c, _ in chosen], at


def _mid(c):
    (a, b, _) = c
    return ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)


def _closed(free, found):
    closed = free.view(np.uint8).copy()
    for _, quad in found:
        poly = np.rint(np.array(quad)).astype(np.int32)
        cv2.fillConvexPoly(closed, poly, 0, cv2.LINE_8)
        cv2.polylines(closed, [poly], True, 0, 1, cv2.LINE_8)
    return closed.view(bool)


def reopen_continuations(raw, lut, area, doorways, chords, free, closed, m_per_px,
                         min_space_m2: float, min_door_m: float, given: bool = False):
    """Give the closed lines back: their free pixels take the nearest space's label (in
    ``raw``, in place), and each line is a doorway between the spaces either side
    (``lut[raw]``), unless one of them is smaller than ``min_space_m2`` (a recess, an
    alcove: it is part of the other, ``lut`` and ``area`` changed in place) or both are one
    space. ``raw``, ``lut``, ``area``, ``doorways``: what
    :func:`perception.rooms.doorways._detect` returned on ``closed``. Returns the doorways.
    ``given``: the chords are given doors' (:func:`close_given`): every one is a doorway,
    in the chords' order, after ``doorways`` (joining one space twice when it separates
    nothing), and no side is merged."""
    hole = free & ~closed
    if hole.any():
        pad = 3
        boxes = [(min(a[1], b[1]) - pad, max(a[1], b[1]) + pad + 1,
                  min(a[0], b[0]) - pad, max(a[0], b[0]) + pad + 1) for a, b, _ in chords]
        _fill_from_neighbours(raw, free, max_dist_px=3.0, boxes=boxes)
        got = raw[hole]
        np.add.at(area, lut[got[got > 0]], 1)
    depth = max(3.0, 0.25 / m_per_px)
    sides = _sides_of(raw, chords, depth)
    min_area = min_space_m2 / m_per_px ** 2
    out = list(doorways)
    for (a, b, w), (sa, sb) in zip(chords, sides):
        la, lb = int(lut[sa]), int(lut[sb])
        if given:
            out.append(Doorway(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), w, (a, b),
                               (la or lb, lb or la), wall_line=True))
            continue
        if not la or not lb or la == lb:
            continue
        small = la if area[la] < area[lb] else lb
        if area[small] < min_area:
            keep = lb if small == la else la
            lut[lut == small] = keep
            area[keep] += area[small]
            area[small] = 0
            out = [Doorway(d.centre_px, d.width_px, d.ends_px,
                           tuple(keep if s == small else s for s in d.spaces), d.wall_line)
                   for d in out]
            out = [d for d in out if d.spaces[0] != d.spaces[1]]
            continue
        if w * m_per_px < min_door_m:
            continue
        out.append(Doorway(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), w, (a, b), (la, lb),
                           wall_line=True))
    return out


#: A door-wide chord whose two ends each lie on a wall that runs on along the way through
#: (the chord's normal) at least this far both ways is across a corridor, between its side
#: walls, not through a doorway: a doorway's ends are jambs, where the wall across the way
#: through is a wall's thickness (at most 0.45 m) deep; a metre both ways is 2 m, four
#: walls' thicknesses, so a door through a deep reveal or a cupboard wall stays a door,
#: and so does a chord at a corridor's mouth (its wall stops there one way). On a plan
#: drawn at an angle the saddle test, looking along a grid direction, sees the rooms
#: beside a narrow corridor through its walls and finds such chords; they are dropped
#: unless the corridor is clearly wider on both sides along itself.
SIDE_WALL_M = 1.0


def across_corridor(chords, free: np.ndarray, m_per_px: float,
                    angle_deg: float | None = None) -> np.ndarray:
    """Which chords ``(a, b, width_px)`` (bool, one per chord) end, at both ends, on walls
    running on along the chord's normal for :data:`SIDE_WALL_M` or more both ways (the
    unbroken wall through the end). The way through is the plan's wall direction
    nearer the chord's normal (``angle_deg``, default
    :func:`perception.wall_lines.dominant_angle_deg`): a chord's orientation is one of 24,
    7.5 degrees apart, and a chord from corner to corner of a corridor's mouth is
    diagonal; a sample is wall when a pixel up to 0.15 m either side of the end's line
    is (a wall's digitised face, scan ragging)."""
    if not chords:
        return np.zeros(0, bool)
    from perception.wall_lines import dominant_angle_deg

    rows, cols = free.shape
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    v = b - a
    v /= np.maximum(np.hypot(v[:, 0], v[:, 1]), 1e-9)[:, None]
    nrm = np.stack([-v[:, 1], v[:, 0]], 1)
    phi = -math.radians(dominant_angle_deg(free) if angle_deg is None else angle_deg)
    walls = np.array([[math.cos(phi), math.sin(phi)], [-math.sin(phi), math.cos(phi)]])
    dots = nrm @ walls.T                                   # (n, 2)
    j = np.argmax(np.abs(dots), axis=1)
    best = dots[np.arange(len(chords)), j]
    nrm = walls[j] * np.where(best < 0, -1.0, 1.0)[:, None]
    t = np.arange(1.0, SIDE_WALL_M / m_per_px + 1.0)
    k = max(2.0, 0.15 / m_per_px)
    depths = np.arange(-k, k + 0.5)
    out = np.ones(len(chords), bool)
    for end, out_dir in ((a, -v), (b, v)):
        extent = np.full(len(chords), np.inf)
        for sign in (1.0, -1.0):
            wall = np.zeros((len(chords), t.size), bool)
            for depth in depths.tolist():
                p = end + depth * out_dir
                pc = np.rint(p[:, None, 0] + sign * t[None, :] * nrm[:, None, 0]).astype(np.int64)
                pr = np.rint(p[:, None, 1] + sign * t[None, :] * nrm[:, None, 1]).astype(np.int64)
                inside = (pc >= 0) & (pc < cols) & (pr >= 0) & (pr < rows)
                wall |= ~inside | ~free[np.clip(pr, 0, rows - 1), np.clip(pc, 0, cols - 1)]
            # unbroken from the end, the shorter way
            extent = np.minimum(extent, np.cumprod(wall, axis=1).sum(axis=1))
        out &= extent >= t.size
    return out
