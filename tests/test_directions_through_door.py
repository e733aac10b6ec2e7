"""A door passed through (issue 11, item 2: "an instruction is given at a decision point — a
junction, a door, a lift"; the contract in docs/angles.md, "A door passed through").

Two plans generated with their truth, run through perception's real stage functions
(:func:`perception.pipeline.centre_lines`, :func:`perception.topology.build_topology`) and
the rule engine (:func:`kbs.engine.infer_routes`):

* the small hall of ``tests/test_topology_small_hall.py`` (a 14 m corridor east from the
  entrance, a door in its north wall into a hall 4 x 1.4 m or 1.4 m square, rooms west,
  north and east off the hall, a control room south of the corridor). The walker walks
  east, turns left (north) through the hall's door, then in the hall turns left to the west
  room, right to the east room, or goes straight on to the north room. Expected: the hall's
  door is a step of its own ("turn normal left through the door"), never summed with the
  turn inside the hall; the target door is counted inside the hall (the corridor's south
  door, passed before the hall's, is never counted); ``turns`` = turn steps = the summary.
* corridors joined only through rooms with two doors (corridor -> room -> corridor), doors
  in line (the walker goes through both straight on) or in the room's south and north walls
  (a turn at each), with doors before the room on the first corridor (left when walking
  east) that must not be counted for a target on the second.

Expected words come from the plans' geometry (the truth's walk: corridor centre lines,
through the doors, straight across the hall or room) and the rule base's bands; sides from
:func:`cognitive_map.side_of` on the truth's points. Units: pixels ``(col, row)``, 0.05 m/px.
"""

from __future__ import annotations

import re

import pytest

from cognitive_map import side_of, turn_angle_deg
from kbs.engine import infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules
from helpers_boxes import box_canvas, gapped_model
from test_topology_small_hall import SHAPE, M, ROBOT_M, _door_node, hall_model

RULES = load_rules()


def _word(angle: float) -> str:
    b = RULES.band_for(abs(angle))
    return b.left if angle < 0 else b.right


def _turning(angle: float) -> bool:
    return abs(angle) >= RULES.turning_threshold_deg and not RULES.band_for(abs(angle)).merge


def _summary(ans) -> int:
    return int(re.search(r"(\d+) turnings?\.$", ans.text()).group(1))


def _one_count(ans) -> None:
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert ans.turns == len(turns) == ans.to_json()["turns"] == _summary(ans), ans.text()


def _door_id(model, centre) -> str:
    node = _door_node(model, centre)
    return next(d.id for d in model.doors.values() if d.node == node
                and abs(d.centre_px[0] - centre[0]) + abs(d.centre_px[1] - centre[1]) < 6)


@pytest.mark.parametrize("hall_w_m,hall_d_m", [(4.0, 1.4), (1.4, 1.4)],
                         ids=["hall 4 x 1.4 m", "hall 1.4 m square"])
