"""One truth in text, JSON and picture (issue 11): the summary's turnings are the turn steps
and `turns` in --json; the target door's side and ordinal are the same in the text, the JSON,
the picture's L/R labels and `cogmap why --door`, and equal the generator's ground truth on
doors on both sides, doors across a junction and target doors reached through a turn.
Steps only where a choice is made: a 210 m concourse weaving round seating is at most three
steps; a route that overshoots a junction and comes back is one right turn, no U-turn; a
150-degree corner drawn as two bends is one hard turn."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bench.directions_truth import sharp_corner
from helpers_graph import make_model
from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs import doors as doormod
from kbs import render
from kbs.directions import ordinal
from kbs.engine import infer_route, infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules
from perception.synth import generate


def turn_steps(ans):
    return [s for s in ans.steps if s.kind == "turn"]


def summary_turnings(ans) -> int:
    return int(re.search(r"(\d+) turnings?\.$", ans.text()).group(1))


@pytest.mark.parametrize("layout,opts", [
    ("straight", {}),                       # doors on both sides
    ("T", {"rotation_deg": 20.0}),          # doors across a junction
    ("cross", {}),                          # passed straight on and turned at
    ("L", {}),                              # target doors reached through a turn
    ("office", {}), ("floor", {"n_rooms": 24}),
])
def test_text_json_picture_and_why_agree_with_the_ground_truth(layout, opts):
    truth = generate(layout=layout, seed=1, **opts).truth
    m = model_from_truth(truth)
    e = entrance_node(m)
    routes = truth["routes"]
    answers = infer_routes(m, [(e, room_node(m, r["to"])) for r in routes], load_rules())
    kinds = set()
    for r, ans in zip(routes, answers):
        js = ans.to_json()
        n = len(turn_steps(ans))
        assert ans.turns == n == js["turns"] == summary_turnings(ans) == r["turns"], r["to"]
        assert [s["kind"] for s in js["steps"]].count("turn") == n
        td = ans.target_door
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), r["to"]
        assert js["target_door"]["side"] == td.side and js["target_door"]["ordinal"] == td.ordinal
        assert ans.steps[-1].text.endswith(f"{ordinal(td.ordinal)} door on your {td.side}")
        # the picture's labels come from the same count: the target's own label, and the
        # doors on its side since the last turn numbered 1..ordinal in walking order
        restarts = {ans.nodes.index(s.node) for s in turn_steps(ans)}
        passed = doormod.passed_doors(m, list(ans.nodes), restarts)
        tgt = [p for p in passed if p.door == td.door]
        assert [p.label for p in tgt] == [f"{td.side[0].upper()}{td.ordinal}"], r["to"]
        last = max(restarts, default=-1)
        same = [p.door for p in passed if p.index >= last and p.side == td.side]
        assert same.index(td.door) + 1 == td.ordinal
        assert dict(render.route_doors(m, ans))[td.door] == tgt[0].label
        # `cogmap why --door` says the same
        assert f"is the {td.ordinal}" in explain_door(ans) and f"on your {td.side}" in explain_door(ans)
        # every numbered step of the picture starts at a node of the route, in walking order
        at = [ans.nodes.index(s.node) for s in ans.steps[:-1]]
        assert at == sorted(at)
        kinds.add(td.side)
        if turn_steps(ans) and ans.nodes.index(turn_steps(ans)[-1].node) > 0:
            kinds.add("through a turn")
    if layout == "straight":
        assert kinds >= {"left", "right"}
    if layout == "L":
        assert "through a turn" in kinds


def test_overshoot_and_back_is_one_right_turn():
    """The lab example: heading east, the route passes junction J1, overshoots to J2 0.22 m
    on, comes back 1 m (-179 degrees) and turns south: the walker turns right once."""
    pts = {"A": (0, 100), "J1": (100, 100), "J2": (104.4, 100), "K": (84.4, 100.4),
           "B": (84.4, 300), "N": (100, 0), "E": (300, 100)}
    m = make_model(pts, [("A", "J1"), ("J1", "J2"), ("J2", "K"), ("K", "B"), ("J1", "N"),
                         ("J2", "E")], m_per_px=0.05,
                   kinds={"J1": "junction", "J2": "junction", "K": "turning"})
    ans = infer_route(m, "A", "B", load_rules())
    assert ans.nodes == ("A", "J1", "J2", "K", "B")
    (turn,) = turn_steps(ans)
    assert turn.direction == "normal right" and turn.angle_deg == pytest.approx(91, abs=2)
    assert ans.turns == 1 and all(abs(s.angle_deg) < 170 for s in ans.steps)
    merged = [a for f in ans.firings if f.rule == "route_turns" for a in f.asserted
              if "MergedBends(" in a]
    assert merged and "J2 +179" in merged[0] and "at=J1" in merged[0]


def test_a_150_degree_corner_in_two_bends_is_one_hard_turn():
    """A 2 m corridor's 150-degree corner drawn as two 75-degree bends 1 m apart."""
    mpp = 0.05
    th = np.radians(75)
    a, b = (0.0, 500.0), (200.0, 500.0)
    c = (b[0] + 20 * np.cos(th), b[1] + 20 * np.sin(th))          # 1 m on, 75 deg right
    d = (c[0] + 200 * np.cos(2 * th), c[1] + 200 * np.sin(2 * th))  # another 75 deg
    m = make_model({"A": a, "B": b, "C": c, "D": d}, [("A", "B"), ("B", "C"), ("C", "D")],
                   m_per_px=mpp, kinds={"B": "turning", "C": "turning"})
    ans = infer_route(m, "A", "D", load_rules())
    (turn,) = turn_steps(ans)
    assert turn.direction == "hard right" and turn.angle_deg == pytest.approx(150, abs=0.5)
    assert ans.turns == 1 == summary_turnings(ans)


