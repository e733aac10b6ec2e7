"""A junction at the corner folded into the leave turn is no "continue" step (issue 11: the
direction word of every corner right, summary turnings = turn steps; docs/angles.md "A
junction at the leave turn's corner"; audit 3 F7).

lab_a_scan room K -> J: K's door opens onto a corridor 1.65 m from its end, where it meets
a corridor running north and south. Out of the door the walker turns right (west) and at
once right again (north): within ``settle_m`` (2 m) one corner, the leave turn
(``kbs.route_walk._leave_window``, rule 2), "leave unnamed room K, turn hard right". The
junction at the corridor's end, whose bend was folded into that turn, was still a decision
point passed "straight" (its bend left at 0) and told "continue straight past the junction
and go 13 m" at the very place of the hard right.

Generated box plan (tests/helpers_boxes.gapped_model, the real perception stages on a drawn
free space; 0.05 m/px, pixels ``(col, row)``): corridor B runs north-south (cols 20-56,
19 m), corridor A east from B's middle (rows 200-236); room K north of A, its door in A's
north wall, its centre ``DOOR_OFF_M`` east of B's centre line; room T east of B near its
north end, its door in B's east wall. The truth: out of K's door the walker faces south,
turns right into A and right again into B (north): +180 in all, one corner when the door is
within ``settle_m`` of B's line, two turns of +90 when it is farther; B then runs straight
to T's door on the right.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from helpers_suite import band_word
from kbs.rulebase import load_rules

RULES = load_rules()
M = 0.05           # metres per pixel
ROBOT_M = 0.25
B_LINE = 38.0      # px: corridor B's centre column


@lru_cache(maxsize=4)
def _plan(door_off_m: float):
    """K's door centred ``door_off_m`` metres east of B's centre line. Returns ``(model,
    answer)``."""
    from helpers_boxes import box_canvas, gapped_model
    from kbs.engine import infer_routes

    c0 = int(round(B_LINE + door_off_m / M)) - 9
    free, lab, box = box_canvas((420, 420))
    box(20, 56, 20, 400, 1)          # corridor B, north-south, 1.8 m wide
    box(56, 400, 200, 236, 1)        # corridor A, east from B's middle
    box(60, 140, 120, 196, 3)        # room K, north of A
    box(60, 140, 20, 90, 4)          # room T, east of B's north end
    gaps = [(c0, c0 + 18, 196, 200, 3), (56, 60, 40, 58, 4)]
    m, top, _, _ = gapped_model(
        free, lab, gaps, {0: (1, 3), 1: (1, 4)}, {3: "K", 4: "T"},
        {1: ("corridor", (38.0, 300.0))}, (38.0, 396.0), name="leave corner",
        m_per_px=M, robot_m=ROBOT_M)
    (ans,) = infer_routes(m, [(top.room_nodes[3], top.room_nodes[4])], RULES)
    return m, ans


def _what(ans) -> str:
    return " | ".join(f"{s.text} [{s.angle_deg}]" for s in ans.steps)


@pytest.mark.parametrize("door_off_m", [1.4, 1.65])
def test_a_junction_at_the_folded_corner_is_no_continue(door_off_m):
    assert door_off_m < RULES.decision("settle_m")       # one corner by rule 2
    _, ans = _plan(door_off_m)
    what = _what(ans)
    start = ans.steps[0]
    # out of K's door: right, right, one corner (+180 in all): "turn hard right"
    assert start.direction == "start" and band_word(RULES, start.angle_deg) == \
        band_word(RULES, 180.0), what
    # the corner's junction is said by that turn: no "continue straight" step after it
    assert all(s.direction != "continue" for s in ans.steps), what
    # B runs straight to T's door: the start walks all the way, then the arrival
    assert len(ans.steps) == 2 and ans.turns == 0, what
    assert ans.steps[-1].direction == "arrive", what


def test_a_door_farther_from_the_corner_keeps_two_turns():
    # 2.05 m: the corner is a turn of its own, at the junction (as before)
    _, ans = _plan(2.05)
    what = _what(ans)
    assert band_word(RULES, ans.steps[0].angle_deg) == band_word(RULES, 90.0), what
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert len(turns) == 1 == ans.turns and turns[0].direction == band_word(RULES, 90.0), what
