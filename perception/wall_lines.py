"""Openings in wall lines: a straight wall interrupted by a gap wider than a door.

A room that opens onto a corridor or a hall through a wide gap (1-3 m: a lab bay, an
alcove, a row of cubicles) is no narrowing of the free space when the room is shallow,
so the clearance saddles of :mod:`perception.rooms` do not find it. Its wall line does:
the two wall ends either side of the gap lie on one straight line, each a thin wall
(a lip, the end of a partition) that stops facing the other. The gap is closed along
that line, as a person drawing the plan (and the ipa ground truth) closes it. This is the
structural half of the ROSE² idea (walls found by their lines, not pixel by pixel):
only thin, straight, collinear wall ends count, so furniture blobs (deep, short),
ragged scan edges (short) and outer walls with unknown space behind them (thick) do not.

:func:`wall_gap_chords` returns the chords ``((col, row), (col, row), width_px)`` from the
first wall pixel on one side of a gap to the first on the other. Walls are searched
along the plan's two dominant directions (the plan may be drawn at an angle: it is turned
so that they are the rows and columns, and the chords turned back).

Pixels ``(col, row)``, origin top-left; ``free`` is a bool mask ``[row, col]``; lengths in
metres are converted with ``m_per_px``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

__all__ = ["wall_gap_chords", "dominant_angle_deg", "structure", "clutter_mask", "furniture_pieces"]

Chord = tuple[tuple[float, float], tuple[float, float], float]


def turning_to_walls(shape, angle_deg: float):
    """``(M, (width, height))``: the affine matrix (``cv2.warpAffine``, x/y pixels) that
    turns an image of ``shape`` (rows, cols) by ``-angle_deg`` about its centre, so walls
    at ``angle_deg`` (:func:`dominant_angle_deg`) run along rows and columns, onto a canvas
    just large enough to hold all of it (one pixel spare each side);
    ``cv2.invertAffineTransform(M)`` turns back."""
    rows, cols = shape[:2]
    c = (cols / 2.0, rows / 2.0)
    M = cv2.getRotationMatrix2D(c, -angle_deg, 1.0)
    cos, sin = abs(M[0, 0]), abs(M[0, 1])
    nw = int(math.ceil(rows * sin + cols * cos)) + 2
    nh = int(math.ceil(rows * cos + cols * sin)) + 2
    M[0, 2] += nw / 2.0 - c[0]
    M[1, 2] += nh / 2.0 - c[1]
    return M, (nw, nh)


def dominant_angle_deg(free: np.ndarray) -> float:
    """The direction (degrees in [-45, 45), counter-clockwise on screen) of the plan's
    walls (0 for an axis-aligned plan): the angle at which the free space's edge pixels
    line up best, i.e. whose projections across that direction and across the one at
    right angles pile up into the fewest 1-px bins (the sum of squared bin counts, the
    projection-profile test of document deskewing).

    Every straight edge of a wall network adds a sharp peak at its own direction and the
    mode over all edges is the main direction, so a plan with a diagonal wing still has
    one. The gradient orientations of a staircase (a digitised edge a few degrees off the
    axes) lean towards the axes: a 4 degree plan read as 1.4 degrees (and was then
    searched row by row, giving wall-line gaps along the walls' faces); the projections
    have no such bias (generated plans at 2-44 degrees within 0.1 degree)."""
    rows, cols = free.shape
    # every k-th row and column (about 2 Mpx looked at: a 16k x 16k plan at 0.5 cm is
    # read at 6 cm, walls are metres long)
    k = max(1, int(math.ceil(math.sqrt(rows * cols / 2.0e6))))
    f = np.ascontiguousarray(free[::k, ::k]) if k > 1 else free
    edge = np.zeros(f.shape, bool)
    np.not_equal(f[:, 1:], f[:, :-1], out=edge[:, 1:])
    edge[1:] |= f[1:] != f[:-1]
    y, x = np.nonzero(edge)
    if y.size < 2:
        return 0.0
    x, y = x.astype(np.float64), y.astype(np.float64)

    def score(a: float, step: int, bin_px: float) -> float:
        t = math.radians(a)
        c, s = math.cos(t), math.sin(t)
        xs, ys = x[::step], y[::step]
        tot = 0.0
        for p in (xs * s + ys * c, xs * c - ys * s):  # across the walls, and along them
            h = np.bincount(((p - p.min()) / bin_px).astype(np.int64))
            tot += float(np.dot(h, h))
        return tot

    # every degree on up to 50k edge pixels with 3-px bins (a wall 0.5 degree off the
    # probe still piles up), then every 0.1 degree within 1 degree on up to 200k, 1-px bins
    coarse = np.arange(-45.0, 45.0, 1.0)
    st = max(1, y.size // 50000)
    a0 = float(coarse[int(np.argmax([score(a, st, 3.0) for a in coarse]))])
    fine = a0 + np.arange(-1.0, 1.0 + 1e-9, 0.1)
    st = max(1, y.size // 200000)
    a = float(fine[int(np.argmax([score(a, st, 1.0) for a in fine]))])
    return float((a + 45.0) % 90.0 - 45.0)


class _Runs:
    """The runs of wall along the rows of a mask: starts and (exclusive) ends as sorted flat
    keys ``row * (cols + 1) + col`` (one ``diff`` of the image; a free column closes every
    row). The same object, made of the transposed mask, answers how far the wall through
    a pixel reaches up and down (a binary search per query, no per-row work)."""

    def __init__(self, wall: np.ndarray):
        rows, cols = wall.shape
        self.wall, self.n = wall, cols + 1
        pad = np.zeros((rows, cols + 2), bool)
        pad[:, 1:-1] = wall
        # where a row changes between free and wall (a bool compare: numpy's fast path)
        at = np.flatnonzero(pad[:, 1:] != pad[:, :-1])      # keys of (rows, cols + 1)
        r, c = np.divmod(at, cols + 1)
        up = pad[r, c + 1]                                  # wall after the change: a start
        self.start, self.end = at[up], at[~up]             # alternate within every row

    def extent(self, r: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Wall pixels before and after ``(r, c)`` (row ``r``, column ``c`` of the mask this
        was made of) in its unbroken run (0, 0 off walls)."""
        if r.size == 0 or self.start.size == 0:
            return np.zeros(r.size, np.int64), np.zeros(r.size, np.int64)
        key = r.astype(np.int64) * self.n + c
        j = np.clip(np.searchsorted(self.start, key, side="right") - 1, 0, None)
        on = self.wall[r, c]
        return np.where(on, key - self.start[j], 0), np.where(on, self.end[j] - 1 - key, 0)


def _row_gaps(runs: _Runs, across: _Runs, lo: int, hi: int, stub: int, thick: int) -> np.ndarray:
    """Gaps along rows: ``(row, c_first_free, c_last_free)`` for every free run of ``lo``..``hi``
    px between two wall ends on the row. A wall end: the wall at the gap reaches at most
    ``thick`` px up or down from the row (it ends on the line, or is a thin wall along it;
    a wall crossing the line does not end there). At least one of the two is a wall along
    the line: a run of >= ``stub`` px on the row, at most ``thick`` px thick across all
    along its first ``stub`` px from the gap (a free end: a lip, a partition's end).
    ``runs``: the rows' wall runs; ``across``: the
    columns' (the transposed mask's)."""
    n = runs.n
    ws_r, ws_c = np.divmod(runs.start, n)
    we_c = runs.end - ws_r * n
    if ws_r.size < 2:
        return np.zeros((0, 3), np.int64)
    length = we_c - ws_c
    gap = ws_c[1:] - we_c[:-1]                              # free run between runs i, i+1
    i = np.flatnonzero((ws_r[1:] == ws_r[:-1]) & (gap >= lo) & (gap <= hi))
    if i.size == 0:
        return np.zeros((0, 3), np.int64)
    r = ws_r[i]
    ta, tb = we_c[i] - 1, ws_c[i + 1]                       # the wall pixels at the gap
    cols = n - 1

    def ends(c, r):
        u, d_ = across.extent(c, r)
        return np.minimum(u, d_) <= thick

    def along(c, r, ln, sign):
        # thin all along its first stub px from the tip: a free end (a lip, a partition's
        # end), not a wall meeting the line's other walls there
        ok = ln >= stub
        for k in np.linspace(0, stub - 1, 5).round().astype(int).tolist():
            at = np.flatnonzero(ok)  # (only where every sample so far was thin)
            if at.size == 0:
                break
            u, d_ = across.extent(np.clip(c[at] - sign * k, 0, cols - 1), r[at])
            ok[at] = u + d_ + 1 <= thick
        return ok

    # (the cheap test first: the free-end test only on gaps between two wall ends, and
    # the second side's only where the first is none)
    e = ends(ta, r) & ends(tb, r)
    i, r, ta, tb = i[e], r[e], ta[e], tb[e]
    keep = along(ta, r, length[i], 1)
    rest = ~keep
    if rest.any():
        keep[rest] = along(tb[rest], r[rest], length[i[rest] + 1], -1)
    i, r = i[keep], r[keep]
    return np.stack([r, we_c[i], ws_c[i + 1] - 1], axis=1)


def structure(free: np.ndarray, m_per_px: float, structure_m: float = 4.0):
    """``(comp2, big)``: the components of not-free space (8-connected) on a copy halved by
    "any not-free pixel in the 2 x 2 block" (walls only thicken, so a component stays
    whole, at a quarter of the pixels; ``comp2[r // 2, c // 2]`` is pixel (r, c)'s), and
    which of them are structure: at least ``structure_m`` across (a wall network spans a
    room; furniture, chairs and scan specks are smaller). ``big[0]`` (free blocks) is
    False."""
    rows0, cols0 = free.shape
    if rows0 % 2 or cols0 % 2:  # (a free row / column completes the last blocks)
        f = np.ones((rows0 + rows0 % 2, cols0 + cols0 % 2), bool)
        f[:rows0, :cols0] = free
    else:
        f = free
    half = ~(f[0::2, 0::2] & f[1::2, 0::2] & f[0::2, 1::2] & f[1::2, 1::2])
    _, comp2, st, _ = cv2.connectedComponentsWithStats(half.view(np.uint8), connectivity=8,
                                                       ltype=cv2.CV_32S)
    big = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT]) * 2 * m_per_px >= structure_m
    big[0] = False
    return comp2, big