def test_bends_farther_apart_than_the_settle_distance_stay_two_turns():
    """Two 75-degree corners 5 m apart in a 2 m corridor are two turns: merging is a rule
    with a distance, not a habit."""
    th = np.radians(75)
    a, b = (0.0, 500.0), (200.0, 500.0)
    c = (b[0] + 100 * np.cos(th), b[1] + 100 * np.sin(th))
    d = (c[0] + 200 * np.cos(2 * th), c[1] + 200 * np.sin(2 * th))
    m = make_model({"A": a, "B": b, "C": c, "D": d}, [("A", "B"), ("B", "C"), ("C", "D")],
                   m_per_px=0.05, kinds={"B": "turning", "C": "turning"})
    ans = infer_route(m, "A", "D", load_rules())
    assert [s.direction for s in turn_steps(ans)] == ["normal right", "normal right"]


def concourse(obstacles: bool = True):
    """A generated 210 m concourse 10 m wide, rooms on both sides, with blocks of seating
    (walls in the image) staggered along it."""
    plan = generate(layout="straight", seed=3, corridor_width_m=10.0, rooms_per_side=50,
                    m_per_px=0.05)
    img, tr = plan.image.copy(), plan.truth
    mpp = tr["m_per_px"]
    (x0, y0), (x1, _) = tr["corridors"][0]["centerline_px"][0], tr["corridors"][0]["centerline_px"][-1]
    rng = np.random.default_rng(0)
    for k, x in enumerate(np.arange(x0 + 15 / mpp, x1 - 10 / mpp, 9 / mpp) if obstacles else []):
        off = (2.2 if k % 2 else -2.2) / mpp + rng.uniform(-0.5, 0.5) / mpp
        w, h = rng.uniform(2, 4) / mpp, rng.uniform(1.0, 1.6) / mpp
        r0, c0 = int(y0 + off - h / 2), int(x - w / 2)
        img[r0:int(r0 + h), c0:int(c0 + w)] = 0
    return img, plan


