"""The door ahead (issue 11): a target door in the wall straight ahead where the walk ends
(a corridor's end wall, a turn's outer wall) is "the target is the door ahead", side
``"ahead"`` and ordinal 1 in --json, ``A`` in the route picture, the same in
``cogmap why --door``, and the generator's truth says so by the same rule from the drawn
geometry (rules/doors.toml ahead_deg, ahead_back_m; docs/angles.md). A side door close to
the end is still on its side, and the doors passed beside the walker count as before.

The plans are generated (perception.synth's builder, walls, doors and truth) with doors put
where the cases need them; they are answered on the truth's exact graph and on the plan
perceived from its image."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs import render
from kbs.directions import ordinal
from kbs.engine import infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room, add
from perception.synth.layouts import _Builder, _finish, _number


def _room(k: _Builder, c, poly, label, centre, along, normal) -> Room:
    """A room with one door into corridor ``c`` at ``centre`` (metres), ``normal`` from the
    corridor into the room."""
    room = Room(f"R{len(k.b.rooms) + 1}", "", poly, label)
    k.b.rooms.append(room)
    k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", c.id, room.id, centre,
                          k.o.door_width_m, along, normal, 1))
    return room


def _box(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], ((x0 + x1) / 2, (y0 + y1) / 2)


def dead_end(o, rng):
    """A 20 m corridor east from the entrance to a dead end: rooms on both sides, the
    north side's last door 0.3 m from the end wall (a side door close to the end), and a
    room beyond the end wall with its door in that wall (the door ahead)."""
    k = _Builder(o, rng)
    w, t, D, dw = o.corridor_width_m, o.wall_m, o.room_depth_m, o.door_width_m
    L = 20.0
    c = k.corridor("corridor", [(0, 0), (L, 0)])
    k.entrance(c, 0)
    rooms = k.rooms(c, 0, "left", 0, L - 4.0 - t, 3)
    poly, lab = _box(L - 4.0, -(w / 2 + t + D), L, -(w / 2 + t))
    rooms.append(_room(k, c, poly, lab, (L - 0.3 - dw / 2, -(w / 2 + t / 2)), (1, 0), (0, -1)))
    rooms += k.rooms(c, 0, "right", 0, L, 4)
    poly, lab = _box(L + t, -2.0, L + t + D, 2.0)
    rooms.append(_room(k, c, poly, lab, (L + t / 2, 0.25), (0, 1), (1, 0)))
    _number(rooms, 101)
    return _finish(k.b)


def outer_wall(o, rng, shift: float):
    """An L: 16 m east, then south; a room beyond the corner's outer wall with its door in
    that wall ``shift`` metres south of the first leg's centre line (0: it projects onto
    the corner; 0.4: onto the next leg 0.4 m past it), rooms on the first leg's north
    side, and on the south leg's east side from 2 m past the outer room (a side door of
    the next leg in the same outer wall)."""
    k = _Builder(o, rng)
    w, t, D, dw = o.corridor_width_m, o.wall_m, o.room_depth_m, o.door_width_m
    A, B = 16.0, 14.0
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, B)])
    k.entrance(c, 0)
    rooms = k.rooms(c, 0, "left", 0, A + w / 2, 3)
    x0 = A + w / 2 + t
    poly, lab = _box(x0, -2.0, x0 + D, 2.0)
    rooms.append(_room(k, c, poly, lab, (A + w / 2 + t / 2, shift), (0, 1), (1, 0)))
    y0 = 2.0 + t
    poly, lab = _box(x0, y0, x0 + D, y0 + 4.0)
    rooms.append(_room(k, c, poly, lab, (A + w / 2 + t / 2, y0 + 0.3 + dw / 2), (0, 1), (1, 0)))
    rooms += k.rooms(c, 1, "right", w / 2 + t, B, 3)
    _number(rooms, 101)
    return _finish(k.b)


LAYOUTS = {"dead_end": dead_end,
           "outer_corner": lambda o, rng: outer_wall(o, rng, 0.0),
           "outer_past": lambda o, rng: outer_wall(o, rng, 0.4),
           "outer_beside": lambda o, rng: outer_wall(o, rng, 0.9)}


@pytest.fixture
def plans(monkeypatch):
    for name, fn in LAYOUTS.items():
        monkeypatch.setitem(synth._ALL_LAYOUTS, name, fn)

    def make(layout, **opts):
        return synth.generate(layout=layout, seed=7, **opts)
    return make


def _end_room(truth, name):
    """The truth's room whose door is in the end wall / outer wall (the last built)."""
    return next(r for r in truth["rooms"] if r["name"] == name)


