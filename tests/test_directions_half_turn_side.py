"""A turn near a half turn keeps the side its bends sum to (issue 11: the direction word of
every corner right; docs/angles.md, "Near a half turn the bends' sum keeps the side").

A group's angle is its legs' angle (``kbs.walked.legs_turn``, the ``leg_turn`` of
:func:`kbs.directions.plan_instructions`): it refines the summed bends by what the corner's
rounding hides. Within 30 degrees of a half turn the legs' angle wraps past 180 and can read
the other side: floor302 room AW -> AL, a room crossed diagonally (+83) and the door into the
corridor (+92) were one +175 group whose legs read -177, "turn hard left through the door"
where the walker turns right. There the bends' sum keeps the side; under it the legs may
still turn a group's side (a centre line's spur to a door and back summing -109 whose legs,
+148, are the walker's right turn).

Hand-made centre lines in metres (x east, y south, as pixels), the legs' angle given.
"""

from __future__ import annotations

import math

import pytest

from helpers_polyline import stations, turn_angles
from kbs.directions import plan_instructions
from kbs.rulebase import load_rules

RULES = load_rules()


def _told(pts, legs_deg):
    """The turn steps of a walk along ``pts`` whose one group of bends has legs at
    ``legs_deg`` (the leg_turn callback's answer), no walked path."""
    nodes = [f"N{i}" for i in range(len(pts))]
    out, _ = plan_instructions(nodes, stations(pts), turn_angles(pts), 0, len(pts) - 1, {},
                               [2.0] * len(pts), RULES.turning_threshold_deg,
                               lambda a: RULES.band_for(a).merge,
                               leg_turn=lambda first, last, net, lo, hi: legs_deg)
    return [x for x in out if x.kind == "turn"]


def _word(angle: float) -> str:
    b = RULES.band_for(abs(angle))
    return b.left if angle < 0 else b.right


def _line(heading_deg: float, bends, lengths):
    """A polyline from (0, 0) heading ``heading_deg`` (atan2 of (dx, dy), y south: +90 is
    south), turning by each of ``bends`` (degrees, positive right) after each of
    ``lengths`` (metres) but the last."""
    pts, th = [(0.0, 0.0)], math.radians(heading_deg)
    for k, length in enumerate(lengths):
        x, y = pts[-1]
        pts.append((x + length * math.cos(th), y + length * math.sin(th)))
        if k < len(bends):
            th += math.radians(bends[k])
    return pts


# west 10 m, right (+83) into a room crossed, 1.2 m on right again (+92) through its door
# and east 10 m: the bends sum to +175
U_RIGHT = _line(180.0, [83.0, 92.0], [10.0, 1.2, 10.0])


def test_the_case_is_a_near_half_turn_to_the_right():
    a = turn_angles(U_RIGHT)
    assert all(x > 0 for x in a) and 170.0 < sum(a) < 180.0


@pytest.mark.parametrize("legs", [-177.2, -172.0, 178.0])
def test_legs_wrapping_past_a_half_turn_keep_the_bends_side(legs):
    (turn,) = _told(U_RIGHT, legs)
    assert turn.angle_deg > 0 and _word(turn.angle_deg) == RULES.band_for(abs(legs)).right, turn
    assert abs(turn.angle_deg) == pytest.approx(abs(legs), abs=0.01)


def test_under_a_near_half_turn_the_legs_may_turn_the_side():
    # a spur to a door and back: -60 then -49 (summed -109), its legs +148
    pts = _line(-90.0, [-60.0, -49.0], [10.0, 1.2, 10.0])
    assert sum(turn_angles(pts)) < -100.0
    (turn,) = _told(pts, 148.0)
    assert turn.angle_deg == pytest.approx(148.0) and _word(turn.angle_deg) == "hard right", turn
