"""`cogmap rules graph`: the rule network is derived from the rules' patterns and the
declarations next to them, and those declarations match what the rules assert and match
in real runs."""

from __future__ import annotations

import re

import cv2
import pytest

from helpers_graph import make_model
from helpers_truth_graph import entrance_node, model_from_truth
from kbs.cli import main
from kbs.engine import RouteEngine, rule_names
from kbs.errors import UserError
from kbs.rule_network import GIVEN, rule_network
from kbs.rulebase import load_rules
from perception.synth import generate

_TYPE = re.compile(r"^f-\d+ (\w+)\(")


def _type(desc: str) -> str:
    return _TYPE.match(desc).group(1)


@pytest.fixture(scope="module")
def firings():
    """Firings of requests that reach every rule: doors and no door, policies applied and
    skipped, a request with no route."""
    rules = load_rules()
    out = []
    for layout, opts in (("office", {}), ("loop", {}), ("floor", {"n_rooms": 12})):
        m = model_from_truth(generate(layout=layout, seed=0, **opts).truth)
        e = entrance_node(m)
        eng = RouteEngine(m, rules)
        for r in [n.id for n in m.nodes.values() if n.kind == "room"][:6]:
            eng.ask(e, r)
            out += eng.firings
        eng.ask(e, next(n.id for n in m.nodes.values() if n.kind in ("junction", "turning")))
        out += eng.firings
    # two eligible candidates (stairs straight on, a detour with two turnings): one beats
    pts = {"A": (0, 100), "B": (100, 100), "C": (0, 130), "D": (100, 130)}
    m = make_model(pts, [("A", "B", {"tags": ["stairs"]}), ("A", "C"), ("C", "D"), ("D", "B")])
    eng = RouteEngine(m, rules)
    eng.ask("A", "B")
    out += eng.firings
    # a jog that cancels (dropped) and two 45-degree bends 1.4 m apart (merged)
    pts = {"A": (0, 100), "B": (100, 100), "C": (110, 103), "D": (120, 100), "E": (200, 100),
           "F": (210, 110), "G": (210, 200)}
    m = make_model(pts, list(zip("ABCDEF", "BCDEFG")))
    eng = RouteEngine(m, rules)
    eng.ask("A", "G")
    out += eng.firings
    pts = {"A": (0, 100), "B": (100, 100)}
    m = make_model(pts, [("A", "B", {"tags": ["stairs"]})])
    eng = RouteEngine(m, rules)
    with pytest.raises(UserError, match="no walkable route"):
        eng.ask("A", "B", "wheelchair")
    return out + eng.firings


def test_declarations_match_what_the_rules_do(firings):
    net = {n.name: n for n in rule_network()}
    assert set(net) == set(rule_names())
    asserted: dict[str, set] = {k: set() for k in net}
    for f in firings:
        n = net[f.rule]
        for a in f.asserted:
            assert _type(a) in n.produces, (f.rule, a)
            asserted[f.rule].add(_type(a))
        for m in f.matched:
            assert _type(m) in n.consumes + n.gathers, (f.rule, m)
    # every rule fired, and every fact type it says it produces was seen
    for name, n in net.items():
        assert asserted[name] == set(n.produces), name


def test_every_consumed_fact_is_given_or_produced():
    net = rule_network()
    produced = {f for n in net for f in n.produces}
    for n in net:
        for f in n.consumes + n.absent + n.forall + n.gathers:
            assert f in produced or f in GIVEN, (n.name, f)


def test_graph_command_writes_dot_md_png(tmp_path, capsys):
    dot, md, png = tmp_path / "r.dot", tmp_path / "r.md", tmp_path / "r.png"
    for p in (dot, md, png):
        assert main(["rules", "graph", "-o", str(p)]) == 0
    text = dot.read_text()
    assert text.startswith("digraph rules {")
    assert '"Eligibility" -> "rule:choose" [style=dotted, label="for all"];' in text
    assert '"rule:k_shortest" -> "Candidate"' in text
    assert '"routing.toml: routing.k" -> "rule:k_shortest"' in text
    rows = [ln for ln in md.read_text().splitlines() if ln.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == rule_names()
    line = load_rules().line("routing.toml", "routing.k")
    assert any(r.startswith("| `k_shortest` | Request, CostsReady |") and
               f"rules/routing.toml:{line}" in r for r in rows)
    img = cv2.imread(str(png))
    assert img is not None and img.shape[0] > 100 and img.shape[1] > 500
    capsys.readouterr()
    assert main(["rules", "graph", "-o", str(tmp_path / "r.svg")]) == 2
    assert ".dot, .md or .png" in capsys.readouterr().err
