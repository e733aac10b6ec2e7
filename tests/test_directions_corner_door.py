"""A turn onto the target door's own leg (issue 11, docs/angles.md "A turn onto the door's
own leg"): a corridor east, a right turn south, and at its end a left turn east; the target
room lies beyond the far (south) wall of the last leg, its door in that wall 1.3-1.9 m east
of the south leg's centre line: round the corner, not in front of the walker coming south
(more than ahead_offset_m off their line). The generated truth says two turns and the 1st
door on the right; the walked path, pulled taut, cuts the last corner straight into the
doorway (its heading there measured over a few tenths of a metre, about 10-20 degrees),
and vetoed the left turn while the door's side was still judged on the leg after it:
"turn normal right and go 9 m, the 1st door on your right" (held-out `loop` s109 room 122
was such a miss). Answered on the truth's exact graph and on the plan perceived from the
image, straight and rotated."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number


def corner_door(o, rng, shift: float):
    """East 12 m, south 10 m, east 12 m; rooms north of the first leg and south of the
    last; the 4th room below the last corner, its door in the last leg's south wall
    ``shift`` metres east of the south leg's centre line (metres, y down)."""
    k = _Builder(o, rng)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    A, B, C = 12.0, 10.0, 12.0
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, B), (A + C, B)])
    k.entrance(c, 0)
    rooms = k.rooms(c, 0, "left", 0, A + w / 2, 3)
    y0 = B + w / 2 + t
    x0, x1 = A - w / 2, A + shift + 2.0
    room = Room(f"R{len(k.b.rooms) + 1}", "", [(x0, y0), (x1, y0), (x1, y0 + D), (x0, y0 + D)],
                ((x0 + x1) / 2, y0 + D / 2))
    k.b.rooms.append(room)
    k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", c.id, room.id, (A + shift, B + w / 2 + t / 2),
                          o.door_width_m, (1, 0), (0, 1), 1))
    rooms.append(room)
    rooms += k.rooms(c, 2, "left", w / 2 + t, C, 3)
    _number(rooms, 101)
    return _finish(k.b)


# 1.55 m straight and 1.6 m at 20 degrees were told one turn before the rule
@pytest.mark.parametrize("shift,rotation", [(1.3, 0.0), (1.55, 0.0), (1.6, 20.0), (1.9, 20.0)])
def test_the_turn_onto_the_doors_leg_is_told_and_the_door_is_on_its_side(monkeypatch, shift,
                                                                          rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "corner_door",
                        lambda o, rng: corner_door(o, rng, shift))
    plan = synth.generate(layout="corner_door", seed=7, rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][3]["name"]
    r = next(x for x in tr["routes"] if x["to"] == name)
    # the truth: right, then left round the corner; the door on the right of the last leg
    assert (r["turns"], r["side"], r["ordinal_from_turn"]) == (2, "right", 1)
    assert [round(a) for a in r["turn_angles_deg"]] == [90, -90]
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "corner_door"):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert ans.turns == len(turns) == 2, (how, ans.text())
        assert [s.direction for s in turns] == ["normal right", "normal left"], (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == ("right", 1), (how, ans.text())
        assert ans.steps[-1].text == "The target is the 1st door on your right", (how, ans.text())


def test_bends_chained_over_more_than_their_decision_distance_are_no_corner_to_the_door():
    """floor848, room E -> room A (audit F1, its step 5): after a right turn the walker heads
    NW; 2.5 m on, the centre line starts weaving between the strands of a 7.4 m bay (a left
    bend, then a hop down to the door nodes' strand and back), bends chained on to the
    arrival over 10.4 m. The target door's wall faces that NW heading and its centre is 7 m
    off its line, but it is 12 m away along the hall, not round a corner: the group is no
    corner onto the door's own leg (``kbs.route_walk._round_corner_to_door``), so the walked
    path judges it (it bears right into the room; the centre line summed -104, "turn normal
    left and go 3 m"). The same geometry with the group within its decision distance is
    still such a corner. Hand-built centre line (pixels, 0.01 m/px, col right, row down)."""
    from types import SimpleNamespace

    import numpy as np

    from kbs.route_walk import _round_corner_to_door

    rules = load_rules()
    model = SimpleNamespace(scale=SimpleNamespace(m_per_px=0.01))
    # N86 (the right turn), then NW 4.5 m to N85, then the weave along the hall west
    px = np.array([(1300.0, 700.0), (1000.0, 700.0), (680.0, 380.0), (430.0, 330.0),
                   (300.0, 450.0), (260.0, 490.0), (-230.0, 200.0), (-420.0, 490.0)])
    cum = [0.0]
    for p, q in zip(px, px[1:]):
        cum.append(cum[-1] + float(np.hypot(*(q - p))) * 0.01)
    door = (-550.0, -50.0)                 # room A's opening, north of the hall's west end
    normal = (0.33, 0.94)                  # out of the opening, towards the walker (south)
    a, b, end = 2, 6, 7
    away = 7.36
    assert cum[b] - cum[a] > away
    # the arrival within reach of the group: its heading after runs into the door
    walked_b, walked_end = cum[b], cum[end]
    assert not _round_corner_to_door(model, rules, px, cum, [f"N{i}" for i in range(8)], 0,
                                     end, a, b, away, 2.0, walked_b, walked_end, normal, door)
    # a group within its decision distance: the corner onto the door's leg, as before
    assert _round_corner_to_door(model, rules, px, cum, [f"N{i}" for i in range(8)], 0, end,
                                 a, 3, away, 2.0, walked_end - 1.0, walked_end, normal, door)