def concourse_walks():
    """The perceived :func:`concourse` and its truth's routes of 200 m or more from the
    entrance: ``(truth, [(route, answer), ...])``."""
    from perception.pipeline import perceive_array

    img, plan = concourse()
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="concourse")
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    far = [r for r in tr["routes"] if r["length_m"] >= 200]
    return tr, [(r, infer_route(m, ent, rooms[r["to"]], load_rules())) for r in far]


def test_a_straight_concourse_walk_is_at_most_three_steps():
    tr, walks = concourse_walks()
    assert len(walks) >= 4
    for r, ans in walks:
        assert len(ans.steps) <= 3, (r["to"], [s.text for s in ans.steps])
        assert ans.turns == len(turn_steps(ans)) == summary_turnings(ans)
        assert all(abs(s.angle_deg) < 170 for s in ans.steps)
        assert ans.target_door.side == r["side"]
        # the walked path crosses the hall straighter than the weaving centre line
        assert ans.length_m < ans.centreline_length_m
        start, end = np.array(ans.waypoints_px[0]), np.array(ans.waypoints_px[-1])
        assert ans.length_m >= np.hypot(*(end - start)) * tr["m_per_px"] - 1e-6


def corner_150():
    th = np.radians(75)
    a, b = (0.0, 500.0), (200.0, 500.0)
    c = (b[0] + 20 * np.cos(th), b[1] + 20 * np.sin(th))
    d = (c[0] + 200 * np.cos(2 * th), c[1] + 200 * np.sin(2 * th))
    return make_model({"A": a, "B": b, "C": c, "D": d}, [("A", "B"), ("B", "C"), ("C", "D")],
                      m_per_px=0.05, kinds={"B": "turning", "C": "turning"})


def test_the_merging_distance_is_a_rule_and_the_trace_names_it(tmp_path):
    import shutil

    from kbs.rulebase import default_rules_dir

    d = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), d)
    p = d / "directions.toml"
    p.write_text(p.read_text().replace("settle_m = 2.0", "settle_m = 0.5")
                 .replace("merge_widths = 1.0", "merge_widths = 0.0")
                 .replace("continue straight past the junction", "keep going"))
    rules = load_rules(d)
    ans = infer_route(corner_150(), "A", "D", rules)
    assert [s.direction for s in turn_steps(ans)] == ["normal right", "normal right"]
    # with the defaults the firing that merged them names the [decisions] line
    ans = infer_route(corner_150(), "A", "D", load_rules())
    (f,) = [f for f in ans.firings if f.rule == "route_turns"]
    line = load_rules().line("directions.toml", "decisions.settle_m")
    assert f.source == f"rules/directions.toml:{line}"
    assert "merged B +75 C +75 into +150 at" in f.note
    # and the continue wording comes from the rule file
    pts = {"A": (0, 100), "J": (100, 100), "B": (200, 100), "S": (100, 300)}
    m = make_model(pts, [("A", "J"), ("J", "B"), ("J", "S")], m_per_px=0.05,
                   kinds={"J": "junction"})
    steps = infer_route(m, "A", "B", rules).steps
    assert [s.text for s in steps[:2]] == ["Start at A and go 5 m", "Keep going and go 5 m"]


def test_a_turn_names_the_landmark_beside_it():
    """Turning left at a corner with the kitchen's door 1 m before it, and right at a corner
    with a lift beside it; a numbered room is no landmark, nor the target itself."""
    pts = {"A": (0, 500), "Q": (100, 500), "K": (190, 500), "B": (200, 500), "C": (200, 300),
           "L": (215, 285), "D": (400, 300)}
    m = make_model(pts, [("A", "Q"), ("Q", "K"), ("K", "B"), ("B", "C"), ("C", "D"),
                         ("C", "L")],
                   m_per_px=0.05, kinds={"B": "turning", "C": "junction", "L": "lift",
                                         "A": "entrance", "Q": "waypoint"},
                   rooms={"kitchen": ("K", (190, 600)), "112": ("Q", (100, 600)),
                          "meeting room": ("D", (400, 200))})
    ans = infer_route(m, "A", "R:meeting room", load_rules())
    texts = [s.text for s in ans.steps]
    assert texts[1].startswith("Turn normal left at the kitchen and go")
    assert texts[2].startswith("Turn normal right at the lift and go")
    assert ans.turns == 2
    (f,) = [f for f in ans.firings if f.rule == "compose_steps"]
    assert "B at the kitchen" in f.note and "C at the lift" in f.note


