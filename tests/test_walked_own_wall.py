"""Crossing a wide space to a door in the walker's own wall is no turn (kbs.walked.own_wall,
across_to_door; docs/angles.md rule 6, "Crossing over to a door in the far wall"): the
label image says whether the door's wall is the wall alongside the way walked, seating in
between (a space's obstacles carry its label) or not (a wall, another space). Hand-made
label images, 0.1 m per pixel, (x, y) = (col, row), y down; and a seated concourse."""

from __future__ import annotations

import numpy as np

from kbs.walked import own_wall

M = 0.1       # metres per pixel


def _concourse():
    """A 10 m concourse (label 1, rows 10-109) 60 m long, rooms north of it (label 2, rows
    0-8) behind a 0.2 m wall (rows 8-9), a block of seating (label 1: the space's own
    obstacle) in its north half."""
    lab = np.zeros((120, 600), dtype=np.int32)
    lab[0:8, :] = 2
    lab[10:110, :] = 1
    lab[30:45, 300:340] = 1           # seating, perception's obstacle of the concourse
    return lab


def test_a_door_in_the_far_wall_of_a_concourse_is_the_walkers_own_wall():
    """The walker on the concourse's south side (row 100), the door in its north wall 9 m
    across and 5 m on, seating between them: the same wall they have been walking beside."""
    lab = _concourse()
    assert own_wall(lab, {1}, (300.0, 100.0), (350.0, 9.0), (0.0, 1.0), M)


def test_a_door_at_the_end_of_a_side_corridor_is_in_another_wall():
    """A 2 m corridor (rows 50-69) with a 2 m stub north (cols 300-319, rows 20-49) to a
    door in its end wall: from the corridor the stub's end wall runs back over the wall
    mass, so the door is round a corner (a turn at the junction)."""
    lab = np.zeros((120, 600), dtype=np.int32)
    lab[50:70, :] = 1
    lab[20:50, 300:320] = 1
    lab[0:18, 280:340] = 2
    assert not own_wall(lab, {1}, (280.0, 60.0), (310.0, 19.0), (0.0, 1.0), M)


def test_a_door_of_a_parallel_corridor_is_in_another_wall():
    """Two corridors of one space (label 1) 4 m apart, a wall between them: the door in
    the far corridor's north wall is not the near corridor's wall."""
    lab = np.zeros((120, 600), dtype=np.int32)
    lab[80:100, :] = 1                # the corridor walked
    lab[40:60, :] = 1                 # the parallel corridor (one space, linked elsewhere)
    lab[20:38, :] = 2
    assert not own_wall(lab, {1}, (200.0, 90.0), (260.0, 39.0), (0.0, 1.0), M)
