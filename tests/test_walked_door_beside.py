"""The walked veto's arrival case (kbs.walked.heading_change, docs/angles.md rule 6): bends
too near the target's door for a heading after them are no turn when the door is beside the
walker, and a turn when the walk comes back to the door. Hand-made walks, 1 m per pixel,
y down (a right turn is positive)."""

from __future__ import annotations

import numpy as np

from kbs.walked import Walked, heading_change, stations


def _walk(pts):
    px = np.asarray(pts, dtype=float)
    return Walked(px=px, length_m=float(stations(Walked(px, 0.0, np.zeros(0), px))[-1]),
                  node_m=np.zeros(0), node_px=px)


def test_a_door_beside_the_walk_stepped_into_at_a_right_angle_is_no_turn():
    """A long walk east, its last stride turning a right angle into a door in the south wall
    (the seated concourse's 15th door on the right, s123 room 130): beside the walker, the
    bends just before it are no turn. The last stride alone turns by 95 degrees (the taut
    path reaching back a little into the opening): it is the step into the doorway, not a
    walk back to the door."""
    w = _walk([(0.0, 0.0), (39.6, 0.0), (39.5, 1.2)])
    # (bends 0.4 m before the walker reaches the door, as the concourse's last strand hop)
    got = heading_change(w, 1.0, 40.4, 40.4, 1.0, 2.0, 0.0, float(stations(w)[-1]),
                         arrival_normal=(0.0, 1.0), arrival_px=(39.5, 1.5))
    assert got == 0.0


def test_a_door_the_walk_turns_back_to_up_a_link_is_a_turn():
    """East 20 m, 2.6 m north up a link, west 2.5 m to a door in the parallel corridor's
    north wall (lab_a_scan room AN -> AH): the door's wall runs along the way walked and it
    lies a little ahead of where the walker was, but the walk turns back to it."""
    w = _walk([(0.0, 0.0), (20.0, 0.0), (20.0, -2.6), (17.5, -2.6), (17.5, -3.2)])
    got = heading_change(w, 1.0, 19.0, 22.6, 2.7, 2.0, 0.0, float(stations(w)[-1]),
                         arrival_normal=(0.0, -1.0), arrival_px=(17.5, -3.0))
    assert got is None or abs(got) >= 90.0, got