def test_the_start_is_no_landmark_of_the_turn_after_it():
    """Leaving the entrance and turning 2 m on: the turn is not "at the entrance" the walker
    just left (floor848 from look-at-real-plans said so), though an entrance is a landmark
    kind; another entrance beside a later turn still names it."""
    pts = {"A": (0, 500), "B": (40, 500), "C": (40, 200), "E": (55, 185), "D": (300, 200)}
    m = make_model(pts, [("A", "B"), ("B", "C"), ("C", "D"), ("C", "E")],
                   m_per_px=0.05, kinds={"A": "entrance", "B": "turning", "C": "junction",
                                         "E": "entrance"},
                   rooms={"meeting room": ("D", (300, 100))})
    texts = [s.text for s in infer_route(m, "A", "R:meeting room", load_rules()).steps]
    assert texts[1].startswith("Turn normal left and go"), texts
    assert texts[2].startswith("Turn normal right at the entrance and go"), texts


def test_the_lift_left_is_no_landmark_by_its_cabin_node():
    """Starting at a lift's landing and turning 2 m on beside the lift's cabin node, which
    carries the lift's name too (an Open-RMF lift: hotel L2 said "start at Lift2 ... turn
    normal left at the Lift2"): the turn names no landmark."""
    from dataclasses import replace

    pts = {"A": (0, 500), "B": (40, 500), "L": (30, 520), "C": (40, 200), "D": (300, 200)}
    m = make_model(pts, [("A", "B"), ("B", "C"), ("C", "D"), ("A", "L")],
                   m_per_px=0.05, kinds={"A": "waypoint", "B": "turning", "C": "turning",
                                         "L": "lift"},
                   rooms={"meeting room": ("D", (300, 100))})
    m.nodes["A"] = replace(m.nodes["A"], name="Lift2")
    m.nodes["L"] = replace(m.nodes["L"], name="Lift2")
    texts = [s.text for s in infer_route(m, "A", "R:meeting room", load_rules()).steps]
    assert texts[1].startswith("Turn normal left and go"), texts
    m.nodes["A"] = replace(m.nodes["A"], name="landing")   # another place: a landmark
    texts = [s.text for s in infer_route(m, "A", "R:meeting room", load_rules()).steps]
    # a name holding a digit is a label, said without "the" (as "take Lift2 up to L3")
    assert texts[1].startswith("Turn normal left at Lift2 and go"), texts


@pytest.mark.parametrize("layout,opts", [
    ("L", {"rotation_deg": 30.0}), ("office", {"noise": 0.5}),
    ("cross", {"rotation_deg": -60.0, "noise": 0.3}), ("T", {"style": "occupancy"}),
])
def test_one_truth_on_perceived_plans(layout, opts):
    """The same agreement on what perception built from the generated images, with the
    walked path: no step and no walked-path vertex reverses by 170 degrees or more."""
    from perception.pipeline import perceive_array
    from test_engine_perceived import optimal

    plan = generate(layout=layout, seed=2, **opts)
    truth = plan.truth
    m = perceive_array(plan.image, truth["m_per_px"], plan.annotations, name=layout)
    entrance = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    routes = [r for r in truth["routes"] if r["to"] in rooms]
    answers = infer_routes(m, [(entrance, rooms[r["to"]]) for r in routes], load_rules())
    for r, ans in zip(routes, answers):
        want = optimal(r)
        td = ans.target_door
        assert ans.turns == len(turn_steps(ans)) == ans.to_json()["turns"] == summary_turnings(ans)
        assert (ans.turns, td.side, td.ordinal) == (want["turns"], want["side"],
                                                    want["ordinal_from_turn"]), r["to"]
        restarts = {ans.nodes.index(s.node) for s in turn_steps(ans)}
        (lab,) = [p.label for p in doormod.passed_doors(m, list(ans.nodes), restarts)
                  if p.door == td.door]
        assert lab == f"{td.side[0].upper()}{td.ordinal}" == dict(render.route_doors(m, ans))[td.door]
        assert all(abs(s.angle_deg) < 170 for s in ans.steps)
        wp = np.asarray(ans.waypoints_px)
        d1, d2 = wp[1:-1] - wp[:-2], wp[2:] - wp[1:-1]
        ang = np.degrees(np.arctan2(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0], (d1 * d2).sum(1)))
        assert (np.abs(ang) < 170).all(), r["to"]
        assert ans.length_m <= ans.centreline_length_m + 1e-6