def _check(m, truth, *, perceived: bool):
    rules = load_rules()
    routes = [r for r in truth["routes"] if r["to"] in _names(m)]
    answers = infer_routes(m, [(entrance_node(m), room_node(m, r["to"])) for r in routes], rules)
    sides = {}
    for r, ans in zip(routes, answers):
        td, js = ans.target_door, ans.to_json()
        got = (td.side, td.ordinal)
        assert got == (r["side"], r["ordinal_from_turn"]), (r["to"], ans.text())
        assert ans.turns == r["turns"] == js["turns"], (r["to"], ans.text())
        assert js["target_door"]["side"] == td.side
        assert js["target_door"]["ordinal"] == td.ordinal
        label = dict(render.route_doors(m, ans))[td.door]
        why = explain_door(ans)
        if td.side == "ahead":
            assert ans.steps[-1].text == "The target is the door ahead", ans.text()
            assert td.ordinal == 1 and td.of is None and js["target_door"]["of"] is None
            assert label == "A"
            assert "is the door ahead" in why
        else:
            assert ans.steps[-1].text.endswith(f"{ordinal(td.ordinal)} door on your {td.side}")
            assert label == f"{td.side[0].upper()}{td.ordinal}"
            assert f"is the {td.ordinal}" in why and f"on your {td.side}" in why
        sides[r["to"]] = got
    return sides


def _names(m):
    return {s.name for s in m.spaces.values() if s.kind == "room"}


def _door_of(truth, name):
    room = next(r for r in truth["rooms"] if r["name"] == name)
    return next(d for d in truth["doors"] if d["room"] == room["id"])


def _route(truth, name):
    return next(r for r in truth["routes"] if r["to"] == name)


@pytest.mark.parametrize("opts", [{}, {"rotation_deg": 30.0}])
def test_the_door_in_a_dead_ends_wall_is_ahead_and_a_side_door_by_it_is_not(plans, opts):
    plan = plans("dead_end", **opts)
    tr = plan.truth
    ends = [r["name"] for r in tr["rooms"]]
    end_room, near_room = ends[-1], ends[3]
    # the truth: the door in the end wall is ahead, the side door 0.3 m from the end wall
    # (its projection well within ahead_back_m of the end) is on its side, counted after
    # the side doors before it; the door ahead is none of the side doors
    assert (_route(tr, end_room)["side"], _route(tr, end_room)["ordinal_from_turn"]) == ("ahead", 1)
    near = _route(tr, near_room)
    assert near["side"] == _door_of(tr, near_room)["side"] == "left" and near["ordinal_from_turn"] == 4
    assert sum(r["side"] == "ahead" for r in tr["routes"]) == 1
    for how, m in truth_and_perceived(plan, "ahead"):
        sides = _check(m, tr, perceived=how == "perceived")
        assert sides[end_room] == ("ahead", 1), how
        assert sides[near_room] == ("left", 4), how


@pytest.mark.parametrize("layout", ["outer_corner", "outer_past"])
def test_the_door_in_a_turns_outer_wall_is_ahead_without_a_turn(plans, layout):
    plan = plans(layout)
    tr = plan.truth
    names = [r["name"] for r in tr["rooms"]]
    ahead, side = names[3], names[4]
    a = _route(tr, ahead)
    # walked to straight on: no turn at the corner, even when it projects past it
    assert (a["side"], a["ordinal_from_turn"], a["turns"]) == ("ahead", 1, 0)
    s = _route(tr, side)
    # the next door in the same outer wall, 2.5 m down the next leg: a side door after
    # the turn (its wall runs along the walk there), on the left of the walker heading
    # south; the door in the corner's outer wall is at their left shoulder as they turn:
    # passed beside them, it counts, so this is the 2nd on the left
    assert (s["turns"], s["side"], s["ordinal_from_turn"]) == (1, "left", 2)
    for how, m in truth_and_perceived(plan, "ahead"):
        sides = _check(m, tr, perceived=how == "perceived")
        assert sides[ahead] == ("ahead", 1), how
        assert sides[side] == ("left", 2), how


def test_a_door_beside_the_corner_off_the_walkers_line_is_on_its_side_after_the_turn(plans):
    """The same outer wall, the door's centre 0.9 m off the first leg's line (its projection
    0.9 m down the next leg, within ahead_back_m of the corner, but beyond ahead_offset_m of
    the walker's line: its opening is mostly beside the corner, not in front of them): the
    walker turns and finds it on their left, the 1st there."""
    plan = plans("outer_beside")
    tr = plan.truth
    name = [r["name"] for r in tr["rooms"]][3]
    r = _route(tr, name)
    assert (r["side"], r["ordinal_from_turn"], r["turns"]) == ("left", 1, 1)
    for how, m in truth_and_perceived(plan, "ahead"):
        sides = _check(m, tr, perceived=how == "perceived")
        assert sides[name] == ("left", 1), how


def test_the_rule_parameters_are_checked_and_worded(tmp_path):
    """ahead_deg, ahead_back_m and arrival_ahead live in rules/doors.toml, checked by
    `cogmap rules check`: an unknown placeholder or an angle past 90 degrees is refused."""
    import shutil

    from kbs.rulebase import check_rules, resolve_rules_dir

    rules = load_rules()
    assert rules.door_ahead == (45.0, 1.0, 0.5)
    assert rules.doors["arrival_ahead"] == "the target is the door ahead"
    for old, new in (('ahead_deg = 45.0', 'ahead_deg = 120.0'),
                     ('arrival_ahead = "the target is the door ahead"',
                      'arrival_ahead = "the target is the door {side}"')):
        d = tmp_path / new[:5]
        shutil.copytree(resolve_rules_dir(None)[0], d)
        p = d / "doors.toml"
        text = p.read_text()
        assert old in text
        p.write_text(text.replace(old, new))
        problems = check_rules(d)
        assert problems, new
