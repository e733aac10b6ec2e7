"""The engine's rules chain through facts, not through their saliences: with every salience
equal, or shuffled, the answers are the same (route, candidates, turnings, steps, target
door), and the engine's own test files pass unchanged (run again in a subprocess with
``COGMAP_SALIENCE`` set)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers_graph import make_model
from helpers_truth_graph import entrance_node, model_from_truth
from kbs.engine import RouteEngine, rule_names, salience_override
from kbs.rulebase import load_rules
from perception.synth import generate

HERE = Path(__file__).resolve().parent
SEEDS = (1, 2, 3)


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def _key(a):
    """What a user relies on in an answer."""
    return (a.nodes, a.length_m, a.turns, a.steps, a.target_door,
            [(c.nodes, c.turns, c.eligible, c.chosen, c.reason) for c in a.candidates])


def _requests():
    """(model, origin, target, profile) over generated plans with known ground truth and a
    plan where the policies decide (stairs, a staff-only door)."""
    out = []
    for layout, opts in (("office", {}), ("floor", {"n_rooms": 24}), ("T", {"rotation_deg": 20.0}),
                         ("oblique", {})):
        m = model_from_truth(generate(layout=layout, seed=1, **opts).truth)
        e = entrance_node(m)
        rooms = [n.id for n in m.nodes.values() if n.kind == "room"]
        out += [(m, e, r, None) for r in rooms[:8]]
    pts = {"A": (0, 100), "B": (100, 100), "C": (0, 130), "D": (100, 130)}
    m = make_model(pts, [("A", "B", {"tags": ["stairs"]}), ("A", "C"), ("C", "D"), ("D", "B")])
    out += [(m, "A", "B", p) for p in ("walker", "wheelchair", "staff")]
    return out


def _answers(rules, saliences):
    out = []
    for m, o, t, p in _requests():
        eng = RouteEngine(m, rules, saliences=saliences)
        out.append((_key(eng.ask(o, t, p)), [f.rule for f in eng.firings]))
    return out


def test_equal_and_shuffled_saliences_give_the_same_answers(rules):
    base = _answers(rules, None)
    assert len(base) > 20
    orders_differ = False
    for spec in ["equal"] + [f"shuffle:{s}" for s in SEEDS]:
        got = _answers(rules, salience_override(spec))
        for (ka, fa), (kb, fb) in zip(base, got):
            assert ka == kb, spec
            orders_differ |= fa != fb
            assert sorted(fa) == sorted(fb), spec      # the same firings, in another order
    # the override does reorder the agenda: otherwise this test would show nothing
    assert orders_differ


def test_salience_spec_is_checked():
    assert set(salience_override("equal").values()) == {0}
    shuffled = salience_override("shuffle:5")
    assert sorted(shuffled.values()) == list(range(len(rule_names())))
    assert salience_override("") is None
    from kbs.errors import UserError
    with pytest.raises(UserError, match="COGMAP_SALIENCE"):
        salience_override("backwards")


@pytest.mark.parametrize("spec", ["equal", "shuffle:11"])
def test_engine_suite_passes_whatever_the_saliences(spec):
    files = sorted(str(p) for p in HERE.glob("test_engine_*.py")
                   if p.name != "test_engine_salience.py")
    files.append(str(HERE / "test_directions_truth.py"))
    env = dict(os.environ, COGMAP_SALIENCE=spec)
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                        *files], cwd=HERE.parent, env=env, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert " passed" in r.stdout
