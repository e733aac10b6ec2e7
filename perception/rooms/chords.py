"""Chords across a passage: rays cast from points over a free mask, the narrowest chord
through a point (its two wall hits are the jambs), and the labels on either side of a
chord. Pixels ``(col, row)``."""

from __future__ import annotations

import math

import numpy as np

from perception.rooms.spaces import Point


class _Rays:
    """Ray look-ups over one free mask, padded with wall so no sample needs a bounds test
    (outside the image is wall, as for a run that leaves it)."""

    def __init__(self, free: np.ndarray, reach_px: float):
        self.rows, self.cols = free.shape
        self.pad = p = int(math.ceil(reach_px)) + 2
        wall = np.ones((self.rows + 2 * p, self.cols + 2 * p), bool)
        np.logical_not(free, out=wall[p:p + self.rows, p:p + self.cols])
        self.wall = wall.ravel()
        self.width = self.cols + 2 * self.pad

    def runs(self, pts: np.ndarray, reach_px: float, n_angles: int):
        """Free runs through every point of ``pts`` (float (n, 2) ``(col, row)``) in
        ``n_angles`` orientations: ``(fwd, back, angles)``, ``fwd``/``back`` (n, n_angles)
        the distance (px, sample step 1) to the first wall sample each way, inf when none
        within ``reach_px``; ``back`` is inf for a point whose own pixel is not free."""
        step = 1.0
        t = np.arange(step, reach_px + step, step)
        ang = np.arange(n_angles) * (np.pi / n_angles)
        dc, dr = np.cos(ang)[None, :, None], np.sin(ang)[None, :, None]
        c0, r0 = pts[:, 0][:, None, None], pts[:, 1][:, None, None]
        ci, ri = np.rint(pts[:, 0]).astype(np.int64), np.rint(pts[:, 1]).astype(np.int64)
        ok = (ri >= 0) & (ri < self.rows) & (ci >= 0) & (ci < self.cols)
        ok[ok] = ~self.wall[(ri[ok] + self.pad) * self.width + ci[ok] + self.pad]
        # every sample stays inside the padding when the points are inside the image and
        # the rays no longer than it; else samples are clipped to it (still wall)
        spare = self.pad - (t[-1] if t.size else 0.0) - 1.0
        inside = bool(pts.size) and bool(
            pts[:, 0].min() >= -spare and pts[:, 0].max() <= self.cols - 1 + spare
            and pts[:, 1].min() >= -spare and pts[:, 1].max() <= self.rows - 1 + spare)
        base = float(self.pad * self.width + self.pad)
        out = []
        for sign in (1.0, -1.0):
            # rounded in place: one (points, angles, samples) array each, not two
            fc = np.add(c0, sign * dc * t)
            np.rint(fc, out=fc)
            fr = np.add(r0, sign * dr * t)
            np.rint(fr, out=fr)
            if not inside:
                np.clip(fc, -self.pad, self.cols + self.pad - 1, out=fc)
                np.clip(fr, -self.pad, self.rows + self.pad - 1, out=fr)
            # whole numbers in float64 are exact here: one conversion to an index
            fr *= self.width
            fr += fc
            fr += base
            wall = self.wall.take(fr.astype(np.intp))
            first = wall.argmax(axis=2)
            hit = np.take_along_axis(wall, first[..., None], axis=2)[..., 0]
            out.append(np.where(hit, t[first], np.inf))
        fwd, back = out
        back[~ok] = np.inf
        return fwd, back, ang


def _best_chord(pts: np.ndarray, fwd: np.ndarray, back: np.ndarray, ang: np.ndarray,
                min_run_px: float = 0.0) -> tuple[Point, Point, float] | None:
    """The shortest of the runs of :meth:`_Rays.runs` (earlier point, then earlier angle, on
    ties) as ``(a, b, free length px)``, None when every run is infinite."""
    run = fwd + back
    if min_run_px > 0:
        run = np.where(run - 1.0 >= min_run_px, run, np.inf)
    flat = int(np.argmin(run))  # row-major: earlier centre wins ties
    i, k = divmod(flat, ang.size)
    if not np.isfinite(run[i, k]):
        return None
    cx, cy = pts[i]
    return _chord(cx, cy, ang[k], fwd[i, k], back[i, k], float(run[i, k]))


def _chord(cx, cy, angle: float, fwd, back, run: float) -> tuple[Point, Point, float]:
    """``(a, b, free length px)`` of the run through ``(cx, cy)`` at ``angle``: ``fwd`` ahead,
    ``back`` behind (px), ``run`` their sum."""
    ca, sa = math.cos(angle), math.sin(angle)
    return (cx + ca * fwd, cy + sa * fwd), (cx - ca * back, cy - sa * back), max(run - 1.0, 0.0)


def _sides_of(labels: np.ndarray, chords, depth_px: float) -> list[tuple[int, int]]:
    """The most common nonzero label on each side of every chord ``(a, b, width)``, within
    ``depth_px``, all samples looked up at once (the smallest on ties, 0 when none)."""
    if not chords:
        return []
    rows, cols = labels.shape
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    mc, mr = (a[:, 0] + b[:, 0]) / 2, (a[:, 1] + b[:, 1]) / 2
    vc, vr = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    n = np.array([math.hypot(x, y) or 1.0 for x, y in zip(vc.tolist(), vr.tolist())])
    nc, nr = -vr / n, vc / n  # unit normal
    along = np.linspace(-0.3, 0.3, 7)[None, :, None]
    depth = np.arange(1.5, max(depth_px, 2.0) + 0.5, 1.0)
    out = []
    m = len(chords)
    for sign in (1.0, -1.0):
        sd = (sign * depth)[None, None, :]
        cc = mc[:, None, None] + along * vc[:, None, None] + sd * nc[:, None, None]
        rr = mr[:, None, None] + along * vr[:, None, None] + sd * nr[:, None, None]
        cc, rr = np.rint(cc).astype(np.int64).reshape(m, -1), np.rint(rr).astype(np.int64).reshape(m, -1)
        ok = (cc >= 0) & (cc < cols) & (rr >= 0) & (rr < rows)
        v = np.where(ok, labels[np.clip(rr, 0, rows - 1), np.clip(cc, 0, cols - 1)], 0)
        # mode of each row's nonzero labels: count (row, label) pairs, most first
        row = np.broadcast_to(np.arange(m)[:, None], v.shape)[v > 0]
        lab = v[v > 0].astype(np.int64)
        best = np.zeros(m, np.int64)
        if lab.size:
            key, cnt = np.unique(row * (int(lab.max()) + 1) + lab, return_counts=True)
            kr, kl = np.divmod(key, int(lab.max()) + 1)
            o = np.lexsort((kl, -cnt, kr))
            first = o[np.r_[True, kr[o][1:] != kr[o][:-1]]]
            best[kr[first]] = kl[first]
        out.append(best)
    return [(int(x), int(y)) for x, y in zip(out[0].tolist(), out[1].tolist())]


def _ipt(p: Point) -> tuple[int, int]:
    return int(round(p[0])), int(round(p[1]))
