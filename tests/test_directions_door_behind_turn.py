"""A door in the end wall of the way before, just beyond the corner from the new way, is not
passed after the turn (issue 11 point 3; audit 4, hotel_L2 #L2-06 -> #L2-11: "the 2nd door
on your left" where L2-12's door, 0.8 m east of the junction the walker turns west at, was
counted). A corridor south into a T, the walker turning west (right); rooms south of the
crossbar, one with its door 0.8 m east of the stem's line. The generated truth: one turn,
the target west of the junction is the 1st door on the left."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number


def tee_end_door(o, rng):
    """A stem south 10 m into a crossbar 24 m west-east; four rooms south of the crossbar
    (metres, y down), doors at x = -6, -2.5, 0.8 (just east of the stem) and 5.5."""
    k = _Builder(o, rng)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    stem = k.corridor("stem", [(0, 0), (0, 10)])
    bar = k.corridor("crossbar", [(-12, 10), (12, 10)])
    k.entrance(stem, 0)
    y0 = 10 + w / 2 + t
    rooms = []
    for x0, x1, door_x in ((-8.0, -4.0 - t, -6.0), (-4.0, -1.0 - t, -2.5), (-1.0, 3.0, 0.8),
                           (3.0 + t, 8.0, 5.5)):
        r = Room(f"R{len(k.b.rooms) + 1}", "",
                 [(x0, y0), (x1, y0), (x1, y0 + D), (x0, y0 + D)], ((x0 + x1) / 2, y0 + D / 2))
        k.b.rooms.append(r)
        k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", bar.id, r.id,
                              (door_x, 10 + w / 2 + t / 2), o.door_width_m, (1, 0), (0, 1), 1))
        rooms.append(r)
    _number(rooms, 101)
    return _finish(k.b)


@pytest.mark.parametrize("rotation", [0.0, 20.0])
def test_a_door_beyond_the_corner_in_the_end_wall_is_not_counted_after_the_turn(monkeypatch,
                                                                                rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "tee_end_door", tee_end_door)
    plan = synth.generate(layout="tee_end_door", seed=3, rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][1]["name"]
    r = next(x for x in tr["routes"] if x["to"] == name)
    assert (r["turns"], r["side"], r["ordinal_from_turn"]) == (1, "left", 1)
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "tee_end_door"):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        assert ans.turns == 1, (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == ("left", 1), (how, ans.text())
        assert ans.steps[-1].text == "The target is the 1st door on your left", (how, ans.text())