def clutter_mask(free: np.ndarray, struct) -> np.ndarray:
    """The not-free pixels of components that are no structure (:func:`structure`): bool
    (rows, cols). They stand apart from every wall (at least a pixel: the halving would
    join them otherwise)."""
    comp2, big = struct
    small = ~big
    small[0] = False
    if not small.any():
        return np.zeros(free.shape, bool)
    m = small.view(np.uint8)[comp2]
    up = cv2.resize(m, (comp2.shape[1] * 2, comp2.shape[0] * 2), interpolation=cv2.INTER_NEAREST)
    return up[:free.shape[0], :free.shape[1]].view(bool) & ~free


def furniture_pieces(unknown: np.ndarray, m_per_px: float, size_m: float = 4.0,
                     thick_m: float = 0.45) -> list[tuple[int, int, np.ndarray]]:
    """The furniture of an occupancy map, piece by piece: ``(row0, col0, mask)``, ``mask``
    bool over the piece's box from that corner. The pieces are the components (8-connected)
    of ``unknown`` (bool (rows, cols): Nav2's unknown cells, neither free nor occupied)
    that are under ``size_m`` across (a room's side, as clutter; the unknown outside the
    building, a courtyard nobody mapped, are larger), do not touch the image's edge (the
    outside does) and hold a disc ``thick_m`` across (a wall is at most 0.45 m thick, as
    for the wall lines: a grey partition is thinner, a desk or a cupboard deeper), with the
    pixel around them (a drawn shape's anti-aliased edge reads occupied). A map that draws
    furniture grey (ipa's furnished maps) draws it standing against the walls too, where no
    component analysis of the not-free space tells it from the wall (:func:`clutter_mask`).

    Only the components holding such a disc are looked at, each in a window ``size_m``
    wider on every side than where the disc fits (a component under ``size_m`` across lies
    inside it; one reaching the window's edge is larger), at full resolution (on a halved
    copy, furniture on both sides of a thin wall, or by a thin outer wall, would join)."""
    rows, cols = unknown.shape
    out: list[tuple[int, int, np.ndarray]] = []
    d = int(round(thick_m / m_per_px))
    if d < 2 or min(rows, cols) < 3:
        return out
    u8 = unknown.view(np.uint8)
    # where a disc thick_m across fits (its centres), found on the box of the unknown
    seeds = cv2.erode(u8, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (d, d)),
                      borderType=cv2.BORDER_CONSTANT, borderValue=0)
    if not seeds.any():
        return out
    # the seeds' own components, on a copy halved by "any seed in the 2 x 2 block" (seeds
    # lie d / 2 px inside their component: no two components' seeds meet there); a seed
    # component as wide as size_m, or on the image's edge, is no furniture's
    f = seeds if rows % 2 == 0 and cols % 2 == 0 else np.pad(seeds, ((0, rows % 2), (0, cols % 2)))
    half = f[0::2, 0::2] | f[1::2, 0::2] | f[0::2, 1::2] | f[1::2, 1::2]
    n, _, st, _ = cv2.connectedComponentsWithStats(half, connectivity=8, ltype=cv2.CV_32S)
    span = int(math.ceil(size_m / m_per_px)) + 3  # (and the box a piece is given in)
    done = np.zeros((rows, cols), bool)
    one = np.ones((3, 3), np.uint8)
    found = []
    for k in range(1, n):
        x, y, w, h = (2 * int(v) for v in st[k, :4])
        if max(w, h) * m_per_px >= size_m + 2 * m_per_px:
            continue
        r0, c0 = max(y - span, 0), max(x - span, 0)
        r1, c1 = min(y + h + span, rows), min(x + w + span, cols)
        sr, sc = np.nonzero(seeds[y:y + h, x:x + w])
        if sr.size == 0 or done[y + sr[0], x + sc[0]]:
            continue  # (another seed of a component found already)
        # the seed's component: a flood fill (its work is the component's, not the
        # window's) on a copy of the window
        win = u8[r0:r1, c0:c1].copy()
        _, _, _, (px, py, pw, ph) = cv2.floodFill(win, None, (int(x + sc[0] - c0), int(y + sr[0] - r0)),
                                                  2, flags=8)
        px, py = px + c0, py + r0
        if (max(pw, ph) * m_per_px >= size_m or px == 0 or py == 0 or px + pw == cols
                or py + ph == rows):
            continue
        # the piece, with the pixel around it and one more (what a caller looks at)
        b0, a0 = max(py - 2, 0), max(px - 2, 0)
        b1, a1 = min(py + ph + 2, rows), min(px + pw + 2, cols)
        piece = (win[b0 - r0:b1 - r0, a0 - c0:a1 - c0] == 2).view(np.uint8)
        done[b0:b1, a0:a1] |= piece.view(bool)
        first = int(np.argmax(piece[py - b0]))  # (the piece's first pixel in raster order)
        found.append(((py, a0 + first), (b0, a0, cv2.dilate(piece, one).view(bool))))
    # in raster order of their first pixels (where two pieces' rings overlap, the first
    # piece's label stands, whatever order the seeds came in)
    found.sort(key=lambda t: t[0])
    return [p for _, p in found]


