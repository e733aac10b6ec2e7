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

from kbs.directions import plan_instructions
from kbs.rulebase import load_rules
from kbs.walked import Walked, heading_change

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


def _angles(pts):
    out = []
    for a, b, c in zip(pts, pts[1:], pts[2:]):
        d1, d2 = np.subtract(b, a), np.subtract(c, b)
        out.append(math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2))))
    return out


def _stations(pts):
    return [0.0] + np.cumsum([math.dist(a, b) for a, b in zip(pts, pts[1:])]).tolist()


def _on_walk(walk, q):
    """Station (metres) of point ``q``'s foot on polyline ``walk``."""
    cum = _stations(walk)
    best = (math.inf, 0.0)
    for k, (a, b) in enumerate(zip(walk, walk[1:])):
        d = np.subtract(b, a)
        t = min(max(float(np.subtract(q, a) @ d) / float(d @ d), 0.0), 1.0)
        foot = np.add(a, t * d)
        best = min(best, (math.dist(foot, q), cum[k] + t * math.dist(a, b)))
    return best[1]


def _plan(rules, walked_m_given=True):
    nodes = [f"N{i}" for i in range(len(LINE))]
    cum = _stations(LINE)
    node_m = np.maximum.accumulate([_on_walk(WALK, q) for q in LINE])
    w = Walked(px=np.asarray(WALK, float), length_m=_stations(WALK)[-1], node_m=node_m,
               node_px=np.asarray(LINE, float))
    end = len(LINE) - 1

    def walked_turn(a, b, away, chord=None):
        return heading_change(w, 1.0, float(node_m[a]), float(node_m[b]), away, SETTLE,
                              0.0, float(node_m[end]), after_chord_m=chord)

    out, dropped = plan_instructions(
        nodes, cum, np.round(_angles(LINE), 2), 0, end, {}, [GAP] * len(LINE),
        rules.turning_threshold_deg, lambda a: rules.band_for(a).merge, walked_turn,
        (lambda i: float(node_m[i])) if walked_m_given else None, settle_m=SETTLE)
    return out, dropped, node_m, cum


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
