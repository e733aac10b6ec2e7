"""Leaving a room (issue 11, directions a person can follow): a route from a room starts with
the turn the walker makes on stepping out of its door into the corridor ("Leave 104, turn
normal right and go 14 m"), checked against the generator's truth on exact and perceived
graphs. The turn out of the door is said in the first step and is no turning of the route.
"""

from __future__ import annotations

import itertools
import math

import pytest

from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.engine import infer_routes
from kbs.explain import explain_step
from kbs.rulebase import load_rules
from perception.synth import generate


def expected_side(truth, a: str, b: str) -> str | None:
    """The side the walker turns to on leaving room ``a`` for room ``b``, from the truth:
    out of ``a``'s door (from the door in the wall to its corridor's centre line), then
    along that corridor towards ``b``'s door, or the junction when ``b`` is on another
    corridor. None when ``b``'s door (or the junction) is nearer along the corridor than
    the rule base's ``settle_m`` (directions.toml [decisions], 2 m): the heading towards
    it does not stay changed for that long, so the turn out of the door and the turn back
    at it are one group of bends (issue 11, a turn is a heading that changes and stays
    changed over settle_m; docs/angles.md, "Where the door count restarts and how the
    leave turn is measured")."""
    rooms = {r["name"]: r for r in truth["rooms"]}
    doors = {d["id"]: d for d in truth["doors"]}
    da, db = doors[rooms[a]["doors"][0]], doors[rooms[b]["doors"][0]]
    p = da["projection_px"]
    if db["corridor"] == da["corridor"]:
        towards = db["projection_px"]
    else:
        towards = next(j["px"] for j in truth["junctions"]
                       if {da["corridor"], db["corridor"]} <= set(j["corridors"]))
    out = (p[0] - da["centre_px"][0], p[1] - da["centre_px"][1])
    along = (towards[0] - p[0], towards[1] - p[1])
    if math.hypot(*along) * truth["m_per_px"] < load_rules().decision("settle_m"):
        return None
    # rows grow downwards: a clockwise turn on screen (positive cross product) is right
    return "right" if out[0] * along[1] - out[1] * along[0] > 0 else "left"


def pairs(truth, n: int = 30):
    names = [r["name"] for r in truth["rooms"] if len(r["doors"]) == 1]
    got = [(a, b) for a, b in itertools.permutations(names, 2)
           if expected_side(truth, a, b) is not None]
    return got[:: max(1, len(got) // n)]


@pytest.mark.parametrize("layout,opts", [
    ("straight", {}),                       # doors on both sides of one corridor
    ("T", {"rotation_deg": 20.0}),          # towards the junction, rotated
    ("cross", {}),
])
def test_the_first_step_turns_out_of_the_door_as_the_truth(layout, opts):
    truth = generate(layout=layout, seed=1, **opts).truth
    m = model_from_truth(truth)
    todo = pairs(truth)
    answers = infer_routes(m, [(room_node(m, a), room_node(m, b)) for a, b in todo], load_rules())
    for (a, b), ans in zip(todo, answers):
        side = expected_side(truth, a, b)
        first = ans.steps[0]
        assert first.text.startswith(f"Leave {a}, turn "), (a, b, first.text)
        assert first.text.split(" and go ")[0].endswith(side), (a, b, first.text)
        assert (first.angle_deg > 0) == (side == "right"), (a, b, first.angle_deg)
        # said in the start step, and no turning of the route
        assert first.kind == "walk" and ans.turns == sum(s.kind == "turn" for s in ans.steps)
    # `cogmap why --step 1` shows the firing that worded the turn out of the door
    why = explain_step(answers[0], 1)
    assert "the turn out of the origin room's door" in why and "kind=leave" in why


def test_a_route_from_the_entrance_starts_without_leaving():
    truth = generate(layout="T", seed=1).truth
    m = model_from_truth(truth)
    ans = infer_routes(m, [(entrance_node(m), room_node(m, truth["routes"][0]["to"]))],
                       load_rules())[0]
    assert ans.steps[0].text.startswith("Start at entrance and go")


def test_perceived_plan_leaves_each_room_to_the_side_of_the_truth():
    from perception.pipeline import perceive_array

    plan = generate(layout="T", seed=2, rotation_deg=30.0)
    truth = plan.truth
    m = perceive_array(plan.image, truth["m_per_px"], plan.annotations, name="T")
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    todo = [(a, b) for a, b in pairs(truth, 16) if a in rooms and b in rooms]
    assert len(todo) >= 10
    answers = infer_routes(m, [(rooms[a], rooms[b]) for a, b in todo], load_rules())
    for (a, b), ans in zip(todo, answers):
        head = ans.steps[0].text.split(" and go ")[0]
        assert head.startswith(f"Leave {a}, turn ") and head.endswith(expected_side(truth, a, b)), \
            (a, b, ans.steps[0].text)


def test_a_rule_base_without_start_turn_keeps_working(tmp_path):
    import shutil

    d = tmp_path / "rules"
    shutil.copytree(load_rules().dir, d)
    f = d / "directions.toml"
    f.write_text("\n".join(line for line in f.read_text().splitlines()
                           if not line.startswith("start_turn")) + "\n")
    rules = load_rules(d)
    truth = generate(layout="straight", seed=1).truth
    m = model_from_truth(truth)
    a, b = pairs(truth, 1)[0]
    ans = infer_routes(m, [(room_node(m, a), room_node(m, b))], rules)[0]
    assert ans.steps[0].text.startswith(f"Leave {a}, turn ")


def test_two_bends_the_walked_path_puts_within_a_corner_are_one_turn():
    """A corner the centre line draws as two bends on either side of a bay (3.2 m apart
    along the centre line, 1.7 m along the walked path: the NLB floor's exit from room A)
    is one turn of their summed angle; without the walked distances they stay two."""
    from kbs.directions import plan_instructions

    nodes = ["A", "D1", "B", "D2", "C", "E"]
    cum = [0.0, 3.0, 4.6, 6.2, 20.0, 23.0]
    angles = [-16.0, 0.0, -58.0, 0.0]     # at D1, B, D2, C
    args = (nodes, cum, angles, 0, 5, {}, [2.0] * 6, 15.0, lambda a: abs(a) < 15.0)
    two, _ = plan_instructions(*args, walked_turn=lambda a, b, g, chord_m=None: -70.0)
    assert [(x.node, x.kind) for x in two] == [("D1", "turn"), ("D2", "turn")]
    walked = {1: 3.0, 3: 4.7}
    one, _ = plan_instructions(*args, walked_turn=lambda a, b, g, chord_m=None: -70.0,
                               walked_m=lambda i: walked.get(i, cum[i]))
    assert [(x.node, x.kind, x.angle_deg) for x in one] == [("D2", "turn", -74.0)]
