"""The walked path: a route's centre line pulled taut inside the walkable space.

A person does not follow the medial axis: they cross a hall in a straight line and cut a
corner as close as they comfortably can. :func:`walked_path` takes the route's centre-line
polyline and the plan's free space (``PlanModel.labels > 0`` without its obstacles,
:func:`walkable`) and keeps, greedily, the
farthest centre-line point still visible from the last one kept through pixels at least
``clearance`` from every wall (never less than the clearance the centre line itself has
there, so a doorway narrower than twice the clearance stays passable), then moves each
bend that stands a stride or more off the taut line onto the corners of the
clearance-eroded free space that bind it (:meth:`_Puller.tighten`): a sample is rarely
where the corner a chord cuts is. The result
is a polyline between the same ends, homotopic to the centre line, never closer to a wall
than the profile allows, and at most as long.

Used when an answer is derived (numpy and scipy's distance transform); answers read from
the knowledge base carry the result and never import this module. Pixels ``(col, row)``,
origin top-left; lengths in pixels unless a name ends in ``_m``.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

# Centre-line points are kept this far apart (metres) before pulling: fine enough that a
# chord between two of them hugs a corner within a few centimetres of the taut line.
SAMPLE_M = 0.25


@dataclass(frozen=True)
class Walked:
    """A walked path: ``px`` its vertices (m x 2 pixels), ``length_m`` its length,
    ``node_m[k]`` the walked distance (metres) at which the walker passes route node k,
    ``node_px[k]`` where on the path that is; ``levels`` the building level of each vertex
    (a route between levels, ``kbs.building.walked_by_level``; empty on one plan)."""

    px: np.ndarray
    length_m: float
    node_m: np.ndarray
    node_px: np.ndarray
    levels: tuple = ()


def _resample(pts: np.ndarray, breaks: list[int], step: float) -> tuple[np.ndarray, list[int]]:
    """Points every ``step`` pixels along the polyline ``pts`` (its vertices kept), and the
    new index of each vertex index in ``breaks``."""
    seg = np.diff(pts, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(int), 1)
    first = np.r_[0, np.cumsum(n)]                     # new index of each vertex
    k = np.repeat(np.arange(len(seg)), n)               # segment of each new point
    t = (np.arange(int(first[-1])) - first[k]) / n[k]
    out = np.vstack([pts[k] + seg[k] * t[:, None], pts[-1:]])
    return out, [int(first[b]) for b in breaks]


# Plans up to this many pixels get one distance transform for all their routes (float32,
# 4 bytes a pixel: 160 MB at the limit); larger ones one per route, of its bounding box.
WHOLE_PLAN_MAX_PX = 40_000_000
_WHOLE: list[tuple[object, np.ndarray]] = []


def _whole(labels: np.ndarray) -> np.ndarray:
    """The distance transform of a whole plan's free space (outside counts as wall), kept
    for the last two label images."""
    from scipy.ndimage import distance_transform_edt

    for lab, dist in _WHOLE:
        if lab is labels:
            return dist
    free = np.zeros((labels.shape[0] + 2, labels.shape[1] + 2), dtype=bool)
    free[1:-1, 1:-1] = labels > 0
    dist = distance_transform_edt(free)[1:-1, 1:-1].astype(np.float32)
    _WHOLE.insert(0, (labels, dist))
    del _WHOLE[2:]
    return dist


def _clearance(labels: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, int]:
    """Distance (pixels) of every pixel of the window ``[lo, hi)`` (col, row) to the nearest
    pixel that is not free (outside the image counts as wall), and the factor ``f`` it is
    sampled at: a window above :data:`WHOLE_PLAN_MAX_PX` is block-reduced by ``f`` (a block
    is free only when all its pixels are, and distances lose half a block's diagonal), so
    a 16000 px plan's long route costs a distance transform of at most that many pixels."""
    from scipy.ndimage import distance_transform_edt

    c0, r0 = lo
    c1, r1 = hi
    f = max(1, int(np.ceil(np.sqrt((r1 - r0) * (c1 - c0) / WHOLE_PLAN_MAX_PX))))
    rows, cols = -(-(r1 - r0) // f) * f, -(-(c1 - c0) // f) * f
    win = np.zeros((rows, cols), dtype=bool)
    h, w = labels.shape[:2]
    rs, re, cs, ce = max(r0, 0), min(r1, h), max(c0, 0), min(c1, w)
    if rs < re and cs < ce:
        win[rs - r0:re - r0, cs - c0:ce - c0] = labels[rs:re, cs:ce] > 0
    if f > 1:
        win = win.reshape(rows // f, f, cols // f, f).all(axis=(1, 3))
    pad = np.zeros((win.shape[0] + 2, win.shape[1] + 2), dtype=bool)
    pad[1:-1, 1:-1] = win
    dist = distance_transform_edt(pad)[1:-1, 1:-1] * f
    if f > 1:      # a pixel may lie up to a block's half diagonal nearer a wall than its block
        dist = np.maximum(dist - f * 0.7072, 0.0)
    return dist.astype(np.float32), f


# A chord is first looked at every CHORD_STRIDE-th of its samples (two a pixel); the
# samples between two of them are looked at only where the distances seen there do not
# prove them clear (see _chords_clear). Any stride gives the same answers; 16 is fastest.
CHORD_STRIDE = 16
_SQRT2 = float(np.sqrt(2.0))


def _looker(flat: np.ndarray, width: int, top: np.ndarray, lo: np.ndarray, f: int,
            half: float, pts: np.ndarray):
    """``look(x, y)``: the distances ``flat`` (row-major, ``width`` columns) at the pixels
    of the points ``(x, y)``, as ``clear_at`` in :func:`walked_path` gives them (pixel
    ``trunc((x - lo) / f + half)``, clamped to ``[0, top]``). When every point of ``pts``
    lies safely inside the grid, so does every chord between two of them, and the clamps
    and the window's shift (0 on a whole plan) are left out: they would change nothing."""
    t0, t1 = int(top[0]), int(top[1])
    if f == 1 and not lo.any() and half == 0.5 and len(pts) and \
            pts.min() > -1.0 and pts[:, 0].max() < t0 + 0.25 and pts[:, 1].max() < t1 + 0.25:
        def look(x, y):
            return flat[(y + 0.5).astype(np.intp) * width + (x + 0.5).astype(np.intp)]
        return look
    l0, l1 = int(lo[0]), int(lo[1])

    def look(x, y):
        i = np.minimum(np.maximum(((x - l0) / f + half).astype(np.intp), 0), t0)
        j = np.minimum(np.maximum(((y - l1) / f + half).astype(np.intp), 0), t1)
        return flat[j * width + i]
    return look


def _chord_clear(look, p: np.ndarray, q: np.ndarray, need: np.float32, f: int,
                 stride: int = CHORD_STRIDE) -> bool:
    """:func:`_chords_clear` of one chord, in fewer numpy calls (some ten thousand a
    route)."""
    dx, dy = float(q[0] - p[0]), float(q[1] - p[1])
    n = max(2, int(np.ceil(np.hypot(q[0] - p[0], q[1] - p[1]) * 2)))
    m = (n + (stride - 1)) // stride + 1
    kk = np.arange(0, m * stride, stride)
    kk[-1] = n
    t = kk / n
    p0, p1 = float(p[0]), float(p[1])
    v = look(p0 + dx * t, p1 + dy * t)
    if v.min() < need:
        return False
    rad = v * (1.0 - 1e-6) - (need + (f * _SQRT2 + 0.01))
    both = rad[1:] + rad[:-1]
    step = float(np.hypot(dx, dy)) / n
    open_ = both < stride * step
    open_[-1] = both[-1] < (n - kk[-2]) * step
    if not open_.any():
        return True
    fk = (kk[:-1][open_][:, None] + np.arange(1, stride)).ravel()
    fk = fk[fk < n]
    if not fk.size:
        return True
    t = fk / n
    return bool(look(p0 + dx * t, p1 + dy * t).min() >= need)


def _chords_clear(look, p: np.ndarray, qs: np.ndarray, needs: np.ndarray, f: int,
                  stride: int = CHORD_STRIDE) -> np.ndarray:
    """For each chord from ``p`` to a row of ``qs`` (pixels): are the distances at all its
    samples (``n + 1`` of them, ``t = 0, 1/n, .., 1`` with ``n = max(2, ceil(2 |q - p|))``)
    at least its ``needs`` (float32)? The answer of looking at every sample, found by
    looking at fewer: every ``stride``-th sample (and the last) first; a chord with one of
    them short is not clear; between two that are not, a sample is clear without looking
    when it lies within ``v - need - f sqrt 2`` pixels of one of them, ``v`` that one's
    distance: a distance transform changes by at most the distance between two pixels
    (``f`` pixels a step on a block-reduced grid), and a sample's pixel is within ``f``
    of it on each axis. Only the samples of gaps those radii do not cover are looked at."""
    d = qs - p
    ns = np.maximum(2, np.ceil(np.hypot(d[:, 0], d[:, 1]) * 2).astype(np.intp))
    k = len(ns)
    m = (ns + (stride - 1)) // stride + 1                 # samples 0, s, 2s, ..., n
    first = np.cumsum(m) - m
    cid = np.repeat(np.arange(k), m)
    kk = np.minimum((np.arange(int(m.sum())) - first[cid]) * stride, ns[cid])
    t = kk / ns[cid]
    v = look(p[0] + d[cid, 0] * t, p[1] + d[cid, 1] * t)
    need = needs[cid]
    bad = np.zeros(k, dtype=bool)
    bad[cid[v < need]] = True
    # radius (pixels) each sample's distance proves clear, less a margin for float32
    rad = v * (1.0 - 1e-6) - need - (f * _SQRT2 + 0.01)
    step = np.hypot(d[:, 0], d[:, 1]) / ns                # pixels between samples
    gap = (kk[1:] - kk[:-1]) * step[cid[:-1]]
    open_ = (rad[1:] + rad[:-1] < gap) & (cid[1:] == cid[:-1]) & ~bad[cid[:-1]]
    if open_.any():
        j = np.flatnonzero(open_)
        cnt = kk[j + 1] - kk[j] - 1
        fc = np.repeat(cid[j], cnt)
        fk = np.repeat(kk[j] + 1 - (np.cumsum(cnt) - cnt), cnt) + np.arange(int(cnt.sum()))
        t = fk / ns[fc]
        v = look(p[0] + d[fc, 0] * t, p[1] + d[fc, 1] * t)
        bad[fc[v < needs[fc]]] = True
    return ~bad


_WALKABLE: list = []


def walkable(model):
    """The label image the walker walks in: ``model.labels`` with its obstacles (furniture,
    a pillar or a partition a room's label covers, ``PlanModel.obstacles``) taken out,
    kept for the last two label images (so the whole-plan distances are too)."""
    obstacles = getattr(model, "obstacles", None)
    labels = model.labels
    if obstacles is None or labels is None:
        return labels
    for lab, ob, out in _WALKABLE:
        if lab is labels and ob is obstacles:
            return out
    out = np.where(np.asarray(obstacles, bool), 0, np.asarray(labels))
    _WALKABLE.insert(0, (labels, obstacles, out))
    del _WALKABLE[2:]
    return out


def walked_path(labels, m_per_px: float, polyline_px, node_at: list[int],
                clearance_m: float, open_labels=None) -> Walked | None:
    """Pull the centre line ``polyline_px`` (n x 2 pixels) taut in the free space of
    ``labels`` (rows x cols, > 0 = free), keeping ``clearance_m`` metres from walls (or
    the centre line's own clearance where that is less). ``node_at[k]`` is the polyline
    vertex index of route node k. None without a label image or for a degenerate line.

    ``open_labels`` (optional): the same free space with the obstacles that stand in it
    (pillars, seating, furniture: ``PlanModel.obstacles``) left in, ``model.labels``. The
    line is then pulled taut there first, past the obstacles, and every straight stretch
    of that line that keeps its clearance from the obstacles too is the walker's (they pass
    a pillar on the side it lies, whichever side of it the centre line runs); the others
    follow the centre line again, and the whole is pulled taut in ``labels``. In a hall the
    centre line has a strand each side of a row of pillars and a route may follow the one
    away from its door, then cross between two pillars; the walker walks straight."""
    if labels is None or m_per_px <= 0:
        return None
    pts = np.asarray(polyline_px, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return None
    step = max(SAMPLE_M / m_per_px, 1.0)
    pts, at = _resample(pts, list(node_at), step)
    r = clearance_m / m_per_px
    labels = labels if isinstance(labels, np.ndarray) else np.asarray(labels)
    if open_labels is not None and open_labels is not labels:
        open_labels = open_labels if isinstance(open_labels, np.ndarray) else \
            np.asarray(open_labels)
        keep0 = _Puller(open_labels, pts, r, m_per_px).taut()
        here = _Puller(labels, pts, r, m_per_px)
        ok = [here.visible(a, b) for a, b in zip(keep0[:-1], keep0[1:])]
        if all(ok):
            return _walked(pts, *here.tighten(keep0), at, m_per_px)
        pts, at = _mixed(pts, keep0, ok, at)
        pts, at = _resample(pts, at, step)
    puller = _Puller(labels, pts, r, m_per_px)
    return _walked(pts, *puller.tighten(puller.taut()), at, m_per_px)


def _mixed(pts: np.ndarray, keep: list[int], ok: list[bool], at: list[int]
           ) -> tuple[np.ndarray, list[int]]:
    """The polyline of ``pts`` (samples) that takes the chord ``keep[j] -> keep[j + 1]``
    where ``ok[j]`` and the samples between them elsewhere, and the new index of each
    sample index of ``at`` (a sample inside a chord: its foot on the chord, a vertex)."""
    out = [pts[keep[0]]]
    where = {keep[0]: 0}
    for j, (a, b) in enumerate(zip(keep[:-1], keep[1:])):
        if ok[j]:
            d = pts[b] - pts[a]
            L2 = float(d @ d)
            feet = []
            for s in sorted({s for s in at if a < s < b}):
                t = 0.0 if L2 == 0 else min(max(float((pts[s] - pts[a]) @ d / L2), 0.0), 1.0)
                feet.append((max([t] + [f for f, _ in feet]), s))   # in walking order
            for t, s in feet:
                out.append(pts[a] + t * d)
                where[s] = len(out) - 1
            out.append(pts[b])
            where[b] = len(out) - 1
        else:
            for s in range(a + 1, b + 1):
                out.append(pts[s])
                where[s] = len(out) - 1
    return np.asarray(out), [where[s] for s in at]


def _off(p, line) -> float:
    """The distance (pixels) from the point ``p`` to the polyline ``line``."""
    best = math.inf
    for q0, q1 in zip(line[:-1], line[1:]):
        e = q1 - q0
        t = min(max(float((p - q0) @ e) / max(float(e @ e), 1e-12), 0.0), 1.0)
        best = min(best, math.hypot(*(q0 + t * e - p)))
    return best


def _onto_sides(chain: np.ndarray, dist: np.ndarray, needs: np.ndarray, a, b, c) -> list:
    """The corners of ``chain`` (pixels) whose distance from a wall ``dist`` is under their
    ``needs``, moved to their nearest point on the sides ``a b`` and ``b c`` (a point of the
    triangle the path ``a b c`` bounds); the others as they are."""
    out = []
    for q, d, need in zip(chain, dist, needs):
        if d >= need:
            out.append(q)
            continue
        best = None
        for p0, p1 in ((a, b), (b, c)):
            e = p1 - p0
            t = min(max(float((q - p0) @ e) / max(float(e @ e), 1e-12), 0.0), 1.0)
            f = p0 + t * e
            if best is None or math.hypot(*(f - q)) < math.hypot(*(best - q)):
                best = f
        out.append(best)
    return out


# A bend moves onto the corner that binds it (:meth:`_Puller.tighten`): the pixels less than
# this much (pixels) past a chord's required distance from a wall count as the corner. The
# corner's chords run along the hull of those pixels' centres, and a chord's sample looks at
# the pixel it falls in, up to 1.2 pixels inside that hull past its last pixel with the
# distance the margin adds (a distance transform changes by at most the distance between
# two pixels): 2.5 keeps that pixel clear by more than half a pixel, so the second margin
# nearly always clears. The first, a pixel, mostly does too, and stands the bend 1 pixel
# (5 cm at 0.05 m/px) outside the clearance-eroded free space, not 2.5 (12 cm, 1.6 % on a
# 9.5 m walk through two doors a few metres apart: four corners).
CORNER_MARGINS_PX = (1.0, 2.5)
# The pixels of a corner are looked for this far (pixels) past the sides of the triangle a
# bend stands in, too (:meth:`_Puller._corners`): a pixel's diagonal and a half.
SIDE_SLACK_PX = 1.5
# A bend whose neighbours' chord is less than this much (pixels) shorter than its two is
# left: no corner could shorten the path more (a pixel's tenth: 5 mm at 0.05 m/px).
MIN_GAIN_PX = 0.1
# A bend the greedy pull put less than this far (metres) from the corners that bind it stays
# where it is: at a doorway the direction rules read the door's turns off the greedy path's
# bends (kbs.route_walk: the walked veto, the turn through a door), which stand on the
# centre line in the rooms either side; the corner chain round a jamb bends there by half
# as much or turns the whole way at once (generated suite s102: into a hall along the
# corridor, "turn hard left through the door" for two lefts; the hall across, "go through
# the door" for a right and a left). A bend this far off stood in open floor: office_a S ->
# U 4.6 m, a concourse's bend 4 m from the jamb it passed.
MAX_MOVE_M = 1.0
# Passes of the tightening at most: each moves every bend with its neighbours held; a pass
# that gains under a pixel ends it (one to three passes on real plans).
TIGHTEN_PASSES = 8


class _Puller:
    """The chords between samples ``pts`` (pixels) that keep ``r`` pixels (or the
    samples' own clearance, if less) from what is not free in ``labels``."""

    def __init__(self, labels: np.ndarray, pts: np.ndarray, r: float, m_per_px: float):
        self.pts, self.r = pts, r
        pad = int(np.ceil(r)) + 3
        lo = np.floor(pts.min(axis=0)).astype(int) - pad
        hi = np.ceil(pts.max(axis=0)).astype(int) + pad + 1
        f = 1
        if labels.shape[0] * labels.shape[1] <= WHOLE_PLAN_MAX_PX:
            dist, lo = _whole(labels), np.zeros(2, dtype=int)    # the centre line is inside
        else:
            dist, f = _clearance(labels, lo, hi)
        shape = dist.shape
        top = np.array([shape[1] - 1, shape[0] - 1])
        flat = np.ascontiguousarray(dist).reshape(-1)   # one flat index, not two: 2.5x faster
        width = shape[1]
        half = 0.5 if f == 1 else 0.0
        # ufuncs, not np.clip: truncation, not floor: what either gives below 0 is clamped
        # to 0 alike
        ij = np.minimum(np.maximum(((pts - lo) / f + half).astype(np.intp), 0), top)
        self.own = flat[ij[:, 1] * width + ij[:, 0]]
        self.look = _looker(flat, width, top, lo, f, half, pts)
        self.f = f
        self.dist, self.lo, self.half = dist, lo, half
        self.max_move = MAX_MOVE_M / m_per_px

    def needs(self, a: int, bs) -> np.ndarray:
        # float32, as the distances: the comparison the samples are held to
        own, r = self.own, self.r
        return np.array([min(r, own[a], own[b]) - 0.5 for b in bs], dtype=np.float32)

    def visible(self, a: int, b: int) -> bool:
        # a centre-line point outside the free space (a lift cabin's node at its door) is
        # left along the centre line: a chord from it would be cleared by no wall at all
        own = self.own
        if own[a] < 1.0 or own[b] < 1.0:
            return b - a <= 1
        return _chord_clear(self.look, self.pts[a], self.pts[b],
                            np.float32(min(self.r, own[a], own[b]) - 0.5), self.f)

    def visible_many(self, a: int, bs: list[int]) -> list[bool]:
        """:meth:`visible` of ``a`` with each of ``bs``, the pixel look-up done once."""
        own = self.own
        if own[a] < 1.0:
            return [b - a <= 1 for b in bs]
        inside = [b for b in bs if own[b] >= 1.0]
        ok = dict(zip(inside, _chords_clear(self.look, self.pts[a], self.pts[inside],
                                            self.needs(a, inside), self.f)
                      .tolist())) if inside else {}
        return [ok[b] if b in ok else b - a <= 1 for b in bs]

    def taut(self) -> list[int]:
        """Indices of the samples kept: greedily the farthest sample visible from the last
        one kept."""
        keep = [0]
        a, last = 0, len(self.pts) - 1
        while a < last:
            # gallop (a + 2, a + 4, a + 8, ... tested at once: the farthest before the first
            # that is not visible), then halve
            tests, k = [], 2
            while a + k <= last:
                tests.append(a + k)
                k *= 2
            ok = self.visible_many(a, tests) if tests else []
            m = next((i for i, v in enumerate(ok) if not v), len(ok))
            b = jump = 1 << m
            b += a
            jump //= 2            # b + 2^m is the failed (or past the end) test
            while jump >= 1:
                if b + jump <= last and self.visible(a, b + jump):
                    b += jump
                jump //= 2
            keep.append(b)
            a = b
        return keep

    def tighten(self, keep: list[int]) -> tuple[np.ndarray, list[float]]:
        """The path through the samples ``pts[keep]`` (:meth:`taut`) with each bend moved
        onto the corners of the free space that bind it: the vertices (m x 2 pixels) and,
        for each, the sample position it stands for (``keep``'s indices; a corner the
        nearest sample between its neighbours', non-decreasing). The greedy pull bends only
        at centre-line samples, so where the corner it cuts is far from every sample (a
        doorway's jamb, an obstacle's corner in an open hall) its bend stands off in open
        floor: office_a room S -> U bent 4.6 m from the wall end it passed, "go 14 m" for
        about 6. Each pass replaces every bend ``b`` between its neighbours ``a`` and ``c``
        by :meth:`_corners` of the triangle ``a b c`` when that is shorter, its chords keep
        the clearance and ``b`` stands :data:`MAX_MOVE_M` or more off it; a bend is tried
        again only once a neighbour has moved, and
        passes stop when one shortens the path by under a pixel."""
        pts, own = self.pts, self.own
        path = [pts[k] for k in keep]
        pos = [float(k) for k in keep]
        cap = [float(own[k]) for k in keep]
        tried = [False] * len(path)       # the bend tried with the neighbours it has now
        for _ in range(TIGHTEN_PASSES):
            gained = 0.0
            i = 1
            while i < len(path) - 1:
                if tried[i]:
                    i += 1
                    continue
                new = self._bend(path[i - 1], path[i], path[i + 1], cap[i - 1], cap[i],
                                 cap[i + 1], pos[i - 1], pos[i + 1])
                if new is None:
                    tried[i] = True
                    i += 1
                    continue
                verts, vpos, vcap, gain = new
                path[i:i + 1], pos[i:i + 1], cap[i:i + 1] = verts, vpos, vcap
                tried[i:i + 1] = [False] * len(verts)
                tried[i - 1] = False
                if i + len(verts) < len(path):
                    tried[i + len(verts)] = False
                gained += gain
                i += max(len(verts), 1)
            if gained < 1.0 or all(tried[1:-1]):
                break
        # a corner's arc of pixels gives bends a pixel or two apart: those whose neighbours
        # see each other clear are dropped (fewer, truer vertices for the headings)
        i, r = 1, self.r
        while i < len(path) - 1:
            if min(cap[i - 1], cap[i + 1]) >= 1.0 and _chord_clear(
                    self.look, path[i - 1], path[i + 1],
                    np.float32(min(r, cap[i - 1], cap[i + 1]) - 0.5), self.f):
                del path[i], pos[i], cap[i]
            else:
                i += 1
        return np.asarray(path, dtype=float).reshape(-1, 2), pos

    def _bend(self, a, b, c, ca: float, cb: float, cc: float, pa: float, pc: float):
        """The corners that replace the bend ``b`` between ``a`` and ``c`` (pixels; ``ca``,
        ``cb``, ``cc`` their clearances as in :meth:`needs`, ``pa``, ``pc`` the sample
        positions of ``a`` and ``c``): ``(vertices, positions, clearances, pixels
        gained)``, or None when none is shorter by a hundredth of a pixel with every chord
        clear, or when ``b`` is within :data:`MAX_MOVE_M` of them. Each side keeps the
        distance its chord kept (:meth:`needs`: a chord from a
        doorway's sample may come as near a wall as the doorway's centre line does), and so
        does a corner nearer that side, its chords too. A bend at a point outside the free
        space (a lift cabin's node) stays."""
        if min(ca, cb, cc) < 1.0:
            return None
        old = math.hypot(*(b - a)) + math.hypot(*(c - b))
        if old - math.hypot(*(c - a)) < MIN_GAIN_PX:
            return None
        r = self.r
        sides = (min(ca, cb), min(cb, cc))
        tries = [(min(r, sides[0]) - 0.5, min(r, sides[1]) - 0.5)]
        if min(tries[0]) < r - 0.5:
            tries.append((r - 0.5, r - 0.5))
        for needs, margin in ((nd, mg) for nd in tries for mg in CORNER_MARGINS_PX):
            got = self._corners(a, b, c, needs, margin)
            if got is None:
                continue
            chain, side = got
            line = [a, *chain, c]
            new = sum(math.hypot(*(q - p)) for p, q in zip(line[:-1], line[1:]))
            if new > old - 0.01:
                continue
            if _off(b, line) < self.max_move:
                # (a bend near the taut line stays: see MAX_MOVE_M)
                return None
            vcap = [sides[k] if needs[k] < r - 0.5 else r for k in side]
            caps = [ca, *vcap, cc]
            for attempt in range(2):
                if all(_chord_clear(self.look, p, q, np.float32(min(r, cp, cq) - 0.5), self.f)
                       for p, q, cp, cq in zip(line[:-1], line[1:], caps[:-1], caps[1:])):
                    new = sum(math.hypot(*(q - p)) for p, q in zip(line[:-1], line[1:]))
                    return line[1:-1], self._stand_for(chain, pa, pc), vcap, old - new
                if attempt == 0:
                    # a corner the triangle's side cuts (the pixels along a chord that clears
                    # can be nearer a wall than the chord): onto that side, which is clear
                    line = [a, *_onto_sides(chain, self.look(chain[:, 0], chain[:, 1]),
                                            np.minimum(r, vcap), a, b, c), c]
        return None

    def _stand_for(self, chain, pa: float, pc: float) -> list[float]:
        """For each corner of ``chain`` (pixels, in walking order) the nearest sample
        between positions ``pa`` and ``pc`` (kept in walking order)."""
        lo, hi = int(math.ceil(pa)), int(math.floor(pc))
        if hi < lo:
            return [pa] * len(chain)
        seg = self.pts[lo:hi + 1]
        pos, last = [], pa
        for q in chain:
            k = lo + int(np.argmin(np.hypot(seg[:, 0] - q[0], seg[:, 1] - q[1])))
            last = max(last, float(k))
            pos.append(last)
        return pos

    def _corners(self, a, b, c, needs: tuple[float, float], margin: float):
        """The corners (k x 2 pixels, walking order, possibly none) of the shortest line
        from ``a`` to ``c`` inside the triangle ``a b c`` that keeps every pixel closer to
        a wall than its need plus ``margin`` (pixels) on the side away from ``b`` (the side
        the path ``a b c`` keeps them on; a pixel's need is ``needs[0]`` when it is nearer
        the side ``a b``, else ``needs[1]``): the upper chain of the convex hull of those
        pixels' centres and ``a``, ``c``, in a frame whose x axis runs from ``a`` to ``c``
        and whose y axis points towards ``b``; and for each corner the side it is nearer
        (0 or 1). None for a triangle without area."""
        import cv2

        u = c - a
        L = math.hypot(*u)
        if L < 1e-6:
            return None
        u = u / L
        n = np.array([-u[1], u[0]])
        hb = float((b - a) @ n)
        if abs(hb) < 1e-6:
            return None
        if hb < 0:
            n = -n
        f, lo, half, dist = self.f, self.lo, self.half, self.dist
        g = (np.array([a, b, c]) - lo) / f + half - 0.5      # grid cells, centre at integers
        i0, j0 = np.maximum(np.floor(g.min(axis=0)).astype(int), 0)
        i1, j1 = np.minimum(np.ceil(g.max(axis=0)).astype(int),
                            [dist.shape[1] - 1, dist.shape[0] - 1])
        if i1 < i0 or j1 < j0:
            return None
        none = np.zeros((0, 2)), []
        sub = dist[j0:j1 + 1, i0:i1 + 1]
        jj, ii = np.nonzero(sub < max(needs) + margin)
        if not len(ii):
            return none
        x = lo[0] + (ii + (i0 + 0.5 - half)) * f - a[0]
        y = lo[1] + (jj + (j0 + 0.5 - half)) * f - a[1]
        pu, pv = x * u[0] + y * u[1], x * n[0] + y * n[1]
        # inside the triangle: above the chord, and on c's side of a->b and a's of b->c
        bu, bv = float((b - a) @ u), hb if hb > 0 else -hb
        lab, lbc = math.hypot(bu, bv), math.hypot(L - bu, bv)

        def near_bc(qu, qv):
            # nearer the side b c than the side a b (distances to the segments)
            ta = np.clip((qu * bu + qv * bv) / (lab * lab), 0.0, 1.0)
            tc = np.clip(((qu - L) * (bu - L) + qv * bv) / (lbc * lbc), 0.0, 1.0)
            return np.hypot(qu - ta * bu, qv - ta * bv) > \
                np.hypot(qu - L - tc * (bu - L), qv - tc * bv)

        def outside_ab(qu, qv):
            return (bu * qv - bv * qu) / lab          # pixels past the line a b, away from c

        def outside_bc(qu, qv):
            return ((L - bu) * qv + bv * (qu - L)) / lbc

        # (and a pixel and a half past the sides: a corner the side a b grazes has pixels
        # either side of it, and the chain round those inside alone ran within half a pixel
        # of one nearer the wall than the chord may come)
        inside = (pv > 0) & (outside_ab(pu, pv) <= SIDE_SLACK_PX) & \
            (outside_bc(pu, pv) <= SIDE_SLACK_PX)
        if needs[0] != needs[1]:
            inside &= sub[jj, ii] < np.where(near_bc(pu, pv), needs[1], needs[0]) + margin
        if not inside.any():
            return none
        # ... and of a wall inside the wedge the two sides bound (their nearest wall pixel,
        # down the distance's gradient): the path a b c passes a wall across a b or b c on
        # its far side, and the margin spills that wall's pixels into the triangle (a jamb
        # of the doorway a b runs through: the corner chain went round it, 0.3 m a door)
        jj, ii = jj[inside], ii[inside]
        hgt, wid = sub.shape
        # (central differences at those pixels alone, one-sided at the crop's edge)
        il, ir = np.maximum(ii - 1, 0), np.minimum(ii + 1, wid - 1)
        ju, jd = np.maximum(jj - 1, 0), np.minimum(jj + 1, hgt - 1)
        d = sub[jj, ii]
        g0 = (sub[jj, ir] - sub[jj, il]) / np.maximum(ir - il, 1)
        g1 = (sub[jd, ii] - sub[ju, ii]) / np.maximum(jd - ju, 1)
        gn = np.hypot(g0, g1)
        k = np.where(gn > 0.1, d / np.maximum(gn, 1e-9), 0.0)
        pu, pv = pu[inside], pv[inside]
        wu = pu - k * (g0 * u[0] + g1 * u[1])
        wv = pv - k * (g0 * n[0] + g1 * n[1])
        mine = (outside_ab(wu, wv) <= 1.0) & (outside_bc(wu, wv) <= 1.0)
        pu, pv = pu[mine], pv[mine]
        # (a cell centred on a or c itself is that end, not a corner past it)
        far = np.minimum(pu * pu + pv * pv, (pu - L) ** 2 + pv * pv) > 1e-4
        pu, pv = pu[far], pv[far]
        cloud = np.empty((len(pu) + 2, 2), dtype=np.float32)
        cloud[0], cloud[1] = (0.0, 0.0), (L, 0.0)
        cloud[2:, 0], cloud[2:, 1] = pu, pv
        hull = cv2.convexHull(cloud, clockwise=False, returnPoints=False).ravel()
        where = {int(h): k for k, h in enumerate(hull)}
        if 0 not in where or 1 not in where:
            return None
        m = len(hull)
        # counter-clockwise in (u, v) with v up: from c (index 1) round the top to a
        k, chain = (where[1] + 1) % m, []
        while hull[k] != 0:
            chain.append(int(hull[k]))
            k = (k + 1) % m
        chain.reverse()                                       # walking order: from a
        q = cloud[chain].astype(float)
        side = near_bc(q[:, 0], q[:, 1]).astype(int).tolist() if len(q) else []
        return a + q[:, :1] * u + q[:, 1:] * n, side


def _walked(pts: np.ndarray, path: np.ndarray, keep: list[float], at: list[int],
            m_per_px: float) -> Walked:
    """The walked path through ``path`` (pixels), its vertices standing for the samples at
    positions ``keep`` (non-decreasing), each route node (sample ``at[k]``) passed where its
    sample projects on the chord spanning it."""
    seg = np.hypot(*np.diff(path, axis=0).T)
    cum = np.r_[0.0, np.cumsum(seg)]
    # where the walker passes each node: its sample projected on the chord spanning it
    # (bisect and math on scalars: the same numbers as numpy's, without its per-call cost)
    node_m, node_px = [], []
    for s in at:
        j = max(min(bisect.bisect_right(keep, s) - 1, len(keep) - 2), 0)
        p, q = path[j], path[j + 1]
        d = q - p
        L2 = float(d @ d)
        t = 0.0 if L2 == 0 else min(max(float((pts[s] - p) @ d / L2), 0.0), 1.0)
        node_m.append(cum[j] + t * math.sqrt(L2))
        node_px.append(p + t * d)
    node_m_arr = np.maximum.accumulate(np.asarray(node_m)) * m_per_px
    return Walked(px=path, length_m=float(cum[-1] * m_per_px), node_m=node_m_arr,
                  node_px=np.asarray(node_px))


def stations(walked: Walked) -> np.ndarray:
    """Walked distance (pixels) at each vertex of ``walked.px``."""
    seg = np.hypot(*np.diff(walked.px, axis=0).T) if len(walked.px) > 1 else np.zeros(0)
    return np.r_[0.0, np.cumsum(seg)]


def _at(px: np.ndarray, cum: np.ndarray, s: float) -> np.ndarray:
    j = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(px) - 2))
    L = cum[j + 1] - cum[j]
    t = 0.0 if L <= 0 else float(np.clip((s - cum[j]) / L, 0.0, 1.0))
    return px[j] + t * (px[j + 1] - px[j])


def arrival_m(walked: Walked, m_per_px: float, door_px, from_m: float = 0.0,
              to_m: float | None = None) -> float | None:
    """Walked distance (metres) at which the walker reaches the door centred at
    ``door_px`` (``(x, y)`` pixels): where the walked path, between walked metres
    ``from_m`` and ``to_m`` (default its end), comes nearest that point (it runs through the
    doorway into the room beyond). A route's last node before its target room is the door's
    node on the corridor's centre line, which the taut path passes abreast of before it
    angles into the doorway: its foot (``node_m``) falls short of the door by up to half
    the corridor's width (0.5-0.7 m at 2 m, "go 1 m" for a walk of 1.9 m to the door), and
    in a hall by up to half the hall's width (a 12 m hall: "go 1 m" for 6.5 m). None when
    the range is empty."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 2 or m_per_px <= 0:
        return None
    cum = stations(walked)
    lo = max(float(from_m), 0.0) / m_per_px
    hi = float(cum[-1]) if to_m is None else min(float(to_m) / m_per_px, float(cum[-1]))
    if hi < lo:
        return None
    a, b = px[:-1], px[1:]
    keep = (cum[1:] >= lo - 1e-9) & (cum[:-1] <= hi + 1e-9)
    if not keep.any():
        return None
    a, b, c0, c1 = a[keep], b[keep], cum[:-1][keep], cum[1:][keep]
    d = b - a
    L2 = (d * d).sum(axis=1)
    q = np.asarray(door_px, dtype=float)
    t = np.where(L2 > 0, ((q - a) * d).sum(axis=1) / np.where(L2 > 0, L2, 1.0), 0.0)
    s = np.clip(c0 + np.clip(t, 0.0, 1.0) * (c1 - c0), lo, hi)
    t = np.where(c1 > c0, (s - c0) / np.where(c1 > c0, c1 - c0, 1.0), 0.0)
    dist = np.hypot(*(a + t[:, None] * d - q).T)
    return float(s[int(dist.argmin())] * m_per_px)


# A heading needs at least this much walked path (metres) to be measured at all: a bend
# nearer a walk's end than this has no heading on that side (before: the way the walker
# faces at the start, ``start_heading``; after: the arrival's own reading). One sample
# step (SAMPLE_M) of the taut path.
MIN_CHORD_M = 0.25
# A heading cut short by the walk's end is measured over at least this much walked path
# (metres) where there is that much between the bends and the end: about a stride (the
# door side's reach, kbs.doors.SIDE_BACK_M). The taut path's vertices are centre-line
# samples SAMPLE_M apart kept where a chord first touches a wall's clearance, so its last
# few tenths of a metre before the target door's node can be one segment veering into the
# doorway or round a jamb. A chord after the bends that short (the last 0.25-1 m before
# the door's node, which jumped to the whole way from the bends once under 0.25 m) turned
# by 6-9 degrees as the door's node moved 5 cm (generated pillared 8 m halls; the corner
# door of docs/angles.md, 10-20 degrees, put a last turn's veto either side of the
# threshold). A chord the end cuts shorter than this slides towards the bends to this
# length (never past them): moving its end 5 cm off its line turns it by atan(0.05 / 1) =
# 3 degrees.
STRIDE_M = 1.0


def _chord_on(px: np.ndarray, cum: np.ndarray, lo: float, hi: float, s0: float, s1: float):
    """The walked path's displacement (pixels) from walked metre ``s0`` to ``s1`` (``cum``
    the vertices' stations in metres), both kept within ``lo..hi``; None when that leaves
    less than :data:`MIN_CHORD_M` or no displacement (no heading to tell)."""
    s0, s1 = min(max(s0, lo), hi), min(max(s1, lo), hi)
    if s1 - s0 < MIN_CHORD_M:
        return None
    d = _at(px, cum, s1) - _at(px, cum, s0)
    return None if float(np.hypot(*d)) < 1e-9 else d


def _heading_before(px: np.ndarray, cum: np.ndarray, lo: float, hi: float, a_m: float,
                    away_m: float, chord_m: float, start_heading=None):
    """The walker's heading (a pixel vector) before bends at walked metre ``a_m``: over
    ``chord_m`` ending ``away_m`` before them, within ``lo..hi``. One the walk's start cuts
    shorter than a stride slides towards the bends, a stride long, never past them (all the
    path there is when they are nearer): so the heading moves by a few degrees at most as
    the start moves a few centimetres. Bends right at the start: ``start_heading`` (pixels,
    the way the walker faces there), else None."""
    need = min(STRIDE_M, chord_m)
    s0 = max(a_m - away_m - chord_m, lo)
    before = _chord_on(px, cum, lo, hi, s0, min(max(a_m - away_m, s0 + need), a_m))
    if before is None and start_heading is not None:
        before = np.asarray(start_heading, dtype=float)
    return before


def heading_change(walked: Walked, m_per_px: float, a_m: float, b_m: float, away_m: float,
                   chord_m: float, lo_m: float, hi_m: float,
                   arrival_normal=None, arrival_px=None, start_heading=None,
                   start_facing: bool = False, labels=None, mine=()) -> float | None:
    """The walked path's change of heading (degrees, (-180, 180], positive right) across
    the stretch ``a_m..b_m`` (walked metres: a group of centre-line bends): between its
    direction over ``chord_m`` ending ``away_m`` before ``a_m`` and over ``chord_m``
    starting ``away_m`` after ``b_m``, kept within ``lo_m..hi_m`` (the walk from the origin's
    door to the target's). Near an end a chord cut shorter than a stride (:data:`STRIDE_M`)
    slides towards the stretch to a stride, never past it (from the end to the stretch when
    that is nearer). None when there is too little path before it to tell (a heading is
    not yet known).

    A stretch too near the arrival for a heading after it clear of the arrival (its chord
    after would reach the target door): 0 (no turn) when the target
    door's wall (``arrival_normal``: the unit normal of its opening, pixels) runs along the
    way already walked, within 45 degrees, and the door (centre ``arrival_px``) lies ahead of
    where the walker was ``away_m`` before the stretch (it is beside them: they need not turn
    to reach it) and, given the plan's ``labels`` and the walker's spaces ``mine`` (label
    values), in the walker's own wall (:func:`own_wall` from that point: no wall or other
    space between them and the door's wall), else the walked turn when a chord after is
    left, else None (the door is round the corner or behind: the centre line's turn
    stands). A door at the end of a short arm off a junction (2.5-4 m), its wall parallel
    to the way walked and ahead, is in the arm's end wall, round the junction's corner.
    ``start_heading`` (pixels, optional): the way the walker faces at ``lo_m``, the
    heading before bends too near the start for a chord of their own. A stretch whose chord
    before would reach back past ``lo_m`` has the walked path's own heading from ``lo_m``
    to it: from an entrance the walker walks the way the path goes at once (across a hall
    to a door farther on), so veering off the way the entrance faces is no turn. With
    ``start_facing`` (a walk from an entrance, where no step tells a turn) the way it faces
    is the heading before such a stretch when the heading after runs into the arrival: a
    door just inside, beside the way the walker came in, needs no turn however the walked
    path angles across to it."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 2:
        return None
    cum = stations(walked) * m_per_px
    lo, hi = max(lo_m, 0.0), min(hi_m, float(cum[-1]))
    before = _heading_before(px, cum, lo, hi, a_m, away_m, chord_m, start_heading)
    # the chord after starts away_m after the bends; one the walk's end cuts shorter than a
    # stride slides towards them, as the chord before does (_heading_before)
    need = min(STRIDE_M, chord_m)
    s1 = min(b_m + away_m + chord_m, hi)
    after = _chord_on(px, cum, lo, hi, max(min(b_m + away_m, s1 - need), b_m), s1)
    if before is None:
        return None
    # the heading after the bends runs into the arrival: that is the approach to the target
    # door (in a hall, angling across to it), no turn when the door is beside the walker
    if after is None or b_m + away_m + chord_m > hi + 1e-9:
        if start_facing and start_heading is not None and a_m - away_m - chord_m < lo:
            # a door within the first steps from an entrance: beside the way the walker
            # came in (the walked path angles off at once, across a hall to it)
            before = np.asarray(start_heading, dtype=float)
        if arrival_normal is None:
            return None if after is None else _turn(before, after)
        n = np.asarray(arrival_normal, dtype=float)
        along = abs(float(before @ np.array([-n[1], n[0]]))) / float(np.hypot(*before))
        # ahead of where the walker was one decision distance before the bends
        at = _at(px, cum, max(a_m - away_m, lo))
        ahead = arrival_px is None or float(before @ (np.asarray(arrival_px, dtype=float)
                                                      - at)) > 0
        if along >= np.cos(np.radians(45.0)) and ahead and not _back_to(
                walked, m_per_px, cum, before, arrival_px, a_m, chord_m, lo):
            # ... and in the walker's own wall (own_wall, on the plan's labels): a door in
            # another corridor's wall parallel to the way walked (the end wall of a short
            # arm off a junction, across the arm) is reached round the bends, a turn. (No
            # distance off the walker's line tells it: beside doors across a hall lie up to
            # 5.7 m off it, the arm's end 2.5 m; a wall between them does.) Not from the
            # walk's start itself (the point clamped to lo_m): an entrance or a door stepped
            # through lies in the space's boundary, and the line from it along that boundary
            # runs in the wall (held-out concourse s125 room 105, 8 m from the entrance: a
            # turn told for a door beside the walker).
            if labels is None or arrival_px is None or a_m - away_m <= lo + 1e-9 or \
                    own_wall(labels, mine, at, arrival_px, n, m_per_px):
                return 0.0
        return None if after is None else _turn(before, after)
    return _turn(before, after)


def heading_onto_door(walked: Walked, m_per_px: float, a_m: float, b_m: float, away_m: float,
                      chord_m: float, lo_m: float, reach_m: float, door_normal, ahead: bool,
                      leg=None) -> float | None:
    """The walker's turn (degrees, (-180, 180], positive right) at bends ``a_m..b_m``
    (walked metres) too near the arrival for a chord after them (:func:`heading_change`):
    from the walked heading over ``chord_m`` ending ``away_m`` before ``a_m`` (not back
    past ``lo_m``) to the way the walker walks on to the target door (reached at walked
    metre ``reach_m``, :func:`arrival_m`):

    * a door ahead (``ahead``, kbs.doors.door_ahead): into it, against ``door_normal``
      (the unit normal of its opening onto the walker's side, pixels);
    * else the walked path from ``a_m`` to the door, at least a stride long
      (:data:`STRIDE_M`; less is the cut into the doorway, no heading): along the door's
      wall, the way that path goes, when it or the centre line's last leg ``leg`` (a
      pixel vector, from the bends to the door's node) runs within 45 degrees of that
      wall (a door beside the way on: the taut path aims at the door's centre in the
      wall, off the way the corridor runs by up to atan(half width / stride), and cuts
      the corner of a turn back up a 2.6 m link to a door 2.5 m on, -125 for a U-turn,
      tests/test_directions_link_uturn.py), else that path's own way (across to the
      door). From the bends' first, not their last: the taut path, pulled greedily (each
      kept point the farthest the last one sees), runs on to a point of a hook of the
      centre line beyond a corner that the approach sees, and back; from there it has the
      hook's own heading.

    The heading before is one the walker holds: at least a stride of walked path clear of
    the bends by ``away_m`` after ``lo_m`` (the step before); nearer, the walker is still in
    that step's turn (a turn through a door and a left 1 m on across a small hall: the
    taut path cuts diagonally between them, and a chord there read -29 for a -90 left).

    None when a heading is unknown."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 2 or a_m - away_m - max(lo_m, 0.0) < STRIDE_M:
        return None
    cum = stations(walked) * m_per_px
    lo, hi = max(lo_m, 0.0), min(reach_m, float(cum[-1]))
    before = _heading_before(px, cum, lo, hi, a_m, away_m, chord_m)
    if before is None:
        return None
    if ahead and door_normal is not None:
        return _turn(before, -np.asarray(door_normal, dtype=float))
    if hi - a_m < STRIDE_M:
        return None
    d = _at(px, cum, hi) - _at(px, cum, a_m)
    L = float(np.hypot(*d))
    if L < 1e-9:
        return None
    after = d
    if door_normal is not None:
        n = np.asarray(door_normal, dtype=float)
        t = np.array([-n[1], n[0]])
        along = float(d @ t) / (L * float(np.hypot(*t)))
        c45 = np.cos(np.radians(45.0))
        beside = abs(along) >= c45
        if not beside and leg is not None and float(np.hypot(*leg)) > 1e-9:
            beside = abs(float(np.asarray(leg, dtype=float) @ t)) / \
                (float(np.hypot(*leg)) * float(np.hypot(*t))) >= c45
        if beside and abs(along) > 1e-9:
            after = t * np.sign(along)
    return _turn(before, after)


def _back_to(walked: Walked, m_per_px: float, cum, before, door_px, from_m: float,
             chord_m: float, lo_m: float) -> bool:
    """True when the walked path comes to the door centred at ``door_px`` (pixels) heading
    more than a right angle off ``before`` (a pixel vector) over the ``chord_m`` before its
    last stride into the doorway (not before walked metre ``from_m`` or ``lo_m``): the walk
    turns back to it, up a short link into the parallel corridor the door is on (lab_a_scan
    room AN -> AH: east along one corridor, 2.6 m north up a link, west to AH's door), so
    the door is no door beside the way walked however its wall runs along it and lies a few
    pixels ahead. (The last stride itself turns a right angle into a door beside the walker:
    the seated concourse s123 room 130, the 15th door on the right, read as turned back to.)"""
    if door_px is None:
        return False
    reach = arrival_m(walked, m_per_px, door_px, from_m)
    if reach is None:
        return False
    # (the last stride is the step into the doorway, a right angle off the way walked at a
    # door beside it: the heading before that says whether the walk came back to it)
    px = np.asarray(walked.px, dtype=float)
    s1 = reach - STRIDE_M
    s0 = max(s1 - chord_m, lo_m, from_m)
    if s1 - s0 < MIN_CHORD_M:
        return False
    approach = _at(px, cum, s1) - _at(px, cum, s0)
    if float(np.hypot(*approach)) < 1e-9:
        return False
    return abs(_turn(before, approach)) > 90.0


def through_doorway(walked: Walked, m_per_px: float, a_m: float, door_m: float,
                    away_m: float, chord_m: float, lo_m: float, normal,
                    start_heading=None) -> tuple[float, float] | None:
    """How the walker's heading changes at a doorway whose turn the centre line draws in
    bends before it (walked metres ``a_m`` to the door's station ``door_m``):
    ``(to_normal, across)``, degrees (positive right) from the walked heading before the
    bends (over ``chord_m`` ending ``away_m`` before ``a_m``, not before ``lo_m``, slid
    towards the bends to a stride as :func:`heading_change` does; ``start_heading``,
    pixels, when less path than that is left) to the door's normal into the space entered
    (``normal``, unit vector, pixels: the walker passes a doorway facing along it) and to
    the walked path's own heading across the doorway (a stride, :data:`STRIDE_M`, centred
    on ``door_m``). None when a heading is unknown."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 2 or normal is None:
        return None
    cum = stations(walked) * m_per_px
    lo, hi = max(lo_m, 0.0), float(cum[-1])
    before = _heading_before(px, cum, lo, hi, a_m, away_m, chord_m, start_heading)
    # (a doorway is crossed within a stride: the taut path turning through it bends at
    # its jamb, inside this chord; one walked straight on has no vertex there)
    across = _chord_on(px, cum, lo, hi, door_m - STRIDE_M / 2.0, door_m + STRIDE_M / 2.0)
    if before is None or across is None:
        return None
    return _turn(before, np.asarray(normal, dtype=float)), _turn(before, across)


def across_to_door(walked: Walked, m_per_px: float, a_m: float, b_m: float, away_m: float,
                   chord_m: float, lo_m: float, door_normal, door_px, labels=None,
                   mine=(), at_choice: bool = False) -> bool:
    """True when the walk from a group of bends (walked metres ``a_m..b_m``) on to the
    target door (centre ``door_px``, the unit normal of its opening ``door_normal``, pixels)
    angles across the space the walker is in to a door in the wall alongside the way walked:
    the walked path's last corner before the door lies within ``away_m`` of the group, from
    it the walk runs straight to the door (to where the walked path reaches it, not to its
    centre: a wide door's centre may lie metres aside of the way walked, floor848 room A ->
    D, a 50 degree turn into a passage read as a 23 degree bearing to the centre of the
    door at its end), less than 45 degrees off the heading before (over
    ``chord_m`` ending ``away_m`` before ``a_m``, not before ``lo_m``), the door's wall runs
    along that heading (within 45 degrees) more than along the way across, and the door lies
    ahead. In a hall or concourse the walker bears across to the door they are counting on
    that side, as they do from an entrance (docs/angles.md rule 6): the generated
    concourse s115 told a 10 m concourse's last island, 17 m before the door, as "turn
    normal left ... the 4th door on your left" for the 49th door on the left of a straight
    walk. A corridor's corner is no such walk: the door is then in the new leg's wall.

    A steeper crossing (45 to 90 degrees off the heading before: the door still ahead of
    the corner), one curving over to the door (walked corners beyond the group, each
    bending on towards the door's side: the walk from the group's last corner straight to
    the door measures it) or one from a decision point (``at_choice``: a junction of the
    centre line among the bends) is no turn only when the door is in the walker's own wall
    (:func:`own_wall`, on the plan's ``labels`` with the walker's spaces ``mine``): the
    walker who hugs one side of a 10 m concourse round its seating and crosses over to a
    door in the far wall is still passing the doors on that side, and the junction is the
    medial axis' braid round the seating, no choice of theirs (held-out concourse s123
    room 131: "go 62 m, turn normal left and go 9 m, the 1st door on your left" for the
    16th door on the left of a straight walk, crossed at 77 degrees; generated s18 room 135
    crossed over 15 m in two bends). Without labels such a crossing stays a turn."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 3 or door_normal is None or door_px is None:
        return False
    cum = stations(walked) * m_per_px
    q = np.asarray(door_px, dtype=float)
    reach = arrival_m(walked, m_per_px, q, b_m)
    if reach is None:
        return False
    # the walked path's corners before the door, ignoring a stride's veer into the doorway
    inner = [j for j in range(1, len(px) - 1) if cum[j] < reach - STRIDE_M]
    # (the taut path turns up to a chord before the centre line's bend where it cuts the
    # corner short: s54's crossing turned 1.8 m before its bend, 1.65 m of decision distance)
    near = [j for j in inner if a_m - max(away_m, chord_m) <= cum[j] <= b_m + away_m]
    if not near:
        return False
    # the crossing starts at the group's last walked corner; corners after it, beyond the
    # group, are the crossing's own only when each bends on towards the door's side (a
    # walk curving over to the door, a steep crossing: checked below)
    first = near[-1]
    corner = px[first]
    # (the heading before is the walk's up to that corner at the latest)
    s1 = max(min(a_m - away_m, float(cum[first])), lo_m, 0.0)
    s0 = max(s1 - chord_m, lo_m, 0.0)
    if s1 - s0 < MIN_CHORD_M:
        return False
    at = _at(px, cum, s1)
    # (the way on is the walked path's, from the corner to where it reaches the door: a
    # wide door's centre lies metres aside of it, and the bearing to it is no way walked)
    before, after = at - _at(px, cum, s0), _at(px, cum, reach) - corner
    nb, na = float(np.hypot(*before)), float(np.hypot(*after))
    if nb < 1e-9 or na < 1e-9:
        return False
    side = _turn(before, after)
    crossing = abs(side)
    later = [j for j in inner if j > first]
    if any(_turn(px[j] - px[j - 1], px[j + 1] - px[j]) * side < 0 for j in later):
        return False
    # (a crossing of 90 degrees or more turns back from the door's side: a turn)
    steep = at_choice or crossing >= 45.0 or bool(later)
    if crossing >= 90.0 or (steep and labels is None):
        return False
    n = np.asarray(door_normal, dtype=float)
    wall = np.array([-n[1], n[0]]) / (float(np.hypot(*n)) or 1.0)
    along_b, along_a = abs(float(before @ wall)) / nb, abs(float(after @ wall)) / na
    if not (along_b >= np.cos(np.radians(45.0)) and along_b > along_a
            and float(before @ (q - at)) > 0):
        return False
    return not steep or own_wall(labels, mine, at, q, n, m_per_px)


# A door's wall is probed this far (metres) in front of its face, on the walker's side: clear
# of a real plan's wall thickness (up to some 0.4 m, the door's centre in the middle of it)
# and the jambs, and well within the 0.8 m or more of free floor a walker passes a wall at.
WALL_INSET_M = 0.5


def own_wall(labels, mine, at_px, door_px, door_normal, m_per_px: float) -> bool:
    """Is the wall of the door at ``door_px`` (unit normal ``door_normal`` onto the
    walker's side, pixels) the wall alongside a walker at ``at_px``: the straight line from
    them to the door's wall (its foot :data:`WALL_INSET_M` in front of the wall's face) and
    on along the wall to the door crosses only the walker's spaces (``mine``, label values
    of ``labels``, the plan's label image; a space's own obstacles, seating or pillars,
    carry its label: they are no wall). A wall or another space on the way (a side
    corridor's end wall, the wall of a parallel corridor, a room) means the door is in
    another wall, reached round a corner: a turn."""
    if labels is None or not mine:
        return False
    lab = np.asarray(labels)
    p, q = np.asarray(at_px, dtype=float), np.asarray(door_px, dtype=float)
    n = np.asarray(door_normal, dtype=float)
    n = n / (float(np.hypot(*n)) or 1.0)
    wall = np.array([-n[1], n[0]])
    front = q + n * (WALL_INSET_M / m_per_px)
    foot = front + wall * float((p - front) @ wall)
    ok = np.asarray(sorted(mine))
    for a, b in ((p, foot), (foot, front)):
        k = max(2, int(math.ceil(float(np.hypot(*(b - a))))) + 1)
        t = np.linspace(0.0, 1.0, k)[:, None]
        pts = np.rint(a + (b - a) * t).astype(int)
        if ((pts[:, 0] < 0) | (pts[:, 1] < 0) | (pts[:, 0] >= lab.shape[1])
                | (pts[:, 1] >= lab.shape[0])).any():
            return False
        if not np.isin(lab[pts[:, 1], pts[:, 0]], ok).all():
            return False
    return True


def _turn(before, after) -> float:
    """Degrees from heading ``before`` to ``after`` (pixel vectors), positive right."""
    cross = before[0] * after[1] - before[1] * after[0]
    return float(np.degrees(np.arctan2(cross, float(before @ after))))


def turns_between(walked: Walked, m_per_px: float, a_m: float, b_m: float,
                  threshold_deg: float) -> bool:
    """Does the walked path turn by ``threshold_deg`` or more (degrees) at a vertex between
    walked metres ``a_m`` and a stride (:data:`STRIDE_M`) before ``b_m``? The taut path's
    veer into a doorway, within the last stride, is no turn of the walk."""
    px = np.asarray(walked.px, dtype=float)
    cum = stations(walked) * m_per_px
    return any(abs(_turn(px[j] - px[j - 1], px[j + 1] - px[j])) >= threshold_deg
               for j in range(1, len(px) - 1) if a_m <= cum[j] <= b_m - STRIDE_M)


def corners(walked: Walked, m_per_px: float, settle_m: float,
            min_deg: float) -> list[tuple[float, float]]:
    """The walked path's corners: ``(metres along it, degrees positive right)``. A vertex is
    at a corner where the path's heading over the ``settle_m`` before it and over the
    ``settle_m`` after it differ by ``min_deg`` or more (a heading changed and held, as a
    walker turns). Such vertices within ``settle_m`` of one another turning the same way are
    one corner the taut path rounds in several: its angle the turns from the heading over
    ``settle_m`` before the first, vertex by vertex, to the heading over ``settle_m`` after
    the last (a 150-degree corner rounded in two vertices 1 m apart is one of 150, not two;
    two rights 1 m apart are +184, beyond a half turn, not -176), its place the vertex
    turning most. None within ``settle_m`` of either end (no heading held there
    to measure) and none on a walk between levels (its levels share pixel coordinates)."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 3 or len(walked.levels):
        return []
    cum = stations(walked)
    s = settle_m / m_per_px

    def before(j):
        return px[j] - _at(px, cum, cum[j] - s)

    def after(j):
        return _at(px, cum, cum[j] + s) - px[j]

    runs: list[list[tuple[int, float]]] = []
    for j in range(1, len(px) - 1):
        if cum[j] < s or cum[-1] - cum[j] < s:
            continue
        u, v = before(j), after(j)
        if np.hypot(*u) < 1e-9 or np.hypot(*v) < 1e-9:
            continue
        a = _turn(u, v)
        if abs(a) < min_deg:
            continue
        if runs and cum[j] - cum[runs[-1][-1][0]] < s and runs[-1][-1][1] * a > 0:
            runs[-1].append((j, a))
        else:
            runs.append([(j, a)])
    out = []
    for run in runs:
        j0, j1 = run[0][0], run[-1][0]
        # (summed vertex by vertex, so a corner rounded past a half turn keeps its way: a
        # right and a right 1 m apart are +184, not -176)
        ways = [before(j0)] + [px[k + 1] - px[k] for k in range(j0, j1)] + [after(j1)]
        ways = [v for v in ways if np.hypot(*v) > 1e-9]
        a = sum(_turn(u, v) for u, v in zip(ways, ways[1:])) if j1 > j0 else run[0][1]
        top = max(run, key=lambda x: abs(x[1]))[0]
        out.append((float(cum[top]) * m_per_px, a))
    return out


def door_alongside(walked: Walked, m_per_px: float, at_m: float, chord_m: float, labels,
                   mine, door_px, door_normal) -> int:
    """The side (+1 right, -1 left; 0: not alongside) of the walker coming to walked metres
    ``at_m`` on which the door at ``door_px`` (unit normal ``door_normal`` onto the
    walker's side, pixels) lies in the wall alongside them: that wall runs along their
    heading over the ``chord_m`` before it (within 45 degrees), the door lies ahead of them
    and :func:`own_wall` finds only their own space between them and it. A corner there,
    turning that way, is the walk's approach to the door (across a concourse to a door in
    its far wall, the walker still passing the doors on that side), told by the arrival's
    side, not as a turn."""
    px = np.asarray(walked.px, dtype=float)
    if len(px) < 2 or door_px is None or door_normal is None:
        return 0
    cum = stations(walked)
    a = at_m / m_per_px
    here = _at(px, cum, a)
    before = here - _at(px, cum, max(a - chord_m / m_per_px, 0.0))
    if np.hypot(*before) < 1e-9:
        return 0
    n = np.asarray(door_normal, dtype=float)
    to = np.asarray(door_px, dtype=float) - here
    along = abs(float(before @ np.array([-n[1], n[0]]))) / float(np.hypot(*before))
    if along < math.cos(math.radians(45.0)) or float(before @ to) <= 0 or \
            not own_wall(labels, mine, here, door_px, n, m_per_px):
        return 0
    return 1 if _turn(before, to) > 0 else -1


def corner_rounding_m(half_width_m: float, angle_deg: float) -> float:
    """How far (metres) along each leg from a corridor's corner its centre line is rounded
    at a corner turning by ``angle_deg`` in a corridor ``half_width_m`` wide each side:
    ``half_width * cot(alpha / 2)``, alpha = 180 - |angle| the angle between the legs. The
    inner corner of the walls lies ``half_width / sin(alpha / 2)`` from the corner along its
    bisector; nearer the corner than that point's foot on a leg's centre line the leg's
    inner wall has ended, so the medial axis leaves the leg's line and bends round. Half a
    width at 53 degrees, one at 90, 2.4 at 135, 3.7 at 150, without bound towards 180 (the
    legs of a hairpin run side by side)."""
    alpha = math.radians(180.0 - min(abs(float(angle_deg)), 180.0))
    if alpha <= 1e-9:
        return math.inf
    return max(float(half_width_m), 0.0) / math.tan(alpha / 2.0)


def legs_turn(px, m_per_px: float, a_m: float, b_m: float, away_m: float, chord_m: float,
              lo_m: float, hi_m: float) -> float | None:
    """The angle (degrees, (-180, 180], positive right) between the two legs of a corner of
    the polyline ``px`` (n x 2 pixels, a route's centre line through its nodes): its heading
    over ``chord_m`` metres ending ``away_m`` before ``a_m`` and over ``chord_m`` starting
    ``away_m`` after ``b_m`` (metres along ``px``: the corner's first and last bend), kept
    within ``lo_m..hi_m`` (the neighbouring corners, the walk's ends); near those the chord
    runs from there to the corner. With ``away_m`` the corner's rounding
    (:func:`corner_rounding_m`) the legs are measured over their straight lengths: a sharp
    corner that perception drew as a large bend and a small one 2 m on (the rounded medial
    axis) is the angle between the corridors. None when a leg is too short to measure."""
    px = np.asarray(px, dtype=float)
    if len(px) < 3:
        return None
    w = Walked(px=px, length_m=0.0, node_m=np.zeros(0), node_px=np.zeros((0, 2)))
    return heading_change(w, m_per_px, a_m, b_m, away_m, chord_m, lo_m, hi_m)
