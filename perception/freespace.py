"""Stage 1: free space. Which pixels of a plan a person or robot could stand on.

* **Occupancy maps** (ROS map_server semantics, :mod:`perception.loading`): free is exactly
  the cells Nav2 calls free (0); occupied and unknown are not free.
* **Blueprints**: ink is what is darker than Otsu's threshold of the grey image. Walls are
  told from thin strokes (door-swing arcs, text, dimension and furniture lines) by stroke
  width: an opening of the ink with a disc of radius ``wall_min_m / 2`` keeps only strokes
  at least ``wall_min_m`` thick; wall blobs smaller than ``blob_min_m`` across (bold
  letters, dots) are dropped. A door leaf drawn open is as thick as the thinnest wall at a
  coarse scale: it is told by its swing, a thin circular arc centred on its hinge
  (:func:`door_leaves`). Thin spots of walls are closed by a closing limited to ink, which
  never grows a stroke that touches a wall into a stub. So door openings stay free, a door
  is open from jamb to jamb, and printed labels never block a corridor. Everything outside the building envelope (paper around the plan, reached
  through openings narrower than ``envelope_gap_m``) is not free.

All masks are ``bool`` (rows, cols), indexed ``[row, col]``; lengths are metres and
converted with ``m_per_px``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from perception.loading import FREE, UNKNOWN

__all__ = ["detect_style", "occupancy_free", "free_cells", "unknown_cells", "blueprint_walls", "blueprint_free", "outside_mask",
           "door_leaves", "wall_dashes", "thin_wall_lines"]


def detect_style(gray: np.ndarray) -> str:
    """``"blueprint"`` when the image frame is mostly white paper, else ``"occupancy"``
    (a SLAM/occupancy map has unknown grey or black around the mapped area)."""
    h, w = gray.shape
    k = max(1, min(h, w) // 50)
    frame = np.concatenate([gray[:k].ravel(), gray[-k:].ravel(), gray[:, :k].ravel(), gray[:, -k:].ravel()])
    return "blueprint" if np.mean(frame >= 235) > 0.5 else "occupancy"


def occupancy_free(cells: np.ndarray) -> np.ndarray:
    """Free cells of a Nav2 occupancy grid (int8, 0 free, 100 occupied, -1 unknown):
    exactly the value 0. Unknown is not free."""
    return cells == FREE


def free_cells(img: np.ndarray, spec) -> np.ndarray:
    """Nav2 free cells of decoded pixels ``img`` under ``spec`` (a
    :class:`perception.loading.MapSpec`): bool (rows, cols), the same as
    ``occupancy_free(occupancy_from_image(img, spec))``. An 8-bit grey image goes through
    one 256-entry table (one level, one answer) in a single ``cv2.LUT`` pass, without the
    int8 occupancy grid in between."""
    from perception.loading import occupancy_from_image

    if img.ndim == 2 and img.dtype == np.uint8:
        levels = np.arange(256, dtype=np.uint8)[None]
        table = occupancy_free(occupancy_from_image(levels, spec)).view(np.uint8)
        return cv2.LUT(img, table).view(bool)
    return occupancy_free(occupancy_from_image(img, spec))


def unknown_cells(img: np.ndarray, spec) -> np.ndarray:
    """Nav2 unknown cells (-1) of decoded pixels ``img`` under ``spec``: bool (rows, cols),
    as :func:`free_cells` (one table pass for 8-bit grey). Neither free nor occupied: what
    no sensor saw, or what a map drew grey (ipa's furniture)."""
    from perception.loading import occupancy_from_image

    if img.ndim == 2 and img.dtype == np.uint8:
        levels = np.arange(256, dtype=np.uint8)[None]
        table = (occupancy_from_image(levels, spec) == UNKNOWN).view(np.uint8)
        return cv2.LUT(img, table).view(bool)
    return occupancy_from_image(img, spec) == UNKNOWN


def blueprint_walls(gray: np.ndarray, m_per_px: float, *, wall_min_m: float = 0.1,
                    blob_min_m: float = 0.25, text_max_m: float = 0.6, bridge_m: float = 0.15,
                    leaf_m: tuple[float, float] = (0.5, 1.6),
                    ink_threshold: int | None = None) -> np.ndarray:
    """Wall pixels of a drawing (``uint8`` grey, dark ink on light paper).

    ``wall_min_m``: thinnest stroke that counts as a wall (at least 2 px whatever the scale,
    so 1-px hairlines are never walls). ``blob_min_m``: isolated thick blobs whose bounding
    box is smaller than this on both sides are dropped (dots); blobs under ``text_max_m``
    are kept only when at least 0.2 m thick (pillars, not letters).
    ``bridge_m``: ink between kept walls up to this far apart is wall again (a closing of
    the walls, limited to ink: thin spots of a wall close, strokes touching a wall do not
    grow a stub).
    ``leaf_m``: door leaves drawn open with their swing, this long, are no walls even when
    their line is as thick as a wall at this scale (:func:`door_leaves`, run only where the
    stroke test is at its pixel limit, about 0.05 m/px and coarser).
    ``ink_threshold``: grey level below which a pixel is ink (default Otsu).
    """
    if ink_threshold is None:
        t, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        ink_threshold = int(t)
    ink = (gray <= ink_threshold).astype(np.uint8)
    # stroke half-thickness test: the opening of the ink by a disc of radius r, done with
    # two distance transforms (exact Euclidean disc, any radius, no per-pixel loop)
    r = max(1.0, 0.5 * wall_min_m / m_per_px)
    # exact distances are not needed for a thickness threshold; a big plan takes the
    # cheaper 3x3 chamfer approximation
    mask = cv2.DIST_MASK_5 if ink.size <= 16_000_000 else cv2.DIST_MASK_3
    dt_ink = cv2.distanceTransform(ink, cv2.DIST_L2, mask)
    core = (dt_ink > r).astype(np.uint8)          # centres of discs that fit in the stroke
    if not core.any():
        return np.zeros(gray.shape, bool)
    dt_core = cv2.distanceTransform(1 - core, cv2.DIST_L2, mask)
    walls = ((dt_core <= r + 0.5) & (ink > 0)).astype(np.uint8)
    del dt_core
    # door leaves: only where the stroke test is at its pixel limit (r under 1.5 px) can
    # a leaf line pass it. Their swings are hairlines, and a blurred 1-px swing can be
    # lighter than the ink threshold in places; half-way to the paper it is whole
    leaves = None
    if r < 1.5:
        paper = int(np.median(gray[::7, ::7]))
        faint = gray <= (ink_threshold + max(paper, ink_threshold)) // 2
        leaves = door_leaves(faint, walls, m_per_px, leaf_m=leaf_m)
        del faint
    if leaves is not None:
        # the leaf out, and the stroke test again: slivers of it beside the cut are thin
        walls[leaves] = 0
        core = (cv2.distanceTransform(walls, cv2.DIST_L2, mask) > r).astype(np.uint8)
        walls = ((cv2.distanceTransform(1 - core, cv2.DIST_L2, mask) <= r + 0.5) & (walls > 0)).astype(np.uint8)
        leaves = (ink > 0) & (walls == 0) & cv2.dilate(leaves.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    # a wall drawn just at the limit is thinner than the test in places (a rotated,
    # blurred 3-px line): ink between kept walls up to ``bridge_m`` apart is wall again (a
    # closing, so such gaps close while a door arc, leaf or text that touches a wall gains
    # nothing: it sticks out of the wall, it does not lie between two walls)
    k = int(math.ceil(bridge_m / m_per_px))
    if k > 0:
        grow = ink if leaves is None else ink & ~leaves.astype(np.uint8)
        closed = cv2.morphologyEx(walls, cv2.MORPH_CLOSE, np.ones((2 * k + 1, 2 * k + 1), np.uint8))
        walls = walls | (closed & grow)
    walls = walls.astype(bool)
    # isolated blobs: smaller than blob_min_m -> dots, dropped; smaller than text_max_m ->
    # kept only when solid (a pillar, at least 0.2 m and 4 px thick), not a printed glyph
    # whose blurred strokes passed the thickness test here and there
    blob_px, text_px = blob_min_m / m_per_px, text_max_m / m_per_px
    if text_px > 2:
        n, lab, stats, _ = cv2.connectedComponentsWithStats(walls.astype(np.uint8), connectivity=8)
        w_, h_ = stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]
        small = (w_ < text_px) & (h_ < text_px)
        small[0] = False
        if small.any():
            thick = np.zeros(n, np.float32)
            np.maximum.at(thick, lab[walls], dt_ink[walls])
            drop = small & ((np.maximum(w_, h_) < blob_px) | (thick < max(2.0, 0.1 / m_per_px)))
            if drop.any():
                walls &= ~drop[lab]
    return walls


def wall_dashes(ink: np.ndarray, m_per_px: float, angle_deg: float, *, gap_m: float = 0.6,
                run_m: float = 0.1, thin_m: float = 0.1, chain_m: float = 1.0,
                share: float = 0.5, flank: float = 1.0,
                ) -> tuple[np.ndarray, np.ndarray]:
    """``(chains, gaps)``: the straight wall lines of ``ink`` drawn dashed, made whole.

    A thin wall a few degrees off the image axes is a staircase of short runs; drawn at
    1-3 px over coloured fills, antialiased or passed through JPEG, its pixels are lost in
    places and the line falls apart into dashes (a 0.1 m wall at 0.04 m/px rotated 3.5
    degrees: dashes of 3-20 px, breaks of 1-10 px), so a room leaks through the breaks and
    the stroke-length test of a line drawing drops the dashes as glyphs. Along each wall
    direction (``angle_deg``, :func:`perception.wall_lines.dominant_angle_deg`, and at right
    angles to it; the ink is turned so that these are the rows and the columns):

    * a *run* is ink on a run along the direction at least ``run_m`` (and 3 px) long that
      is no stroke across it: not on a run across longer than ``thin_m`` (the thinnest
      wall) and a turned pixel either side (a door leaf standing open from its jamb, a
      wall at right angles), give or take a pixel across (a turned line's rows jitter);
    * a break between two runs on the same line is closed when it is at most ``gap_m``
      (0.6 m: under the narrowest door, 0.7 m, :func:`perception.interior.building_interior`'s
      ``min_entrance_m``, by two pixels at 0.05 m/px) and the runs either side are each at
      least ``flank`` times as long as it (a dashed wall is at least half line; a speck of
      ringing in a doorway is shorter than either half of the doorway it stands in);
    * a closed line is a wall line (``chains``) when at least ``chain_m`` long (walls are
      metres long; a row of letters whose bars line up is shorter) and its runs cover
      ``share`` of its length (scattered specks along a line are not).

    ``chains`` are a pixel wider than the line either side; ``gaps``: the pixels that close
    their breaks (no ink, three pixels across the line). Both bool (rows, cols) of
    ``ink``'s shape; ``ink`` bool or uint8, True / nonzero is ink."""
    rows, cols = ink.shape
    src = (np.asarray(ink) > 0).view(np.uint8) * np.uint8(255)
    turn = abs(angle_deg) >= 0.05
    if turn:
        from perception.wall_lines import turning_to_walls

        M, (nw, nh) = turning_to_walls(ink.shape, angle_deg)
        # linear: a turned 1-px line stays one unbroken 1-2 px line (nearest breaks it)
        R = cv2.warpAffine(src, M, (nw, nh), flags=cv2.INTER_LINEAR) > 64
    else:
        R = src > 0
    run = max(3, int(round(run_m / m_per_px)))
    thick = max(2, int(round(thin_m / m_per_px)))
    gap = max(1, int(math.floor(gap_m / m_per_px)))
    chain_px = chain_m / m_per_px
    R8 = R.view(np.uint8)
    chains = np.zeros(R.shape, np.uint8)
    gaps = np.zeros(R.shape, np.uint8)
    for along in (0, 1):  # 0: along the rows, 1: along the columns
        line = (1, run) if along == 0 else (run, 1)
        cross = (thick + 3, 1) if along == 0 else (1, thick + 3)
        across = (3, 1) if along == 0 else (1, 3)
        # pixels on runs along the direction, not on strokes across it (a door leaf
        # standing open from its jamb, a wall at right angles)
        runs = cv2.morphologyEx(R8, cv2.MORPH_OPEN, np.ones(line, np.uint8))
        runs &= 1 - cv2.morphologyEx(R8, cv2.MORPH_OPEN, np.ones(cross, np.uint8))
        if not runs.any():
            continue
        band = cv2.dilate(runs, np.ones(across, np.uint8))
        if along == 0:
            closed = _close_breaks(band, gap, flank)
        else:
            closed = np.ascontiguousarray(_close_breaks(np.ascontiguousarray(band.T), gap, flank).T)
        n, lab, st, _ = cv2.connectedComponentsWithStats(closed, connectivity=8)
        length = st[:, cv2.CC_STAT_WIDTH if along == 0 else cv2.CC_STAT_HEIGHT]
        cand = length >= chain_px
        cand[0] = False
        if not cand.any():
            continue
        # the share of the line its runs cover: positions along it holding a run
        rr, cc = np.nonzero(runs)
        ll = lab[rr, cc]
        pos = cc if along == 0 else rr
        key = np.unique(ll.astype(np.int64) * (max(R.shape) + 1) + pos)
        covered = np.bincount(key // (max(R.shape) + 1), minlength=n)
        keep = cand & (covered >= share * np.maximum(length, 1))
        if keep.any():
            k = keep[lab] & (closed > 0)
            chains |= k.view(np.uint8)
            gaps |= (k & (band == 0)).view(np.uint8)
    if turn:
        Mi = cv2.invertAffineTransform(M)
        chains, gaps = (cv2.warpAffine(m * np.uint8(255), Mi, (cols, rows), flags=cv2.INTER_LINEAR) > 127
                        for m in (chains, gaps))
    else:
        chains, gaps = chains > 0, gaps > 0
    return chains, gaps & (src == 0)


def _close_breaks(band: np.ndarray, gap: int, flank: float) -> np.ndarray:
    """``band`` (uint8 0/1, (rows, cols)) with every break along a row closed that is at
    most ``gap`` px long and whose runs either side are each at least ``flank`` times as
    long as it (a dashed line is more line than break; a speck beside a doorway is not a
    piece of wall that halves it). uint8 0/1 of ``band``'s shape."""
    rows, cols = band.shape
    pad = np.zeros((rows, cols + 2), np.int8)
    pad[:, 1:-1] = band > 0
    flat = pad.ravel()
    d = np.diff(flat)
    start = np.flatnonzero(d == 1) + 1      # first pixel of each run (flat, padded)
    end = np.flatnonzero(d == -1) + 1       # one past its last pixel
    if start.size < 2:
        return band
    length = end - start
    row = start // (cols + 2)
    brk = start[1:] - end[:-1]
    ok = (row[1:] == row[:-1]) & (brk <= gap) & (np.minimum(length[1:], length[:-1]) >= flank * brk)
    if not ok.any():
        return band
    mark = np.zeros(flat.size + 1, np.int32)
    np.add.at(mark, end[:-1][ok], 1)
    np.add.at(mark, start[1:][ok], -1)
    fill = np.cumsum(mark[:-1]) > 0
    out = (flat > 0) | fill
    return out.reshape(rows, cols + 2)[:, 1:-1].view(np.uint8)


def door_leaves(hair_ink: np.ndarray, walls: np.ndarray, m_per_px: float, *,
                leaf_m: tuple[float, float] = (0.5, 1.6), fit_px: float = 1.5) -> np.ndarray | None:
    """Pixels of ``walls`` that are door leaves drawn open, as a bool mask (None: none).

    A door is drawn as a leaf (a straight line from the hinge) and its swing (a thin
    quarter circle centred on the hinge, from the leaf's tip to the other jamb). At a
    coarse scale the leaf line is as many pixels thick as the thinnest wall, so stroke
    width cannot tell it; its swing can. Every thin stroke of ``hair_ink`` that is no wall
    and is about ``leaf_m`` across is fitted with a circle; when the fit is good (RMS under
    ``fit_px``) the arc's two ends are looked at: from the leaf's tip the way to the centre
    runs along wall ink (the leaf), from the other end through the open doorway. The leaf's
    pixels are the wall pixels along the line fitted to that ink, from the tip to where the
    stroke widens into the jamb. ``hair_ink``, ``walls``: bool/uint8 (rows, cols)."""
    halo = cv2.dilate(walls.astype(np.uint8), np.ones((3, 3), np.uint8))
    hair = ((hair_ink > 0) & (halo == 0)).astype(np.uint8)
    n, lab, st, _ = cv2.connectedComponentsWithStats(hair, connectivity=8)
    if n <= 1:
        return None
    lo, hi = leaf_m[0] / m_per_px, leaf_m[1] / m_per_px
    ext = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT])
    cand = np.flatnonzero((ext >= 0.4 * lo) & (ext <= 1.2 * hi))
    cand = cand[cand > 0]
    if cand.size == 0:
        return None
    wall = walls > 0
    rows, cols = wall.shape
    out = np.zeros(wall.shape, bool)
    found = False
    band = np.arange(-3, 4, dtype=float)
    for k in cand:
        x0, y0, w, h = (int(v) for v in st[k, :4])
        yy, xx = np.nonzero(lab[y0:y0 + h, x0:x0 + w] == k)
        if xx.size < 8:
            continue
        xs, ys = xx + float(x0), yy + float(y0)
        # algebraic circle fit: x^2 + y^2 = 2 a x + 2 b y + c
        A = np.stack([2 * xs, 2 * ys, np.ones_like(xs)], 1)
        sol, *_ = np.linalg.lstsq(A, xs ** 2 + ys ** 2, rcond=None)
        a, b = sol[0], sol[1]
        rad2 = sol[2] + a * a + b * b
        if rad2 <= 0:
            continue
        R = math.sqrt(rad2)
        if not 0.6 * lo <= R <= hi:
            continue
        resid = np.hypot(xs - a, ys - b) - R
        if float(np.sqrt(np.mean(resid ** 2))) > fit_px:
            continue
        ang = np.arctan2(ys - b, xs - a)
        mean = math.atan2(float(np.mean(np.sin(ang))), float(np.mean(np.cos(ang))))
        rel = (ang - mean + math.pi) % (2 * math.pi) - math.pi
        if float(rel.max() - rel.min()) < math.radians(45):
            continue
        c = np.array([a, b])
        ends, share = [], []
        for end in (rel.argmin(), rel.argmax()):
            e = np.array([xs[end], ys[end]])
            L = float(np.hypot(*(e - c)))
            d = (c - e) / max(L, 1e-9)
            nn = np.array([-d[1], d[0]])
            s = np.arange(0.15 * L, 0.85 * L)
            q = e[None, None] + s[:, None, None] * d + band[None, :, None] * nn
            hit = _at(wall, q).any(axis=1)
            ends.append((e, L, d))
            share.append(float(hit.mean()) if hit.size else 0.0)
        # the leaf runs through wall ink, the other radius through the open doorway
        j = int(np.argmax(share))
        if share[j] < 0.6 or share[1 - j] > 0.35:
            continue
        e, L, d = ends[j]
        sel = _leaf_pixels(wall, e, d, L, thin_px=5.0)
        if sel is not None:
            out |= sel
            found = True
    return out if found else None


