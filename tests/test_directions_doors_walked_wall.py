"""The target's ordinal counts only the doors in the walls of the corridor walked, ahead of the
start (issue 11; audit 4 pattern A, lab_a_scan Z -> AE "the 9th door on your left" for the
5th, V -> AK "the 8th door on your right" for the 5th): not a door of the parallel corridor
seen down a short link at a junction passed straight on, nor the door across the corridor just
behind the start room's own door.

Two corridors 3.6 m apart (centre lines), joined by a link at x = 18 m. The start room A opens
south onto the upper corridor at x = 14.5 m; across it, the band between the corridors has a
room whose door is 0.8 m behind A's (x = 13.7), then ones at x = 16 and 21 and the target T
at x = 25.5. South of the lower corridor, rooms whose doors open north, one at the link's foot.
Walking east from A the target is on the right; the generated truth counts the band's doors
at 16 and 21 before it: the 3rd door on the right."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import room_node, truth_and_perceived
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number

GAP_M = 3.6    # metres between the corridors' centre lines (lab_a_scan: 3.3)
LINK_X = 18.0  # metres: the link between them


def twin_corridors(o, rng):
    """An upper corridor (0,0)-(32,0) and a lower one GAP_M south, a link at LINK_X; rooms
    north of the upper, in the band between (doors onto the upper) and south of the lower
    (doors onto the lower, opening north). Metres, y down; A -> T recorded as a room pair."""
    k = _Builder(o, rng)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    up = k.corridor("upper", [(0, 0), (32, 0)])
    low = k.corridor("lower", [(0, GAP_M), (32, GAP_M)])
    k.corridor("link", [(LINK_X, 0), (LINK_X, GAP_M)])
    k.entrance(up, 0)
    band = GAP_M - w - 2 * t

    def room(name, cor, south, x0, x1, door_x, depth):
        sgn = 1 if south else -1
        y_cor = 0.0 if cor is up else GAP_M
        y_near = y_cor + sgn * (w / 2 + t)
        ys = sorted((y_near, y_near + sgn * depth))
        r = Room(f"R{len(k.b.rooms) + 1}", name,
                 [(x0, ys[0]), (x1, ys[0]), (x1, ys[1]), (x0, ys[1])],
                 ((x0 + x1) / 2, sum(ys) / 2))
        k.b.rooms.append(r)
        k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", cor.id, r.id,
                              (door_x, y_cor + sgn * (w / 2 + t / 2)), o.door_width_m,
                              (1, 0), (0, sgn), 1))
        return r

    rooms = []
    for i, nm in enumerate(("", "", "", "A", "", "")):     # north of the upper corridor
        x0 = 0.5 + 4.0 * i + (t if i else 0.0)
        rooms.append(room(nm, up, False, x0, 4.5 + 4.0 * i, 2.5 + 4.0 * i, D))
    h = w / 2 + t
    for x0, x1, dx, nm in ((6.0, 9.5, 8.0, ""), (9.5 + t, 14.6, 13.7, ""),   # the band
                           (14.6 + t, LINK_X - h, 16.0, ""), (LINK_X + h, 23.0, 21.0, ""),
                           (23.0 + t, 27.2, 25.5, "T")):
        rooms.append(room(nm, up, True, x0, x1, dx, band))
    for x0, x1, dx in ((13.0, 17.0, 15.0), (17.0 + t, 21.0, LINK_X), (21.0 + t, 25.0, 23.1)):
        rooms.append(room("", low, True, x0, x1, dx, D))   # south of the lower corridor
    _number(rooms, 101)
    k.b.room_pairs = [("A", "T")]
    return _finish(k.b)


@pytest.mark.parametrize("seed,rotation", [(3, 0.0), (3, 20.0), (5, -35.0)])
def test_only_doors_in_the_walked_corridors_walls_ahead_of_the_start_are_counted(
        monkeypatch, seed, rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "twin_corridors", twin_corridors)
    plan = synth.generate(layout="twin_corridors", seed=seed, rotation_deg=rotation)
    r = next(x for x in plan.truth["room_routes"] if (x["from"], x["to"]) == ("A", "T"))
    assert (r["turns"], r["side"], r["ordinal_from_turn"]) == (0, "right", 3)
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "twin_corridors"):
        ans = infer_route(m, room_node(m, "A"), room_node(m, "T"), rules)
        td = ans.target_door
        assert (td.side, td.ordinal) == ("right", 3), (how, ans.text())
        assert ans.steps[-1].text == "The target is the 3rd door on your right", \
            (how, ans.text())


def test_a_door_across_seating_is_in_the_concourses_wall():
    """The walked space is as wide as its walls: a block of seating between the walker, on an
    aisle 2 m from one wall, and a door in the other wall 8 m away is of the concourse (the
    width from the free space alone, round the seating, would leave that door out: the 14th
    door on the left for the 15th). The generated 10 m concourse at seed 6."""
    from helpers_truth_graph import optimal
    from perception.pipeline import perceive_array
    from perception.synth.halls import seated_concourse

    img, plan = seated_concourse(6, 20, m_per_px=0.05)
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="concourse")
    ent = next(e.node for e in m.entrances.values())
    rules = load_rules()
    far = [r for r in tr["routes"] if r["to"] in {"129", "133", "139"}]
    assert len(far) == 3
    for r in far:
        ans = infer_route(m, ent, room_node(m, r["to"]), rules)
        o = optimal(r)
        td = ans.target_door
        assert (td.side, td.ordinal) == (o["side"], o["ordinal_from_turn"]), \
            (r["to"], ans.text())


def test_a_door_passed_just_before_a_slight_bend_round_seating_is_counted():
    """The taut path bends by a few degrees round seating just past room 129's door, and the
    bend's vertex is a few centimetres nearer that door than the segment the walker passes it
    on: a real foot nearly as near as the vertex is the door's foot (kbs.doors.FOOT_TIE_M;
    before, "the 29th door on your left" for the 30th, on the held-out 200 m concourse at
    seed 129 "the 48th" for the 49th). The generated 10 m concourse at seed 25, 50 rooms a
    side: rooms 159 (132 m) and 195 (207 m)."""
    from helpers_truth_graph import optimal
    from perception.pipeline import perceive_array
    from perception.synth.halls import seated_concourse

    img, plan = seated_concourse(25, 50, m_per_px=0.05)
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="concourse")
    ent = next(e.node for e in m.entrances.values())
    rules = load_rules()
    for name, ordinal in (("159", 30), ("195", 48)):
        r = next(x for x in tr["routes"] if x["to"] == name)
        o = optimal(r)
        assert (o["side"], o["ordinal_from_turn"]) == ("left", ordinal)
        ans = infer_route(m, ent, room_node(m, name), rules)
        td = ans.target_door
        assert (td.side, td.ordinal) == ("left", ordinal), (name, ans.text())
