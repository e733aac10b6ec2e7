"""Two turns the walk puts within half a metre are one turn even with a door (or a
junction) passed straight on between them (issue 11, audit 3 F3: willow room AY -> room
Z, "Turn normal right and go 0 m", then "Turn light right through the door and go 3 m",
for one right turn at the door between two rooms passed through; docs/angles.md "No 0 m
steps" rule 4).

Hand-made instructions as :func:`kbs.directions.plan_instructions` gives them for the
case (route positions, metres walked): the walk crosses room A turning right by 97 degrees
at its crossing (position 2, 20.00 m walked), passes door D1 into room B at the same
station (position 3, a zero-angle "continue": the room crossing puts the turn point at the
door) and turns right again by 29 degrees crossing room B (position 4, 0.47 m on), then
walks 3 m to the target's door. The truth: one right turn, 126 degrees, through the door."""

from __future__ import annotations

import pytest

from kbs.directions import (SHORT_WALK_M, Direction, Instruction, compose_steps,
                            fold_close_turns)
from kbs.rulebase import load_rules

RULES = load_rules()

NODES = ["S", "C", "RA", "D1", "RB", "T"]
AT_M = [0.0, 8.0, 20.0, 20.0, 20.47, 23.47]     # walked metres to each position


def _turn(i, a, decision=""):
    return Instruction(index=i, node=NODES[i], angle_deg=a, kind="turn",
                       bends=((NODES[i], a),), decision=decision)


def _through(i, decision="door"):
    return Instruction(index=i, node=NODES[i], angle_deg=0.0, kind="continue", bends=(),
                       decision=decision)


def _fold(instr):
    return fold_close_turns(instr, [], lambda i: AT_M[i], RULES.turning_threshold_deg,
                            lambda a: RULES.band_for(a).merge, end=len(NODES) - 1)


def _word(a):
    b = RULES.band_for(abs(a))
    return b.right if a > 0 else b.left


def _steps(instr):
    dirs = [Direction(x.index, x.node, _word(x.angle_deg), x.angle_deg,
                      RULES.band_for(abs(x.angle_deg)).merge, kind=x.kind,
                      decision=x.decision, door="D1" if x.decision == "door" else "")
            for x in instr]
    return compose_steps(NODES, AT_M, len(NODES) - 1, dirs, RULES, "room S")


def test_the_case_as_built():
    assert AT_M[4] - AT_M[2] < SHORT_WALK_M and AT_M[3] == AT_M[2]
    assert _word(97.0) == "normal right" and _word(29.0) == "light right"


def test_a_door_between_two_close_turns_is_one_turn_through_it():
    out, dropped = _fold([_turn(2, 96.68), _through(3), _turn(4, 29.26)])
    assert [(x.index, x.kind, x.decision) for x in out] == [(3, "turn", "door")], out
    assert out[0].angle_deg == pytest.approx(125.94) and not dropped
    steps = _steps(out)
    assert [s.text for s in steps] == ["Start at room S and go 20 m",
                                       "Turn normal right through the door and go 3 m"]
    assert steps[1].kind == "turn" and steps[1].door == "D1"
    assert not any(s.distance_m < SHORT_WALK_M for s in steps)


def test_a_junction_between_two_close_turns_is_one_turn_there():
    out, _ = _fold([_turn(2, 96.68), _through(3, "junction"), _turn(4, 29.26)])
    assert [(x.index, x.kind) for x in out] == [(2, "turn")], out
    assert out[0].angle_deg == pytest.approx(125.94)


def test_two_doors_within_half_a_metre_keep_their_places():
    # the second turn at a door of its own: the door between stays a step of its own
    instr = [_turn(2, 96.68), _through(3), _turn(4, 29.26, "door")]
    out, _ = _fold(instr)
    assert [(x.index, x.kind) for x in out] == [(2, "turn"), (3, "continue"), (4, "turn")]


def test_turns_farther_apart_than_half_a_metre_stay_two():
    at = list(AT_M)
    at[4] = 21.0
    out, _ = fold_close_turns([_turn(2, 96.68), _through(3), _turn(4, 29.26)], [],
                              lambda i: at[i], RULES.turning_threshold_deg,
                              lambda a: RULES.band_for(a).merge, end=len(NODES) - 1)
    assert [(x.index, x.kind) for x in out] == [(2, "turn"), (3, "continue"), (4, "turn")]