def _at(mask: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """``mask`` at the nearest pixel of points ``(..., 2)`` (col, row); outside False."""
    cc = np.rint(pts[..., 0]).astype(np.int64)
    rr = np.rint(pts[..., 1]).astype(np.int64)
    ok = (cc >= 0) & (cc < mask.shape[1]) & (rr >= 0) & (rr < mask.shape[0])
    v = np.zeros(cc.shape, bool)
    v[ok] = mask[rr[ok], cc[ok]]
    return v


def _leaf_pixels(wall: np.ndarray, tip: np.ndarray, d: np.ndarray, L: float,
                 thin_px: float) -> np.ndarray | None:
    """Wall pixels of the leaf that starts at ``tip`` and runs about along ``d`` for about
    ``L`` px: the line fitted to the wall pixels near that way, followed from the tip until
    the stroke is wider than ``thin_px`` (the jamb it hangs from)."""
    rows, cols = wall.shape
    r = int(math.ceil(L)) + 8
    x0, x1 = max(0, int(tip[0]) - r), min(cols, int(tip[0]) + r + 1)
    y0, y1 = max(0, int(tip[1]) - r), min(rows, int(tip[1]) + r + 1)
    gy, gx = np.nonzero(wall[y0:y1, x0:x1])
    if gx.size < 4:
        return None
    px, py = gx + float(x0) - tip[0], gy + float(y0) - tip[1]
    along = px * d[0] + py * d[1]
    across = -px * d[1] + py * d[0]
    near = (along >= -1) & (along <= 0.85 * L) & (np.abs(across) <= 3.5)
    if near.sum() < 4:
        return None
    # the leaf's own line through those pixels
    P = np.stack([px[near], py[near]], 1)
    m = P.mean(axis=0)
    _, _, vt = np.linalg.svd(P - m, full_matrices=False)
    v = vt[0] if float(np.dot(vt[0], d)) >= 0 else -vt[0]
    along = (px - m[0]) * v[0] + (py - m[1]) * v[1]
    across = -(px - m[0]) * v[1] + (py - m[1]) * v[0]
    a_tip = -(m[0] * v[0] + m[1] * v[1])          # the tip's position along the line
    # cross-section of the wall at every step along the line: where it widens, the jamb
    steps = np.arange(math.floor(a_tip) - 1, a_tip + L + 4)
    idx = np.rint(along).astype(np.int64)
    width = np.zeros(steps.size)
    inrow = np.abs(across) <= 6
    pos = idx - int(steps[0])
    okp = inrow & (pos >= 0) & (pos < steps.size)
    np.add.at(width, pos[okp], 1)
    wide = np.flatnonzero((width > thin_px) & (steps > a_tip + 0.4 * L))
    stop = steps[wide[0]] - 1 if wide.size else a_tip + L + 1
    sel = (along >= a_tip - 1) & (along <= stop) & (np.abs(across) <= 2.0)
    if not sel.any():
        return None
    out = np.zeros(wall.shape, bool)
    out[gy[sel] + y0, gx[sel] + x0] = True
    return out

def outside_mask(free: np.ndarray, m_per_px: float, *, envelope_gap_m: float = 2.5) -> np.ndarray:
    """Free pixels outside the building envelope: reachable from beyond the image border by
    a disc of diameter ``envelope_gap_m`` (so it cannot enter through doors and entrances
    narrower than that), grown back by the disc radius. The image is padded with free
    paper first, so a narrow margin between the building and the image edge still counts
    as outside."""
    g = 0.5 * envelope_gap_m / m_per_px
    pad = int(math.ceil(g)) + 2
    big = cv2.copyMakeBorder(free.astype(np.uint8), pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=1)
    dist = cv2.distanceTransform(big, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    core = (dist > g).astype(np.uint8)
    del dist
    # the core component holding the padding is the outside
    n, lab = cv2.connectedComponents(core, connectivity=8)
    out_lab = lab[0, 0]
    if out_lab == 0:
        return np.zeros(free.shape, bool)
    outer = (lab == out_lab).astype(np.uint8)
    del lab, core
    d = cv2.distanceTransform(1 - outer, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return (d[pad:-pad, pad:-pad] <= g + 1.0) & free


def blueprint_free(gray: np.ndarray, m_per_px: float, *, wall_min_m: float = 0.1,
                   blob_min_m: float = 0.25, envelope_gap_m: float = 2.5,
                   ink_threshold: int | None = None) -> np.ndarray:
    """Free space of a drawing: not a wall and inside the building envelope (see
    :func:`blueprint_walls`, :func:`outside_mask`). The image's outermost pixel ring is
    never free."""
    free = ~blueprint_walls(gray, m_per_px, wall_min_m=wall_min_m, blob_min_m=blob_min_m,
                            ink_threshold=ink_threshold)
    free &= ~outside_mask(free, m_per_px, envelope_gap_m=envelope_gap_m)
    free[0, :] = free[-1, :] = False
    free[:, 0] = free[:, -1] = False
    return free


def drawing_free(image: np.ndarray, m_per_px: float, kind, *, source: str = "plan",
                 wall_min_m: float = 0.1, factor: int = 1, stroke_m_per_px: float = 0.025,
                 widest_door_m: float = 2.0, lines: bool | None = None,
                 line_share: float = 0.5):
    """``(free, passable, kind, interior)`` of a drawing (``kind`` from
    :func:`perception.drawing.detect_kind`), masks block-reduced by ``factor``.

    Ink: dark on the paper (light-on-dark drawings inverted; with floor fills, darker than
    the local background). Walls: by stroke width (:func:`blueprint_walls`) for a filled
    plan; for a line drawing (``lines`` True, or None and the stroke test keeps under
    ``line_share`` of the ink: the walls are thin lines) every long line and the hollow of
    drawn wall outlines (:func:`perception.drawing.line_walls`). ``passable`` = not wall;
    ``free`` = the building's interior (:func:`perception.interior.building_interior`).
    The returned ``kind`` says which reading was used."""
    from dataclasses import replace

    from perception.door_arcs import arcs_mask, find_arcs, open_sills, scale_swings, speckless, swings_of
    from perception.drawing import colour_layers, drawing_gray, layer_masks, line_walls
    from perception.interior import building_interior

    gray = drawing_gray(image)
    if kind.polarity == "light on dark":
        gray = 255 - gray
    shade = gray  # the grey drawing, for the door arcs' ink without its specks
    if kind.fills:
        gray = np.where(_fill_ink(gray, m_per_px), np.uint8(0), np.uint8(255))
    # the stroke test needs strokes, not every pixel of a very fine scan: it runs at about
    # stroke_m_per_px (an area-averaged grid dividing the work grid)
    g = max((d for d in range(1, factor + 1) if factor % d == 0 and m_per_px * d <= stroke_m_per_px),
            default=1)
    h, w = gray.shape
    hs, ws = h // factor * factor // g, w // factor * factor // g
    t, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    walls = None
    swings: list = []  # doors marked by swing arcs (perception.door_arcs), on the stroke grid
    if lines is not True:
        sg = gray if g == 1 else cv2.resize(gray[:hs * g, :ws * g], (ws, hs), interpolation=cv2.INTER_AREA)
        walls = blueprint_walls(sg, m_per_px * g, wall_min_m=wall_min_m)
        del sg
    if lines is None:
        ink_px = int(np.count_nonzero(gray <= t)) / (g * g)
        lines = int(np.count_nonzero(walls)) < line_share * ink_px
    if lines:
        # a 1-px line must survive the coarser grid: a block with any ink is ink
        ink = (gray <= t).view(np.uint8)
        # a colour CAD drawing's layers: its strokes judged layer by layer
        lab = colour_layers(image, ink.view(bool))
        if g > 1:
            ink = cv2.resize(ink[:hs * g, :ws * g] * np.uint8(255), (ws, hs),
                             interpolation=cv2.INTER_AREA) > 0
        layers = None if lab is None else layer_masks(lab, g, ink.shape)
        del lab
        # a thin wall drawn dashed over floor fills (rotated, antialiased, JPEG: the fills
        # take its pixels) is made whole along the wall directions before the strokes are
        # judged by their length (its dashes are shorter than a glyph); a colour CAD
        # drawing's layers each on their own. Only with fills: on paper a line drawing's
        # strokes keep their pixels, and there the join moved doorways of the rotated
        # generated line drawings (tests/test_drawings.py, lines at 3 degrees)
        ink = ink.view(bool) if ink.dtype != bool else ink
        if kind.fills:
            ink = _join_dashes(ink, layers, m_per_px * g)
        walls = line_walls(ink.view(bool) if ink.dtype != bool else ink, m_per_px * g,
                           swings=swings, layers=layers)
        del layers
        del ink
        if kind.kind != "wall raster":
            kind = replace(kind, kind="line drawing",
                           reason=kind.reason + ("" if kind.forced else ", walls are thin lines"))
    else:
        if kind.kind != "filled plan":
            kind = replace(kind, kind="filled plan")
        # the thin swings beside the solid walls (they are no walls: the stroke test left them)
        ink = (gray <= t).view(np.uint8)
        clean = speckless(shade, ink, m_per_px).view(np.uint8)
        if g > 1:
            ink = cv2.resize(ink[:hs * g, :ws * g] * np.uint8(255), (ws, hs),
                             interpolation=cv2.INTER_AREA) > 0
            clean = cv2.resize(clean[:hs * g, :ws * g] * np.uint8(255), (ws, hs),
                               interpolation=cv2.INTER_AREA) > 0
        arcs = find_arcs(ink, m_per_px * g, clean=clean)[1]
        # a wall drawn at the stroke test's limit (0.1 m at 0.03-0.05 m/px, rotated: 1-3
        # px) passes it in pieces; its straight thin line, made whole, is wall where it
        # meets the walls the test kept (:func:`thin_wall_lines`); the door arcs found and
        # their leaves (a leaf is a straight line from its jamb) are no such lines. Only
        # with floor fills, where walls are drawn thin over them (a plain blueprint's
        # walls are solid; there its leaves and labels joined to walls moved doorways:
        # tests/test_perception_doors.py)
        if kind.fills:
            ink_b = ink.view(bool) if ink.dtype != bool else ink
            swung = arcs_mask(ink_b, arcs) if arcs else None
            walls = thin_wall_lines(walls, ink_b if swung is None else ink_b & ~swung, m_per_px * g)
            del ink_b, swung
        del ink, clean
        swings.extend(swings_of(arcs, walls, m_per_px * g) if arcs else [])
        # a thin line drawn across a swing's opening (its threshold) is no wall
        open_sills(walls, swings, m_per_px * g)
    del gray, shade
    passable = block_all(~walls, factor // g)
    del walls
    interior = building_interior(passable, m_per_px * factor, widest_door_m=widest_door_m)
    if interior.cut:
        kind = replace(kind, reason=kind.reason + f", cut by the image edge: {interior.cut} "
                       f"space{'s' if interior.cut != 1 else ''} open to it kept")
    # the doors the swings mark, in the returned grid's pixels
    interior.swings = scale_swings(swings, lambda p: ((p[0] * g + (g - 1) / 2 - (factor - 1) / 2) / factor,
                                                      (p[1] * g + (g - 1) / 2 - (factor - 1) / 2) / factor))
    return interior.free, passable, kind, interior


def _fill_ink(gray: np.ndarray, m_per_px: float, *, widest_wall_m: float = 1.0,
              contrast: int = 40) -> np.ndarray:
    """Ink of a drawing with floor fills (bool (rows, cols)): what
    :func:`perception.drawing.local_ink` calls ink (``contrast`` grey levels darker than
    the grey closing by a square ``widest_wall_m`` across, the same kernel), and at least
    half as dark against that background as the drawing's strokes are (the median contrast
    of those pixels). A pen stroke is dark on any fill; where two fills meet (a door
    opening's corridor grey drawn a pixel into a light room: 40-60 levels) is no stroke,
    and on a drawing read as lines it would be one across the doorway. On the generated
    filled plans the contrasts of the ink are 140-225 and of such edges 40-60, nothing
    between (JPEG at quality 70 included)."""
    k = max(3, int(math.ceil(widest_wall_m / m_per_px)) | 1)
    bg = cv2.morphologyEx(gray, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (k, k)))
    c = cv2.subtract(bg, gray)
    del bg
    ink = c >= contrast
    if ink.any():
        typical = float(np.median(c[::3, ::3][ink[::3, ::3]])) if ink[::3, ::3].any() else float(np.median(c[ink]))
        ink &= c >= max(contrast, 0.5 * typical)
    return ink


def thin_wall_lines(walls: np.ndarray, ink: np.ndarray, m_per_px: float, *,
                    chain_m: float = 0.3) -> np.ndarray:
    """``walls`` (bool (rows, cols), by the stroke test) with the thin wall lines of
    ``ink`` (bool, same grid) that meet them: the straight lines along the plan's wall
    directions at least ``chain_m`` long, their breaks under 0.6 m closed
    (:func:`wall_dashes`), and only those 8-connected to a wall the stroke test kept (a
    wall at the test's limit passes it in pieces; a free-standing line -- a desk's edge, a
    dimension line, a row of printed letters -- touches no wall). ``chain_m`` = 0.3 m,
    three times the thinnest wall: the piece of wall between a door's jamb and a corner
    (0.6 m on the generated T at 0.033 m/px) is one. An arc is not straight; the caller
    leaves the door arcs it found and their leaves (straight lines from a jamb) out of
    ``ink``. Hysteresis: the kept walls are the strong evidence, a thin straight line the
    weak, taken only where joined to the strong."""
    from perception.wall_lines import dominant_angle_deg

    if not walls.any() or not ink.any():
        return walls
    chains, gaps = wall_dashes(ink, m_per_px, dominant_angle_deg(~ink), chain_m=chain_m)
    line = (chains & ink) | gaps
    line &= ~walls
    if not line.any():
        return walls
    both = (walls | line).view(np.uint8)
    n, lab = cv2.connectedComponents(both, connectivity=8)
    strong = np.zeros(n, bool)
    strong[np.unique(lab[walls])] = True
    strong[0] = False
    add = line & strong[lab]
    del lab, both
    # not the ink beside a kept wall nor the breaks closed within two pixels of one: a solid
    # wall's own face, the pixels of its staircase the stroke test trimmed and the breaks
    # between them (a pixel off the face: the breaks are closed a pixel either side of a
    # line), is no line of its own
    # (added, its bumps made doorways along the faces of the generated filled T's 0.2 m
    # walls at 3 degrees: 19 for 12 doors); where a line meets a wall end-on, the two
    # pixels between them close again (a closing by 5 x 5 px limited to the line's ink and
    # breaks, as blueprint_walls' bridge: a bump on a face lies between no two walls)
    w8 = walls.view(np.uint8)
    near1 = cv2.dilate(w8, np.ones((3, 3), np.uint8)).view(bool)
    near2 = cv2.dilate(w8, np.ones((5, 5), np.uint8)).view(bool)
    out = walls | (add & ink & ~near1) | (add & gaps & ~near2)
    shut = cv2.morphologyEx(out.view(np.uint8), cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)).view(bool)
    return out | (shut & (ink | gaps))


def _join_dashes(ink: np.ndarray, layers: list | None, m_per_px: float) -> np.ndarray:
    """``ink`` (bool (rows, cols)) with the breaks of its dashed wall lines closed
    (:func:`wall_dashes`, along the plan's wall direction); with colour ``layers`` each
    layer's own lines are closed (and the layer mask updated in place), so a stroke of one
    layer is never joined to another's."""
    from perception.wall_lines import dominant_angle_deg

    if not ink.any():
        return ink
    a = dominant_angle_deg(~ink)
    out = ink.copy()
    for m in (layers if layers else [ink]):
        gaps = wall_dashes(m, m_per_px, a)[1]
        if gaps.any():
            out |= gaps
            if layers:
                m |= gaps
    return out


def block_all(mask: np.ndarray, f: int) -> np.ndarray:
    """Bool mask reduced by blocks of ``f`` x ``f`` (a block is True only if all its pixels
    are; trailing rows/cols dropped)."""
    if f <= 1:
        return np.ascontiguousarray(mask, dtype=bool)
    h, w = mask.shape
    hc, wc = h // f, w // f
    return cv2.resize(mask[:hc * f, :wc * f].view(np.uint8) * np.uint8(255), (wc, hc),
                      interpolation=cv2.INTER_AREA) == 255