def test_a_lift_between_levels_is_a_decision_point_not_a_junction():
    """Edges of kinds the engine does not know (the lead's multi-level "lift"/"stairs") end
    a walk: a step at the lift, worded as taking it, never "past the junction"."""
    pts = {"A": (0, 100), "L1": (100, 100), "L2": (100, 100.5), "B": (300, 100)}
    m = make_model(pts, [("A", "L1"), ("L1", "L2", {"kind": "lift"}), ("L2", "B")],
                   m_per_px=0.05, kinds={"L1": "waypoint", "L2": "waypoint"})
    ans = infer_route(m, "A", "B", load_rules())
    assert [s.kind for s in ans.steps] == ["walk", "continue", "arrive"]
    assert ans.steps[1].text.startswith("Take the lift and go") and ans.turns == 0


def test_junctions_passed_one_after_another_are_one_step():
    """Three side corridors passed straight on, then a right turn: one continue step that
    counts them, then the turn; the summary counts one turning."""
    pts = {"A": (0, 100), "J1": (100, 100), "J2": (200, 100), "J3": (300, 100),
           "C": (400, 100), "B": (400, 300),
           "S1": (100, 0), "S2": (200, 0), "S3": (300, 0)}
    m = make_model(pts, [("A", "J1"), ("J1", "J2"), ("J2", "J3"), ("J3", "C"), ("C", "B"),
                         ("J1", "S1"), ("J2", "S2"), ("J3", "S3")], m_per_px=0.05,
                   kinds={"C": "turning"})
    ans = infer_route(m, "A", "B", load_rules())
    assert [s.text for s in ans.steps[:3]] == [
        "Start at A and go 5 m", "Continue straight past 3 junctions and go 15 m",
        "Turn normal right and go 10 m"]
    assert ans.steps[1].node == "J1" and ans.turns == 1 == summary_turnings(ans)


def test_a_room_crossed_on_the_way_turns_at_its_doors_and_its_door_is_not_passed():
    """A corridor east, through room X (in by one door, out by another) to a second corridor
    and the target: the turns are at X's doors (the walker crosses X door to door, never via
    its centre), X's entry door is walked through, not passed, and the picture labels the
    target door as the text counts it."""
    import math

    from cognitive_map import Door, Edge

    pts = {"A": (0, 100), "Q": (100, 100), "K1": (200, 100), "K2": (300, 200),
           "T": (500, 200)}
    m = make_model(pts, [("A", "Q"), ("Q", "K1"), ("K2", "T")],
                   m_per_px=0.05, kinds={"A": "entrance", "Q": "door", "K1": "door",
                                         "K2": "door", "T": "door"},
                   rooms={"q": ("Q", (100, 0)), "X": ("K1", (200, 200)),
                          "Y": ("T", (500, 300))})
    c = (266.7, 200.0)
    m.doors["D:X2"] = Door("D:X2", c, m.scale.to_m(c), 0.9, ("C1", "S:X"), node="K2")
    x, k2 = m.nodes["R:X"].px, m.nodes["K2"].px
    m.edges["W:X2"] = Edge("W:X2", "K2", "R:X", math.dist(x, k2) * 0.05, 1.0, (k2, x),
                           kind="doorway")
    ans = infer_route(m, "A", "R:Y", load_rules())
    assert ans.nodes == ("A", "Q", "K1", "R:X", "K2", "T", "R:Y")
    steps = [(s.node, s.direction) for s in ans.steps]
    assert steps == [("A", "start"), ("K1", "normal right"), ("K2", "normal left"),
                     ("R:Y", "arrive")]
    td = ans.target_door
    assert (td.door, td.side, td.ordinal) == ("D:Y", "right", 1)
    labels = dict(render.route_doors(m, ans))
    assert labels["D:Y"] == "R1" and "D:X" not in labels


