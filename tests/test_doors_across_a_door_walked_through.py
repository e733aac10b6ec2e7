"""Doors counted after stepping through a door into a corridor and turning at once (issue 11:
"doors across a junction", "a target door reached through a turn").

Generated plan (``perception.synth``, a layout made here from its builder): corridor north
runs 12 m south from the entrance, rooms 101-103 on its east side; at its south end a door
DX in the wall (its centre ``offset`` metres east of the corridor's axis) opens into
corridor south, which runs east-west, rooms 104-110 along its south side. Perceived as the
benchmark does, each room on corridor south asked from the entrance.

The truth (the generator's): through DX, a right turn (west) to rooms 104-106, a left turn
(east) to 108-110, the target's door counted from the turn. Before: with DX 0.3-0.6 m east
of the axis, perception's junction of the two centre lines lies that far east, past the
door walked through, and room 107's door, straight across the corridor from DX, was counted
as passed after a right turn: "the 2nd door on your left" for room 106, the 1st
(kbs.doors.doors_along_path, ``counted_in``). Room 107, its door across from DX, is no
door reached through a turn (its door is ahead of the walker coming through DX) and is not
asked."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.synth.building import Door
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()


def t_through_a_door(o, rng, offset_m: float):
    """The stem corridor, the door DX in its end wall ``offset_m`` east of its axis, the
    corridor across (metres, y down: south is +y)."""
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    north = k.corridor("corridor north", [(0.0, 0.0), (0.0, 12.0)])
    y = 12.0 + t + w / 2
    south = k.corridor("corridor south", [(-9.0, y), (12.0, y)])
    k.entrance(north, 0)
    rooms = k.rooms(north, 0, "left", 1.0, 11.0, 3)
    rooms += k.rooms(south, 0, "right", 0.5, 20.5, 7)
    k.b.doors.append(Door("DX", north.id, None, (offset_m, 12.0 + t / 2), o.door_width_m,
                          (1.0, 0.0), (0.0, 1.0), 1, into=south.id))
    _number(rooms, 101)
    return _finish(k.b)


@pytest.mark.parametrize("offset,rotation", [(0.3, 0.0), (0.6, 0.0), (0.3, 20.0)])
def test_the_door_across_the_door_walked_through_is_not_passed(monkeypatch, offset, rotation):
    from perception.pipeline import perceive_array

    monkeypatch.setitem(synth._ALL_LAYOUTS, "t_door",
                        lambda o, rng: t_through_a_door(o, rng, offset))
    plan = synth.generate(layout="t_door", seed=3, rotation_deg=rotation)
    tr = plan.truth
    m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="t_door")
    want = {r["to"]: r for r in tr["routes"] if r["from"] == "entrance"}
    names = ["104", "105", "106", "108", "109", "110"]
    answers = infer_routes(m, [(entrance_node(m), room_node(m, n)) for n in names], RULES)
    for name, ans in zip(names, answers):
        r = want[name]
        what = f"{name} @{offset} m/{rotation}: " + " | ".join(s.text for s in ans.steps)
        # one turn for the walker: right (west) to 104-106, left (east) to 108-110
        (turn,) = [s for s in ans.steps if s.kind == "turn"]
        assert turn.direction == ("normal right" if name < "107" else "normal left"), what
        td = ans.target_door
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), what
