"""A target door ahead at the end of a short arm off a T-junction is reached by turning into
the arm (docs/angles.md "A door at the end of a short arm"): from the entrance east along a
side corridor to a junction, the main corridor runs north from it and a short arm (2.5-4 m)
south ends at room 101's door. The junction lies within a decision distance + settle_m of
the arrival, so the walked veto measured it with kbs.walked.heading_change's near-arrival
case, which took the door for one beside the walker (its wall runs along the way walked
east, the door lies ahead) though it is in the arm's end wall, 2.5-4 m off the walker's
line in another corridor: "Continue straight past the junction and go 2 m, the target is
the 2nd door on your left" for "turn normal right, the door ahead".

Layout (metres, y down): the side corridor (-9, 12) -> (0, 12), the entrance at its west
end; the main corridor (0, 12 + S) -> (0, 0); room 101 south of the arm's end; a room east
of the arm, two rooms each side of the main corridor north of the junction."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_suite import band_word
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()


def _end_room(k, o, corridor, y_end: float):
    """A 4 m wide room south of the arm's end wall (at ``y_end`` metres, y down) of
    ``corridor``, its door in that wall facing north, up the arm."""
    y0 = y_end + o.wall_m
    depth = o.room_depth_m
    end = Room(f"R{len(k.b.rooms) + 1}", "", [(-2, y0), (2, y0), (2, y0 + depth),
                                               (-2, y0 + depth)], (0, y0 + depth / 2))
    k.b.rooms.append(end)
    k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", corridor.id, end.id,
                          (0, y_end + o.wall_m / 2), o.door_width_m, (1, 0), (0, 1), 1))
    return end


def near_end(arm_m: float):
    """The layout with a south arm of ``arm_m`` metres, junction to the arm's end."""

    def layout(o, rng):
        k = _Builder(o, rng)
        main = k.corridor("main corridor", [(0, 12 + arm_m), (0, 0)])
        side = k.corridor("side corridor", [(0, 12), (-9, 12)])
        k.entrance(side, 1)
        rooms = [_end_room(k, o, main, 12 + arm_m)]
        rooms += k.rooms(main, 0, "right", 0.3, arm_m + 1.0, 1)    # east of the arm
        rooms += k.rooms(main, 0, "right", 5.5, 11.5, 2)
        rooms += k.rooms(main, 0, "left", 5.5, 11.5, 2)
        _number(rooms, 101)
        return _finish(k.b)

    return layout


def _words(ans) -> list[str]:
    return [s.direction for s in ans.steps if s.kind == "turn"]


@pytest.mark.parametrize("arm_m,rotation", [(2.5, 0.0), (3.0, 0.0), (4.0, 0.0),
                                            (3.0, 20.0)])
def test_a_door_at_the_end_of_a_short_arm_is_a_turn_into_it(monkeypatch, arm_m, rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "near_end", near_end(arm_m))
    plan = synth.generate(layout="near_end", seed=3, rotation_deg=rotation)
    tr = plan.truth
    routes = {r["to"]: r for r in tr["routes"] if r["from"] == "entrance"}
    r = routes["101"]
    assert ([round(a) for a in r["turn_angles_deg"]], r["side"], r["ordinal_from_turn"]) \
        == ([90], "ahead", 1)
    for how, answers in _every_room_as_the_truth(plan, "near_end", routes):
        ans = answers["101"]
        assert ans.steps[-1].text == "The target is the door ahead", (how, ans.text())


def _every_room_as_the_truth(plan, layout: str, routes: dict):
    """``(how, {room: answer})`` per graph (truth's, perceived) of ``plan``, each room's
    answer from the entrance asserted against the truth's ``routes``: its turn words, door
    side and ordinal."""
    for how, m in truth_and_perceived(plan, layout):
        names = sorted(routes)
        answers = infer_routes(m, [(entrance_node(m), room_node(m, n)) for n in names], RULES)
        for name, ans in zip(names, answers):
            want = routes[name]
            td = ans.target_door
            assert _words(ans) == [band_word(RULES, a) for a in want["turn_angles_deg"]], \
                (how, name, ans.text())
            assert (td.side, td.ordinal) == (want["side"], want["ordinal_from_turn"]), \
                (how, name, ans.text())
        yield how, dict(zip(names, answers))


def corner(arm_m: float):
    """No junction: the side corridor turns south at x = 0 into an arm of ``arm_m`` metres
    ending at room 101's door; a room east of the arm, two north of the side corridor."""

    def layout(o, rng):
        k = _Builder(o, rng)
        side = k.corridor("side corridor", [(-9, 12), (0, 12), (0, 12 + arm_m)])
        k.entrance(side, 0)
        rooms = [_end_room(k, o, side, 12 + arm_m)]
        rooms += k.rooms(side, 1, "left", 0.3, arm_m - 0.6, 1)      # east of the arm
        rooms += k.rooms(side, 0, "left", 1, 7, 2)
        _number(rooms, 101)
        return _finish(k.b)

    return layout


@pytest.mark.parametrize("arm_m,rotation", [(4.0, 0.0), (4.5, 0.0), (4.0, 20.0)])
def test_a_door_at_the_end_of_a_short_arm_round_a_corner_is_a_turn_into_it(monkeypatch,
                                                                            arm_m, rotation):
    """The same arm at a corridor's corner (no junction): "go 11 m, the 4th door on your
    left" (4 m) or "the 1st door on your right" (4.5 m) before. Shorter arms are not
    perceived as a leg of the centre line at all (the door put at the corridor's end):
    not fixed."""
    monkeypatch.setitem(synth._ALL_LAYOUTS, "corner", corner(arm_m))
    plan = synth.generate(layout="corner", seed=3, rotation_deg=rotation)
    routes = {r["to"]: r for r in plan.truth["routes"] if r["from"] == "entrance"}
    assert (routes["101"]["side"], len(routes["101"]["turn_angles_deg"])) == ("ahead", 1)
    for _ in _every_room_as_the_truth(plan, "corner", routes):
        pass