def _gaps_axis_aligned(free: np.ndarray, m_per_px: float, width_m, stub_m: float,
                       thick_m: float, side_m: float, structure_m: float,
                       struct=None) -> list[Chord]:
    """:func:`wall_gap_chords` on a plan whose walls run along rows and columns.
    ``struct``: :func:`structure` of ``free``."""
    wall = ~free
    # structure: wall components at least structure_m across
    comp2, big = struct if struct is not None else structure(free, m_per_px, structure_m)
    lo = max(1, int(math.floor(width_m[0] / m_per_px)))
    hi = int(math.ceil(width_m[1] / m_per_px))
    stub = max(2, int(round(stub_m / m_per_px)))
    thick = max(1, int(round(thick_m / m_per_px)))
    side = max(2, int(round(side_m / m_per_px)))
    out: list[Chord] = []
    rows, cols = free.shape
    # (cv2.transpose: a bool mask turned several times faster than numpy copies it)
    runs = {False: _Runs(wall), True: _Runs(cv2.transpose(wall.view(np.uint8)).view(bool))}
    for transpose in (False, True):
        f = free.T if transpose else free
        g = _row_gaps(runs[transpose], runs[not transpose], lo, hi, stub, thick)
        if g.size == 0:
            continue
        # free space on both sides of the line across the gap's middle: the line
        # separates two places (not a slot along a wall)
        rr, ca, cb = g[:, 0], g[:, 1], g[:, 2]
        def on_structure(r_, c_):
            rr_, cc_ = (c_, r_) if transpose else (r_, c_)
            return big[comp2[rr_ // 2, cc_ // 2]]
        g = g[on_structure(rr, ca - 1) & on_structure(rr, cb + 1)]
        rr, ca, cb = g[:, 0], g[:, 1], g[:, 2]
        mid = (ca + cb) // 2
        R, C = f.shape
        up, dn = rr - side, rr + side
        inside = (up >= 0) & (dn < R)
        ok = np.zeros(rr.size, bool)
        ri, mi = rr[inside], mid[inside]
        # ... and right beside it (not a row grazing a wall's face)
        ok[inside] = f[ri - side, mi] & f[ri + side, mi] & f[ri - 1, mi] & f[ri + 1, mi]
        g = g[ok]
        if g.size == 0:
            continue
        # one chord per wall: the rows of one wall's thickness give the same gap; keep
        # the middle row of each group of rows whose gaps overlap
        order = np.lexsort((g[:, 1], g[:, 0]))              # by row, then start
        g = g[order]
        gl = g.tolist()
        for grp in same_gap_rows(gl):
            r, a, b = gl[grp[len(grp) // 2]]
            if len(grp) > thick + 2:
                continue  # thicker than a wall: a free run between two long masses
            a0, b0 = a - 1, b + 1                          # first wall pixel each side
            if transpose:
                out.append(((float(r), float(a0)), (float(r), float(b0)), float(b - a + 1)))
            else:
                out.append(((float(a0), float(r)), (float(b0), float(r)), float(b - a + 1)))
    return out


def same_gap_rows(gaps: list) -> list[list[int]]:
    """Indices of ``gaps`` (``[row, first, last, ...]`` sorted by row, then first) grouped
    where consecutive rows (up to 2 apart) have the same gap within 2 px: the rows of one
    wall's thickness across one opening."""
    groups: list[list[int]] = []
    for j, (r, a, b) in enumerate(x[:3] for x in gaps):
        hit = None
        for gi in range(len(groups) - 1, max(-1, len(groups) - 64), -1):
            r2, a2, b2 = gaps[groups[gi][-1]][:3]
            if 0 < r - r2 <= 2 and abs(a - a2) <= 2 and abs(b - b2) <= 2:
                hit = gi
                break
        if hit is None:
            groups.append([j])
        else:
            groups[hit].append(j)
    return groups


def wall_gap_chords(free: np.ndarray, m_per_px: float, *, width_m=(1.0, 3.0),
                    stub_m: float = 0.25, thick_m: float = 0.45, side_m: float = 0.5,
                    structure_m: float = 4.0, angle_deg: float | None = None,
                    struct=None) -> list[Chord]:
    """Chords closing the gaps of straight wall lines.

    A gap is a free run ``width_m`` (min, max) long along a wall direction between two
    wall runs at least ``stub_m`` long on that line, each no thicker than ``thick_m``
    across it (measured ``stub_m / 2`` back from the gap: a wall end, not a wall corner
    with a wall running away from the line there), with free space ``side_m`` away on both
    sides of the line at the gap's middle, both ends on walls that span ``structure_m``
    or more (a wall network, not furniture). The rows of one wall's thickness give one
    chord, through the middle of the wall. ``angle_deg``: the wall direction
    (default :func:`dominant_angle_deg`); ``struct``: :func:`structure` of ``free``, when
    the caller has it. Returns ``[((col, row), (col, row), width_px)]``,
    the ends being the first wall pixel on each side."""
    free = np.ascontiguousarray(np.asarray(free, bool))
    a = dominant_angle_deg(free) if angle_deg is None else float(angle_deg)
    kw = dict(width_m=width_m, stub_m=stub_m, thick_m=thick_m, side_m=side_m,
              structure_m=structure_m)
    if abs(a) < 3.0:  # a wall tilted less than this crosses a row over 20+ wall thicknesses: rows do
        return _gaps_axis_aligned(free, m_per_px, **kw, struct=struct)
    # turn the plan so its walls run along rows and columns, find the gaps, turn back
    M, (nw, nh) = turning_to_walls(free.shape, a)
    turned = cv2.warpAffine(free.view(np.uint8), M, (nw, nh), flags=cv2.INTER_NEAREST,
                            borderValue=0).astype(bool)
    inv = cv2.invertAffineTransform(M)
    out = []
    for p, q, w in _gaps_axis_aligned(turned, m_per_px, **kw):
        pq = np.array([[p[0], p[1], 1.0], [q[0], q[1], 1.0]]) @ inv.T
        out.append(((float(pq[0, 0]), float(pq[0, 1])), (float(pq[1, 0]), float(pq[1, 1])), w))
    return out
