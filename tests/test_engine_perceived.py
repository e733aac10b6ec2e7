"""End to end on perceived plans: generated images -> perception -> the engine, answers
equal to the generator's ground truth (optimal choice, turnings, door side and ordinal);
and the turn measurement survives perception's near-duplicate nodes."""

from __future__ import annotations

import pytest

from helpers_graph import make_model
from kbs.engine import infer_route, infer_routes
from kbs.rulebase import load_rules
from perception.synth import generate

from helpers_truth_graph import optimal


@pytest.mark.parametrize("layout,opts", [
    ("loop", {}), ("loop", {"rotation_deg": 30.0}), ("office", {"noise": 0.5}),
    ("cross", {"rotation_deg": -60.0, "noise": 0.3}), ("T", {"style": "occupancy"}),
])
def test_perceived_plans_answer_as_the_ground_truth(layout, opts):
    from perception.pipeline import perceive_array

    plan = generate(layout=layout, seed=2, **opts)
    truth = plan.truth
    m = perceive_array(plan.image, truth["m_per_px"], plan.annotations, name=layout)
    entrance = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    routes = [r for r in truth["routes"] if r["to"] in rooms]
    assert len(routes) == len(truth["routes"])
    answers = infer_routes(m, [(entrance, rooms[r["to"]]) for r in routes], load_rules())
    for r, ans in zip(routes, answers):
        want = optimal(r)
        td = ans.target_door
        assert (ans.turns, td.side, td.ordinal) == (want["turns"], want["side"],
                                                    want["ordinal_from_turn"]), r["to"]
        assert ans.centreline_length_m == pytest.approx(want["length_m"], abs=1.0), r["to"]
        # the walked path is the centre line pulled taut: never longer, and every step's
        # distance is walked
        assert ans.length_m <= ans.centreline_length_m + 1e-6, r["to"]
        assert sum(s.distance_m for s in ans.steps) <= ans.length_m + 1e-6, r["to"]


def test_a_split_junction_is_one_place():
    """A corridor east with a junction perception split into J1/J2 3 cm apart (off the line
    by 2 cm): no turn, the junction passed straight on is said once; the same split at a
    right-angle corner: one turn of 90 degrees."""
    pts = {"A": (0, 100), "J1": (100, 100), "J2": (100.6, 100.4), "B": (200, 100),
           "S": (100.3, 300)}
    straight = make_model(pts, [("A", "J1"), ("J1", "J2"), ("J2", "B"), ("J2", "S")],
                          m_per_px=0.05, kinds={"J1": "junction", "J2": "junction"})
    ans = infer_route(straight, "A", "B", load_rules())
    assert ans.turns == 0
    assert [s.direction for s in ans.steps] == ["start", "continue", "arrive"]
    assert ans.steps[1].node == "J2" and ans.steps[1].text.startswith("Continue straight past")
    corner = make_model({"A": (0, 100), "J1": (100, 100), "J2": (100.4, 100.6),
                         "C": (100.4, 300), "E": (200, 100)},
                        [("A", "J1"), ("J1", "J2"), ("J2", "C"), ("J1", "E")],
                        m_per_px=0.05, kinds={"J1": "junction", "J2": "junction"})
    ans = infer_route(corner, "A", "C", load_rules())
    turns = [s for s in ans.steps if s.direction not in ("start", "arrive")]
    assert ans.turns == 1 and len(turns) == 1
    assert turns[0].direction == "normal right" and turns[0].angle_deg == pytest.approx(90, abs=1)
