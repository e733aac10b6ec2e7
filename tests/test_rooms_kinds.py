"""Corridor or room with free-standing furniture and pillars (issue 9: hotel_L1's
Restaurant, three dining tables standing in it, was a corridor).

Plans built here with known truth, at 0.05 m/px (free = True): a restaurant 14 x 10 m with
three or six tables (1.6 x 1.0 m) standing free in it is one room, as it is without them
(the tables lowered its mean clearance: area / width² 7.6 and 14.7, over the corridor's 5,
before their islands were filled in); a hall 6 m wide and 40 m long with a row of pillars
(0.6 m, every 4 m) down its middle, and a concourse 10 m wide and 90 m long with blocks of
seats (3 x 1.3 m) staggered along it, are corridors, as they are without them; a square
hall 12 x 12 m with four pillars is a room. perception.rooms.kinds.elongation (used for
the rooms doors swing into) measures the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from perception.rooms import segment_spaces
from perception.rooms.kinds import elongation

M = 0.05
PAD = 20  # px of wall around the space


def _space(w_m: float, h_m: float, blocks) -> np.ndarray:
    """Free mask of a ``w_m`` x ``h_m`` space (x along columns) with wall ``blocks``
    ``(cx_m, cy_m, w_m, h_m)`` standing free in it."""
    rows, cols = int(round(h_m / M)) + 2 * PAD, int(round(w_m / M)) + 2 * PAD
    free = np.zeros((rows, cols), bool)
    free[PAD:rows - PAD, PAD:cols - PAD] = True
    for cx, cy, bw, bh in blocks:
        c, r = PAD + cx / M, PAD + cy / M
        free[int(r - bh / M / 2):int(r + bh / M / 2), int(c - bw / M / 2):int(c + bw / M / 2)] = False
    return free


def _restaurant(n_tables: int) -> np.ndarray:
    ys = {0: [], 3: [5.0], 6: [3.3, 6.7]}[n_tables]
    return _space(14.0, 10.0, [(x, y, 1.6, 1.0) for y in ys for x in (3.5, 7.0, 10.5)])


def _hall(pillars: bool) -> np.ndarray:
    return _space(40.0, 6.0, [(x, 3.0, 0.6, 0.6) for x in np.arange(4.0, 37.0, 4.0)] if pillars else [])


def _concourse(seats: bool) -> np.ndarray:
    blocks = [(x, 5.0 + (2.2 if k % 2 else -2.2), 3.0, 1.3)
              for k, x in enumerate(np.arange(8.0, 84.0, 9.0))] if seats else []
    return _space(90.0, 10.0, blocks)


def _square_hall(pillars: bool) -> np.ndarray:
    return _space(12.0, 12.0, [(x, y, 0.6, 0.6) for x in (4.0, 8.0) for y in (4.0, 8.0)]
                  if pillars else [])


CASES = [
    ("restaurant, 3 tables", lambda: _restaurant(3), "room"),
    ("restaurant, 6 tables", lambda: _restaurant(6), "room"),
    ("hall, pillars", lambda: _hall(True), "corridor"),
    ("concourse, seats", lambda: _concourse(True), "corridor"),
    ("square hall, pillars", lambda: _square_hall(True), "room"),
]


def _kind_at_centre(free: np.ndarray) -> tuple[str, int, object]:
    seg = segment_spaces(free, M)
    # the space's centre may be a table: the kind of the space most of the free space is
    labels = seg.labels[free]
    k = int(np.bincount(labels[labels > 0]).argmax())
    return seg.kinds[k], k, seg


@pytest.mark.parametrize("name,build,kind", CASES, ids=[c[0] for c in CASES])
def test_islands_do_not_change_the_kind(name, build, kind):
    free = build()
    got, k, seg = _kind_at_centre(free)
    # one space holds (nearly) all the free space: the islands cut nothing off
    share = np.count_nonzero(seg.labels == k) / np.count_nonzero(free)
    assert share > 0.95, f"{name}: the main space holds {share:.0%} of the free space"
    assert got == kind, f"{name}: {got}, want {kind}"


@pytest.mark.parametrize("name,build,kind", CASES, ids=[c[0] for c in CASES])
def test_elongation_fills_the_islands(name, build, kind):
    """The helper measures the space as if its islands were floor: within 5 % of the same
    space drawn without them, and on the side of the corridor threshold (5) the truth is."""
    free = build()
    _, k, seg = _kind_at_centre(free)
    el = elongation(seg.labels, free, k, M)
    bare = {"restaurant, 3 tables": _restaurant(0), "restaurant, 6 tables": _restaurant(0),
            "hall, pillars": _hall(False), "concourse, seats": _concourse(False),
            "square hall, pillars": _square_hall(False)}[name]
    el0 = elongation(bare.astype(np.int32), bare, 1, M)
    assert el == pytest.approx(el0, rel=0.05), f"{name}: {el:.2f} with islands, {el0:.2f} without"
    assert (el >= 5.0) == (kind == "corridor"), f"{name}: {el:.2f}"


def test_a_courtyard_is_no_island():
    """A ring corridor 3 m wide round a courtyard 20 x 20 m (wall, no free pixel, larger
    than any furniture) stays a corridor: the courtyard is not filled in."""
    free = _space(26.0, 26.0, [(13.0, 13.0, 20.0, 20.0)])
    got, _, _ = _kind_at_centre(free)
    assert got == "corridor"


def _alcoved_hall() -> np.ndarray:
    """A hall 16 x 12 m with alcoves 0.45 m wide (under a door's width: no doorway) and 3 m
    deep every metre round all four walls: the alcoves add area at little clearance, so
    area / width² is a corridor's (about 6), as the hotel's L1 Lobby with its recesses is."""
    depth, aw, w, h = 3.0, 0.45, 16.0, 12.0
    pad = 4
    rows, cols = int(round((h + 2 * depth) / M)) + 2 * pad, int(round((w + 2 * depth) / M)) + 2 * pad
    free = np.zeros((rows, cols), bool)
    d, a = int(round(depth / M)), int(round(aw / M))
    r0, c0, hh, ww = pad + d, pad + d, int(round(h / M)), int(round(w / M))
    free[r0:r0 + hh, c0:c0 + ww] = True
    for x in np.arange(0.5, w - 0.4, 1.0):
        c = c0 + int(round(x / M))
        free[r0 - d:r0, c:c + a] = True
        free[r0 + hh:r0 + hh + d, c:c + a] = True
    for y in np.arange(0.5, h - 0.4, 1.0):
        r = r0 + int(round(y / M))
        free[r:r + a, c0 - d:c0] = True
        free[r:r + a, c0 + ww:c0 + ww + d] = True
    return free


def test_a_hall_wide_in_both_directions_is_a_room():
    """Its walked length (about 26 m) is under three times the widest disc it holds (12 m):
    a hall, not a corridor, whatever its area / width² says (docs/rooms.md, "Wide in both
    directions"); the long halls above stay corridors."""
    free = _alcoved_hall()
    got, k, seg = _kind_at_centre(free)
    assert np.count_nonzero(seg.labels == k) / np.count_nonzero(free) > 0.95
    assert elongation(seg.labels, free, k, M) >= 5.0      # a corridor by area / width²
    assert got == "room"
