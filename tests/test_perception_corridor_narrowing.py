"""A corridor narrowed by partition stubs is one corridor, not a chain of rooms (issue 11,
audit F8: lab_a_scan's corridors between rows of offices read as rooms joined by
"doorways" at the partitions' ends).

The plans are drawn with numpy at 5 cm per pixel, in metres, so the truth (where the
corridor, the bays, the offices and their doors are) is known exactly:

* a lab wing: a 1.4 m corridor between two rows of open bays (3 m wide, their 2.1 m
  mouths beside a 0.9 m lip) whose partitions line up across the corridor and stick out
  0.1 m into it on both sides, so the corridor is 1.2 m between the partitions' ends
  (1.4 / 1.2 = 1.17: less than the saddle test's door_contrast 1.25 once the bays' mouths
  are closed); east of the bays, offices with 0.9 m doors off the corridor, and two
  rooms joined by a 1.2 m door (as wide as the narrowing) with one of them off the
  corridor through a 0.9 m door;
* an office row: a 1.3 m corridor along closed offices whose 1.0 m doors sit in pairs
  either side of the partition between two offices (lab_a_scan's south corridor): the
  partition's end between the two door gaps is a saddle of the clearance, though the
  corridor is 1.3 m on both sides of it.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from perception.rooms import segment_spaces

M = 0.05  # metres per pixel


def px(v_m: float) -> int:
    return int(round(v_m / M))


class Plan:
    """A bool free-space mask drawn in metres: ``wall(x0, y0, x1, y1)`` fills the box
    (x = col, y = row, metres from the top-left corner)."""

    def __init__(self, w_m: float, h_m: float):
        self.free = np.ones((px(h_m), px(w_m)), bool)
        self.wall(0, 0, w_m, 0.2)
        self.wall(0, h_m - 0.2, w_m, h_m)
        self.wall(0, 0, 0.2, h_m)
        self.wall(w_m - 0.2, 0, w_m, h_m)

    def wall(self, x0, y0, x1, y1):
        self.free[px(y0):px(y1), px(x0):px(x1)] = False

    def opening(self, x0, y0, x1, y1):
        self.free[px(y0):px(y1), px(x0):px(x1)] = True

    def at(self, seg, x, y) -> int:
        return int(seg.labels[px(y), px(x)])


# the lab wing, in metres
CY0, CY1 = 5.0, 6.4          # the corridor's walls (1.4 m apart)
STUB = 0.1                   # the partitions stick out this far into the corridor
PARTS = [2.0, 5.0, 8.0, 11.0, 14.0, 17.0]   # partition lines (x), 3 m bays between
OFFICES = [(17.0, 20.5), (20.5, 24.0), (24.0, 27.5)]  # closed offices north, 0.9 m doors
P_ROOM, Q_ROOM = (17.0, 22.0), (22.0, 27.0)            # south: P off the corridor, Q off P


def lab_wing():
    p = Plan(30.0, 11.2)
    p.wall(0.2, 0.2, 2.0, CY0)                                 # solid ends: the corridor
    p.wall(0.2, CY1, 2.0, 11.0)                                # runs from wall to wall
    p.wall(27.5, 0.2, 29.8, CY0)
    p.wall(27.0, CY1, 29.8, 11.0)
    t = 0.1  # partitions and lips
    for x in PARTS:
        p.wall(x - t / 2, 0.2, x + t / 2, CY0 + STUB)          # north row, to the corridor
        p.wall(x - t / 2, CY1 - STUB, x + t / 2, 11.0)         # south row, lined up
    for a, b in zip(PARTS[:-1], PARTS[1:]):
        p.wall(a, CY0 - t, a + 0.9, CY0)                       # the lips; 2.1 m mouths
        p.wall(b - 0.9, CY1, b, CY1 + t)
    # north offices: a 0.15 m wall along the corridor with a 0.9 m door each
    p.wall(17.0, CY0 - 0.15, 27.5, CY0)
    for a, b in OFFICES[1:] + [(27.5, 27.5)]:
        p.wall(a - 0.075, 0.2, a + 0.075, CY0)
    doors = []
    for a, b in OFFICES:
        c = (a + b) / 2
        p.opening(c - 0.45, CY0 - 0.15, c + 0.45, CY0)
        doors.append((c, CY0 - 0.075))
    # south: P and Q, a 1.2 m door between them, P's 0.9 m door off the corridor
    p.wall(17.0, CY1, 27.0, CY1 + 0.15)
    p.wall(27.0 - 0.075, CY1, 27.0 + 0.075, 11.0)
    p.wall(22.0 - 0.075, CY1, 22.0 + 0.075, 11.0)
    p.opening(19.05, CY1, 19.95, CY1 + 0.15)
    p.opening(22.0 - 0.075, 8.1, 22.0 + 0.075, 9.3)
    return p, doors, (19.5, CY1 + 0.075), (22.0, 8.7)


def office_row(stub_m=0.1):
    """A 1.3 m corridor (y 4.0-5.3) along six closed offices (3.5 m wide) south of it;
    each office's 1.0 m door is beside the partition it shares with its neighbour, so
    two doors sit side by side either side of every other partition's end, which sticks
    out ``stub_m`` into the corridor."""
    p = Plan(24.0, 9.0)
    y0, y1 = 4.0, 5.3
    p.wall(0.2, y0 - 0.15, 23.8, y0)            # the corridor's north wall, whole
    p.wall(0.2, y1, 23.8, y1 + 0.15)            # the offices' wall along the corridor
    xs = [1.0 + 3.5 * i for i in range(7)]      # partitions
    for x in xs:
        p.wall(x - 0.05, y1 - stub_m, x + 0.05, 8.8)
    doors = []
    for i, (a, b) in enumerate(zip(xs[:-1], xs[1:])):
        # offices 0/1 share the doors at partition xs[1], 2/3 at xs[3], 4/5 at xs[5]
        x = b if i % 2 == 0 else a
        lo, hi = (x - 1.05, x - 0.05) if i % 2 == 0 else (x + 0.05, x + 1.05)
        p.opening(lo, y1, hi, y1 + 0.15)
        doors.append(((lo + hi) / 2, y1 + 0.075))
    return p, doors, xs, (y0, y1)


def _door_near(seg, x, y, r_m=0.5):
    for d in seg.doorways:
        if np.hypot(d.centre_px[0] * M - x, d.centre_px[1] * M - y) <= r_m:
            return d
    return None


def _one_corridor(p, seg, xs, y0: float, y1: float) -> int:
    """The one corridor space along the line halfway between ``y0`` and ``y1`` (metres,
    the corridor's walls) at ``xs`` (metres), with no doorway whose centre lies inside the
    corridor (more than 0.1 m from both walls)."""
    along = [p.at(seg, x, (y0 + y1) / 2) for x in xs]
    assert len(set(along)) == 1, f"the corridor is split into {sorted(set(along))}"
    corridor = along[0]
    assert seg.kinds[corridor] == "corridor"
    on_line = [d.centre_px for d in seg.doorways if y0 + 0.1 < d.centre_px[1] * M < y1 - 0.1]
    assert on_line == [], f"doorways across the corridor at {on_line}"
    return corridor


def test_lab_wing_corridor_between_bays_is_one_corridor():
    p, doors, p_door, pq_door = lab_wing()
    seg = segment_spaces(p.free, M)
    corridor = _one_corridor(p, seg, np.arange(1.0, 29.0, 0.5), CY0 + STUB, CY1 - STUB)
    # every bay is a space of its own off the corridor (its mouth closed), a room
    for a, b in zip(PARTS[:-1], PARTS[1:]):
        for y in (2.5, 8.5):
            bay = p.at(seg, (a + b) / 2, y)
            assert bay != corridor and seg.kinds[bay] == "room"
            assert any(set(d.spaces) == {bay, corridor} for d in seg.doorways)
    # the offices keep their 0.9 m doors onto the corridor
    for (a, b), (x, y) in zip(OFFICES, doors):
        office = p.at(seg, (a + b) / 2, 2.5)
        d = _door_near(seg, x, y)
        assert d is not None and set(d.spaces) == {office, corridor}, (x, y)
    # P's door off the corridor, and the 1.2 m door between P and Q (as wide as the
    # corridor's narrowing) stay doors
    room_p, room_q = p.at(seg, 19.5, 9.0), p.at(seg, 24.5, 9.0)
    assert len({room_p, room_q, corridor}) == 3
    d = _door_near(seg, *p_door)
    assert d is not None and set(d.spaces) == {room_p, corridor}
    d = _door_near(seg, *pq_door)
    assert d is not None and set(d.spaces) == {room_p, room_q}
    assert abs(d.width_px * M - 1.2) <= 0.1


@pytest.mark.parametrize("stub_m", [0.0, 0.1])
def test_lab_wing_thresholds_hold_for_a_flush_or_stubbed_partition(stub_m, monkeypatch):
    """The same wing with the partitions ending flush with the bays' mouths (lab_a_scan's
    own: 1.2 m everywhere once the mouths are closed) and sticking out 0.1 m: one
    corridor either way."""
    monkeypatch.setattr(sys.modules[__name__], "STUB", stub_m)
    p, _, _, _ = lab_wing()
    seg = segment_spaces(p.free, M)
    along = {p.at(seg, x, (CY0 + CY1) / 2) for x in np.arange(1.0, 29.0, 0.5)}
    assert len(along) == 1


@pytest.mark.parametrize("stub_m", [0.05, 0.1, 0.2])
def test_office_row_corridor_with_paired_doors_is_one_corridor(stub_m):
    p, doors, xs, (y0, y1) = office_row(stub_m)
    seg = segment_spaces(p.free, M)
    corridor = _one_corridor(p, seg, np.arange(0.5, 23.5, 0.5), y0, y1 - stub_m)
    # every office is a room with its door onto the corridor
    for (a, b), (x, y) in zip(zip(xs[:-1], xs[1:]), doors):
        office = p.at(seg, (a + b) / 2, 7.0)
        assert office != corridor and seg.kinds[office] == "room"
        d = _door_near(seg, x, y)
        assert d is not None and set(d.spaces) == {office, corridor}, (x, y)


def test_a_door_in_a_wall_across_a_corridor_stays_a_door():
    """A 0.9 m door in a wall across a 1.4 m corridor (1.56 x narrower) joins two
    corridors: a doorway, as before."""
    p = Plan(20.0, 4.0)
    p.wall(0.2, 1.0, 19.8, 1.2)
    p.wall(0.2, 2.6, 19.8, 2.8)
    p.wall(0.2, 0.2, 19.8, 1.0)
    p.wall(0.2, 2.8, 19.8, 3.8)
    p.wall(9.9, 1.2, 10.1, 2.6)
    p.opening(9.9, 1.45, 10.1, 2.35)
    seg = segment_spaces(p.free, M)
    a, b = p.at(seg, 5.0, 1.9), p.at(seg, 15.0, 1.9)
    assert a != b
    d = _door_near(seg, 10.0, 1.9)
    assert d is not None and set(d.spaces) == {a, b}
