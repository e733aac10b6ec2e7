"""A crossing between blocks of rooms is a choice (issue 11 item 2: "continue straight past
the junction"): a corridor south from the entrance crosses two east-west corridors that are
joined at both ends by spines, so every way off a crossing comes back onto the route round a
block of rooms within ``bypass_max_m`` (rules/directions.toml). That used to make the
crossings "the other side of an obstacle", as round seating in a hall, and no choice at all:
"Start at entrance and go 20 m", though at each crossing a corridor lined with doors leaves
both ways. A loop round a room's centre is a second corridor, not an obstacle (lab_a_scan
B -> AR: the junction at the foot of a 2.6 m link into the parallel corridor was no choice,
and its left turn was summed into "continue straight past the junction").

Layout (metres, y down): the entrance at (7, -6); the spine south (7, -6) -> (7, 14); two
corridors (0, 0) -> (14, 0) and (0, 3.6) -> (14, 3.6), joined by spines at x = 0 and 14;
rooms inside each block face the north corridor; the target rooms line the spine's last
stretch."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.layouts import _Builder, _finish, _number

GAP_M = 3.6     # centre line to centre line of the two east-west corridors


def blocks(o, rng):
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    h = w / 2
    spine = k.corridor("spine", [(7, -6), (7, GAP_M + 10)])
    k.entrance(spine, 0)
    north = k.corridor("north corridor", [(0, 0), (14, 0)])
    south = k.corridor("south corridor", [(0, GAP_M), (14, GAP_M)])
    k.corridor("west spine", [(0, 0), (0, GAP_M)])
    k.corridor("east spine", [(14, 0), (14, GAP_M)])
    depth = GAP_M - w - 2 * t
    # inside the blocks, facing the north corridor (on its right walking east)
    rooms = k.rooms(north, 0, "right", h + t, 7 - h - t, 2, depth=depth)
    rooms += k.rooms(north, 0, "right", 7 + h + t, 14 - h - t, 2, depth=depth)
    # the targets: along the spine's last stretch, both sides
    s0 = 6 + GAP_M + h + t
    rooms += k.rooms(spine, 0, "left", s0, 16 + GAP_M, 2)
    rooms += k.rooms(spine, 0, "right", s0, 16 + GAP_M, 2)
    _number(rooms, 101)
    return _finish(k.b)


@pytest.mark.parametrize("rotation", [0.0, 20.0])
def test_crossings_between_blocks_of_rooms_are_said(monkeypatch, rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "blocks", blocks)
    plan = synth.generate(layout="blocks", seed=5, corridor_width_m=1.6,
                          rotation_deg=rotation)
    tr = plan.truth
    targets = [r["name"] for r in tr["rooms"][4:]]
    routes = {x["to"]: x for x in tr["routes"]}
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "blocks"):
        for name in targets:
            r = routes[name]
            assert r["turns"] == 0
            ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
            assert ans.turns == 0, (how, name, ans.text())
            # both crossings are said, however the steps group them
            said = [s for s in ans.steps if s.direction == "continue"]
            assert said and "2 junctions" in said[0].text or len(said) == 2, \
                (how, name, ans.text())
            td = ans.target_door
            assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), \
                (how, name, ans.text())


LINK_M = 2.6     # the link between the two corridors, centre line to centre line


def jog(o, rng):
    """East 20 m; at x = 12 a 2.6 m link south into a parallel corridor running 8 m west and
    8 m east of it (rooms on its south side); rooms north of the first corridor."""
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    h = w / 2
    upper = k.corridor("upper corridor", [(0, 0), (20, 0)])
    k.entrance(upper, 0)
    k.corridor("link", [(12, 0), (12, LINK_M)])
    lower = k.corridor("lower corridor", [(4, LINK_M), (20, LINK_M)])
    rooms = k.rooms(upper, 0, "left", 1, 20 + h, 5)
    rooms += k.rooms(lower, 0, "right", -h, 8 - h - t, 2)
    rooms += k.rooms(lower, 0, "right", 8 + h + t, 16 + h, 3)
    _number(rooms, 101)
    return _finish(k.b)


@pytest.mark.parametrize("rotation", [0.0, 20.0])
def test_a_short_link_near_the_target_is_two_turns(monkeypatch, rotation):
    """Right into the link, left at its foot (the corridor runs on both ways there: a
    choice), and the door counted from that turn: the two bends 2.6 m apart, nearer each
    other than the corridors' width at the junctions and near the arrival, were summed into
    "continue straight past the junction", and the walker went on along the first
    corridor."""
    monkeypatch.setitem(synth._ALL_LAYOUTS, "jog", jog)
    plan = synth.generate(layout="jog", seed=5, corridor_width_m=2.0,
                          rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][7]["name"]           # the first room east of the link's foot
    r = next(x for x in tr["routes"] if x["to"] == name)
    assert [round(a) for a in r["turn_angles_deg"]] == [90, -90]
    assert (r["side"], r["ordinal_from_turn"]) == ("right", 1)
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "jog"):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert [s.direction.split()[-1] for s in turns] == ["right", "left"], \
            (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == ("right", 1), (how, ans.text())


@pytest.mark.parametrize("rotation", [0.0, 20.0])
@pytest.mark.parametrize("room", [5, 6])
def test_up_a_link_and_back_along_the_parallel_corridor_is_two_turns(monkeypatch, rotation,
                                                                     room):
    """Right into the link and right again at its foot, back west along the lower corridor
    (docs/angles.md "A link between two corridors"): the two bends at two junctions, 2.1 m
    apart, were summed into one "turn hard right" (+176), a turn back the way the walker
    came that no junction offers, and its walked angle was measured with chords reaching
    round both corners (+163)."""
    monkeypatch.setitem(synth._ALL_LAYOUTS, "jog", jog)
    plan = synth.generate(layout="jog", seed=5, corridor_width_m=2.0,
                          rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][room]["name"]        # west of the link's foot, on the lower corridor
    r = next(x for x in tr["routes"] if x["to"] == name)
    assert [round(a) for a in r["turn_angles_deg"]] == [90, 90]
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "jog"):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert [s.direction for s in turns] == ["normal right", "normal right"], \
            (how, ans.text())
        assert ans.turns == 2 and all(abs(s.angle_deg) < 170 for s in ans.steps), \
            (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), \
            (how, ans.text())
