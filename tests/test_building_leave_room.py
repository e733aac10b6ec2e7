"""A route between levels that starts in a room (issue 11): the corner between the room's
door and the lift is told, the way the generator's truth turns it seen from the other end.

On the origin's level the walked path starts at the room's centre, and every heading is
measured on that level's own run of it; the metres of the run count from its first vertex.
Counted from the origin's door instead, each chord fell the room-to-door distance short of
its bends, and the corner read as the walk out of the room: no turn (hotel #L3-14 ->
#L2-06 said "Leave #L3-14, turn normal left and go 25 m" over a right turn at the corridor
corner)."""

from __future__ import annotations

import pytest

from bench.directions_truth import two_level_building
from kbs.building import qualify
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.synth import generate

# a door nearer the corner than this (metres along the leg after it) opens onto the first
# leg already: the walker leaving it faces the lift's way and turns nowhere
LEG_M = 3.0


@pytest.mark.parametrize("layout,kind,seed", [("L", "lift", 4), ("L", "stairs", 7),
                                              ("T", "lift", 4)])
def test_the_corner_before_the_lift_is_told_from_an_upper_room(layout, kind, seed):
    def thunk():
        plan = generate(layout=layout, seed=seed)
        return plan.image, plan

    model, levels, truth = two_level_building(layout, kind, thunk)
    ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
    rooms = {s.name: qualify("F1", s.node) for s in levels[1].spaces.values()
             if s.kind == "room"}
    routes = [r for r in truth["routes"] if r["to"] in rooms and r["turns"]
              and r["leg_length_m"] >= LEG_M]
    assert routes, "the layout has rooms round a corner"
    answers = infer_routes(model, [(rooms[r["to"]], ent) for r in routes], load_rules())
    for r, ans in zip(routes, answers):
        kinds = [s.kind for s in ans.steps]
        upper = [s for s in ans.steps[:kinds.index(kind)] if s.kind == "turn"]
        # walked back, each of the truth's turns (entrance -> room) is the other way round
        want = [("left" if a > 0 else "right") for a in reversed(r["turn_angles_deg"])]
        said = [s.direction.split()[-1] for s in upper]
        assert said == want, (r["to"], ans.text())
        assert ans.turns == len([s for s in ans.steps if s.kind == "turn"])


def test_a_turn_beside_another_lift_is_not_named_by_it():
    """A route that boards one lift names no other lift at its turns on that level: the L's
    corner has a second lift beside it, the route takes the one at the entrance; "turn left
    at Lift T ... take Lift S" would send the walker into the wrong lift."""
    import copy
    import math
    from dataclasses import replace

    from kbs.building import join_levels
    from perception.pipeline import perceive_array

    levels, truth = [], None
    for lv in ("F0", "F1"):
        plan = generate(layout="L", seed=4)
        tr = plan.truth
        ann = copy.deepcopy(plan.annotations)
        e = tr["entrances"][0]["px"]
        (x0, y0), (x1, y1), (x2, y2) = tr["corridors"][0]["centerline_px"]
        k = (3.0 if lv == "F0" else 0.0) / tr["m_per_px"] / math.hypot(x1 - x0, y1 - y0)
        # S: the lift the route takes; T: another, on F1 at the corner (1 m short of it),
        # on F0 at the far end of the L (a longer way round: not taken)
        back = 1.0 / tr["m_per_px"] / math.hypot(x1 - x0, y1 - y0)
        t = [x1 - (x1 - x0) * back, y1 - (y1 - y0) * back] if lv == "F1" else \
            [x1 + (x2 - x1) * 0.9, y1 + (y2 - y1) * 0.9]
        ann["links"] = [{"id": "S", "kind": "lift", "name": "Lift S",
                         "px": [e[0] + (x1 - x0) * k, e[1] + (y1 - y0) * k]},
                        {"id": "T", "kind": "lift", "name": "Lift T", "px": t}]
        m = perceive_array(plan.image, tr["m_per_px"], ann, name=f"L_{lv}")
        levels.append(replace(m, level=lv))
        truth = tr
    model = join_levels("tower", levels)
    ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
    rooms = {s.name: qualify("F1", s.node) for s in levels[1].spaces.values()
             if s.kind == "room"}
    far = [r for r in truth["routes"] if r["turns"] and r["leg_length_m"] >= LEG_M
           and r["to"] in rooms]
    answers = infer_routes(model, [(rooms[r["to"]], ent) for r in far], load_rules())
    told = 0
    for r, ans in zip(far, answers):
        kinds = [s.kind for s in ans.steps]
        assert "lift" in kinds, ans.text()
        ride = ans.steps[kinds.index("lift")]
        assert "Lift S" in ride.text, ans.text()
        # the corner's turn is told, and by no other lift's name
        turn = [s for s in ans.steps[:kinds.index("lift")] if s.kind == "turn"]
        assert len(turn) == 1, ans.text()
        assert "Lift T" not in ans.text(), ans.text()
        told += 1
    assert told
