"""A heading held between two turns is measured to where the second turn begins (issue 11,
docs/angles.md "A heading held between two turns"): a right turn (+60, +36 0.6 m on), a
-6 degree wiggle 1.95 m on (a junction's node, off the corridor's line), and a left turn
1.7 m after it. The wiggle began the second group, and the heading held from where the
first settled to the wiggle (1.95 m) was under settle_m (2 m), so the two groups were
joined again and their bends cancelled: no step at all where the walker turns right, walks
3.6 m and turns left (willow room AR -> AE: "turn normal right and go 7 m" for a right and
a left 3.5 m apart, the left untold)."""

from __future__ import annotations

import math

from helpers_polyline import plan_on_walk
from kbs.rulebase import load_rules


def _line(legs):
    """A polyline (metres, y down: heading 0 east, a right turn positive) from (0, 0) of
    ``legs``: (turn in degrees at the leg's start, its length)."""
    pts, h = [(0.0, 0.0)], 0.0
    for turn, d in legs:
        h += turn
        x, y = pts[-1]
        pts.append((x + d * math.cos(math.radians(h)), y + d * math.sin(math.radians(h))))
    return pts


def test_a_right_and_a_left_with_a_wiggle_between_are_two_turns():
    rules = load_rules()
    line = _line([(0, 10.0), (60, 0.6), (36, 1.95), (-6, 1.7), (-89, 0.5), (0, 8.0)])
    out, dropped, *_ = plan_on_walk(rules, line, line, gap_m=2.5, settle_m=2.0)
    turns = [i for i in out if i.kind == "turn"]
    assert [round(i.angle_deg) for i in turns] == [96, -95], (out, dropped)
    assert [rules.band_for(i.angle_deg).name for i in turns] == ["normal", "normal"]


def test_a_wiggle_within_a_corner_is_still_one_turn():
    """The control: the same bends with the left only 1 m after the wiggle (a jog the
    heading does not hold through) stay one group, as before."""
    rules = load_rules()
    line = _line([(0, 10.0), (60, 0.6), (36, 0.5), (-6, 0.5), (-89, 0.5), (0, 8.0)])
    out, dropped, *_ = plan_on_walk(rules, line, line, gap_m=2.5, settle_m=2.0)
    assert not [i for i in out if i.kind == "turn"], (out, dropped)
