"""Door-swing arcs of a drawing, and the doors they mark (the paper's door masks).

A door is drafted as its leaf (a line from the hinge, standing open at right angles to the
wall) and its swing (a quarter circle of the leaf's length from the leaf's tip to the other
jamb). The arc's radius is the door's width, its two ends say where the opening is (from
the hinge to the end that meets the far jamb) and which room the door opens into (the side
of the wall the leaf stands in: the sweep).

* :func:`find_arcs` -- the arcs among a drawing's ink (circles of a door's radius, each
  piece of ink searched for its own, deterministically), with the mask of their pixels (so
  that a swing closes no doorway);
* :func:`swings_of` -- the door of each arc, placed on the walls: its opening's centre in
  the middle of the wall's thickness, its jambs, its width, a point in its sweep;
  two leaves meeting in the middle are one double door;
* :func:`apply_swings` -- a segmentation into spaces cut at every swing's opening, the
  detected doorways of those doors replaced by the swings' (docs/plan-formats.md, "Door
  swings").

Pixels ``(col, row)`` origin top-left; lengths in metres unless ``_px``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

__all__ = ["Arc", "Swing", "find_arcs", "arcs_mask", "speckless", "swings_of", "apply_swings",
           "scale_swings"]

Point = tuple[float, float]


@dataclass(frozen=True)
class Arc:
    """A swing arc on the grid it was found on: ``hinge`` (the circle's centre), ``radius``
    (px), the angles (radians, image axes: x right, y down) of its two ends, counter-
    clockwise on screen from the first to the second."""

    hinge: Point
    radius: float
    ends: tuple[float, float]
    #: a quarter circle about a right-angled hinge (a door's swing), not only a fit
    square: bool = False
    #: the angle of the end whose radius is drawn (the door's leaf), None: no leaf
    leaf: float | None = None
    #: its pixels and its leaf's ``(col, row)`` on the grid it was looked for on, ``grid``
    #: times coarser than the ink's (:func:`arcs_mask`)
    pixels: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64), compare=False,
                               repr=False)
    grid: int = 1


@dataclass(frozen=True)
class Swing:
    """A door marked by its swing. ``centre_px``: the middle of the opening, in the middle
    of the wall's thickness; ``ends_px``: the two jambs there; ``width_m``: the clear width
    (the arc's radius, two leaves' for a double door); ``into_px``: a point in the sweep,
    in the room the door opens into; ``out_px``: its mirror across the wall (the space the
    door opens from); ``leaves``: 1, or 2 for a double door."""

    centre_px: Point
    ends_px: tuple[Point, Point]
    width_m: float
    into_px: Point
    out_px: Point
    leaves: int = 1
    #: the indices of its arcs in the list :func:`swings_of` was given
    arcs: tuple[int, ...] = ()


# ------------------------------------------------------------------------------------------
# the arcs


def find_arcs(ink: np.ndarray, m_per_px: float, *, radius_m: tuple[float, float] = (0.5, 1.4),
              straight_m: float = 1.6, work_m_per_px: float = 0.05, fit_px: float = 1.5,
              min_span_deg: float = 60.0, max_per_piece: int = 3,
              clean: np.ndarray | None = None) -> tuple[np.ndarray | None, list[Arc]]:
    """Door-swing arcs among the ink (bool or 0/1, rows x cols) of a drawing: ``(mask of
    their pixels and their leaves' on ``ink``'s grid, or None; the arcs in ``ink``'s
    pixels)``.

    Ink on a straight run of ``straight_m`` (within a 3-px band) is a wall line; each
    8-connected piece of the rest (an arc with its leaf, short wall pieces, symbols) is
    searched for its circles (:func:`_search_arc`: every circle centred on ink near it,
    inliers within ``fit_px``; no random draw, so a piece's arc does not change with ink
    elsewhere, as text erased by OCR): a circle of a door's radius (``radius_m``) whose
    inliers cover at least ``min_span_deg`` of it without a gap, and whose centre (the
    hinge) is on ink, is a swing; its inliers, but for a pixel or two at each end (where it
    meets the leaf and the jamb), are the arc. Of a piece's three best circles the first
    that makes a quarter with its leaf drawn along the piece is taken (a circle through a
    thick leaf and a jamb's stub can be a few px longer than the arc), else the first that
    makes a quarter with a leaf, else the best. Looked for on a grid about
    ``work_m_per_px`` fine (a block with any ink is ink).

    ``clean`` (the same grid as ``ink``, :func:`speckless`): the ink without its specks, looked
    at as well; its door-like arcs (quarters with a leaf) are taken where ``ink`` gave none
    within half a radius (a JPEG's ringing or a scan's speckle stuck to a 1-px arc takes its
    piece's fit off; the specks gone, a stroke they broke is no door), replacing the arcs
    ``ink`` gave there; its other arcs are added where ``ink`` gave none.

    On a grid coarser than ``ink``'s every arc must also be drawn along its circle on
    ``ink``'s pixels (:func:`_drawn_on`), and once a piece's door (a quarter with its leaf)
    is taken the rest of the piece is searched again for up to ``max_per_piece`` doors in
    all (two doors whose strokes touch; :func:`_without`)."""
    if clean is not None:
        kw = dict(radius_m=radius_m, straight_m=straight_m, work_m_per_px=work_m_per_px,
                  fit_px=fit_px, min_span_deg=min_span_deg, max_per_piece=max_per_piece)
        arcs = _merge(find_arcs(ink, m_per_px, **kw)[1], find_arcs(clean, m_per_px, **kw)[1])
        if not arcs:
            return None, []
        return arcs_mask(ink, arcs), arcs
    f = max(1, int(math.floor(work_m_per_px / m_per_px + 1e-6)))
    small = _coarse(ink, f)
    mw = m_per_px * f
    lo, hi = radius_m[0] / mw, radius_m[1] / mw
    if hi < 4:
        return None, []
    band = cv2.dilate(small, np.ones((3, 3), np.uint8))
    L = max(5, int(round(straight_m / mw))) | 1
    c = L // 2
    straight = np.zeros(small.shape, np.uint8)
    for deg in range(0, 180, 10):
        k = np.zeros((L, L), np.uint8)
        dx, dy = math.cos(math.radians(deg)) * c, math.sin(math.radians(deg)) * c
        cv2.line(k, (int(round(c - dx)), int(round(c - dy))), (int(round(c + dx)), int(round(c + dy))), 1, 1)
        straight |= cv2.morphologyEx(band, cv2.MORPH_OPEN, k)
    curved = (small > 0) & (straight == 0)
    n, lab, st, _ = cv2.connectedComponentsWithStats(curved.view(np.uint8), connectivity=8)
    # the centres a circle may have: within 2 px of the band (a fitted centre is a pixel or
    # two off the ink; as _on_ink)
    hub = cv2.dilate(band, np.ones((5, 5), np.uint8))
    arcs: list[Arc] = []
    for k in range(1, n):
        x0, y0, ww, hh = (int(v) for v in st[k, :4])
        ext = max(ww, hh)
        if ext < 0.6 * lo or ext > 2.5 * hi or st[k, cv2.CC_STAT_AREA] < 8:
            continue
        yy, xx = np.nonzero(lab[y0:y0 + hh, x0:x0 + ww] == k)
        P = np.stack([xx + float(x0), yy + float(y0)], 1)
        # the circles that best fit the piece, best first: the first that is a door's swing
        # with its leaf on the piece is the piece's arc, else the first swing with a leaf,
        # else the best (a door's leaf is drawn from its hinge to the arc: a piece of the
        # same ink, unless it lies along a wall; a wall line taken for a leaf lets a circle
        # through the leaf and a jamb's stub pass for a swing)
        # a piece may hold two swings (two doors hinged on one jamb, their arcs touching
        # at it: a bath's door and the bedroom's beside it): once a door's swing is taken,
        # the rest of the piece (its arc and leaf taken out) is searched again
        # (the rest is searched only where its arcs can be checked on the ink's own finer
        # pixels, f > 1: at the search's own grid a leftover stub and a wall's end pass
        # for a quarter -- stage 889_05, 0.05 m/px, gave 5 more such)
        for i in range(max_per_piece if f > 1 else 1):
            arc = _piece_arc(P, lo, hi, fit_px, min_span_deg, hub, small, band, f, ink)
            if arc is None or (i and not _door_like(arc)):
                break  # (the rest of a door's piece gives only doors: its stubs no arc)
            arcs.append(arc)
            if not _door_like(arc):
                break
            P = _without(P, arc, f, fit_px)
            if P.shape[0] < 8 or float(np.max(P.max(0) - P.min(0))) + 1 < 0.6 * lo:
                break
    if not arcs:
        return None, []
    return arcs_mask(ink, arcs), arcs


def _piece_arc(P: np.ndarray, lo: float, hi: float, fit_px: float, min_span_deg: float,
               hub: np.ndarray, small: np.ndarray, band: np.ndarray, f: int,
               ink: np.ndarray) -> Arc | None:
    """The arc of the piece ``P`` (k, 2; pixels ``(col, row)`` of the grid ``f`` times
    coarser than ``ink``), as :func:`find_arcs` ranks them (see there), or None. On a grid
    coarser than the ink's (``f`` > 1) an arc must also be drawn along its circle on the
    ink's own pixels (:func:`_drawn_on`)."""
    ranked = []
    for hit in _search_arc(P, lo, hi, fit_px, math.radians(min_span_deg), hub):
        arc = _arc_of(hit, small, band, fit_px, P, f)
        if arc is not None and (f == 1 or _drawn_on(ink, arc, fit_px * f)):
            own = _door_like(arc) and _leaf_on(P, arc, f)
            ranked.append((0 if own else 1 if _door_like(arc) else 2, len(ranked), arc))
            if own:
                break  # (none after it can rank before it)
    return min(ranked, key=lambda r: r[:2])[2] if ranked else None


def _without(P: np.ndarray, a: Arc, f: int, fit_px: float) -> np.ndarray:
    """The pixels of the piece ``P`` (k, 2; the coarse grid, ``f`` times the ink's) that are
    neither on the door's quarter ``a`` (within ``fit_px`` of its circle, over its span and
    a pixel past its ends) nor on its leaf (within 1.5 px of the radius to the leaf's
    end): the rest of the piece, another door's arc among it. (A double door's two arcs
    meet tangent at the middle of the opening: a band no wider than the fit's keeps three
    quarters of the other's span.)"""
    off = (f - 1) / 2.0
    hx, hy, R = (a.hinge[0] - off) / f, (a.hinge[1] - off) / f, a.radius / f
    e0, e1 = a.ends
    span = (e1 - e0) % (2 * math.pi)
    d = np.hypot(P[:, 0] - hx, P[:, 1] - hy)
    pad = 1.0 / max(R, 1.0)
    rel = (np.arctan2(P[:, 1] - hy, P[:, 0] - hx) - e0 + pad) % (2 * math.pi)
    on = (np.abs(d - R) <= fit_px) & (rel <= span + 2 * pad)
    if a.leaf is not None:
        u = np.array([math.cos(a.leaf), math.sin(a.leaf)])
        t = (P[:, 0] - hx) * u[0] + (P[:, 1] - hy) * u[1]
        across = np.abs(-(P[:, 0] - hx) * u[1] + (P[:, 1] - hy) * u[0])
        on |= (t >= -1.5) & (t <= R + 1.5) & (across <= 1.5)
    return P[~on]


def _drawn_on(ink: np.ndarray, a: Arc, tol_px: float, *, share: float = 0.8,
              rms_px: float = 0.8) -> bool:
    """Is the arc ``a`` (found on a grid coarser than ``ink``'s, bool or 0/1 rows x cols;
    its hinge and radius in ``ink``'s pixels) drawn along a circle on ``ink``'s own pixels?
    A swing is one thin circular stroke, so some circle whose centre is within ``tol_px`` /
    1.5 of the hinge (the coarse fit is a block loose; a block is ``tol_px`` / 1.5 px) and
    whose radius is within ``tol_px`` of the arc's has ink of one stroke (8-connected)
    within a pixel (Chebyshev: the pen) at ``share`` of its points a pixel apart along the
    arc's span (80 %, as
    :func:`_quarter` asks of 5-degree steps on the coarse grid; a circle that only crosses
    strokes meets each over a pixel or two), and that stroke's pixels there, fitted with a
    circle (least squares, then again on those within 1.5 px of it), lie on it with an RMS
    of ``rms_px`` or less along ``share`` of the arc, its radius the arc's (within
    ``tol_px`` or 20 %: a 0.5 m quarter at 10 px fits 1.5 px small; a smaller circle
    through an outline's chamfered corner is no swing) (a rasterised circle's pixels are
    within half a pixel of it, an antialiased one within a pixel). On the coarse grid the two lines of a box
    drawn double (a duct inside its frame, a bath tub's rim: lines 0.07 m apart, one block
    there) merge into a band, and a circle cutting the band's inner corner passes there for
    a quarter with its leaf (mlstruct floor302: three such, whose strokes were then taken
    out as arcs); on the ink's pixels those are two straight lines meeting at a right
    angle, which no circle follows over a quarter."""
    h, w = ink.shape
    (hx, hy), R = a.hinge, a.radius
    e0, e1 = a.ends
    span = (e1 - e0) % (2 * math.pi)
    if span <= 0:
        return False
    k = max(1, int(round(tol_px / 1.5)))
    r = int(math.ceil(R + tol_px + k + 2))
    x0, x1 = max(0, int(hx) - r), min(w, int(hx) + r + 2)
    y0, y1 = max(0, int(hy) - r), min(h, int(hy) + r + 2)
    if x1 - x0 < 3 or y1 - y0 < 3:
        return False
    # the strokes (8-connected), each sample's stroke the one within a pixel of it: a drawn
    # swing is one stroke, while a circle hugging two lines drawn close together (a box
    # and its frame, a tub's outline and its rim) meets one, then the other
    n_lab, lab = cv2.connectedComponents((ink[y0:y1, x0:x1] > 0).view(np.uint8), connectivity=8)
    if n_lab < 2:
        return False
    win = cv2.dilate(lab.astype(np.float32), np.ones((3, 3), np.uint8)).astype(np.int64)
    hh, ww = win.shape
    radii = np.arange(max(2.0, R - tol_px), R + tol_px + 1e-9, 0.5)
    m = max(8, int(math.ceil(span * (R + tol_px))))
    t = e0 + np.linspace(0.0, span, m)
    ct, st = np.cos(t), np.sin(t)
    best = (0.0, 0, 0.0, 0.0, 0.0)   # (share, stroke, cx, cy, r) of the best circle
    for dy in range(-k, k + 1):
        for dx in range(-k, k + 1):
            cx, cy = hx + dx - x0, hy + dy - y0
            xs = np.rint(cx + radii[:, None] * ct[None, :]).astype(np.int64)
            ys = np.rint(cy + radii[:, None] * st[None, :]).astype(np.int64)
            ok = (xs >= 0) & (xs < ww) & (ys >= 0) & (ys < hh)
            got = np.zeros(xs.shape, np.int64)
            got[ok] = win[ys[ok], xs[ok]]
            for i, row in enumerate(got):
                if np.count_nonzero(row) < share * row.size:
                    continue
                cnt = np.bincount(row[row > 0])
                j = int(np.argmax(cnt))
                if cnt[j] / row.size > best[0]:
                    best = (cnt[j] / row.size, j, cx, cy, float(radii[i]))
    if best[0] < share:
        return False
    # the stroke's own pixels there follow a circle (a drawn arc's pixels lie within half
    # a pixel of one; an outline's corner cut by a circle is two straight runs)
    _, j, cx, cy, rr = best
    yy, xx = np.nonzero(lab == j)
    px, py = xx.astype(float), yy.astype(float)
    rel = (np.arctan2(py - cy, px - cx) - e0) % (2 * math.pi)
    sel = (np.abs(np.hypot(px - cx, py - cy) - rr) <= tol_px) & (rel <= span)
    for _ in range(2):
        if np.count_nonzero(sel) < 5:
            return False
        fit = _circle_fit(px[sel], py[sel], (cx, cy, rr))
        if fit is None:
            return False
        cx, cy, rr = fit
        res = np.abs(np.hypot(px - cx, py - cy) - rr)
        sel = (res <= 1.5) & (rel <= span)
    if np.count_nonzero(sel) < 5 or float(np.sqrt(np.mean(res[sel] ** 2))) > rms_px or \
            abs(rr - R) > max(tol_px, 0.2 * R):
        return False
    # (steps of 2 px of arc: an 8-connected raster steps diagonally, a pixel per 1.4 px)
    steps = np.unique(np.minimum((rel[sel] * rr / 2.0).astype(np.int64), int(span * rr / 2.0)))
    return steps.size >= share * (span * rr / 2.0)

def _circle_fit(x: np.ndarray, y: np.ndarray, start: tuple[float, float, float]):
    """``(cx, cy, R)`` of the circle nearest the points (px) in the least-squares sense
    of their distances to it (geometric: Gauss-Newton from ``start``, 10 steps at most),
    or None when it does not converge to a circle."""
    cx, cy, r = start
    for _ in range(10):
        dx, dy = x - cx, y - cy
        d = np.hypot(dx, dy)
        if np.any(d < 1e-9):
            return None
        J = np.stack([-dx / d, -dy / d, -np.ones_like(d)], 1)
        f = d - r
        try:
            step, *_ = np.linalg.lstsq(J, -f, rcond=None)
        except np.linalg.LinAlgError:
            return None
        cx, cy, r = cx + step[0], cy + step[1], r + step[2]
        if not (np.isfinite(cx) and np.isfinite(cy) and np.isfinite(r)) or r <= 0:
            return None
        if float(np.abs(step).max()) < 1e-3:
            break
    return float(cx), float(cy), float(r)


def _arc_of(hit, small: np.ndarray, band: np.ndarray, fit_px: float, P: np.ndarray,
            f: int) -> Arc | None:
    """The :class:`Arc` (on the grid ``f`` times finer than ``small``'s) of a circle
    :func:`_search_arc` fitted to the piece ``P``: a quarter about a right-angled hinge when
    its pixels make one (:func:`_quarter`, :func:`_quarter_search`), with its leaf if drawn;
    else the arc as fitted. None: its centre is off the ink."""
    pix, circle, run_ends = hit
    if not _on_ink(band, circle[0], circle[1]):
        return None  # a swing turns about its hinge, which is on the jamb's ink
    off = (f - 1) / 2.0  # a block's centre on the finer grid
    mine = [pix]
    leaf = _leaf(small, circle)
    if leaf is not None:
        mine.append(leaf[0])
    q = _quarter(run_ends, circle, pix, band, fit_px, P)
    if q is None:
        q = _quarter_search(P, circle, band, fit_px)
        if q is not None:
            # the right-angled apex over the ends of that quarter's run
            (hx, hy), R, (b0, b1) = q
            ends = [(hx + R * math.cos(b), hy + R * math.sin(b)) for b in (b0, b1)]
            q = _quarter(ends, (hx, hy, R), pix, band, fit_px, P) or q
    if q is not None:
        (hx, hy), R, ends = q
        # the leaf drawn from the hinge to one end of the quarter
        lq = _leaf(small, (hx, hy, R, ends[0], (ends[1] - ends[0]) % (2 * math.pi)))
        if lq is not None:
            mine.append(lq[0])
        return Arc((hx * f + off, hy * f + off), R * f, ends, True,
                   None if lq is None else lq[1], np.vstack(mine), f)
    cx, cy, R, start, span = circle
    return Arc((cx * f + off, cy * f + off), R * f, (start, start + span),
               pixels=np.vstack(mine), grid=f)


def _leaf_on(P: np.ndarray, a: Arc, f: int) -> bool:
    """Does the leaf of the arc ``a`` (ink's grid) run along the piece ``P`` (k, 2; the
    coarse grid's pixels) it was fitted to: a pixel of it within 1 px of at least half of
    the leaf's stations, from 0.2 R off the hinge to 0.9 R?"""
    off = (f - 1) / 2.0
    hx, hy, R = (a.hinge[0] - off) / f, (a.hinge[1] - off) / f, a.radius / f
    t = np.linspace(0.2, 0.9, max(4, int(R)))
    xs, ys = hx + t * R * math.cos(a.leaf), hy + t * R * math.sin(a.leaf)
    d = np.maximum(np.abs(xs[:, None] - P[None, :, 0]), np.abs(ys[:, None] - P[None, :, 1]))
    return float(np.mean(d.min(1) <= 1.5)) >= 0.5


def _door_like(a: Arc) -> bool:
    return a.square and a.leaf is not None


def _merge(arcs: list[Arc], more: list[Arc]) -> list[Arc]:
    """``arcs`` with those of ``more`` (found on the same ink without its specks) where
    ``arcs`` has no door-like arc (a quarter with a leaf) within half a radius: a door-like
    one of ``more`` replaces the arcs there, another is added beside them."""
    out = list(arcs)
    for a in more:
        near = [b for b in out if math.dist(a.hinge, b.hinge) < 0.5 * max(a.radius, b.radius)]
        if _door_like(a) and not any(_door_like(b) for b in near):
            out = [b for b in out if all(b is not c for c in near)]
            out.append(a)
        elif not near:
            out.append(a)
    return out


def speckless(shade: np.ndarray, ink: np.ndarray, m_per_px: float, *, sigma_px: float = 1.0,
              contrast: int = 20, widest_wall_m: float = 1.0) -> np.ndarray:
    """The ``ink`` (bool or 0/1, rows x cols) of the grey drawing ``shade`` (uint8, dark ink
    on a light floor, the same grid) without its specks: the ink pixels that, the drawing
    smoothed by a Gaussian of ``sigma_px`` (pixels: JPEG's ringing and a scan's speckle are
    artefacts of the file's pixels, not of the building), are still ``contrast`` grey levels
    darker than their local background (the grey closing by a square ``widest_wall_m``
    across, as :func:`perception.drawing.local_ink`). A stroke's pixels keep most of their
    darkness (a 1-px line about half of it), an isolated speck loses it; never a pixel more
    than ``ink``. bool (rows, cols)."""
    g = cv2.GaussianBlur(shade, (0, 0), sigma_px)
    k = max(3, int(math.ceil(widest_wall_m / m_per_px)) | 1)
    bg = cv2.morphologyEx(g, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (k, k)))
    out = cv2.subtract(bg, g) >= contrast
    del g, bg
    out &= ink.view(bool) if ink.dtype == bool else ink > 0
    return out


def arcs_mask(ink: np.ndarray, arcs: list[Arc]) -> np.ndarray | None:
    """The ink (bool or 0/1, rows x cols, the grid :func:`find_arcs` was given) of the
    ``arcs`` and their leaves, a pixel around them included: what is taken out of the walls
    so that a swing closes no doorway. None: no arcs."""
    if not arcs:
        return None
    f = arcs[0].grid
    small = _coarse(ink, f)
    out = np.zeros(small.shape, bool)
    for a in arcs:
        out[a.pixels[:, 1], a.pixels[:, 0]] = True
    out = cv2.dilate(out.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool) & (small > 0)
    inked = ink > 0
    if f > 1:
        big = np.zeros(ink.shape, bool)
        up = np.repeat(np.repeat(out, f, axis=0), f, axis=1)
        big[:up.shape[0], :up.shape[1]] = up
        return big & inked
    return out & inked


def _coarse(ink: np.ndarray, f: int) -> np.ndarray:
    """The ink (bool or 0/1, rows x cols) on a grid ``f`` times coarser (uint8 0/1): a block
    with any ink is ink; ``f`` 1 is the ink itself."""
    u8 = ink.view(np.uint8) if ink.dtype == bool else (ink > 0).astype(np.uint8)
    if f <= 1:
        return u8
    hc, wc = ink.shape[0] // f, ink.shape[1] // f
    return (cv2.resize(u8[:hc * f, :wc * f] * np.uint8(255), (wc, hc),
                       interpolation=cv2.INTER_AREA) > 0).view(np.uint8)


def _search_arc(P: np.ndarray, lo: float, hi: float, fit_px: float, min_span: float,
                hub: np.ndarray, *, sectors: int = 36, most: int = 48, refine: int = 8,
                alts: int = 3):
    """The circular arcs that best fit the points ``P`` (k, 2; pixels ``(col, row)``) of
    one piece of ink, best first, up to ``alts`` of them through different pixels: each
    ``(integer pixels (col, row) of the arc, (cx, cy, R, start, span), (the run's first
    point, its last))``; none: no arc. Deterministic: a function of ``P`` and of ``hub``
    around them alone, whatever else the drawing holds (RANSAC's single random stream made
    each piece's fit depend on every piece looked at before it).

    Every circle is tried whose centre is a pixel of ``hub`` (the ink dilated to within
    3 px: a swing turns about its hinge, on the jamb's ink; a circle centred off it can take
    the leaf for a stretch of arc) within reach of the piece, and whose radius (whole px) is
    in [lo, hi]. Each point votes, as in a Hough transform, for the circles it is within
    ``fit_px`` of, in the one of ``sectors`` equal sectors of angle about the centre it lies
    in: a circle's vote is its longest run of sectors with a point in each, in px (the arc's
    extent, whatever the stroke's thickness: counting pixels prefers a circle through the
    thick ends of a leaf and a jamb to the thin arc). The ``most`` circles with the longest
    such runs, of half ``min_span`` at least, are judged exactly (:func:`_ranked_circles`:
    the longest run of their inliers without a gap over 2 px of arc, scored by how close
    to the circle its points lie all along it); the ``refine`` best are tried again with
    their centres moved by half pixels and their radii by quarter pixels, and all are
    ranked by that score (ties: more inliers, then the first: the longer vote, the first
    centre in row-major order, the smaller radius). A circle through mostly (half) the
    pixels of a better one is the same arc; a run must cover ``min_span`` radians to at
    most 200 degrees (a round table or a column's full circle is no swing). The pixels but
    two px of arc at each end are returned (where the arc meets the leaf and the jamb)."""
    m = P.shape[0]
    if m < 3:
        return
    H, W = hub.shape
    reach = hi + fit_px
    x0 = max(0, int(math.floor(P[:, 0].min() - reach)))
    x1 = min(W, int(math.ceil(P[:, 0].max() + reach)) + 1)
    y0 = max(0, int(math.floor(P[:, 1].min() - reach)))
    y1 = min(H, int(math.ceil(P[:, 1].max() + reach)) + 1)
    if x1 <= x0 or y1 <= y0:
        return
    cy, cx = np.nonzero(hub[y0:y1, x0:x1])
    if cx.size == 0:
        return
    cx = (cx + x0).astype(np.float32)
    cy = (cy + y0).astype(np.float32)
    px, py = P[:, 0].astype(np.float32), P[:, 1].astype(np.float32)
    r0 = int(math.ceil(lo))
    radii = np.arange(r0, int(math.floor(hi)) + 1, dtype=float)
    nr = radii.size
    if nr == 0:
        return
    w = int(math.floor(2 * fit_px)) + 1                # whole radii within fit_px of a point
    sec = 2 * math.pi / sectors
    need = int(math.ceil(0.5 * min_span / sec))
    C = cx.size
    rows, rads, vote = [], [], []
    chunk = max(1, 300_000 // (m * w))
    for s in range(0, C, chunk):
        e = min(C, s + chunk)
        n = e - s
        dx = px[None, :] - cx[s:e, None]
        dy = py[None, :] - cy[s:e, None]
        d = np.hypot(dx, dy)
        near = (d >= r0 - fit_px) & (d <= r0 + nr - 1 + fit_px)
        row, col = np.nonzero(near)
        d = d[row, col]
        a = ((np.arctan2(dy[row, col], dx[row, col]) + math.pi) / sec).astype(np.int32) % sectors
        jlo = np.maximum(np.ceil(d - fit_px - r0), 0).astype(np.int32)
        jhi = np.minimum(np.floor(d + fit_px - r0), nr - 1).astype(np.int32)
        # (centre and radius, sector) voted, a circle's sectors as the bits of a word
        occ = np.zeros((n * nr, 64), bool)
        at = row.astype(np.int32) * nr + jlo
        for o in range(w):
            ok = jlo + o <= jhi
            occ[at[ok] + o, a[ok]] = True
        x = np.packbits(occ, axis=1, bitorder="little").view("<u8").ravel()
        cand = np.flatnonzero(np.bitwise_count(x) >= need)
        if cand.size == 0:
            continue
        run = _bit_runs(x[cand], sectors)
        keep = run >= need
        rows.append(s + cand[keep] // nr)
        rads.append(cand[keep] % nr)
        vote.append(run[keep] * radii[cand[keep] % nr])
    if not rows or not sum(r.size for r in rows):
        return
    ci, rj, v = np.concatenate(rows), np.concatenate(rads), np.concatenate(vote)
    order = np.lexsort((rj, ci, -v))[:most]
    ux, uy, R = cx[ci[order]].astype(float), cy[ci[order]].astype(float), radii[rj[order]]
    # the best of them refined: their centres by half pixels, their radii by quarter pixels
    top = _ranked_circles(P, ux, uy, R, fit_px)
    g = np.array([-0.5, 0.0, 0.5])
    rq = np.array([-0.5, -0.25, 0.0, 0.25, 0.5])
    fx, fy, fr = (np.concatenate([v.ravel() for v in vs]) for vs in zip(*(
        np.meshgrid(top[0][i] + g, top[1][i] + g, top[2][i] + rq, indexing="ij")
        for i in range(min(refine, top[0].size)))))
    fine = (fr >= lo) & (fr <= hi)
    ux, uy, R = np.r_[fx[fine], ux], np.r_[fy[fine], uy], np.r_[fr[fine], R]
    ux, uy, R, start, span, inl = _ranked_circles(P, ux, uy, R, fit_px)
    left = np.ones(ux.size, bool)
    size = inl.sum(1)
    n_out = 0
    while n_out < alts and left.any():
        i = int(np.argmax(left))
        # a circle through mostly (half) the same pixels is the same arc
        left &= ~(np.count_nonzero(inl & inl[i], axis=1) > 0.5 * size)
        left[i] = False
        ux_, uy_, R_, st, sp, sel = (float(ux[i]), float(uy[i]), float(R[i]), float(start[i]),
                                     float(span[i]), inl[i])
        if sp < min_span or sp > math.radians(200):
            continue
        Q = P[sel]
        rel = (np.arctan2(Q[:, 1] - uy_, Q[:, 0] - ux_) - st) % (2 * math.pi)
        on = rel <= sp + 1e-9
        e0, e1 = Q[on][int(np.argmin(rel[on]))], Q[on][int(np.argmax(rel[on]))]
        trim = 2.0 / R_
        keep = (rel >= trim) & (rel <= sp - trim)
        n_out += 1
        yield np.rint(Q[keep]).astype(np.int64), (ux_, uy_, R_, st, sp), (e0, e1)


def _ranked_circles(P: np.ndarray, ux: np.ndarray, uy: np.ndarray, R: np.ndarray,
                    fit_px: float) -> list:
    """``(cx, cy, R, start, span, inliers (n, k) bool)`` of the candidate circles (centres
    ``ux``, ``uy``, radii ``R``; px; arrays of n), best first. Each circle's arc is the longest run of its
    inliers among the points ``P`` (k, 2), within ``fit_px``, without a gap over 2 px of arc;
    its score is how well the arc is drawn along it: each px of the run counts ``1 -
    (r / fit_px)²`` for the point on it off the circle by the least ``r`` (the points of a
    drawn arc lie on its circle all along; a circle that cuts across a leaf or a jamb's end
    at an angle, or runs past the arc's end into them, is longer by a few px but off by a
    px or more along most of its run). Ties: more inliers, then the first candidate."""
    d = np.hypot(ux[:, None] - P[None, :, 0], uy[:, None] - P[None, :, 1])
    res = np.abs(d - R[:, None])
    inl = res <= fit_px
    ang = np.arctan2(P[None, :, 1] - uy[:, None], P[None, :, 0] - ux[:, None])
    start, span = _longest_runs(ang, inl, R)
    rel = (ang - start[:, None]) % (2 * math.pi)
    on = inl & (rel <= span[:, None] + 1e-9)
    k = int(math.ceil(2 * math.pi * float(R.max()))) + 1
    st = np.minimum((rel * R[:, None]).astype(np.int64), k - 1)   # the px of the run
    best = np.zeros((R.size, k))
    rows = np.broadcast_to(np.arange(R.size)[:, None], st.shape)
    np.maximum.at(best, (rows[on], st[on]), 1.0 - (res[on] / fit_px) ** 2)
    score = np.round(best.sum(1), 6)
    o = np.lexsort((np.arange(score.size), -inl.sum(1), -score))
    return ux[o], uy[o], R[o], start[o], span[o], inl[o]


def _bit_runs(x: np.ndarray, k: int) -> np.ndarray:
    """The longest cyclic run of set bits among the low ``k`` bits of each of ``x`` (uint64):
    how many times ``x & rotate(x)`` can be taken before it is 0 (k: every bit set)."""
    mask = np.uint64((1 << k) - 1)
    one, back = np.uint64(1), np.uint64(k - 1)
    x = x & mask
    run = np.zeros(x.size, np.int64)
    full = x == mask
    live = ~full & (x != 0)
    y = x.copy()
    while live.any():
        run += live
        y = y & (((y << one) | (y >> back)) & mask)
        live &= y != 0
    run[full] = k
    return run


def _longest_runs(ang: np.ndarray, inl: np.ndarray, R: np.ndarray,
                  gap_px: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_longest_run` of each row at once: ``(start angle, span radians)`` of the
    longest stretch of the angles ``ang`` (n, k; radians) where ``inl`` (n, k) is True, on a
    circle of radius ``R`` (n,; px), with no gap over ``gap_px`` of arc; span 0 for a row
    of fewer than two."""
    n, k = ang.shape
    two_pi = 2 * math.pi
    far = 1e3                                    # past every angle (a sentinel, finite)
    rows = np.arange(n)
    a = np.where(inl, ang, far)
    a.sort(axis=1)
    cnt = inl.sum(1)
    idx = np.arange(k)
    valid = idx[None, :] < cnt[:, None]
    # the gap after each angle (the last one's wraps round to the first)
    nxt = np.roll(a, -1, axis=1)
    nxt[rows, np.maximum(cnt - 1, 0)] = a[:, 0] + two_pi
    gap = np.where(valid, (nxt - a) * R[:, None], -1.0)
    g = np.argmax(gap, axis=1)                   # the widest gap: no run crosses it
    full = gap[rows, g] <= gap_px                # no gap at all: the whole circle
    # the angles from the one after the widest gap, in order
    a0 = a[rows, (g + 1) % np.maximum(cnt, 1)]
    rel = np.where(valid, (a - a0[:, None]) % two_pi, far)
    rel.sort(axis=1)
    brk = np.ones((n, k), bool)                  # a run starts at each True
    brk[:, 1:] = np.diff(rel, axis=1) * R[:, None] > gap_px
    first = np.maximum.accumulate(np.where(brk, idx[None, :], 0), axis=1)
    rel0 = np.take_along_axis(rel, first, axis=1)
    span = np.where(valid, rel - rel0, -1.0)
    j = np.argmax(span, axis=1)
    out_span = np.maximum(span[rows, j], 0.0)
    out_start = (a0 + rel0[rows, j]) % two_pi
    out_start = np.where(out_start > math.pi, out_start - two_pi, out_start)
    out_span = np.where(cnt < 2, 0.0, np.where(full, two_pi, out_span))
    out_start = np.where(full, a[:, 0], out_start)
    return np.where(cnt < 1, 0.0, out_start), out_span


def _quarter(run_ends, circle, pix: np.ndarray, band: np.ndarray, fit_px: float,
             every: np.ndarray | None = None):
    """``((hinge col, row), radius, (angle of one end, of the other))`` of the quarter circle
    through the two ends of an arc's run, on the side of its fitted centre, when the arc's
    pixels lie on it (median off by ``fit_px`` or less) and its centre is on ink; None
    otherwise. A door is drafted open at right angles: the hinge is the right-angled apex
    over the chord of its swing, which a fit to a quarter circle's pixels alone leaves loose
    (a smaller circle centred nearer the arc fits them almost as well)."""
    e0, e1 = np.asarray(run_ends[0], float), np.asarray(run_ends[1], float)
    c = e1 - e0
    ln = float(np.hypot(*c))
    if ln < 4:
        return None
    mid = 0.5 * (e0 + e1)
    q = np.array([-c[1], c[0]]) / ln
    cands = (mid + q * ln / 2, mid - q * ln / 2)
    fc = np.array(circle[:2])
    h = min(cands, key=lambda p: float(np.hypot(*(p - fc))))
    R = ln / math.sqrt(2.0)
    res = np.abs(np.hypot(pix[:, 0] - h[0], pix[:, 1] - h[1]) - R)
    if pix.shape[0] < 5 or float(np.median(res)) > fit_px or not _on_ink(band, h[0], h[1]):
        return None
    a0 = math.atan2(e0[1] - h[1], e0[0] - h[0])
    a1 = math.atan2(e1[1] - h[1], e1[0] - h[0])
    if (a1 - a0) % (2 * math.pi) > math.pi:
        a0, a1 = a1, a0
    # drawn all along: a pixel of the piece on the circle in at least 80 % of its 5-degree
    # steps
    allp = pix if every is None else every
    on = allp[np.abs(np.hypot(allp[:, 0] - h[0], allp[:, 1] - h[1]) - R) <= fit_px]
    rel = (np.arctan2(on[:, 1] - h[1], on[:, 0] - h[0]) - a0) % (2 * math.pi)
    steps = np.unique(np.floor(rel[rel <= math.pi / 2 + 1e-9] / math.radians(5.0)))
    if steps.size < 0.8 * 18:
        return None
    return (float(h[0]), float(h[1])), R, (a0, a1)


def _quarter_search(P: np.ndarray, circle, band: np.ndarray, fit_px: float,
             span_deg: tuple[float, float] = (75.0, 105.0), search: float = 0.25):
    """``((hinge col, row), radius, (angle of one end, of the other))`` of the quarter circle
    that best fits the points ``P`` (k, 2) of an arc's piece, or None.

    A door is drafted open at right angles, and a fit to a quarter circle's pixels alone
    is loose along its bisector (a smaller circle centred nearer the arc fits them almost
    as well, the leaf helping). So hinges on ink within ``search`` of the radius around the
    fitted centre are each given the radius most pixels are at (1-px bins), and the one
    whose pixels within ``fit_px`` run without a gap over ``span_deg`` (a quarter) for the
    longest arc wins."""
    cx, cy, R0 = circle[:3]
    k = max(1, int(math.ceil(search * R0)))
    best, best_len = None, 0.0
    lo, hi = (math.radians(v) for v in span_deg)
    for dy in range(-k, k + 1):
        for dx in range(-k, k + 1):
            hx, hy = cx + dx, cy + dy
            if not _on_ink(band, hx, hy):
                continue
            d = np.hypot(P[:, 0] - hx, P[:, 1] - hy)
            near = d[(d >= 0.7 * R0) & (d <= 1.3 * R0)]
            if near.size < 8:
                continue
            hist = np.bincount(np.rint(near).astype(np.int64))
            # the radius: the densest 3-px window of distances, its mean
            win = np.convolve(hist, np.ones(3), "same")
            r = int(np.argmax(win))
            sel = np.abs(near - r) <= 1.5
            R = float(near[sel].mean())
            inl = np.abs(d - R) <= fit_px
            if inl.sum() < 8:
                continue
            start, length, span = _longest_run(np.arctan2(P[inl, 1] - hy, P[inl, 0] - hx), R)
            if lo <= span <= hi and length > best_len:
                best_len, best = length, ((float(hx), float(hy)), R, (start, start + span))
    return best


def _on_ink(band: np.ndarray, x: float, y: float) -> bool:
    """Is there (dilated) ink within 2 px of ``(x, y)`` (a fitted centre is a pixel or two
    off)?"""
    c, r = int(round(x)), int(round(y))
    if not (0 <= r < band.shape[0] and 0 <= c < band.shape[1]):
        return False
    return bool(band[max(0, r - 2):r + 3, max(0, c - 2):c + 3].any())


def _leaf(ink: np.ndarray, circle):
    """``(pixels (col, row), angle of its end)`` of the door leaf of a swing ``circle``
    ``(cx, cy, R, start, span)``: the radius to whichever end of the arc runs along ink
    (70 % of it), from 0.2 R off the hinge (the jamb stays) to the arc, 3 px wide. None:
    no leaf drawn."""
    cx, cy, R, start, span = circle
    h, w = ink.shape
    t = np.linspace(0.2, 1.0, max(4, int(R)))
    for a in (start, start + span):
        ex, ey = math.cos(a), math.sin(a)
        xs, ys = cx + t * R * ex, cy + t * R * ey
        ok = (xs >= 0) & (xs < w - 0.5) & (ys >= 0) & (ys < h - 0.5)
        if not ok.all():
            continue
        on = ink[np.rint(ys).astype(int), np.rint(xs).astype(int)] > 0
        near = on.copy()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            q = ink[np.clip(np.rint(ys + dy).astype(int), 0, h - 1), np.clip(np.rint(xs + dx).astype(int), 0, w - 1)] > 0
            near |= q
        if near.mean() >= 0.7:
            pts = np.stack([xs, ys], 1)
            off = np.array([(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)], float)
            allp = np.rint((pts[:, None, :] + off[None]).reshape(-1, 2)).astype(np.int64)
            allp[:, 0] = np.clip(allp[:, 0], 0, w - 1)
            allp[:, 1] = np.clip(allp[:, 1], 0, h - 1)
            return allp, float(a)
    return None


def _longest_run(ang: np.ndarray, R: float, gap_px: float = 2.0) -> tuple[float, float, float]:
    """``(start angle, run length px, span radians)`` of the longest stretch of the angles
    ``ang`` on a circle of radius ``R`` with no gap over ``gap_px`` of arc."""
    s = np.sort(ang)
    n = s.size
    if n < 2:
        return 0.0, 0.0, 0.0
    d = np.diff(np.r_[s, s[0] + 2 * math.pi]) * R          # gap after each angle (px)
    breaks = np.flatnonzero(d > gap_px)
    if breaks.size == 0:
        return float(s[0]), 2 * math.pi * R, 2 * math.pi
    # runs go from just after one break to the next break (cyclically)
    starts = (breaks + 1) % n
    ends = np.r_[breaks[1:], breaks[0]]
    spans = (s[ends] - s[starts]) % (2 * math.pi)
    j = int(np.argmax(spans))
    return float(s[starts[j]]), float(spans[j] * R), float(spans[j])


# ------------------------------------------------------------------------------------------
# the doors they mark


def swings_of(arcs: list[Arc], walls: np.ndarray, m_per_px: float, *,
              span_deg: tuple[float, float] = (60.0, 120.0), behind: float = 0.6,
              thick_m: float = 1.0, double_m: float = 0.2,
              width_tol: float = 0.15, open_share: float = 0.9,
              jambs: np.ndarray | None = None,
              radius_m: tuple[float, float] = (0.5, 1.4),
              need_leaf: bool = True) -> list[Swing]:
    """The door of each arc among ``walls`` (bool, rows x cols, the same grid as the arcs).

    A door's swing spans a quarter circle (``span_deg``) of a door's radius (``radius_m``,
    as :func:`find_arcs`; the ends cut where the arc meets
    the leaf and the jamb). Of its two ends, the opening runs from the hinge to the one that
    meets the far jamb (wall just past the arc) and whose direction, turned back past the
    hinge, runs along the wall (``behind`` of it); the leaf (drawn: an arc without one is
    no door, unless not ``need_leaf``) is the other, standing into the room. The opening and the quarter the leaf sweeps are open floor (``open_share`` of
    them not wall). ``jambs``: the walls to measure the opening on (default ``walls``; a line
    drawing's walls before its arcs were taken out, whose jambs are whole). The directions are set square about the arc's bisector. The opening's centre is in
    the middle of the wall's thickness (the wall run through the jambs, across the opening,
    at most ``thick_m`` thick); its width the clear run between the jambs there when
    that is within ``width_tol`` of the radius (the leaf fills its opening; a drawn arc's
    ends are a pixel or two loose), else the radius. Two leaves whose tips' far ends meet within ``double_m`` and
    that open into the same side are one double door."""
    h, w = walls.shape
    wall = walls.view(np.uint8) if walls.dtype == bool else (walls > 0).astype(np.uint8)
    jamb = wall if jambs is None else (jambs.view(np.uint8) if jambs.dtype == bool else
                                       (jambs > 0).astype(np.uint8))
    # a wall within a pixel or two: a fitted hinge is a pixel or two off the face
    band = cv2.dilate(wall, np.ones((5, 5), np.uint8)) > 0

    def at(mask, pts) -> np.ndarray:
        c = np.rint(pts[:, 0]).astype(int)
        r = np.rint(pts[:, 1]).astype(int)
        ok = (c >= 0) & (c < w) & (r >= 0) & (r < h)
        v = np.zeros(len(pts), bool)
        v[ok] = mask[r[ok], c[ok]]
        return v

    raw = []
    lo, hi = (math.radians(v) for v in span_deg)
    for ia, a in enumerate(arcs):
        if not a.square or (a.leaf is None and need_leaf) or \
                not radius_m[0] <= a.radius * m_per_px <= radius_m[1]:
            continue
        e0, e1 = a.ends
        span = (e1 - e0) % (2 * math.pi)
        if not lo <= span <= hi:
            continue
        hinge = np.array(a.hinge, float)
        R = a.radius
        mid = e0 + span / 2
        # the ends squared about the bisector: 45 degrees either side
        u0 = np.array([math.cos(mid - math.pi / 4), math.sin(mid - math.pi / 4)])
        u1 = np.array([math.cos(mid + math.pi / 4), math.sin(mid + math.pi / 4)])
        t = np.linspace(0.15, 0.7, 12)[:, None]
        # the far jamb: wall just past the arc's end, within a fifth of the radius of it
        # (the end's direction is a few degrees loose)
        tf, sf = np.meshgrid(np.linspace(0.95, 1.2, 6), np.linspace(-0.2, 0.2, 5))
        fan = np.radians([0.0, -3.0, 3.0, -6.0, 6.0])
        score = []
        for u in (u0, u1):
            # the wall behind the hinge, along the opening turned back: the best of a fan of
            # directions a few degrees either side (the end's direction is a few degrees
            # loose, and a curved wall leaves the straight line)
            back = max(float(at(band, hinge - t * R * (math.cos(dl) * u + math.sin(dl) *
                                                       np.array([-u[1], u[0]]))).mean())
                       for dl in fan)
            v = np.array([-u[1], u[0]])
            far = bool(at(band, hinge + R * (tf.reshape(-1, 1) * u + sf.reshape(-1, 1) * v)).any())
            score.append((back, far))
        # the opening runs along the wall to the far jamb; the leaf stands into the room,
        # at the other end (on a plan whose walls are solid ink the leaf's test can take the
        # wall's face for a leaf: the walls decide first)
        lean = [0.0, 0.0]
        if a.leaf is not None:
            lv = np.array([math.cos(a.leaf), math.sin(a.leaf)])
            lean = [0.5 * float(lv @ u1 > lv @ u0), 0.5 * float(lv @ u0 > lv @ u1)]
        i = 0 if score[0][0] + score[0][1] + lean[0] >= score[1][0] + score[1][1] + lean[1] else 1
        a_dir, n_dir = (u0, u1) if i == 0 else (u1, u0)
        if score[i][0] < behind or not score[i][1]:
            continue
        # a door's opening and the quarter its leaf sweeps are open floor (the arc and the
        # leaf taken out): a corner or a notch of walls that looks like an arc is not
        ang = np.linspace(0.1, 0.9, 9) * (math.pi / 2)
        rad = np.linspace(0.2, 0.85, 8)
        sweep = (hinge[None, None, :] + R * rad[None, :, None] *
                 (np.cos(ang)[:, None, None] * a_dir + np.sin(ang)[:, None, None] * n_dir))
        opening = hinge[None, :] + np.linspace(0.2, 0.8, 13)[:, None] * R * a_dir[None, :]
        # (the arc's own ink, its leaf above all, is no wall in the sweep: where walls are
        # found by stroke width a leaf drawn on a slant can be two pixels wide and kept as
        # wall, and the sweep's edge runs along it. The opening's samples, 0.2-0.8 of the
        # radius from the hinge, are no nearer than 0.1 m to the leaf or the arc's end, so
        # nothing of a swing lies on them: its wall is wall whatever ink the circle took in.
        # A circle fitted through a wall's corner where the swing's hairline is lost (scan
        # noise blurs it lighter than the ink threshold) takes wall pixels for its arc and
        # its leaf; excused, a hinge inside an outer wall, its opening along the wall's face,
        # passed, and open_sills cut the wall: python -m bench directions --seed 105, office
        # noise=0.5 seed 106, corridor and room 108 one space, 8 doors wrong)
        own = a.pixels * float(a.grid) + (a.grid - 1) / 2.0
        if _walled(at, wall, sweep.reshape(-1, 2), own, 1.5 * a.grid) > 1 - open_share or \
                _walled(at, wall, opening, own[:0], 1.5 * a.grid) > 1 - open_share:
            continue
        # the wall's thickness through both jambs, across the opening (along n)
        s = np.arange(-thick_m / m_per_px, 0.3 / m_per_px + 1e-9, 1.0)
        mids, halves = [], []
        for q in (hinge - 2.0 * a_dir, hinge + (R + 2.0) * a_dir):
            on = at(wall > 0, q[None, :] + s[:, None] * n_dir[None, :])
            run = _run_at(on, s)
            if run is not None:
                mids.append(0.5 * (run[0] + run[1]))
                halves.append(0.5 * (run[1] - run[0]))
        m0 = float(np.mean(mids)) if mids else 0.0
        half = float(np.mean(halves)) if halves else 0.0
        j0 = hinge + m0 * n_dir
        j1 = j0 + R * a_dir
        # the leaf fills its opening: its width is the clear gap between the two jambs (the
        # walls within 0.4 R of the hinge and of the far end) when that is about the arc's
        # radius (a drawn arc's ends are a pixel or two loose)
        # (not the stubs of the leaf and arc left on the room's side of the wall)
        gap = _jamb_gap(jamb, hinge, hinge + R * a_dir, 0.4 * R, n_dir, m0 + 0.5 * half)
        if gap is not None:
            pa, pb = gap
            wd = float(np.hypot(*(pb - pa))) - 1.0   # (wall pixels' centres: one pixel less)
            # (and a pixel: the fitted radius and the jambs' wall pixels are each a pixel
            # loose on the grid)
            if abs(wd - R) <= width_tol * R + 1.0:
                u = (pb - pa) / (wd + 1.0)
                # the jambs' faces, in the wall's middle (along the opening's own normal)
                nn = np.array([-u[1], u[0]]) * (1.0 if float(np.array([-u[1], u[0]]) @ n_dir) >= 0 else -1.0)
                base = pa + 0.5 * u - float((pa - hinge) @ nn) * nn + m0 * nn
                j0, j1, R = base, base + wd * u, wd
        raw.append((j0, j1, R, n_dir, half, ia))
    # double doors: two leaves hinged on either jamb, their arcs meeting in the middle
    used = [False] * len(raw)
    out = []
    for i, (j0, j1, R, n_dir, half, ia) in enumerate(raw):
        if used[i]:
            continue
        used[i] = True
        ends, width, leaves, which = (j0, j1), R, 1, (ia,)
        for k in range(i + 1, len(raw)):
            k0, k1, Rk, nk, _, ka = raw[k]
            if used[k] or float(n_dir @ nk) < 0.9:
                continue
            if np.hypot(*(j1 - k1)) * m_per_px <= double_m:
                used[k] = True
                ends, width, leaves, which = (j0, k0), float(np.hypot(*(k0 - j0))), 2, (ia, ka)
                break
        c = 0.5 * (ends[0] + ends[1])
        depth = half + min(0.3 / m_per_px, 0.5 * width)
        into = c + n_dir * depth
        outp = c - n_dir * depth
        out.append(Swing(_pt(c), (_pt(ends[0]), _pt(ends[1])), float(width * m_per_px),
                         _pt(into), _pt(outp), leaves, which))
    return out


def _walled(at, wall: np.ndarray, pts: np.ndarray, own: np.ndarray, near_px: float) -> float:
    """The share of the points ``pts`` (k, 2) on ``wall`` but farther than ``near_px`` from
    every pixel ``own`` (m, 2) of the arc being judged."""
    hit = at(wall > 0, pts)
    if own.size and hit.any():
        d = np.hypot(pts[hit, None, 0] - own[None, :, 0], pts[hit, None, 1] - own[None, :, 1])
        hit[np.flatnonzero(hit)[d.min(1) <= near_px]] = False
    return float(hit.mean()) if hit.size else 0.0


def _jamb_gap(wall: np.ndarray, p: np.ndarray, q: np.ndarray, r: float, n: np.ndarray,
              face: float):
    """``(a, b)``: the closest pair of wall pixels, ``a`` within ``r`` of ``p`` and ``b``
    within ``r`` of ``q`` (the two jambs of an opening from ``p`` to ``q``), both no farther
    than ``face`` from ``p`` along ``n``; None when either has no wall."""
    h, w = wall.shape
    x0 = max(0, int(math.floor(min(p[0], q[0]) - r - 1)))
    x1 = min(w, int(math.ceil(max(p[0], q[0]) + r + 2)))
    y0 = max(0, int(math.floor(min(p[1], q[1]) - r - 1)))
    y1 = min(h, int(math.ceil(max(p[1], q[1]) + r + 2)))
    if x1 <= x0 or y1 <= y0:
        return None
    sub = wall[y0:y1, x0:x1] > 0
    yy, xx = np.mgrid[y0:y1, x0:x1]
    sub &= (xx - p[0]) * n[0] + (yy - p[1]) * n[1] <= face
    A = sub & (np.hypot(xx - p[0], yy - p[1]) <= r)
    B = sub & (np.hypot(xx - q[0], yy - q[1]) <= r)
    if not A.any() or not B.any():
        return None
    dt, lab = cv2.distanceTransformWithLabels((~B).view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5,
                                              labelType=cv2.DIST_LABEL_PIXEL)
    ay, ax = np.nonzero(A)
    i = int(np.argmin(dt[ay, ax]))
    a = np.array([ax[i] + x0, ay[i] + y0], float)
    by, bx = np.nonzero(B)
    j = int(np.argmin(np.hypot(bx + x0 - a[0], by + y0 - a[1])))
    return a, np.array([bx[j] + x0, by[j] + y0], float)


def _free_run(on: np.ndarray, t: np.ndarray, at_t: float):
    """``(t0, t1)``: the stretch without wall (``on`` False) of the samples at stations
    ``t`` (0.5 px apart) around station ``at_t``, walled at both ends, half a sample added
    either side; None when ``at_t`` is on wall or the stretch reaches an end."""
    i = int(np.argmin(np.abs(t - at_t)))
    if on[i]:
        return None
    i0 = i
    while i0 > 0 and not on[i0 - 1]:
        i0 -= 1
    i1 = i
    while i1 + 1 < on.size and not on[i1 + 1]:
        i1 += 1
    if i0 == 0 or i1 == on.size - 1:
        return None
    return float(t[i0]) - 0.25, float(t[i1]) + 0.25


def _run_at(on: np.ndarray, s: np.ndarray, near_px: float = 3.0):
    """``(s0, s1)``: the run of True samples of ``on`` (at stations ``s``) that holds or is
    within ``near_px`` of station 0; None when there is none."""
    idx = np.flatnonzero(on)
    if idx.size == 0:
        return None
    j = idx[int(np.argmin(np.abs(s[idx])))]
    if abs(s[j]) > near_px:
        return None
    a = j
    while a > 0 and on[a - 1]:
        a -= 1
    b = j
    while b + 1 < on.size and on[b + 1]:
        b += 1
    return float(s[a]), float(s[b])


def _pt(p) -> Point:
    return (float(p[0]), float(p[1]))


def scale_swings(swings: list[Swing], to) -> list[Swing]:
    """The swings with every point mapped by ``to`` (a point -> point function; widths are
    in metres and stay)."""
    return [replace(s, centre_px=to(s.centre_px), ends_px=(to(s.ends_px[0]), to(s.ends_px[1])),
                    into_px=to(s.into_px), out_px=to(s.out_px)) for s in swings]


# ------------------------------------------------------------------------------------------
# the spaces cut at them


def apply_swings(seg, free: np.ndarray, swings: list[Swing], m_per_px: float, *,
                 min_space_m2: float = 2.0, elongation: float = 5.0, near_m: float = 0.6):
    """``(segmentation, [(doorway index, label of the room it opens into) per swing
    applied])``: ``seg`` (:class:`perception.rooms.Segmentation` of the free space ``free``)
    with every space cut across each swing's opening, jamb to jamb, and each swing a
    doorway of its width there.

    A detected doorway of the same door (its centre within the door's width, or
    ``near_m``, of the swing's) is dropped: when it joins the swing's two spaces, or a
    sliver under ``min_space_m2`` (cut off between it and the opening) to a space, that
    sliver joining the space. A swing whose two sides stay one space (the space goes
    round by another way) moves the detected doorway of its door, if any, to the opening.
    Spaces cut or joined are classified again as :mod:`perception.rooms` does (a corridor
    when area / width² >= ``elongation``, width four times the mean clearance)."""
    from perception.rooms import Doorway, Segmentation

    if not swings:
        return seg, []
    labels = seg.labels.copy()
    h, w = labels.shape
    cut = np.zeros((h, w), np.uint8)
    for s in swings:
        a, b = np.array(s.ends_px), np.array(s.ends_px[1])
        a = np.array(s.ends_px[0])
        u = (b - a) / max(1e-9, float(np.hypot(*(b - a))))
        cv2.line(cut, _ipt(a - 2 * u), _ipt(b + 2 * u), 1, 1, cv2.LINE_8)
    cut_on = (cut > 0) & (labels > 0)
    nxt = int(labels.max()) + 1
    changed: set[int] = set()
    born: set[int] = set()
    for k in np.unique(labels[cut_on]).tolist():
        sel = labels == k
        x0, y0, ww, hh = cv2.boundingRect(sel.view(np.uint8))
        sub = sel[y0:y0 + hh, x0:x0 + ww] & ~(cut[y0:y0 + hh, x0:x0 + ww] > 0)
        n, lab, st, _ = cv2.connectedComponentsWithStats(sub.view(np.uint8), connectivity=4)
        if n <= 2:
            continue
        order = np.argsort(-st[1:, cv2.CC_STAT_AREA]) + 1
        win = labels[y0:y0 + hh, x0:x0 + ww]
        for j in order[1:].tolist():
            if st[j, cv2.CC_STAT_AREA] * m_per_px ** 2 < 0.05:
                continue  # a corner the line clipped: stays
            win[lab == j] = nxt
            born.add(nxt)
            changed.add(nxt)
            nxt += 1
        changed.add(int(k))
    depth = max(3.0, 0.3 / m_per_px)

    def near_label(p: Point) -> int:
        c, r = int(round(p[0])), int(round(p[1]))
        if 0 <= r < h and 0 <= c < w and labels[r, c] > 0:
            return int(labels[r, c])
        k = int(math.ceil(0.2 / m_per_px))
        win = labels[max(0, r - k):r + k + 1, max(0, c - k):c + k + 1]
        v = win[win > 0]
        return int(np.bincount(v).argmax()) if v.size else 0

    # the detected doorways' spaces where a space was cut: the labels either side of them
    doorways = list(seg.doorways)
    if changed:
        for i, d in enumerate(doorways):
            if not set(d.spaces) & (changed - born):
                continue
            a, b = np.array(d.ends_px[0]), np.array(d.ends_px[1])
            c = np.array(d.centre_px)
            v = b - a
            ln = float(np.hypot(*v))
            if ln < 1e-6:
                continue
            nrm = np.array([-v[1], v[0]]) / ln
            la, lb = near_label(_pt(c + depth * nrm)), near_label(_pt(c - depth * nrm))
            if la and lb and la != lb:
                doorways[i] = Doorway(d.centre_px, d.width_px, d.ends_px, (la, lb))
    parent: dict[int, int] = {}

    def find(x: int) -> int:
        while parent.get(x, x) != x:
            x = parent[x]
        return x

    area = np.bincount(labels.ravel(), minlength=nxt)
    # a piece cut off that is smaller than a space (the corner of a swing's sweep that a
    # detected doorway had given the other side) joins the space it touches most, not
    # counting across the cut
    for b in sorted(born):
        if area[b] * m_per_px ** 2 >= min_space_m2:
            continue
        sel = labels == b
        x0, y0, ww, hh = cv2.boundingRect(sel.view(np.uint8))
        r0, c0 = max(0, y0 - 1), max(0, x0 - 1)
        win = sel[r0:y0 + hh + 1, c0:x0 + ww + 1]
        ring = (cv2.dilate(win.view(np.uint8), np.ones((3, 3), np.uint8)) > 0) & ~win
        ring &= cut[r0:y0 + hh + 1, c0:x0 + ww + 1] == 0
        v = labels[r0:y0 + hh + 1, c0:x0 + ww + 1][ring]
        v = np.array([find(int(x)) for x in v[v > 0]], np.int64)
        v = v[v != b]
        if v.size:
            other = int(np.bincount(v).argmax())
            parent[b] = other
            area[other] += area[b]
            changed.add(other)
    applied = []  # (doorway index or None, swing, (out label, in label) or None)
    drop: set[int] = set()
    for s in swings:
        c = np.array(s.centre_px)
        reach = max(near_m, s.width_m) / m_per_px
        lin, lout = near_label(s.into_px), near_label(s.out_px)
        close = [i for i, d in enumerate(doorways) if i not in drop and
                 math.hypot(d.centre_px[0] - c[0], d.centre_px[1] - c[1]) <= reach]
        if not lin or not lout:
            continue
        if find(lin) == find(lout):
            # no cut here: the detected doorway of this door, if any, moves to the opening
            if close:
                i = min(close, key=lambda i: math.hypot(doorways[i].centre_px[0] - c[0],
                                                        doorways[i].centre_px[1] - c[1]))
                d = doorways[i]
                doorways[i] = Doorway(s.centre_px, s.width_m / m_per_px, s.ends_px, d.spaces)
                applied.append((i, s, None))
            continue
        for i in close:
            sp = {find(x) for x in doorways[i].spaces}
            if sp == {find(lin), find(lout)}:
                drop.add(i)
                continue
            small = [x for x in sp if x in (find(lin), find(lout))
                     and area[x] * m_per_px ** 2 < min_space_m2]
            if small and len(sp) == 2:
                x = small[0]
                other = next(iter(sp - {x}))
                parent[x] = other
                area[other] += area[x]
                changed.add(other)
                drop.add(i)
        applied.append((None, s, (lout, lin)))
    # relabel: joined slivers to their space, then 1..n in order
    n_old = nxt
    lut = np.arange(n_old, dtype=np.int64)
    for x in list(parent):
        lut[x] = find(x)
    labels = lut[labels].astype(np.int32)
    used = np.zeros(n_old, bool)
    used[np.unique(labels)] = True
    used[0] = False
    ren = np.zeros(n_old, np.int32)
    ren[used] = np.arange(1, int(used.sum()) + 1, dtype=np.int32)
    labels = ren[labels]

    def rl(x: int) -> int:
        return int(ren[lut[x]])

    out_doors, result = [], []
    for i, d in enumerate(doorways):
        if i in drop:
            continue
        sp = (rl(d.spaces[0]), rl(d.spaces[1]))
        if sp[0] == 0 or sp[1] == 0 or (sp[0] == sp[1] and d.spaces[0] != d.spaces[1]):
            continue  # (a doorway of a sliver that joined the space beyond it)
        for j, s, _ in applied:
            if j == i:
                result.append((len(out_doors), rl(near_label(s.into_px))))
        out_doors.append(Doorway(d.centre_px, d.width_px, d.ends_px, sp))
    for j, s, sides in applied:
        if j is not None or sides is None:
            continue
        sp = (rl(sides[0]), rl(sides[1]))
        if sp[0] == sp[1] or 0 in sp:
            continue
        result.append((len(out_doors), sp[1]))
        out_doors.append(Doorway(s.centre_px, s.width_m / m_per_px, s.ends_px, sp))
    # kinds: kept where nothing changed, classified again where a space was cut or joined
    kinds: dict[int, str] = {}
    redo = {rl(x) for x in changed if rl(x)}
    for k, v in seg.kinds.items():
        nk = rl(k)
        if nk and nk not in redo:
            kinds[nk] = v
    if redo:
        n_doors = np.zeros(int(labels.max()) + 1, np.int64)
        for d in out_doors:
            for x in set(d.spaces):
                n_doors[x] += 1
        for k in sorted(redo):
            kinds[k] = _kind(labels, free, k, m_per_px, elongation, int(n_doors[k]))
    for k in range(1, int(labels.max()) + 1):
        kinds.setdefault(k, "room")
    names = {rl(k): v for k, v in seg.names.items() if rl(k)}
    return Segmentation(labels=labels, kinds=dict(sorted(kinds.items())), doorways=out_doors,
                        names=names, clutter=seg.clutter), result


def _kind(labels: np.ndarray, free: np.ndarray, k: int, m_per_px: float, elongation: float,
          n_doors: int) -> str:
    """``corridor`` or ``room`` by the rule of :mod:`perception.rooms` (docs/rooms.md): width
    = 4 x the mean clearance (to walls) of the space, a corridor when area / width² is at
    least ``elongation`` (or 0.6 of it with three doors or more)."""
    sel = labels == k
    x0, y0, ww, hh = cv2.boundingRect(sel.view(np.uint8))
    pad = int(math.ceil(2.0 / m_per_px))
    r0, c0 = max(0, y0 - pad), max(0, x0 - pad)
    r1, c1 = min(labels.shape[0], y0 + hh + pad), min(labels.shape[1], x0 + ww + pad)
    fr = np.ascontiguousarray(free[r0:r1, c0:c1]).view(np.uint8)
    dist = cv2.distanceTransform(fr, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    m = sel[r0:r1, c0:c1]
    area = float(np.count_nonzero(m))
    if area == 0:
        return "room"
    width = 4.0 * float(dist[m].mean())
    el = area / max(width * width, 1.0)
    return "corridor" if el >= elongation or (el >= 0.6 * elongation and n_doors >= 3) else "room"


def _ipt(p) -> tuple[int, int]:
    return int(round(float(p[0]))), int(round(float(p[1])))


def open_sills(walls: np.ndarray, swings: list[Swing], m_per_px: float, *,
               thin: float = 0.6, reach_m: float = 1.0) -> int:
    """Take out of ``walls`` (bool, rows x cols, the swings' grid; changed in place) the
    line drawn across a swing's opening when it is thinner than the wall at its jambs
    (``thin`` of it or less): a door's threshold or its leaf shown closed, drawn as a thin
    wall between the jambs, which would close the doorway the swing marks. Measured along
    the opening's normal (up to ``reach_m`` either side) through its middle and beside each
    jamb (up to half the opening's width past it); the band between the jambs (a pixel short
    of each), as deep as the jambs' wall, is cleared. Returns the number of openings
    cleared.

    The swing's opening is where its arc says (the leaves may stand in front of the wall, as
    a double door's on a curved wall): the wall nearest to it along the normal is taken, and
    the thicker of the two jambs (one of a double door's leaves may be the only one found,
    its far jamb the threshold again), when the band lies within that wall's thickness; a
    run of wall as long as the look (a wall along the normal, beside the opening) is no
    jamb."""
    h, w = walls.shape
    n_open = 0
    k = int(math.ceil(reach_m / m_per_px))
    s = np.arange(-k, k + 1, dtype=float)

    def run(p: np.ndarray, n: np.ndarray):
        pts = p[None, :] + s[:, None] * n[None, :]
        c = np.rint(pts[:, 0]).astype(int)
        r = np.rint(pts[:, 1]).astype(int)
        ok = (c >= 0) & (c < w) & (r >= 0) & (r < h)
        on = np.zeros(s.size, bool)
        on[ok] = walls[r[ok], c[ok]]
        return _run_at(on, s, float(k))

    for sw in swings:
        a, b = np.array(sw.ends_px[0], float), np.array(sw.ends_px[1], float)
        ln = float(np.hypot(*(b - a)))
        if ln < 3:
            continue
        u = (b - a) / ln
        n = np.array([-u[1], u[0]])
        mid = run(0.5 * (a + b), n)
        if mid is None:
            continue  # open already
        # the jambs: the wall beside each end, up to half the opening's width past it
        jam = [run(e + t * d * u, n) for e, d in ((a, -1.0), (b, 1.0))
               for t in np.arange(2.0, max(3.0, 0.5 * ln) + 1e-9)]
        # (a run as long as the look is a wall along the normal, not a jamb)
        jam = [j for j in jam if j is not None and j[0] > s[0] and j[1] < s[-1]]
        if not jam:
            continue
        deep = max(j[1] - j[0] for j in jam)
        # the band lies in the jambs' wall (not another wall beside the opening)
        if mid[1] - mid[0] > thin * deep or mid[0] < min(j[0] for j in jam) - 1.0 or \
                mid[1] > max(j[1] for j in jam) + 1.0:
            continue
        lo = min(min(j[0] for j in jam), mid[0]) - 1.0
        hi = max(max(j[1] for j in jam), mid[1]) + 1.0
        quad = np.array([a + u + lo * n, b - u + lo * n, b - u + hi * n, a + u + hi * n])
        x0, y0 = np.floor(quad.min(0)).astype(int)
        x1, y1 = np.ceil(quad.max(0)).astype(int)
        x0, y0, x1, y1 = max(0, x0), max(0, y0), min(w, x1 + 1), min(h, y1 + 1)
        if x1 <= x0 or y1 <= y0:
            continue
        sub = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillConvexPoly(sub, np.rint(quad - [x0, y0]).astype(np.int32), 1)
        walls[y0:y1, x0:x1] &= sub == 0
        n_open += 1
    return n_open
