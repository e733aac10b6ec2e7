"""The engine's Rete root hands each fact only to the branches that test for its type
(kbs._experta.TypedBusNode); experta's own root hands it to every branch. Both must give
the same answers and the same firings, in the same order, with the same facts matched:
checked on generated plans (an exact graph, a perceived one, with expert rules of every
kind) and under shuffled saliences."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from helpers_truth_graph import entrance_node, model_from_truth
from kbs._experta import BusNode, TypedBusNode
from kbs.engine import RouteEngine, salience_override
from kbs.rulebase import load_rules
from perception.synth import generate

RULES = Path(__file__).resolve().parents[1] / "rules"


def _plain(eng: RouteEngine) -> RouteEngine:
    root = eng.matcher.root_node
    assert type(root) is TypedBusNode        # what the engine runs with
    root.__class__ = BusNode                 # experta's own root, every branch
    return eng


def _run(eng, pairs):
    return [(eng.ask(o, t), [(f.rule, f.matched, f.asserted) for f in eng.firings])
            for o, t in pairs]


@pytest.fixture(scope="module")
def perceived():
    from perception.pipeline import perceive_array

    plan = generate(layout="office", seed=2)
    model = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations, name="office")
    e = next(x.node for x in model.entrances.values())
    rooms = [s.node for s in model.spaces.values() if s.kind == "room" and s.node]
    return model, [(e, r) for r in rooms[:6]]


def _exact():
    m = model_from_truth(generate(layout="floor", seed=4, n_rooms=16).truth)
    e = entrance_node(m)
    return m, [(e, n.id) for n in m.nodes.values() if n.kind == "room"][:8]


@pytest.mark.parametrize("spec", ["", "shuffle:3"])
def test_typed_root_matches_as_experta_does(perceived, spec):
    rules = load_rules()
    sal = salience_override(spec)
    for model, pairs in (perceived, _exact()):
        fast = _run(RouteEngine(model, rules, saliences=sal), pairs)
        plain = _run(_plain(RouteEngine(model, rules, saliences=sal)), pairs)
        assert [a for a, _ in fast] == [a for a, _ in plain]
        assert [f for _, f in fast] == [f for _, f in plain]
        assert sum(len(f) for _, f in fast) > 10 * len(pairs)


def test_typed_root_with_expert_rules(tmp_path):
    # expert rules compile to more rules and patterns (cost stages, say): the same answers
    d = tmp_path / "rules"
    shutil.copytree(RULES, d)
    (d / "expert.toml").write_text(
        '[[rule]]\nname = "mind the doors"\nkind = "say"\non = "door"\n'
        'when = { width_m = { min = 0.1 } }\ntext = "mind the door"\n\n'
        '[[rule]]\nname = "long ways cost"\nkind = "penalise"\non = "edge"\n'
        'when = { length_m = { min = 5.0 } }\nfactor = 1.5\n')
    rules = load_rules(d)
    assert len(rules.expert_rules) == 2
    model, pairs = _exact()
    fast = _run(RouteEngine(model, rules), pairs)
    plain = _run(_plain(RouteEngine(model, rules)), pairs)
    assert fast == plain
    assert any("mind the door" in s.text for a, _ in fast for s in a.steps)
