"""Bends of a wide hall's centre line (issue 11, audit F9/F12): a group of bends is one corner
only within the decision distance of its FIRST bend (not chained bend to bend over many
metres), and a bend against the group's turn after its heading held for more than settle_m
is a turn of its own when the walker makes it. A weave the walker walks straight through
stays no step.

The geometry is built here in metres (x east, y south, so a positive angle is a right turn),
on a hall whose clearance is 3 m (a 6 m wide hall: decision distance 6 m); the walked path is
given as a polyline too, and the walked heading change is measured on it, so the truth is
the drawn geometry: a staircase the walker must walk (islands force it) and a weave round
pillars the walker walks straight past.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kbs.directions import plan_instructions
from kbs.rulebase import load_rules

SETTLE = 2.0
HALL_GAP = 6.0     # merge_widths (1) x 2 x clearance (3 m)


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def _angles(pts):
    """Signed heading change (degrees, right positive, y south) at each inner point."""
    out = []
    for a, b, c in zip(pts, pts[1:], pts[2:]):
        d1, d2 = np.subtract(b, a), np.subtract(c, b)
        out.append(math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2))))
    return out


def _stations(pts):
    return [0.0] + np.cumsum([math.dist(a, b) for a, b in zip(pts, pts[1:])]).tolist()


def _heading_at(pts, s):
    """Heading (radians) of polyline ``pts`` at station ``s`` metres (clamped)."""
    st = _stations(pts)
    s = min(max(s, 0.0), st[-1] - 1e-9)
    k = max(j for j in range(len(pts) - 1) if st[j] <= s)
    d = np.subtract(pts[k + 1], pts[k])
    return math.atan2(d[1], d[0])


def _walked_turn(walked, cum):
    """``walked_turn(first, last, away)`` of plan_instructions on a walked polyline whose
    stations are the centre line's (the walker walks the same distances): the change of
    heading between ``away`` + half a settle distance before the group and as far after."""
    def turn(first, last, away, chord=None):
        # (``chord``: the chord after ends at the walk's next corner; this polyline
        # heading model takes a point heading either side, whatever its length)
        h0 = _heading_at(walked, cum[first] - away - SETTLE / 2)
        h1 = _heading_at(walked, cum[last] + away + SETTLE / 2)
        return math.degrees((h1 - h0 + math.pi) % (2 * math.pi) - math.pi)
    return turn


def _plan(pts, walked, rules, decisions=None):
    """The steps plan_instructions gives for centre line ``pts`` (metres) walked as
    ``walked``: [(kind, word, angle)]."""
    ang = np.round(_angles(pts), 2)
    cum = _stations(pts)
    nodes = [f"N{i}" for i in range(len(pts))]
    out, dropped = plan_instructions(
        nodes, cum, ang, 0, len(pts) - 1, decisions or {}, [HALL_GAP] * len(pts),
        rules.turning_threshold_deg, lambda a: rules.band_for(a).merge,
        _walked_turn(walked, cum), None, settle_m=SETTLE)
    def word(a):
        b = rules.band_for(a)
        return b.right if a > 0 else b.left

    return [(x.kind, word(x.angle_deg), x.angle_deg, x.node) for x in out], dropped


def _sides(steps):
    return ["right" if a > 0 else "left" for k, _, a, _ in steps if k == "turn"]


def test_a_staircase_through_a_hall_is_three_turns(rules):
    """North 10 m, right (east) 6 m, left (north) 3 m, right (east) 10 m: all three corners
    lie within 9 m, each within the hall's decision distance (6 m) of the next, so chained
    they summed to +90 (one "turn right" at the first, the 3 m north leg lost). Each heading
    holds longer than settle_m and the walker walks it (islands either side): three turns,
    right, left, right, each about 90 degrees, at the drawn corners."""
    pts = [(0, 0), (0, -10), (6, -10), (6, -13), (16, -13)]
    steps, _ = _plan(pts, pts, rules)
    turns = [s for s in steps if s[0] == "turn"]
    assert _sides(steps) == ["right", "left", "right"]
    assert [t[1] for t in turns] == ["normal right", "normal left", "normal right"]
    assert [t[3] for t in turns] == ["N1", "N2", "N3"]
    assert all(75 <= abs(t[2]) <= 105 for t in turns), turns


def test_bends_a_hall_width_apart_do_not_chain_into_one_straight(rules):
    """Willow BC -> U (F9): right, 5 m, left, 5 m, right, 5 m, left, 5 m, right, each
    within 6 m of the next; chained transitively they summed to +60 and the walker was
    told nothing for 20 m. Walked as drawn: five turns, alternating."""
    pts = [(0, 0), (0, -10), (5, -10), (5, -15), (10, -15), (10, -20), (20, -20)]
    steps, _ = _plan(pts, pts, rules)
    assert _sides(steps) == ["right", "left", "right", "left", "right"]


def test_a_weave_round_a_pillar_within_settle_m_is_no_step(rules):
    """East along the hall; the centre line swings 1 m north round a pillar and back, its
    bends 1.4 m apart (under settle_m): one group summing to 0, no step, the walker walks
    straight on (walked path straight)."""
    pts = [(0, 0), (10, 0), (11, -1), (12.4, -1), (13.4, 0), (25, 0)]
    walked = [(0, 0), (25, 0)]
    steps, dropped = _plan(pts, walked, rules)
    assert steps == []
    assert dropped and all(abs(d.angle_deg) < 1.0 for d in dropped)


def test_a_strand_hop_the_walker_walks_straight_past_is_no_step(rules):
    """The centre line hops 2.5 m sideways from one strand to the other between two rows of
    pillars (left, 2.5 m, right: the heading held longer than settle_m), but the walker walks
    straight on: the two bends are one group again (their sum 0), no step."""
    pts = [(0, 0), (10, 0), (10, -2.5), (25, -2.5)]
    walked = [(0, 0), (25, -2.5)]
    steps, _ = _plan(pts, walked, rules)
    assert steps == []


def test_a_junction_the_walker_passes_straight_is_a_continue_with_the_walked_angle(rules):
    """Warehouse N10 -> N25 (F12): the centre line bends +60 at a junction but the walked
    path runs straight: a "continue" whose angle is the walker's (under the turning
    threshold), never the centre line's normal-band angle."""
    pts = [(0, 0), (15, 0), (16, 1.7), (30, 1.7)]
    walked = [(0, 0), (30, 1.7)]
    steps, _ = _plan(pts, walked, rules, decisions={1: "junction"})
    assert [s[0] for s in steps] == ["continue"]
    assert abs(steps[0][2]) < rules.turning_threshold_deg