def test_the_hall_door_is_a_step_and_the_count_starts_inside_the_hall(hall_w_m, hall_d_m):
    m, top, truth, ent = hall_model(hall_w_m, hall_d_m)
    names = ["west", "north", "east"]
    answers = infer_routes(m, [(ent.node, top.room_nodes[truth["rooms"][n][0]]) for n in names],
                           RULES)
    hx, hy = truth["hall_door"]
    row = truth["row"]
    foot = (hx, row)                        # the hall door's foot on the corridor's line
    inside = truth["hall"][1]               # the hall's centre
    hall_door = _door_id(m, truth["hall_door"])
    south = _door_id(m, truth["rooms"]["south"][2])
    # the turn through the hall's door: east along the corridor, then north into the hall
    at_door = turn_angle_deg(truth["entrance"], foot, inside)
    assert _turning(at_door) and at_door < 0
    for name, ans in zip(names, answers):
        k, _, dc = truth["rooms"][name]
        what = f"{hall_w_m} m hall, room {name}: {ans.text()}"
        _one_count(ans)
        steps = list(ans.steps)
        door_steps = [i for i, s in enumerate(steps) if s.door is not None]
        # exactly one door passed through, the hall's, and it is a step of its own
        assert [steps[i].door for i in door_steps] == [hall_door], what
        d = steps[door_steps[0]]
        assert d.kind == "turn" and d.direction == _word(at_door), what
        assert d.node == m.doors[hall_door].node, what
        assert "through the door" in d.text.lower(), what
        assert ans.to_json()["steps"][door_steps[0]]["door"] == hall_door
        # nothing before it but the start; the turn inside the hall is another step
        assert door_steps[0] == 1 and steps[0].kind == "walk", what
        after = [s for s in steps[door_steps[0] + 1:-1] if s.kind == "turn"]
        # the walker's way in the hall: from its centre to the room's door
        in_hall = turn_angle_deg(foot, inside, dc)
        td = ans.target_door
        assert td is not None and td.door == _door_id(m, dc), what
        if not _turning(in_hall):
            # straight on across the hall to the door in its far wall: the door ahead
            assert after == [] and (td.side, td.ordinal) == ("ahead", 1), what
        elif after:
            # turned left or right in the hall: the room's door is then in the wall ahead
            assert [s.direction for s in after] == [_word(in_hall)], what
            assert (td.side, td.ordinal) == ("ahead", 1), what
        else:
            # no turn told: only where the door is within the door-ahead distance of the
            # walker coming in (the square hall), beside them, the 1st on its side counted
            # from the hall's door (the corridor's south door, passed before it, is not)
            assert hall_d_m == hall_w_m, what
            assert (td.side, td.ordinal) == (side_of(foot, inside, dc), 1), what
        if hall_w_m > hall_d_m:
            # the 4 m hall: a turn in the hall wherever the room's door is not straight on
            assert len(after) == (1 if _turning(in_hall) else 0), what
        # why --door: the count starts at the door passed through
        why = explain_door(ans)
        assert f"door {hall_door}, passed through" in why, why
        assert south not in why.split("doors on the")[-1], why
    # the control: a room off the corridor before the hall passes no door through
    (ans,) = infer_routes(m, [(ent.node, top.room_nodes[truth["rooms"]["south"][0]])], RULES)
    assert all(s.door is None for s in ans.steps) and ans.turns == 0, ans.text()


# ----------------------------------------------------------------- corridors joined by rooms

def _rooms_between(turning: bool):
    """Two corridors joined only through a room with two doors, with their truth.

    ``turning`` False: corridor A (west, the entrance at its west end) ends at the room's
    west door, the room's east door opens onto corridor C, which runs on east: doors in
    line. True: corridor A runs east below the room, the room's south door opens onto it and
    its north door onto corridor C above, which runs east. Rooms off C's north wall (left
    walking east): U then T; a room P off A's north wall (left, before the room). Returns
    ``(model, entrance node, truth)``; truth: ``rooms`` {name: (label, label point, door
    centre)}, ``doors`` the room's two door centres in walking order, ``points`` the
    truth's walk to the room's first door, across it and on along C (pixels)."""
    free, lab, box = box_canvas(SHAPE)

    if not turning:
        box(10, 120, 100, 136, 1)          # corridor A, 5.5 x 1.8 m
        box(124, 184, 88, 148, 3)          # room R, 3 m square
        box(188, 310, 100, 136, 2)         # corridor C
        box(60, 110, 46, 96, 5)            # P north of A
        box(192, 236, 46, 96, 6)           # U north of C
        box(240, 290, 46, 96, 4)           # T north of C
        gaps = [(120, 124, 109, 127, 3), (184, 188, 109, 127, 3), (76, 94, 96, 100, 5),
                (205, 223, 96, 100, 6), (256, 274, 96, 100, 4)]
        spaces_of = {0: (1, 3), 1: (2, 3), 2: (1, 5), 3: (2, 6), 4: (2, 4)}
        entrance = (12.0, 117.5)
        a_row, c_row = 117.5, 117.5
    else:
        box(10, 300, 160, 196, 1)          # corridor A, 14.5 x 1.8 m
        box(120, 180, 96, 156, 3)          # room R above it
        box(60, 300, 56, 92, 2)            # corridor C above the room
        box(40, 90, 100, 156, 5)           # P north of A, before the room
        box(160, 210, 2, 52, 6)            # U north of C
        box(220, 270, 2, 52, 4)            # T north of C
        gaps = [(141, 159, 156, 160, 3), (141, 159, 92, 96, 3), (56, 74, 156, 160, 5),
                (176, 194, 52, 56, 6), (236, 254, 52, 56, 4)]
        spaces_of = {0: (1, 3), 1: (2, 3), 2: (1, 5), 3: (2, 6), 4: (2, 4)}
        entrance = (12.0, 177.5)
        a_row, c_row = 177.5, 73.5
    names = {3: "R", 4: "T", 5: "P", 6: "U"}
    m, top, centre, label_pt = gapped_model(
        free, lab, gaps, spaces_of, names,
        {1: ("corridor A", entrance), 2: ("corridor C", (250.0, c_row))}, entrance,
        name="rooms between", m_per_px=M, robot_m=ROBOT_M)
    ent = m.entrances["EN1"]
    a, b = centre[0], centre[1]
    # the truth's walk: along A's line to the first door's foot, across the room door to
    # door, and from the second door's foot on C's line east
    points = [entrance, (a[0], a_row), (b[0], c_row), (b[0] + 40.0, c_row)] if turning else \
        [entrance, a, b, (b[0] + 40.0, c_row)]
    truth = {"rooms": {names[k]: (k, label_pt[k], centre[i]) for i, (_, _, _, _, k)
                       in enumerate(gaps) if k != 3},
             "doors": (a, b), "points": points}
    return m, ent.node, top, truth


