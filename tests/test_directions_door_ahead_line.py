"""The door ahead after a door passed through a corner's width before it (issue 11, the
``suite`` case; docs/angles.md, "The door ahead").

A suite's hall runs along the corridor and is read as a corridor space; a room's door in the
hall's far wall faces the suite's front door across the hall (1.2-1.8 m). The walker turns
through the front door and walks straight into the room's door: the door ahead. The walker's
line to the door's node is taken from the route 2 ``ahead_back_m`` back, and that point lay
round the corner at the front door, on the corridor: the line ran diagonally and put the
door 0.51 m off it (``ahead_offset_m`` 0.5), "the 1st door on your left". The line now starts
no farther back than the last corner (``kbs.doors._line_start``).

Each case: a generated plan (seeds the benchmark does not use), perceived as the benchmark
does, answered by the rule engine, checked against the generator's truth
(``bench.directions_truth.optimal``): the target door ahead, ordinal 1, and the number and
band words of the turns.
"""

from __future__ import annotations

import pytest

from bench.directions_suite import _hall_kinds, hall_kind
from bench.directions_truth import answer_all, optimal
from kbs.rulebase import load_rules
from helpers_suite import band_word, suite_plan

RULES = load_rules()


# (seed, room): the front door and the room's door face each other across an along hall read
# as a corridor; both were told as a side door before (left at 15, right at 32)
@pytest.mark.parametrize("seed,room", [(15, "C1"), (32, "C1")])
def test_the_door_facing_the_front_door_across_the_hall_is_the_door_ahead(seed, room):
    m, tr = suite_plan(seed)
    route = next(r for r in tr["routes"] if r["to"] == room)
    front = {d["id"]: d for d in tr["doors"] if d.get("into")}
    fd = front[route["doors_through"][-1]]
    assert hall_kind(tr, fd) == "along" and _hall_kinds(m, tr)[fd["into"]] == "corridor"
    want = optimal(route)
    assert want["side"] == "ahead" and want["ordinal_from_turn"] == 1
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    ent = next(e.node for e in m.entrances.values())
    (ans,) = answer_all(m, [(ent, rooms[room])], RULES)
    what = " | ".join(s.text for s in ans.steps)
    td = ans.target_door
    assert (td.side, td.ordinal) == ("ahead", 1), what
    assert "door ahead" in ans.steps[-1].text, what
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == [band_word(RULES, a) for a in want["turn_angles_deg"]], what
    assert ans.to_json()["target_door"]["side"] == "ahead", what
