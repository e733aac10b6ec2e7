"""The optimal route: among the k shortest, the fewest turnings (ties: shorter), never a
candidate beyond the length tolerance; editing routing.toml (k, tolerance, preference)
changes the answers accordingly."""

from __future__ import annotations

import shutil

import pytest

from helpers_graph import make_model
from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.engine import infer_route, infer_routes
from kbs.rulebase import default_rules_dir, load_rules
from perception.synth import generate


def rules_with(tmp_path, **routing):
    d = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), d, dirs_exist_ok=True)
    p = d / "routing.toml"
    text = p.read_text()
    for key, value in routing.items():
        old = next(ln for ln in text.splitlines() if ln.startswith(f"{key} ="))
        text = text.replace(old, f"{key} = {value!r}".replace("'", '"'))
    p.write_text(text)
    return load_rules(d)


@pytest.fixture(scope="module")
def loop():
    truth = generate(layout="loop", seed=0).truth
    m = model_from_truth(truth)
    e = entrance_node(m)
    routes = [r for r in truth["routes"] if len(r["alternatives"]) > 1]
    return m, e, routes


def expected_choice(alts, tolerance):
    """From the generator's truth: the fewest turnings among alternatives within tolerance."""
    shortest = min(a["length_m"] for a in alts)
    ok = [a for a in alts if a["length_m"] <= tolerance * shortest + 1e-6]
    return min(ok, key=lambda a: (a["turns"], a["length_m"]))


def test_loop_fewest_turnings_within_tolerance(loop):
    m, e, routes = loop
    answers = infer_routes(m, [(e, room_node(m, r["to"])) for r in routes], load_rules())
    not_shortest = beyond = 0
    for r, ans in zip(routes, answers):
        want = expected_choice(r["alternatives"], 1.3)
        assert (ans.length_m, ans.turns) == pytest.approx((want["length_m"], want["turns"]),
                                                          abs=0.01), r["to"]
        shortest = min(a["length_m"] for a in r["alternatives"])
        fewest = min(a["turns"] for a in r["alternatives"])
        not_shortest += ans.length_m > shortest + 0.01
        beyond += fewest < ans.turns     # a fewer-turn candidate lost: beyond the tolerance
        chosen = [c for c in ans.candidates if c.chosen]
        assert len(chosen) == 1 and chosen[0].nodes == ans.nodes
    assert not_shortest >= 3 and beyond >= 2     # 118, 119, 120 and 117, B


def test_loop_reason_names_turnings_and_length(loop):
    m, e, _ = loop
    ans = infer_route(m, e, room_node(m, "119"), load_rules())
    first, second = ans.candidates
    assert second.chosen and not first.chosen
    assert second.reason == ("chosen: 2 turnings against 4 for route 1 (the shortest, "
                             "11 % shorter)")
    assert first.reason == "beaten by route 2: 2 turnings against 4"
    far = infer_route(m, e, room_node(m, "117"), load_rules())
    assert far.candidates[0].chosen and not far.candidates[1].eligible
    assert far.candidates[1].reason == ("not eligible: 52 % longer than the shortest "
                                        "(tolerance 1.3)")


def test_tighter_tolerance_k1_and_prefer_shortest_give_the_shortest(loop, tmp_path):
    m, e, routes = loop
    pairs = [(e, room_node(m, r["to"])) for r in routes]
    shortest = [min(a["length_m"] for a in r["alternatives"]) for r in routes]
    for rules in (rules_with(tmp_path / "a", tolerance=1.05), rules_with(tmp_path / "b", k=1),
                  rules_with(tmp_path / "c", prefer="shortest")):
        got = [a.length_m for a in infer_routes(m, pairs, rules)]
        assert got == pytest.approx(shortest, abs=0.01)


def zigzags_and_bracket():
    """S -> T by five parallel ways: zig-zags with 3 turnings of 101.3, 101.6, 102.0 and
    102.4 px and a bracket (down, along, up) with 2 turnings of 105 px; 1 px = 0.1 m."""
    pts = {"S": (0.0, 100.0), "T": (100.0, 100.0)}
    edges = []
    for i, a in enumerate((4.0, 4.5, 5.0, 5.5)):
        names = [f"Z{i}a", f"Z{i}b", f"Z{i}c"]
        pts.update({names[0]: (25, 100 - a), names[1]: (50, 100), names[2]: (75, 100 - a)})
        chain = ["S"] + names + ["T"]
        edges += list(zip(chain[:-1], chain[1:]))
    pts.update({"U1": (0, 102.5), "U2": (100, 102.5)})
    edges += [("S", "U1", {"tags": ["construction"]}), ("U1", "U2"), ("U2", "T")]
    return make_model(pts, edges)


def test_k5_finds_the_fewer_turn_route_k3_misses(tmp_path):
    m = zigzags_and_bracket()
    k3 = infer_route(m, "S", "T", load_rules())
    assert (len(k3.candidates), k3.turns) == (3, 3)
    assert k3.nodes == ("S", "Z0a", "Z0b", "Z0c", "T")
    k5 = infer_route(m, "S", "T", rules_with(tmp_path, k=5))
    assert len(k5.candidates) == 5 and k5.turns == 2
    assert k5.nodes == ("S", "U1", "U2", "T") and k5.length_m == pytest.approx(10.5)
    assert k5.candidates[4].reason.startswith("chosen: 2 turnings against 3 for route 1")
    tight = infer_route(m, "S", "T", rules_with(tmp_path / "t", k=5, tolerance=1.02))
    assert tight.nodes == ("S", "Z0a", "Z0b", "Z0c", "T")


def test_a_forbidden_tag_in_policies_changes_the_answer(tmp_path):
    rules = rules_with(tmp_path, k=5)
    with open(rules.dir / "policies.toml", "a") as f:
        f.write('\n[[policy]]\nname = "building works"\napplies_to = "edge"\n'
                'tag = "construction"\naction = "forbid"\n')
    rules = load_rules(rules.dir)
    ans = infer_route(zigzags_and_bracket(), "S", "T", rules)
    assert "U1" not in ans.nodes and ans.turns == 3
    assert all("U1" not in c.nodes for c in ans.candidates)
    (fired,) = [f for f in ans.firings if f.rule == "apply_policy" and "building works" in f.note]
    assert "1 edges forbidden" in fired.note
    last = f"policy[{len(rules.policies) - 1}]"  # the one appended above
    assert fired.source == f"{rules.dir / 'policies.toml'}:{rules.line('policies.toml', last)}"


def test_turning_threshold_decides_what_counts(tmp_path):
    m = zigzags_and_bracket()          # zig-zag turns are 18..25 degrees
    loose = infer_route(m, "S", "T", rules_with(tmp_path, turning_threshold_deg=30, k=5))
    assert loose.turns == 0 and loose.nodes[1] == "Z0a"
