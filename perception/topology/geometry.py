"""Polyline geometry of the topology stage, vectorised over vertices: simplification,
arc lengths, projection and cutting, sampling an image along a line, line fits.

Pixels are ``(col, row)`` floats; lengths in pixels.
"""

from __future__ import annotations

import math

import numpy as np

from perception.topology.records import Point


def simplify(pts: np.ndarray, tol: float) -> np.ndarray:
    """Douglas-Peucker: indices of the vertices of ``pts`` (k, 2) kept at tolerance ``tol``
    (same units), ends always kept. Iterative over segments, vectorised over points."""
    n = len(pts)
    if n <= 2:
        return np.arange(n)
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        seg = pts[b] - pts[a]
        L = math.hypot(*seg)
        q = pts[a + 1:b] - pts[a]
        if L < 1e-9:
            d = np.hypot(q[:, 0], q[:, 1])
        else:
            d = np.abs(q[:, 0] * seg[1] - q[:, 1] * seg[0]) / L
        i = int(np.argmax(d))
        if d[i] > tol:
            m = a + 1 + i
            keep[m] = True
            stack.append((a, m))
            stack.append((m, b))
    return np.flatnonzero(keep)


def _median(x: np.ndarray) -> float:
    """``float(np.median(x))`` of a small non-empty 1-D array, without its wrappers
    (called for every centre-line branch): the middle value, or the mean of the two."""
    x = np.sort(x)
    n = x.size
    a, b = x[(n - 1) // 2], x[n // 2]
    return float(a if n % 2 else (a + b) / x.dtype.type(2))


def _cum(pts: np.ndarray) -> np.ndarray:
    """Arc length (same units as ``pts``) at every vertex of polyline ``pts`` (k, 2)."""
    if len(pts) < 2:
        return np.zeros(1)
    d = pts[1:] - pts[:-1]
    dx, dy = d[:, 0], d[:, 1]
    out = np.empty(len(pts))
    out[0] = 0.0
    # add.accumulate is what cumsum runs, without its Python wrappers (called ~1000 times
    # per plan)
    _accumulate(_sqrt(dx * dx + dy * dy), out=out[1:])
    return out


_accumulate = np.add.accumulate
_sqrt = np.sqrt


def _project(pts: np.ndarray, p: Point) -> tuple[float, float, int, np.ndarray]:
    """(distance, arc position, segment index, foot point) of ``p`` on polyline ``pts``."""
    if len(pts) < 2:
        pts = np.vstack([pts, pts])
    a = pts[:-1]
    d = pts[1:] - a
    L2 = (d ** 2).sum(axis=1)
    t = np.where(L2 > 0, ((p[0] - a[:, 0]) * d[:, 0] + (p[1] - a[:, 1]) * d[:, 1]) / np.maximum(L2, 1e-12), 0.0)
    t = np.clip(t, 0.0, 1.0)
    foot = a + d * t[:, None]
    dist = np.hypot(foot[:, 0] - p[0], foot[:, 1] - p[1])
    i = int(np.argmin(dist))
    cum = _cum(pts)
    return float(dist[i]), float(cum[i] + t[i] * math.sqrt(L2[i])), i, foot[i]


def _locate(pts: np.ndarray, s: float) -> tuple[int, np.ndarray]:
    """``(i, q)``: the point ``q`` at arc length ``s`` of polyline ``pts`` (clamped to its
    ends) and the index ``i`` of the segment ``pts[i] -> pts[i + 1]`` it lies on."""
    cum = _cum(pts)
    s = min(max(float(s), 0.0), float(cum[-1]))
    i = int(np.searchsorted(cum, s, side="right") - 1)
    i = min(max(i, 0), len(pts) - 2)
    seg = cum[i + 1] - cum[i]
    t = (s - cum[i]) / seg if seg > 0 else 0.0
    return i, pts[i] + (pts[i + 1] - pts[i]) * t


def _cut(pts: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split polyline at arc length ``s``: (first part, second part, cut point)."""
    i, q = _locate(pts, s)
    first = np.vstack([pts[:i + 1], q[None]])
    second = np.vstack([q[None], pts[i + 1:]])
    return first, second, q


def _point_at(pts: np.ndarray, s: float) -> np.ndarray:
    """The point at arc length ``s`` of polyline ``pts`` (clamped to its ends): the cut
    point of :func:`_cut`, without building the two parts."""
    return _locate(pts, s)[1]


def _stations(total: float, step: float) -> np.ndarray:
    """Arc positions 0, step, 2 step, ... and the end ``total`` (once)."""
    s = np.arange(0.0, total, step)
    return np.append(s, total) if s.size == 0 or s[-1] < total else s


def value_at(image: np.ndarray, p) -> float:
    """``image`` at the pixel nearest point ``p`` ``(col, row)``, clamped to the image."""
    h, w = image.shape[:2]
    return float(image[min(max(int(round(p[1])), 0), h - 1), min(max(int(round(p[0])), 0), w - 1)])


def _sample(image: np.ndarray, pts: np.ndarray, step: float = 0.5,
            cum: np.ndarray | None = None) -> np.ndarray:
    """Values of ``image`` along polyline ``pts`` every ``step`` pixels (nearest pixel);
    ``cum``: ``_cum(pts)`` if already computed."""
    pts = np.asarray(pts, float)
    h, w = image.shape[:2]
    x, y = _stations_xy(pts, step, cum)
    # round half up and clamp, without numpy's clip wrapper (called thousands of times)
    r = np.minimum(np.maximum((y + 0.5).astype(np.intp), 0), h - 1)
    c = np.minimum(np.maximum((x + 0.5).astype(np.intp), 0), w - 1)
    return image[r, c]


def _stations_xy(pts: np.ndarray, step: float, cum: np.ndarray | None = None):
    """``(x, y)`` of the points every ``step`` pixels along ``pts`` and its end."""
    if len(pts) == 1:
        return pts[:, 0], pts[:, 1]
    if cum is None:
        cum = _cum(pts)
    total = float(cum[-1])
    s = np.arange(0.0, total, step)
    if s.size == 0 or s[-1] < total:  # the stations and the end (_stations)
        s = np.concatenate((s, (total,)))
    return _interp(s, cum, pts[:, 0]), _interp(s, cum, pts[:, 1])


def _sample_many(image: np.ndarray, polys: list[np.ndarray], step: float,
                 cums: list[np.ndarray]) -> list[np.ndarray]:
    """:func:`_sample` of every polyline of ``polys`` (float (k, 2) arrays with their
    ``cums``), the pixel look-up done once for all."""
    if not polys:
        return []
    h, w = image.shape[:2]
    xy = [_stations_xy(p, step, c) for p, c in zip(polys, cums)]
    x = np.concatenate([a for a, _ in xy])
    y = np.concatenate([b for _, b in xy])
    r = np.minimum(np.maximum((y + 0.5).astype(np.intp), 0), h - 1)
    c = np.minimum(np.maximum((x + 0.5).astype(np.intp), 0), w - 1)
    vals = image[r, c]
    return np.split(vals, np.cumsum([len(a) for a, _ in xy])[:-1])


_interp = np.interp


def _line_intersection(p0, d0, p1, d1) -> np.ndarray | None:
    m = np.array([[d0[0], -d1[0]], [d0[1], -d1[1]]], float)
    if abs(np.linalg.det(m)) < 1e-6:
        return None
    t = np.linalg.solve(m, np.asarray(p1, float) - np.asarray(p0, float))
    return np.asarray(p0, float) + t[0] * np.asarray(d0, float)


def _fit_line(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - m, full_matrices=False)
    return m, vt[0]
