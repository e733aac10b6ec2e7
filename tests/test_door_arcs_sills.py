"""A thin line drawn across a door's opening (its threshold, or its leaf shown shut) is no
wall when a swing marks the door there (perception.door_arcs.open_sills); a wall without an
opening keeps its thickness, and an opening that is open stays as it is."""

from __future__ import annotations

import numpy as np

from perception.door_arcs import Swing, open_sills

S = 0.05  # m per px


def _wall(gap_band_px: int | None) -> np.ndarray:
    """A horizontal wall 0.6 m thick (rows 40-51) across a 200 x 100 px sheet, with a 1.0 m
    opening (cols 80-99) that holds a band ``gap_band_px`` thick in the wall's middle (None:
    the opening is open)."""
    w = np.zeros((100, 200), bool)
    w[40:52, :] = True
    w[40:52, 80:100] = False
    if gap_band_px:
        mid = 46 - gap_band_px // 2
        w[mid:mid + gap_band_px, 80:100] = True
    return w


def _swing(row: float = 46.0) -> Swing:
    # the opening from jamb to jamb, in the wall's middle; it opens downwards (rows grow)
    return Swing(centre_px=(89.5, row), ends_px=((79.5, row), (99.5, row)), width_m=1.0,
                 into_px=(89.5, row + 12), out_px=(89.5, row - 12))


def test_threshold_across_the_opening_is_taken_out():
    w = _wall(4)  # a 0.2 m band between 0.6 m jambs
    before = w.copy()
    assert open_sills(w, [_swing()], S) == 1
    assert not w[40:52, 81:99].any()                       # the opening is open
    assert (w[40:52, :79] == before[40:52, :79]).all()      # the jambs stay whole
    assert (w[40:52, 101:] == before[40:52, 101:]).all()


def test_swing_in_front_of_its_wall_still_opens_it():
    """The leaves may stand in front of the wall (a double door on a curved wall): the band
    is found along the opening's normal, 0.35 m off the swing's own line."""
    w = _wall(4)
    assert open_sills(w, [_swing(row=53.0)], S) == 1
    assert not w[40:52, 81:99].any()


def test_a_wall_as_thick_as_its_jambs_is_no_threshold():
    w = np.zeros((100, 200), bool)
    w[40:52, :] = True                                       # no opening at all
    before = w.copy()
    assert open_sills(w, [_swing()], S) == 0
    assert (w == before).all()


def test_an_open_opening_is_left_as_it_is():
    w = _wall(None)
    before = w.copy()
    assert open_sills(w, [_swing()], S) == 0
    assert (w == before).all()


def test_walls_beside_an_open_opening_are_left_whole():
    """An open opening with a wall running along its normal just past a jamb and another
    wall parallel to it 0.5 m away: neither is the opening's threshold."""
    w = _wall(None)
    w[:, 101:104] = True                                     # a partition meeting the jamb
    w[60:63, :] = True                                       # a wall 0.5 m beside the opening
    before = w.copy()
    assert open_sills(w, [_swing()], S) == 0
    assert (w == before).all()
