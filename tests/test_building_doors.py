"""Doors on a route between levels (issue 11): on the target's level the doors are counted
along that level's walked path in its own plan, as on one plan, so the target door's side
and ordinal equal the generator's truth; the summary's turnings are the turn steps; bends on
two floors are never one corner, and a turn is never hidden in a ride step; the upper
floor's picture labels the doors as the text counts them.

The building is two generated floors of one layout, joined by a lift or stairs (an
annotation ``links`` entry with the same id on both): on the ground floor 3 m into the
corridor, on the upper floor at the entrance, so the upper floor's walk from the landing is
the generator's route from its entrance."""

from __future__ import annotations


import pytest

from bench.directions_truth import two_level_building
from kbs import render
from kbs.building import qualify, split
from kbs.engine import infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules
from perception.synth import generate
from test_directions_halls import pillared_hall


def building(layout: str, kind: str, opts: dict):
    """Two levels F0, F1 of one generated plan joined by a ``kind`` link; the upper
    floor's truth."""
    def thunk():
        if layout == "hall":
            return pillared_hall(**opts)
        plan = generate(layout=layout, **opts)
        return plan.image, plan

    return two_level_building(layout, kind, thunk)


@pytest.mark.parametrize("layout,kind,opts", [
    ("hall", "stairs", {"width_m": 8.0}),            # doors on other strands of the centre line
    ("hall", "lift", {"width_m": 6.0}),
    ("straight", "lift", {"seed": 4}),               # doors on both sides
    ("L", "stairs", {"seed": 4}),                    # target doors reached through a turn
    ("T", "lift", {"seed": 4, "rotation_deg": 20.0}),  # doors across a junction
])
def test_doors_on_the_upper_floor_are_counted_as_the_truth(layout, kind, opts):
    model, levels, truth = building(layout, kind, opts)
    ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
    rooms = {s.name: qualify("F1", s.node) for s in levels[1].spaces.values()
             if s.kind == "room"}
    routes = [r for r in truth["routes"] if r["to"] in rooms]
    assert len(routes) == len(truth["routes"])
    answers = infer_routes(model, [(ent, rooms[r["to"]]) for r in routes], load_rules())
    sides = set()
    for r, ans in zip(routes, answers):
        kinds = [s.kind for s in ans.steps]
        assert kinds.count(kind) == 1, (r["to"], [s.text for s in ans.steps])
        turns = [s for s in ans.steps if s.kind == "turn"]
        # one truth: the summary's turnings are the turn steps, on both floors
        assert ans.turns == len(turns) == ans.to_json()["turns"], (r["to"], ans.text())
        # the upper floor's walk is the generator's route from its entrance
        upper = [s for s in ans.steps[kinds.index(kind) + 1:] if s.kind == "turn"]
        assert len(upper) == r["turns"], (r["to"], [s.text for s in ans.steps])
        td = ans.target_door
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), \
            (r["to"], [s.text for s in ans.steps])
        assert td.door.startswith("F1/")
        why = explain_door(ans)
        assert f"is the {td.ordinal}" in why and f"door on your {td.side}" in why
        # the upper floor's picture (drawn on that level's plan) labels the doors of the
        # target's side up to it 1..ordinal, the target's own label the text's
        part = render.level_part(ans, "F1")
        assert part.target_door.door == split(td.door)[1]   # the level's own id, as drawn
        order = render.route_doors(levels[1], part)
        mark = td.side[0].upper()
        ids = [k for k, _ in order]
        assert dict(order)[part.target_door.door] == f"{mark}{td.ordinal}", (r["to"], order)
        upto = [v for k, v in order[:ids.index(split(td.door)[1]) + 1] if v[0] == mark]
        assert upto[-td.ordinal:] == [f"{mark}{k}" for k in range(1, td.ordinal + 1)], \
            (r["to"], order)
        assert all(abs(s.angle_deg) < 170 for s in ans.steps)
        sides.add(td.side)
    assert sides == {"left", "right"} or layout == "L"


def test_bends_either_side_of_a_ride_are_no_one_corner():
    """Two 60-degree bends 0 m apart along the walk, one just before the stairs and one
    just after (the ride adds no length): grouped they would be one 120-degree turn."""
    from kbs.directions import plan_instructions

    nodes = ["A", "B", "S0", "S1", "C", "D"]
    cum = [0.0, 10.0, 10.5, 10.5, 11.0, 20.0]
    angles = [60.0, 0.0, 0.0, 60.0]          # at B and C
    instr, _ = plan_instructions(nodes, cum, angles, 0, 5, {2: "stairs", 3: "stairs"},
                                 [2.0] * 6, 15.0, lambda a: False, breaks=[2])
    assert [(i.node, i.angle_deg, i.kind) for i in instr if i.kind == "turn"] == \
        [("B", 60.0, "turn"), ("C", 60.0, "turn")]
    # without the break they were one turn at the stairs, which no step tells
    instr, _ = plan_instructions(nodes, cum, angles, 0, 5, {2: "stairs", 3: "stairs"},
                                 [2.0] * 6, 15.0, lambda a: False)
    assert [(i.node, i.angle_deg) for i in instr if i.kind == "turn"] == [("S0", 120.0)]
