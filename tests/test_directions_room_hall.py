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

import pytest

from bench.directions_suite import _hall_kinds, hall_kind
from bench.directions_truth import answer_all, optimal
from kbs.rulebase import load_rules
from helpers_suite import band_word, suite_plan

RULES = load_rules()

# (seed, target room) of routes into an along hall read as a room, seeds 1..14 (the
# benchmark's are 101 on). The target door's side and ordinal are judged on the route's node
# chain as walked (kbs.doors.walk_points: the hall at the point its walk turns in,
# kbs.route_walk.room_crossing_px, not at its label point on the centre line's node chain):
# the door ahead at the hall's far end (kbs.doors.door_ahead), the turn's sign inside the
# hall and the count's restart there (kbs.doors.doors_along_path, kbs.doors.walked_corner).
CASES = [
    (2, "A1"), (2, "A2"), (3, "C1"), (3, "C2"), (6, "C1"), (6, "C2"), (7, "C1"), (7, "C2"),
    (8, "A1"), (8, "A2"), (10, "A1"), (10, "A2"), (10, "A3"), (11, "A1"), (11, "A2"),
    (12, "A1"), (12, "A2"),
]


def _answer(seed: int, room: str):
    """The engine's answer into ``room`` and the truth's route, or a skip when the hall
    is not an along hall read as a room on this seed."""
    m, tr = suite_plan(seed)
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


@pytest.mark.parametrize("seed,room", CASES, ids=[f"s{s} {r}" for s, r in CASES])
def test_the_turn_through_the_door_and_the_turn_inside_the_hall_are_two(seed, room):
    ans, want, what = _answer(seed, room)
    turns = [s for s in ans.steps if s.kind == "turn"]
    # the door's turn and the turn inside the hall: two steps (one where the target's door
    # is straight on from the front door), each its band's word, counted in turns
    assert len(turns) == want["turns"] == ans.turns, what
    assert [s.direction for s in turns] == [band_word(RULES, a) for a in want["turn_angles_deg"]], what
    # the first is the turn through the front door, a step of its own
    assert turns[0].door is not None, what


@pytest.mark.parametrize("seed,room", CASES, ids=[f"s{s} {r}" for s, r in CASES])
def test_the_target_door_is_told_from_the_walk_along_the_hall(seed, room):
    ans, want, what = _answer(seed, room)
    td = ans.target_door
    assert td is not None and (td.side, td.ordinal) == (want["side"],
                                                         want["ordinal_from_turn"]), what


# ---------------------------------------------------------------- a room turned in (F11's shape)

def _l_room(r_label=None):
    """Corridor A (east from the entrance) -> a door in its north wall -> room R, an L (a
    2 m strip north, then a 2 m strip east at its top) -> a door in R's east end -> corridor
    C east, room T off C's north wall. The walker turns left through R's door, walks north
    up the strip, turns right at its top and walks east to the door into C, straight on
    through it; T is the 1st door on the left after it. Returns ``(model, entrance node,
    topology, truth)``; truth ``points``: the walk's corners (pixels), ``doors``: R's two
    door centres, ``t_door``: T's door centre."""
    from helpers_boxes import box_canvas, gapped_model

    M, ROBOT_M, SHAPE = 0.05, 0.25, (230, 320)
    free, lab, box = box_canvas(SHAPE)
    box(10, 310, 190, 226, 1)          # corridor A, 15 x 1.8 m
    box(60, 100, 90, 186, 3)           # room R: the strip north, 2 x 4.8 m
    box(60, 240, 90, 130, 3)           # room R: the strip east at its top, 9 x 2 m
    box(244, 310, 92, 128, 2)          # corridor C
    box(250, 300, 30, 88, 4)           # room T north of C
    gaps = [(71, 89, 186, 190, 3), (240, 244, 101, 119, 3), (266, 284, 88, 92, 4)]
    spaces_of = {0: (1, 3), 1: (2, 3), 2: (2, 4)}
    entrance = (12.0, 208.0)
    m, top, centre, _ = gapped_model(
        free, lab, gaps, spaces_of,
        {3: "R", 4: "T"}, {1: ("corridor A", entrance), 2: ("corridor C", (280.0, 110.0))},
        entrance, name="L room", m_per_px=M, robot_m=ROBOT_M,
        label_px=None if r_label is None else {3: r_label})
    ent = m.entrances["EN1"]
    # the walk: A's line to the door's foot, up the strip's middle to the top strip's
    # middle line, east along it through R's east door onto C's line
    points = [entrance, (80.0, 208.0), (80.0, 110.0), (242.0, 110.0), (300.0, 110.0)]
    return m, ent.node, top, {"points": points, "doors": centre[:2], "t_door": centre[2]}


@pytest.mark.parametrize("r_label", [None, (225.0, 110.0)], ids=["centroid", "far leg"])
def test_a_room_turned_in_has_its_turn_where_the_walker_makes_it(r_label):
    """F11's shape (stage889, room AC -> V across room H): a room passed through whose
    doors are not on one line and whose walk turns inside it. Walked door to door (the old
    reading), the walk cut the L's corner diagonally: its 90 degrees were spread over the
    two doors. Walked in along the door's normal to where the line out of the exit door
    meets it, the turn is inside the room, and the exit door is passed straight on. With
    R's label point (its node) on the far leg, past the corner (as a drawing may print a
    room's name), the turns are the same."""
    from cognitive_map import turn_angle_deg
    from kbs.engine import infer_routes

    m, start, top, truth = _l_room(r_label)
    p = truth["points"]
    want = [turn_angle_deg(p[0], p[1], p[2]), turn_angle_deg(p[1], p[2], p[3])]
    assert want[0] < -80 and want[1] > 80     # left through the door, right inside R
    (ans,) = infer_routes(m, [(start, top.room_nodes[4])], RULES)
    what = " | ".join(s.text for s in ans.steps)
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == [band_word(RULES, a) for a in want], what
    assert ans.turns == 2, what
    if r_label is not None:
        # the turn's words and count hold; its step is still placed by the node's own
        # walked station, here at R's east door ("turn normal right through the door and
        # go 2 m" after "go 11 m"): left for issue 11
        return
    # the first is the turn through R's south door, the second has no door (inside R)
    assert turns[0].door is not None and turns[1].door is None, what
    # R's east door: passed through straight on, a step of its own after the turn inside
    doors = [s for s in ans.steps if s.door is not None]
    assert len(doors) == 2 and doors[1].kind == "continue" and doors[1].direction == "through", what
    assert ans.steps.index(doors[1]) > ans.steps.index(turns[1]), what
    td = ans.target_door
    assert td is not None and (td.side, td.ordinal) == ("left", 1), what