def test_a_plan_too_large_for_one_distance_transform_is_walked_on_a_coarser_grid(monkeypatch):
    """Above the whole-plan limit the route's window is block-reduced: the walked path stays
    inside the free space, never longer than the centre line, and close to the full-size one."""
    from kbs import walked

    plan = generate(layout="L", seed=1)
    from perception.pipeline import perceive_array

    m = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations, name="L")
    ent = next(e.node for e in m.entrances.values())
    room = next(s.node for s in m.spaces.values() if s.kind == "room" and s.name == plan.truth["routes"][-1]["to"])
    full = infer_route(m, ent, room, load_rules())
    monkeypatch.setattr(walked, "WHOLE_PLAN_MAX_PX", 20_000)
    coarse = infer_route(m, ent, room, load_rules())
    assert coarse.length_m <= coarse.centreline_length_m + 1e-6
    assert coarse.length_m == pytest.approx(full.length_m, rel=0.03)
    lab = np.asarray(m.labels)
    for c, r in coarse.waypoints_px:
        assert lab[int(round(r)), int(round(c))] > 0


@pytest.mark.parametrize("turn,word", [(150, "hard right"), (165, "hard right"),
                                       (-150, "hard left"), (120, "normal right"),
                                       (-100, "normal left")])
def test_a_sharp_corner_through_perception_is_one_turn_of_its_word(turn, word):
    """A 2 m corridor drawn with one corner of a known angle (15 m legs, 0.05 m/px),
    perceived: one turn step whose word is the band of the drawn angle, however the medial
    axis splits the corner."""
    m, s, t = sharp_corner(turn)
    ans = infer_route(m, s, t, load_rules())
    (step,) = turn_steps(ans)
    assert step.direction == word and step.angle_deg == pytest.approx(turn, abs=5)
    assert ans.turns == 1 == summary_turnings(ans)


def test_a_place_for_robots_is_no_landmark():
    """An Open-RMF building names its robots' places (chargers, cleaning zones) like any
    other; the hotel said "turn normal right at the clean_waiting_area". A named place with
    a tag of `[landmarks] not_tags` names no turn; without the tag it does."""
    from dataclasses import replace

    from cognitive_map import Entrance

    pts = {"A": (0, 500), "B": (40, 500), "C": (40, 200), "E": (55, 185), "D": (300, 200)}

    def route(tags):
        m = make_model(pts, [("A", "B"), ("B", "C"), ("C", "D"), ("C", "E")],
                       m_per_px=0.05, kinds={"A": "entrance", "B": "turning", "C": "junction",
                                             "E": "entrance"},
                       rooms={"meeting room": ("D", (300, 100))})
        m.nodes["E"] = replace(m.nodes["E"], name="clean_waiting_area")
        m.entrances["EN9"] = Entrance(id="EN9", name="clean_waiting_area", px=pts["E"],
                                      node="E", tags=frozenset(tags))
        return [s.text for s in infer_route(m, "A", "R:meeting room", load_rules()).steps]

    assert route({"cleaning_zone"})[2].startswith("Turn normal right and go")
    assert route(set())[2].startswith("Turn normal right at the clean_waiting_area and go")
