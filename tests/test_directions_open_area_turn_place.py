"""Where a turn drawn as a weave over an open area is told (floor848 room A -> D): the
centre line runs 3.5 m north from the origin and bends +88, -74 (5.6 m on), +55 (2.3 m
on), +35 (2.5 m on) across an open area, while the walker walks straight on east and turns
right 40 degrees at the last bend, 10 m after the first. The bends rejoin into one group
(the walker makes none of the sub-turns as drawn) summing to a right turn, and that turn
was told at the group's largest bend (or first), 10 m before the walker turns. A group
spanning more than [decisions] merge_max_m (a corner is a few strides long) is told where
the walked path turns; a weave the walker walks straight through stays no step.

The geometry is drawn in metres (x east, y south, a positive angle a right turn); the
walked path is a polyline whose stations are the centre line's (as the hall-weave tests
measure it), so the truth is the drawn geometry: the walker's one corner is at node N4.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kbs.directions import plan_instructions
from kbs.rulebase import load_rules
from helpers_polyline import stations, turn_angles
from test_directions_hall_weave import SETTLE, _walked_turn


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def _polyline(h0_deg: float, legs) -> list[tuple[float, float]]:
    """From (0, 0): each leg (turn degrees, length metres) turns the heading, then runs."""
    pts, h = [(0.0, 0.0)], h0_deg
    for turn, length in legs:
        h += turn
        x, y = pts[-1]
        pts.append((x + length * math.cos(math.radians(h)),
                    y + length * math.sin(math.radians(h))))
    return pts


# north 3.5 m, then N1 +88, N2 -74, N3 +55, N4 +35 (floor848's four bends and spacings)
WEAVE = _polyline(0.0, [(-90.0, 3.5), (88.0, 5.6), (-74.0, 2.3), (55.0, 2.5), (35.0, 6.0)])


def _walk(turn_deg: float) -> list[tuple[float, float]]:
    """Straight east to the station of N4, then on turned by ``turn_deg``."""
    at = float(stations(WEAVE)[4])
    h = math.radians(turn_deg)
    return [(0.0, 0.0), (at, 0.0), (at + 6.0 * math.cos(h), 6.0 * math.sin(h))]


def _plan(pts, walked, rules, gap_m):
    ang = np.round(turn_angles(pts), 2)
    cum = stations(pts)
    nodes = [f"N{i}" for i in range(len(pts))]
    out, _ = plan_instructions(
        nodes, cum, ang, 0, len(pts) - 1, {}, [gap_m] * len(pts),
        rules.turning_threshold_deg, lambda a: rules.band_for(a).merge,
        _walked_turn(walked, cum), None, settle_m=SETTLE,
        corner_max_m=max(SETTLE, rules.decision("merge_max_m")))
    return [(x.kind, x.angle_deg, x.node) for x in out]


@pytest.mark.parametrize("gap_m", [6.0, 7.4, 10.0, 12.0])
def test_a_turn_drawn_as_an_open_area_weave_is_told_where_the_walker_turns(rules, gap_m):
    steps = _plan(WEAVE, _walk(40.0), rules, gap_m)
    turns = [s for s in steps if s[0] == "turn"]
    assert len(turns) == 1, steps
    assert turns[0][1] > 0, steps                       # a right turn
    assert turns[0][2] == "N4", steps                   # where the walker turns


@pytest.mark.parametrize("gap_m", [6.0, 10.0])
def test_the_same_weave_walked_straight_through_is_no_step(rules, gap_m):
    assert _plan(WEAVE, _walk(0.0), rules, gap_m) == []
