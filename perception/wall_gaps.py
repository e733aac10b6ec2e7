"""Detected doorways snapped to the wall gap they pass through, duplicates merged.

A doorway found as a narrow place of the free space (:mod:`perception.rooms`) can sit
beside the opening rather than in it: next to a door leaf drawn open into the room, where
scan noise narrows the free space, or twice for one door (once at each face of the wall).
The opening itself is told by its jambs: in a wall gap the free run parallel to the wall
stays the same (the door's width) across the whole thickness of the wall, because both
jamb faces run across the wall. A chord from a leaf tip to a jamb corner, or between two
noise specks, changes length as soon as it is moved.

:func:`snap_doorways` searches, around every doorway, chords at all orientations and
offsets and keeps the one whose free run is shortest even when moved a little across
(the largest run over a small window of offsets, so one lucky pixel does not win); the
doorway's new centre is the middle of the chord in the middle of that plateau (the middle
of the wall gap), its width the plateau's median run. Doorways that then lie closer than
``merge_m`` (a wall thickness) are one door.

Pixels ``(col, row)``, origin top-left; ``free`` is a bool mask ``[row, col]``; lengths in
metres are converted with ``m_per_px``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["Gap", "snap_doorways"]


@dataclass(frozen=True)
class Gap:
    """A doorway's opening: ``centre_px`` (col, row) the middle of the wall gap,
    ``width_px`` the free run between the jambs, ``ends_px`` the first wall pixel on each
    side, ``source`` the index of the doorway it came from, ``moved`` whether the centre
    moved."""

    centre_px: tuple[float, float]
    width_px: float
    ends_px: tuple[tuple[float, float], tuple[float, float]]
    source: int
    moved: bool


@lru_cache(maxsize=8)
def _pattern(reach: int, k: int, n_angles: int):
    """The sample pattern around a doorway's centre pixel, computed once per scale:
    chord directions ``u`` and offset directions ``n`` (A, 2) (col, row), offsets ``t``
    (T,) and samples ``sa`` (N,) in px, and ``local`` (N, A, T): the flat index, in a
    (2 margin + 1)-square window centred on the pixel (margin = reach + k + 2), of the
    pixel nearest to ``t n_a + s u_a`` (the line at offset t, sampled at s)."""
    th = np.arange(n_angles) * (math.pi / n_angles)
    u = np.stack([np.cos(th), np.sin(th)], 1)
    n = np.stack([-u[:, 1], u[:, 0]], 1)
    t = np.arange(-k, k + 1, dtype=float)
    sa = np.arange(-reach, reach + 1, dtype=float)
    rel = (t[None, :, None] * n[:, None, :])[:, :, None, :] + sa[None, None, :, None] * u[:, None, None, :]
    rel_i = np.rint(rel).astype(np.int64)
    margin = reach + k + 2
    side = 2 * margin + 1
    local = np.ascontiguousarray(np.moveaxis((rel_i[..., 1] + margin) * side + rel_i[..., 0] + margin,
                                             -1, 0))
    for a in (u, n, t, sa, local):
        a.flags.writeable = False
    return u, n, t, sa, local


def snap_doorways(free: np.ndarray, m_per_px: float, doorways, *,
                  door_width_m: tuple[float, float] = (0.6, 2.0), search_m: float = 0.5,
                  window_m: float = 0.05, merge_m: float = 0.35, shift_m: float = 0.35,
                  wider: float = 1.5, n_angles: int = 36,
                  space_area_m2: Mapping | None = None, sliver_m2: float = 2.0) -> list[Gap]:
    """The wall gap of every doorway (objects with ``centre_px``, ``width_px``,
    ``ends_px``), duplicates merged (the first of a pair closer than ``merge_m`` is kept,
    the better snapped first). A doorway whose neighbourhood has no gap within
    ``door_width_m`` keeps its own chord. ``search_m``: how far across the centre moves;
    ``window_m``: half the offset window a gap's run must hold over; ``shift_m``: how far
    along a chord its free start may lie from the detected centre. Two close gaps are one
    door when their doorways join the same spaces, or share only spaces smaller than
    ``sliver_m2`` (``space_area_m2``: label -> m², the doorways' ``spaces`` labels)."""
    free = np.asarray(free, bool)
    rows, cols = free.shape
    s = float(m_per_px)
    lo, hi = door_width_m[0] / s, door_width_m[1] / s
    reach = int(math.ceil(hi)) + 1                       # along the chord, each side
    k = max(1, int(round(search_m / s)))                 # offsets across
    h = max(1, int(round(window_m / s)))
    u, n, t, sa, local = _pattern(reach, k, n_angles)
    N = sa.size
    margin = reach + k + 2
    side = 2 * margin + 1
    shift_px = max(1.0, shift_m / s)
    fp = np.zeros((rows + 2 * margin, cols + 2 * margin), bool)
    fp[margin:-margin, margin:-margin] = free
    # samples within shift_px of the line's foot, nearest first (the negative side first
    # on a tie): the first free one of them is the free sample nearest to the foot
    by_foot = np.argsort(np.abs(sa), kind="stable")
    by_foot = by_foot[np.abs(sa[by_foot]) <= shift_px]
    j_lo, j_hi = int(by_foot.min()), int(by_foot.max())
    nf = by_foot.size
    it = np.int16 if N < 2**14 else np.int32                # sample indices, signed
    qa = np.arange(N, dtype=np.uint8 if N < 255 else it)  # (small weights: less to move)
    rank_w = (nf - np.arange(nf)).astype(qa.dtype)[:, None, None, None]
    T = t.size
    slide_max = max(1.5, h + 0.5)
    dws = list(doorways)
    inside = []
    for i, d in enumerate(dws):
        c = np.rint(np.asarray(d.centre_px, float))
        if 0 <= c[0] < cols and 0 <= c[1] < rows:
            inside.append((i, c))
    held_of: dict[int, tuple] = {}
    chunk = max(1, 4_000_000 // local.size)              # doorways per batch (memory)
    for b0 in range(0, len(inside), chunk):
        batch = inside[b0:b0 + chunk]
        win = np.stack([fp[int(c[1]):int(c[1]) + side, int(c[0]):int(c[0]) + side] for _, c in batch])
        # samples first: running max / min and picks along them are element-wise over
        # contiguous planes, and the gather copies one row of all the batch's doorways
        winT = np.ascontiguousarray(win.reshape(len(batch), -1).T)
        wall = np.take(~winT, local, axis=0)                            # (N, A, T, B)
        # on each line the free run holding the free sample nearest to the line's foot
        # (within shift_px: a detected centre can lie on a jamb's end beside the gap; a
        # line without one gets no run, so its js, left and right are never used); the
        # first free sample in by_foot order by its rank, a max of weighted masks
        # (np.copyto(..., where=) over the planes is several times slower)
        rank = (np.take(winT, local[by_foot], axis=0) * rank_w).max(axis=0)
        near = rank > 0
        js = by_foot[np.where(near, nf - rank, 0)].astype(qa.dtype)
        # the nearest wall sample before / after js (js lies within the foot's +-shift_px),
        # again as maxima of weighted masks: q + 1 before, N - q after
        left = np.maximum(
            (wall[:j_lo] * (qa[:j_lo] + 1)[:, None, None, None]).max(axis=0, initial=0),
            ((wall[j_lo:j_hi] & (js > qa[j_lo:j_hi, None, None, None]))
             * (qa[j_lo:j_hi] + 1)[:, None, None, None]).max(axis=0, initial=0)).astype(it) - 1
        right = N - np.maximum(
            (wall[j_hi + 1:] * (N - qa[j_hi + 1:])[:, None, None, None]).max(axis=0, initial=0),
            ((wall[j_lo + 1:j_hi + 1] & (js < qa[j_lo + 1:j_hi + 1, None, None, None]))
             * (N - qa[j_lo + 1:j_hi + 1])[:, None, None, None]).max(axis=0, initial=0)).astype(it)
        run = (right - left - 1).astype(float)                           # (A, T, B)
        run[~near | (left < 0) | (right >= N)] = np.inf
        sl, sr = sa[np.clip(left, 0, N - 1)], sa[np.clip(right, 0, N - 1)]
        # the run must hold over +-h offsets (a running maximum): a gap between jamb faces does
        pad = np.pad(run, ((0, 0), (h, h), (0, 0)), constant_values=np.inf)
        held = pad[:, 0:T].copy()
        for j in range(1, 2 * h + 1):
            np.maximum(held, pad[:, j:j + T], out=held)
        # ... and with both ends in place: jamb faces run across the wall, while in the
        # wedge between two walls meeting at an angle one end slides as the chord moves
        lp = np.pad(sl, ((0, 0), (h, h), (0, 0)), mode="edge")
        rp = np.pad(sr, ((0, 0), (h, h), (0, 0)), mode="edge")
        slide = np.zeros_like(sl)
        for j in range(2 * h + 1):
            np.maximum(slide, np.abs(lp[:, j:j + T] - sl), out=slide)
            np.maximum(slide, np.abs(rp[:, j:j + T] - sr), out=slide)
        held[slide > slide_max] = np.inf
        held[(held < lo) | (held > hi)] = np.inf
        # a chord that holds across the whole search range is a passage (a corridor's
        # width), not a gap in a wall
        fin = np.isfinite(held)
        spans = fin[:, 0] & fin[:, -1] & fin.all(axis=1)                 # (A, B)
        held[np.broadcast_to(spans[:, None], held.shape)] = np.inf
        for q, (i, c) in enumerate(batch):
            held_of[i] = (c, held[..., q], run[..., q], sl[..., q], sr[..., q])
    out: list[tuple[float, Gap]] = []
    for i, d in enumerate(dws):
        if getattr(d, "wall_line", False):
            # closed along a wall line that goes on beyond it: the chord is the gap itself
            # (a snap would cross the corridor beside a door as wide as it); first in the
            # merge below
            out.append((-1.0, Gap(tuple(map(float, d.centre_px)), float(d.width_px),
                                  tuple(tuple(map(float, e)) for e in d.ends_px), i, False)))
            continue
        if i not in held_of:
            continue
        c, held, run, sl, sr = held_of[i]
        best = float(held.min())
        # a gap much wider than the detected chord is another opening (a wall too thin
        # here to hold a run across it): the detection stays
        if not np.isfinite(best) or best > wider * max(float(d.width_px), lo):
            out.append((math.inf, Gap(tuple(map(float, c)), float(d.width_px),
                                      tuple(tuple(map(float, e)) for e in d.ends_px), i, False)))
            continue
        # among equally good chords, the one nearest the detected centre
        cand = np.argwhere(held <= best + 0.5)
        ai, ti = cand[np.lexsort((cand[:, 1], cand[:, 0], np.abs(t)[cand[:, 1]]))[0]]
        ai, ti = int(ai), int(ti)
        # the plateau of this orientation: offsets around ti whose run stays near the gap's
        tol = max(1.5, 0.05 / s)
        ok = np.isfinite(run[ai]) & (run[ai] <= best + tol)
        j0 = j1 = ti
        while j0 - 1 >= 0 and ok[j0 - 1]:
            j0 -= 1
        while j1 + 1 < len(t) and ok[j1 + 1]:
            j1 += 1
        tm = 0.5 * (t[j0] + t[j1])
        jm = int(round((tm + k)))
        jm = min(max(jm, j0), j1)
        p = c + t[jm] * n[ai]                            # the foot of line (ai, jm)
        e0 = p + sl[ai, jm] * u[ai] + (tm - t[jm]) * n[ai]
        e1 = p + sr[ai, jm] * u[ai] + (tm - t[jm]) * n[ai]
        mid = 0.5 * (e0 + e1)
        v = sorted(run[ai, j0:j1 + 1].tolist())          # the median (finite runs)
        width = float(v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2]))
        moved = math.dist(mid, c) > 0.5
        out.append((best, Gap((float(mid[0]), float(mid[1])), width,
                              ((float(e0[0]), float(e0[1])), (float(e1[0]), float(e1[1]))), i, moved)))
    # merge: of two close gaps the better snapped stays, when they are one door found
    # twice (the same two spaces, or two cuts around a sliver between them); two doorways
    # into different rooms that snapped onto one gap (side-by-side doors) are two doors:
    # the later keeps its own chord
    order = sorted(range(len(out)), key=lambda j: out[j][0])
    kept: list[Gap] = []
    lim = merge_m / s

    def one_door(a, b) -> bool:
        sa_, sb_ = set(getattr(a, "spaces", ()) or ()), set(getattr(b, "spaces", ()) or ())
        if not sa_ or not sb_ or sa_ == sb_:
            return True
        shared = sa_ & sb_
        return bool(shared) and space_area_m2 is not None and \
            all(space_area_m2.get(x, 0.0) < sliver_m2 for x in shared)

    for j in order:
        g = out[j][1]
        clash = [q for q in kept if math.dist(g.centre_px, q.centre_px) <= lim]
        if not clash:
            kept.append(g)
            continue
        if any(one_door(doorways[g.source], doorways[q.source]) for q in clash):
            continue
        d = doorways[g.source]
        raw = Gap(tuple(map(float, d.centre_px)), float(d.width_px),
                  tuple(tuple(map(float, e)) for e in d.ends_px), g.source, False)
        if all(math.dist(raw.centre_px, q.centre_px) > lim for q in kept):
            kept.append(raw)
    kept.sort(key=lambda g: g.source)
    return kept

