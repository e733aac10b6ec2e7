"""A turn back up a short link into the parallel corridor the target door is on (issue 11,
docs/angles.md "The door beside the walker, or behind a wall"): a corridor east 16 m, 2.6 m
north up a link, west along the parallel corridor; the target's door in that corridor's
north wall 2.5 m west of the link. The door's wall runs along the way walked east and its
centre lies a few tenths of a metre ahead of where the walker was one decision distance
before the link, so the walked veto took it for a door beside the walker and dropped the
U-turn: "Start at entrance and go 20 m / The target is the 5th door on your right", 0
turnings (lab_a_scan room AN -> AH said "continue straight past the junction" there).
The generated truth: two left turns and the 1st door on the right of the last corridor."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node, truth_and_perceived
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.layouts import _Builder, _finish, _number

LINK_M = 2.6          # the link's length, centre line to centre line (corridors 2.2 m wide)


def link_uturn(o, rng):
    """East 16 m, north ``LINK_M``, west 10 m; four rooms south of the first leg, four north
    of the last (metres, y down: north is -y)."""
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    A, C = 16.0, 10.0
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, -LINK_M), (A - C, -LINK_M)])
    k.entrance(c, 0)
    rooms = k.rooms(c, 0, "right", 0, A + w / 2, 4)
    rooms += k.rooms(c, 2, "right", w / 2 + t, C, 4)
    _number(rooms, 101)
    return _finish(k.b)


@pytest.mark.parametrize("rotation", [0.0, 25.0])
def test_the_turn_back_up_a_link_is_told_and_the_door_counted_from_it(monkeypatch, rotation):
    monkeypatch.setitem(synth._ALL_LAYOUTS, "link_uturn", link_uturn)
    plan = synth.generate(layout="link_uturn", seed=3, corridor_width_m=2.2,
                          rotation_deg=rotation)
    tr = plan.truth
    name = tr["rooms"][4]["name"]           # the first room on the far corridor
    r = next(x for x in tr["routes"] if x["to"] == name)
    assert (r["side"], r["ordinal_from_turn"]) == ("right", 1)
    assert [round(a) for a in r["turn_angles_deg"]] == [-90, -90]
    rules = load_rules()
    for how, m in truth_and_perceived(plan, "link_uturn"):
        ans = infer_route(m, entrance_node(m), room_node(m, name), rules)
        turns = [s for s in ans.steps if s.kind == "turn"]
        # two lefts, or one "hard left" where the link is within the corridor's width
        assert ans.turns == len(turns) >= 1, (how, ans.text())
        assert all(s.direction.endswith("left") for s in turns), (how, ans.text())
        assert -200.0 <= sum(s.angle_deg for s in turns) <= -150.0, (how, ans.text())
        td = ans.target_door
        assert (td.side, td.ordinal) == ("right", 1), (how, ans.text())
