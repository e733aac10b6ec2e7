"""The walked veto's chord before a turn is kept clear of the turn told before it by the
distance WALKED between them, not the centre line's (issue 11, audit 2 A1: warehouse
N23 -> N26 step 5, "turn normal left" 3 m after a real left turn, where the walker walks
straight on).

Generated geometry (metres, x east, y south; ``m_per_px`` 1): an aisle walked north-east
turns left round a rack's corner; the centre line then jogs 40 degrees left round the
rack's end 3.8 m on and 40 degrees right back 3.9 m later, while the walked path (taut,
:class:`kbs.walked.Walked`) has one corner, 0.26 m past the centre line's first bend, and
then runs straight. The truth: one left turn (the walked corner, about -97 degrees), then
none until the end; the jog is no turn. The walked path puts the jog's first bend 2.9 m
after the corner, the centre line 3.8 m: kept clear by the centre line's metres, the chord
before it reached back round the corner and read a -59 degree "walked" turn."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kbs.rulebase import load_rules
from helpers_polyline import plan_on_walk

SETTLE = 2.0
GAP = 2.0        # a narrow aisle: max(settle_m, 2 x clearance)


@pytest.fixture(scope="module")
def rules():
    return load_rules()


# centre line: start, bend onto the aisle's north-east leg, the corner, the jog's two
# bends, a straight bend-free point, the end
LINE = [(12.0, 33.0), (12.75, 22.11), (28.84, 18.20), (28.83, 14.43), (26.31, 11.46),
        (26.40, 9.21), (26.54, 3.02)]
# the walked path: one corner (0.26 m past the centre line's corner node) and straight on
WALK = [(12.0, 33.0), (12.75, 22.11), (28.83, 17.25), (22.86, 3.39)]


def _plan(rules, walked_m_given=True):
    return plan_on_walk(rules, LINE, WALK, GAP, SETTLE, walked_m_given)


def test_geometry_is_the_case(rules):
    """The case as built: the jog's first bend is farther from the corner along the centre
    line than settle_m + a decision distance, nearer along the walked path; the walked
    path turns once, left, by a normal-band angle."""
    _, _, node_m, cum = _plan(rules)
    assert cum[3] - cum[2] > SETTLE + 1.5
    assert node_m[3] - node_m[2] < SETTLE + 1.0
    a, b, c = (np.asarray(p) for p in WALK[1:])
    d1, d2 = b - a, c - b
    corner = math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2)))
    assert -135 < corner < -30


def test_one_left_turn_and_no_turn_at_the_jog(rules):
    out, dropped, _, _ = _plan(rules)
    turns = [x for x in out if x.kind == "turn"]
    # the corner: one normal left at the centre line's corner node
    assert [(x.node, rules.band_for(x.angle_deg).left) for x in turns
            if x.node != "N1"] == [("N2", "normal left")], turns
    # the jog round the rack's end (-40 then +40) is no turn: dropped, the walker walks on
    assert not any(x.node in ("N3", "N4") for x in out), out
