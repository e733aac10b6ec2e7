"""The walked path's chord test (kbs.walked._chord_clear, _chords_clear) looks at fewer
pixels than the chord's samples but must answer as looking at every sample does: the
walked path (its length, its turns, the turn veto) rests on it. Checked against that
definition on a generated plan's free space, on the whole-plan distance transform and on
block-reduced windows (a large plan's), with clearances set exactly at a chord's
narrowest sample and one float32 step above it."""

from __future__ import annotations

import numpy as np
import pytest

from kbs import walked as W
from perception.synth import generate


def _every_sample(flat, width, top, lo, f, half, p, q, need) -> bool:
    # the definition: every one of the chord's n + 1 samples at least ``need`` away from walls
    n = max(2, int(np.ceil(np.hypot(*(q - p)) * 2)))
    seg = p + (q - p) * (np.arange(n + 1) / n)[:, None]
    ij = np.minimum(np.maximum(((seg - lo) / f + half).astype(np.intp), 0), top)
    return bool((flat[ij[:, 1] * width + ij[:, 0]] >= need).all())


def _min_sample(flat, width, top, lo, f, half, p, q) -> np.float32:
    n = max(2, int(np.ceil(np.hypot(*(q - p)) * 2)))
    seg = p + (q - p) * (np.arange(n + 1) / n)[:, None]
    ij = np.minimum(np.maximum(((seg - lo) / f + half).astype(np.intp), 0), top)
    return flat[ij[:, 1] * width + ij[:, 0]].min()


@pytest.fixture(scope="module")
def free():
    plan = generate(layout="floor", seed=3, n_rooms=12)
    return (plan.image > 128).astype(np.int32)     # white = free


def _grid(free, whole: bool, monkeypatch=None):
    if whole:
        dist, lo, f = W._whole(free), np.zeros(2, dtype=int), 1
    else:
        h, w = free.shape
        lo, hi = np.array([-7, -5]), np.array([w + 9, h + 4])
        dist, f = W._clearance(free, lo, hi)
    flat = np.ascontiguousarray(dist).reshape(-1)
    top = np.array([dist.shape[1] - 1, dist.shape[0] - 1])
    return flat, dist.shape[1], top, lo, f, 0.5 if f == 1 else 0.0


@pytest.mark.parametrize("whole,max_px", [(True, None), (False, 60_000), (False, 25_000)])
def test_chords_answer_as_every_sample(free, monkeypatch, whole, max_px):
    if max_px:
        monkeypatch.setattr(W, "WHOLE_PLAN_MAX_PX", max_px)   # block-reduced: f = 2, 3, ...
    flat, width, top, lo, f, half = _grid(free, whole)
    assert (f == 1) == whole
    rng = np.random.default_rng(7)
    rows, cols = np.nonzero(free)
    # points of the free space, some at the image border (the clamps), chords 1..400 px
    k = 400
    pick = rng.integers(0, len(rows), k)
    starts = np.c_[cols[pick], rows[pick]] + rng.uniform(-0.5, 0.5, (k, 2))
    ang = rng.uniform(0, 2 * np.pi, k)
    length = rng.uniform(1, 400, k)
    ends = starts + np.c_[np.cos(ang), np.sin(ang)] * length[:, None]
    # half of them inside the image (the look-up without clamps), some on its border
    ends[::2] = np.clip(ends[::2], -0.4, np.array(free.shape[::-1]) - 0.6)
    outcomes = set()
    for p, q in zip(starts, ends):
        look = W._looker(flat, width, top, lo, f, half, np.vstack([p, q]))
        low = _min_sample(flat, width, top, lo, f, half, p, q)
        for need in (np.float32(low), np.nextafter(np.float32(low), np.float32(np.inf)),
                     np.float32(rng.uniform(0, 12)), np.float32(4.5)):
            want = _every_sample(flat, width, top, lo, f, half, p, q, need)
            outcomes.add(want)
            assert W._chord_clear(look, p, q, need, f) == want, (p, q, need)
    assert outcomes == {True, False}
    # many chords from one point at once (the gallop), each with its own clearance
    for p in starts[:60]:
        qs = ends[rng.integers(0, k, 7)]
        look = W._looker(flat, width, top, lo, f, half, np.vstack([p, qs]))
        needs = np.array([_min_sample(flat, width, top, lo, f, half, p, q) for q in qs],
                         dtype=np.float32)
        needs[::2] = np.nextafter(needs[::2], np.float32(np.inf))
        want = [_every_sample(flat, width, top, lo, f, half, p, q, n) for q, n in zip(qs, needs)]
        assert W._chords_clear(look, p, qs, needs, f).tolist() == want
