"""The engine's answers on exact graphs of generated plans equal the generator's ground
truth: length, turnings and their angles, the target door's side and ordinal (counted from
the last turning), and one turn step per turning with the word of its angle."""

from __future__ import annotations

import pytest

from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.synth import generate


def word(angle):
    a, side = abs(angle), ("left" if angle < 0 else "right")
    return "straight" if a < 15 else f"light {side}" if a < 30 else \
        f"normal {side}" if a < 135 else f"hard {side}"


@pytest.mark.parametrize("layout,opts", [
    ("straight", {}), ("L", {}), ("T", {"rotation_deg": 20.0}), ("cross", {}),
    ("office", {}), ("widths", {}), ("oblique", {}), ("floor", {"n_rooms": 24}),
])
def test_routes_match_ground_truth(layout, opts):
    truth = generate(layout=layout, seed=1, **opts).truth
    m = model_from_truth(truth)
    e = entrance_node(m)
    routes = truth["routes"]
    assert routes
    answers = infer_routes(m, [(e, room_node(m, r["to"])) for r in routes], load_rules())
    for r, ans in zip(routes, answers):
        assert ans.length_m == pytest.approx(r["length_m"], abs=0.01), r["to"]
        assert ans.turns == r["turns"], r["to"]
        td = ans.target_door
        assert (td.door, td.side, td.ordinal) == (r["target_door"], r["side"],
                                                  r["ordinal_from_turn"]), r["to"]
        turn_steps = [s for s in ans.steps if s.direction not in ("start", "arrive", "continue")]
        assert [s.direction for s in turn_steps] == [word(a) for a in r["turn_angles_deg"]]
        # one truth: the summary's turnings are the turn steps
        assert ans.turns == len(turn_steps)
        # every junction the route passes straight on is said (a run of them, with no turn
        # between, by one "continue ... past n junctions" at its first), nothing else is
        junctions = {(round(j["px"][0], 1), round(j["px"][1], 1)) for j in truth["junctions"]}
        at = {s.node: s for s in ans.steps[1:-1]}
        said, counted = False, 0
        for n in ans.nodes[1:-1]:
            step = at.get(n)
            is_junction = (round(m.nodes[n].px[0], 1), round(m.nodes[n].px[1], 1)) in junctions
            if step is not None:
                said = step.direction == "continue"
                assert not said or is_junction, r["to"]
            if is_junction and (step is None or step.direction == "continue"):
                assert said, (r["to"], n)
                counted += 1
        assert counted == sum(int(s.text.split("past ")[1].split()[0])
                              if "junctions" in s.text else 1
                              for s in ans.steps if s.direction == "continue"), r["to"]
        assert [s.angle_deg for s in turn_steps] == pytest.approx(r["turn_angles_deg"], abs=0.01)
        assert sum(s.distance_m for s in ans.steps) == pytest.approx(r["corridor_length_m"],
                                                                     abs=0.01)
        assert ans.waypoints_px[0] == pytest.approx(r["waypoints_px"][0])
        assert ans.waypoints_px[-1] == pytest.approx(r["waypoints_px"][-1])
