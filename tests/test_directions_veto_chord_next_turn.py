"""The walked veto's chords stop short of the neighbouring turn's bends (issue 11, audit 3
F4: office_a room F -> room Q, "turn light left and go 2 m" at a junction the walker
passes straight on).

Hand-made geometry (metres, x east, y south; ``m_per_px`` 1): a corridor walked north;
its centre line jogs 16 degrees left at N1 and turns 77 degrees left at N2, 2.2 m on, into
the corridor west. The walked path (taut, :class:`kbs.walked.Walked`) is one straight
segment from the start to its corner at N2, then straight on west. The truth: one left
turn, at N2; the jog is no turn. The jog's group is 2.2 m from the corner, less than the
decision distance plus a chord (2 + 2 m): its chords start settle_m / 2 = 1 m off it, and a
2 m chord after reached 0.8 m round N2's corner and read a -39 degree "walked" turn."""

from __future__ import annotations

import math

import pytest

from kbs.rulebase import load_rules
from helpers_polyline import plan_on_walk, turn_angles

SETTLE = 2.0
GAP = 2.0        # a 2 m corridor: max(settle_m, 2 x clearance)


def _ahead(p, heading_deg, d):
    """The point ``d`` metres from ``p`` heading ``heading_deg`` (0 north, positive right,
    y south)."""
    h = math.radians(heading_deg)
    return (p[0] + d * math.sin(h), p[1] - d * math.cos(h))


N1 = (0.0, 19.8)
N2 = _ahead(N1, -15.7, 2.2)
END = _ahead(N2, -15.7 - 77.0, 11.0)
# centre line: start, the jog, the corner, the end
LINE = [(0.0, 30.0), N1, N2, END]
# the walked path: straight from the start to the corner, then on west
WALK = [(0.0, 30.0), N2, END]


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def _plan(rules):
    return plan_on_walk(rules, LINE, WALK, GAP, SETTLE)[:2]


def test_geometry_is_the_case(rules):
    """As built: the jog turns by a light-band angle, the corner 2.2 m on (more than the
    decision distance, less than it plus a chord) by a normal one; the walked path has one
    corner, at N2."""
    ang = turn_angles(LINE)
    assert rules.band_for(ang[0]).name == "light" and ang[0] < 0
    assert rules.band_for(ang[1]).name == "normal" and ang[1] < 0
    gap = math.dist(N1, N2)
    assert GAP < gap < GAP + SETTLE
    assert len(WALK) == 3 and WALK[1] == N2


def test_the_jog_is_no_turn_and_the_corner_one(rules):
    out, dropped = _plan(rules)
    turns = [(x.node, rules.band_for(x.angle_deg).left) for x in out if x.kind == "turn"]
    assert turns == [("N2", "normal left")], out
    # the jog is dropped: the walked path runs straight across it
    jog = next(d for d in dropped if d.bends[0][0] == "N1")
    assert abs(jog.walked_deg) < rules.turning_threshold_deg, jog
