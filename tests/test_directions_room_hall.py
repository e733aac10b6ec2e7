"""A small hall that perception reads as a ROOM, walked through (issue 11, the ``suite`` case;
docs/angles.md, "A room passed through").

The generated ``suite`` layout (``perception.synth``, docs/synth.md) has a front door off the
corridor into a small hall (1.2-1.8 m wide) with rooms off it. Where the hall runs ALONG the
corridor the walker turns through the front door and turns again inside the hall, to walk
along it (the truth: two turns, "turn left through the door and go 1 m, turn left and go
3 m, the target is the 1st door on your right"). Perception reads some such halls as a room
(a room node with a star of doorway edges); the route then passes through that room. It was
walked from door to door (the room's centre put on the line between its doors), so the
walk crossed the hall diagonally: the turn inside vanished, or was summed with the door's
into one "hard left", and the door in the hall's end wall was told as a side door.

Each case: a generated plan (seeds the benchmark does not use), perceived as the benchmark
does (``perception.pipeline.perceive_array``), answered by the rule engine, checked against
the generator's truth (its route with the fewest turns within 1.3x the shortest,
``bench.directions_truth.optimal``): the number of turn steps, each turn's band word, the
target door's side and ordinal. The halls are found from the truth (an ``along`` hall,
``bench.directions_suite.hall_kind``) and perception (the space at the hall's centre line
is a room); a seed whose hall is not read so is skipped (the case is then not this one).
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from bench.directions_suite import _hall_kinds, hall_kind
from bench.directions_truth import answer_all, optimal
from kbs.rulebase import load_rules

RULES = load_rules()

# (seed, target room) of routes into an along hall read as a room, seeds 1..14 (the
# benchmark's are 101 on). The xfail ones tell the target door's side wrongly for a reason
# outside the walk through the room: the door-ahead rule (kbs.doors.door_ahead, from
# kbs.doors.doors_along_path) judges the last leg from the room node's own position (the
# hall's label point, on the centre line's node chain), not from where the walk turns
# inside the hall (kbs.route_walk.room_crossing_px).
AHEAD = "door ahead judged from the room node's own position (kbs.doors.door_ahead)"
CASES = [
    (2, "A1", None), (2, "A2", AHEAD), (3, "C1", None), (3, "C2", None),
    (6, "C1", AHEAD), (6, "C2", None), (7, "C1", None), (7, "C2", AHEAD),
    (8, "A1", AHEAD), (8, "A2", None), (10, "A1", AHEAD), (10, "A2", AHEAD),
    (10, "A3", None), (11, "A1", None), (11, "A2", None), (12, "A1", AHEAD),
    (12, "A2", AHEAD),
]


@lru_cache(maxsize=4)
def _plan(seed: int):
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate("suite", seed=seed)
    tr = plan.truth
    m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="test")
    return m, tr


def _word(angle: float) -> str:
    b = RULES.band_for(abs(angle))
    return b.left if angle < 0 else b.right


def _answer(seed: int, room: str):
    """The engine's answer into ``room`` and the truth's route, or a skip when the hall
    is not an along hall read as a room on this seed."""
    m, tr = _plan(seed)
    route = next(r for r in tr["routes"] if r["to"] == room)
    front = {d["id"]: d for d in tr["doors"] if d.get("into")}
    fd = front[route["doors_through"][-1]]
    if hall_kind(tr, fd) != "along" or _hall_kinds(m, tr)[fd["into"]] != "room":
        pytest.skip("the hall is not an along hall read as a room on this seed")
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    assert room in rooms, f"room {room} not perceived"
    ent = next(e.node for e in m.entrances.values())
    (ans,) = answer_all(m, [(ent, rooms[room])], RULES)
    assert ans is not None
    want = optimal(route)
    what = f"s{seed} {room}: truth {want['turn_angles_deg']} {want['side']} " \
           f"{want['ordinal_from_turn']}; {' | '.join(s.text for s in ans.steps)}"
    return ans, want, what


@pytest.mark.parametrize("seed,room", [(s, r) for s, r, _ in CASES],
                         ids=[f"s{s} {r}" for s, r, _ in CASES])
def test_the_turn_through_the_door_and_the_turn_inside_the_hall_are_two(seed, room):
    ans, want, what = _answer(seed, room)
    turns = [s for s in ans.steps if s.kind == "turn"]
    # the door's turn and the turn inside the hall: two steps (one where the target's door
    # is straight on from the front door), each its band's word, counted in turns
    assert len(turns) == want["turns"] == ans.turns, what
    assert [s.direction for s in turns] == [_word(a) for a in want["turn_angles_deg"]], what
    # the first is the turn through the front door, a step of its own
    assert turns[0].door is not None, what


@pytest.mark.parametrize(
    "seed,room",
    [pytest.param(s, r, marks=pytest.mark.xfail(reason=why, strict=False)) if why
     else pytest.param(s, r) for s, r, why in CASES],
    ids=[f"s{s} {r}" for s, r, _ in CASES])
def test_the_target_door_is_told_from_the_walk_along_the_hall(seed, room):
    ans, want, what = _answer(seed, room)
    td = ans.target_door
    assert td is not None and (td.side, td.ordinal) == (want["side"],
                                                         want["ordinal_from_turn"]), what
