"""A turn into a short last leg whose target door sits in the wall ahead, its node drawn a
little off the leg's line (docs/angles.md "The step onto the door's node"): east 14 m, left
3.5 m up a 3.6 m wide leg, the corridor turning right at its end; the target's door in the
corner's outer (north) wall, 1 m west of the leg's centre line. Perception draws the corner
as a junction and the door's node 0.2 m on along the next leg (willow room AR -> AE: N42,
N193), so the centre line bends back right (+90) onto the door's node within a stride of
it. Summed into the left turn (-90) that bend made "go 18 m, the 4th door on your left"
with 0 turnings (on willow, -89 + 69: "turn light left"); the walker turns left and walks
on to the door. The generated truth: one left turn (-90), the 1st door on the left of the
last corridor (the door 1 m off the walker's line is no door ahead, doors.toml
ahead_offset_m)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number

A, LEG, C = 14.0, 3.5, 10.0   # metres: the first leg, the short last leg, the corridor on
OFF_M = 1.0                   # the target door's centre west of the short leg's line
WIDTH_M = 3.6                 # the corridor's width (willow's leg: clearance 1.85 m)
STEP_M = 0.2                  # the door's node past the corner, as perceived on willow


def corner_door(o, rng):
    """East ``A``, north ``LEG``, east ``C`` (metres, y down: north is -y); three rooms each
    side of the first leg, the target north of the corner with its door ``OFF_M`` west of
    the short leg's line, rooms on the last leg."""
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, -LEG), (A + C, -LEG)])
    k.entrance(c, 0)
    rooms = k.rooms(c, 0, "right", 0, A - w / 2 - t, 3)
    rooms += k.rooms(c, 0, "left", 0, A - w / 2 - t, 3)
    y0, x0, x1 = -LEG - w / 2 - t, A - w / 2, A + w / 2 + 1.0
    room = Room(f"R{len(k.b.rooms) + 1}", "",
                [(x0, y0), (x1, y0), (x1, y0 - 4.0), (x0, y0 - 4.0)], ((x0 + x1) / 2, y0 - 2.0))
    k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", c.id, room.id,
                          (A - OFF_M, -LEG - w / 2 - t / 2), o.door_width_m, (1.0, 0.0),
                          (0.0, -1.0), 1))
    k.b.rooms.append(room)
    rooms.append(room)
    rooms += k.rooms(c, 2, "left", w / 2 + 1.0 + 2 * t, C, 2)
    rooms += k.rooms(c, 2, "right", w / 2 + t, C, 3)
    _number(rooms, 101)
    return _finish(k.b)


def _length(model, pl) -> float:
    return sum(math.dist(a, b) for a, b in zip(pl, pl[1:])) * model.scale.m_per_px


def drawn_as_perceived(m, door_id: str):
    """The truth graph ``m`` with the corner the target door's node sits at drawn as
    perception drew willow's: a junction at the corner and the door's node ``STEP_M`` on
    along the next leg (pixels moved along the leg's first segment); every corridor node's
    clearance half the corridor's width."""
    dn = m.nodes[m.doors[door_id].node]
    corner = dn.px
    into = next(e for e in m.edges.values() if e.v == dn.id and e.kind == "corridor")
    on = next(e for e in m.edges.values() if e.u == dn.id and e.kind == "corridor")
    ax, ay = on.polyline_px[1][0] - corner[0], on.polyline_px[1][1] - corner[1]
    step = STEP_M / m.scale.m_per_px
    p = (corner[0] + ax / math.hypot(ax, ay) * step, corner[1] + ay / math.hypot(ax, ay) * step)
    nodes = {k: v if v.kind == "room" else replace(v, clearance_m=WIDTH_M / 2)
             for k, v in m.nodes.items()}
    nodes["K"] = replace(dn, id="K", kind="junction", clearance_m=WIDTH_M / 2, name=None)
    nodes[dn.id] = replace(nodes[dn.id], px=p, m=m.scale.to_m(p))
    edges = dict(m.edges)
    edges[into.id] = replace(into, v="K")
    edges["EK"] = replace(into, id="EK", u="K", v=dn.id, length_m=STEP_M, polyline_px=(corner, p))
    pl = (p, *[q for q in on.polyline_px if math.dist(q, corner) > step])
    edges[on.id] = replace(on, polyline_px=pl, length_m=_length(m, pl))
    for e in m.edges.values():
        if e.kind == "doorway" and dn.id in (e.u, e.v):
            pl = list(e.polyline_px)
            pl[0 if e.u == dn.id else -1] = p
            edges[e.id] = replace(e, polyline_px=tuple(pl), length_m=_length(m, pl))
    return replace(m, nodes=nodes, edges=edges)


@pytest.mark.parametrize("rotation", [0.0, 25.0])
def test_the_step_onto_the_door_node_is_no_part_of_the_turn_into_the_last_leg(monkeypatch,
                                                                               rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "corner_door", corner_door)
    plan = synth.generate(layout="corner_door", seed=3, corridor_width_m=WIDTH_M,
                          rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][6]["name"]           # the room north of the corner
    r = next(x for x in tr["routes"] if x["to"] == name and x["from"] == "entrance")
    assert [round(a) for a in r["turn_angles_deg"]] == [-90]
    assert (r["side"], r["ordinal_from_turn"]) == ("left", 1)
    rules = load_rules()
    for how, m in (("truth graph", model_from_truth(tr)),
                   ("drawn as perceived", drawn_as_perceived(model_from_truth(tr),
                                                             r["target_door"]))):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert [s.direction for s in turns] == ["normal left"], (how, ans.text())
        assert ans.turns == 1, (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == ("left", 1), (how, ans.text())