@pytest.mark.parametrize("turning", [False, True], ids=["doors in line", "a turn at each door"])
def test_a_room_with_two_doors_is_passed_through_door_by_door(turning):
    m, start, top, truth = _rooms_between(turning)
    p = truth["points"]
    # the truth's turns at the room's two doors
    angles = [turn_angle_deg(p[0], p[1], p[2]), turn_angle_deg(p[1], p[2], p[3])]
    first, second = (_door_id(m, c) for c in truth["doors"])
    targets = ["U", "T"]
    answers = infer_routes(m, [(start, top.room_nodes[truth["rooms"][n][0]]) for n in targets],
                           RULES)
    for name, ans in zip(targets, answers):
        what = f"room {name} ({'turning' if turning else 'in line'}): {ans.text()}"
        _one_count(ans)
        steps = list(ans.steps)
        # one step at each door passed through, in walking order, nothing between them
        door_steps = [s for s in steps if s.door is not None]
        assert [s.door for s in door_steps] == [first, second], what
        assert steps[1:3] == door_steps, what
        for s, a in zip(door_steps, angles):
            if _turning(a):
                assert s.kind == "turn" and s.direction == _word(a), what
            else:
                assert s.kind == "continue" and s.direction == "through", what
                assert s.text.lower().startswith("go through the door"), what
        assert ans.turns == sum(_turning(a) for a in angles), what
        # counted on corridor C after the second door: P's door on A (on the left too,
        # before the room) and the room's own doors are not; U is the 1st on the left,
        # T the 2nd, of the 2 on C's left
        dc = truth["rooms"][name][2]
        td = ans.target_door
        side = side_of(p[2], p[3], dc)
        on_c = sorted(c[0] for n, (_, _, c) in truth["rooms"].items()
                      if n != "P" and side_of(p[2], p[3], c) == side and c[0] > p[2][0])
        assert (td.side, td.ordinal, td.of) == (side, on_c.index(dc[0]) + 1, len(on_c)), what
        why = explain_door(ans)
        assert f"door {second}, passed through" in why, why


def test_the_door_passed_through_is_kept_by_the_knowledge_base(tmp_path):
    """A stored answer reads back with its steps' doors (``steps.door``, schema 6): the
    answer `cogmap ask` reads from the knowledge base says the door as the engine does."""
    from kbs.store import Store

    m, start, top, truth = _rooms_between(True)
    (ans,) = infer_routes(m, [(start, top.room_nodes[truth["rooms"]["T"][0]])], RULES)
    assert [s.door for s in ans.steps if s.door] == [_door_id(m, c) for c in truth["doors"]]
    st = Store(str(tmp_path / "kb.db"))
    st.save_plan(m, [ans], None, RULES.hash)
    back = st.get_route(m.name, ans.origin, ans.target, RULES.hash)
    assert back is not None
    assert [s.door for s in back.steps] == [s.door for s in ans.steps]
    assert back.to_json()["steps"] == ans.to_json()["steps"]
