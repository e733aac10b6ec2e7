"""The turn through a room's exit door is the walker's turn there (issue 11: the direction
word of every corner right; docs/angles.md "A room crossed is no part of its exit door's
turn"; audit 3 F9).

floor302 room AW -> AL: out of AW's door the walker is in room S37, crosses it diagonally to
its door in the far corner, walks the last metres north into that door and turns right
(north -> east, +100 walked) into the corridor. Rule 7 (the walked regrouping of
:func:`kbs.directions.plan_instructions`) joined the room's turn inside (+83) with the door's
(+92), as the walked path put the two 1.95 m apart, and told "turn hard right through the
door" (+179): a walker turns back.

Generated box plan (tests/helpers_boxes.gapped_model, the real perception stages on a drawn
free space; 0.05 m/px, pixels ``(col, row)``): corridor C runs east-west along the top; room
S below it, 6 m x 4.5-5.5 m, with a 1.2 m wide alcove in its north-west corner whose top is
S's door into C; room AW east of S, its door in S's east wall; room T off C's south wall 17
m east. The truth: through S's door the walker faces north (the alcove's axis, the door's
normal) and turns into C towards T, east: +90, "normal right".
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from helpers_suite import band_word
from kbs.rulebase import load_rules

RULES = load_rules()
M = 0.05           # metres per pixel
ROBOT_M = 0.25
ALCOVE_W = 24      # px: 1.2 m
EXIT = (26, 44, 56, 60)          # S's door into C: cols, rows (the alcove's top)
T_DOOR = (380, 398, 56, 60)      # T's door off C's south wall


@lru_cache(maxsize=4)
def _plan(body_top: int):
    """S's body from row ``body_top`` down to row 190 (its alcove above, rows 60 to
    ``body_top``). Returns ``(model, answer, S's node, S's exit door node)``."""
    from helpers_boxes import box_canvas, gapped_model
    from kbs.engine import infer_routes

    free, lab, box = box_canvas((220, 460))
    box(10, 450, 20, 56, 1)                      # corridor C, 22 x 1.8 m
    box(20, 140, body_top, 190, 3)               # room S
    box(20, 20 + ALCOVE_W, 60, body_top, 3)      # S's alcove, north to its door
    box(144, 240, 120, 190, 4)                   # room AW, east of S
    box(340, 440, 60, 120, 5)                    # room T, off C's south wall
    gaps = [(*EXIT, 3), (140, 144, 150, 168, 4), (*T_DOOR, 5)]
    m, top, _, _ = gapped_model(
        free, lab, gaps, {0: (1, 3), 1: (3, 4), 2: (1, 5)}, {3: "S", 4: "AW", 5: "T"},
        {1: ("corridor C", (200.0, 38.0))}, (12.0, 38.0), name="room exit", m_per_px=M,
        robot_m=ROBOT_M)
    (ans,) = infer_routes(m, [(top.room_nodes[4], top.room_nodes[5])], RULES)
    exit_c = np.array([(EXIT[0] + EXIT[1]) / 2.0, (EXIT[2] + EXIT[3]) / 2.0])
    door = min((d for d in m.doors.values() if "S3" in d.spaces and "S1" in d.spaces),
               key=lambda d: float(np.hypot(*(np.asarray(d.centre_px) - exit_c))))
    return m, ans, top.room_nodes[3], door


def _truth_at_exit() -> float:
    """The walker's turn through S's door (degrees, positive right, rows down): from the
    door's normal out of S (north, up the alcove) to C's way on to T's door (east)."""
    into = np.array([0.0, -1.0])
    on = np.array([1.0, 0.0])
    return float(np.degrees(np.arctan2(into[0] * on[1] - into[1] * on[0], into @ on)))


@pytest.mark.parametrize("body_top", [70, 80, 90], ids=["alcove 0.5 m", "alcove 1 m",
                                                        "alcove 1.5 m"])
def test_the_exit_door_says_the_walkers_turn_there(body_top):
    m, ans, room, door = _plan(body_top)
    what = " | ".join(f"{s.text} [{s.angle_deg}]" for s in ans.steps)
    assert room in ans.nodes, what                       # the walk crosses S
    truth = _truth_at_exit()
    assert truth == pytest.approx(90.0)
    at = [s for s in ans.steps if s.door == door.id]
    assert len(at) == 1, what
    step = at[0]
    # the door's step says the walker's turn there, not the room's and the door's summed
    assert step.kind == "turn" and step.direction == band_word(RULES, truth), what
    # no step sends the walker back the way they came: their heading changes by +180 in
    # all, spread over a room and a door, never at one place
    assert all(RULES.band_for(abs(s.angle_deg)).name != "hard" for s in ans.steps), what
    # the room's turn inside, where told, is the same way (right) and a step of its own
    inside = [s for s in ans.steps if s.node == room]
    assert all(s.angle_deg > 0 and s.door is None for s in inside), what
    # the summary counts the turn steps
    assert ans.turns == sum(1 for s in ans.steps if s.kind == "turn"), what
