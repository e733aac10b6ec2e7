"""`cogmap why` on the bundled example (its exact graph from the generator's truth, stored
in a fresh knowledge base): the route choice, one direction, the door; broken rules are
refused with exit 2 and nothing is derived or stored with them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from helpers_truth_graph import model_from_truth
from kbs.cli import main
from kbs.rulebase import default_rules_dir, load_rules

EXAMPLE = Path(__file__).resolve().parents[1] / "kbs" / "examples" / "office.truth.json"


@pytest.fixture()
def kb(tmp_path):
    from kbs.store import Store

    model = model_from_truth(json.loads(EXAMPLE.read_text()), name="office")
    db = tmp_path / "knowledge.db"
    Store(str(db)).save_plan(model)
    return str(db)


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_why_route_then_from_the_knowledge_base(kb, capsys):
    code, out, _ = run(capsys, "why", "--db", kb, "--to", "113")
    assert code == 0, out
    assert "answer from the rule engine" in out
    assert "Route 1 chosen: the shortest, 2 turnings" in out
    assert "k_shortest [rules/routing.toml:" in out and "count_turnings" in out
    code, out2, _ = run(capsys, "why", "--db", kb, "--to", "113")
    assert code == 0 and "answer from the knowledge base" in out2
    assert out2.split("\n", 1)[1] == out.split("\n", 1)[1]    # the same chain, stored


def test_why_a_direction(kb, capsys):
    code, out, _ = run(capsys, "why", "--db", kb, "how do I reach 113", "--step", "2")
    assert code == 0
    line = load_rules().line("directions.toml", "band[2]")
    assert "Step 2: 'Turn normal right and go 15 m'" in out
    assert ("normal right: angle 90 degrees at turning" in out
            and f"lies in band [30, 135) of rules/directions.toml line {line}" in out)


def test_why_the_door(kb, capsys):
    code, out, _ = run(capsys, "why", "--db", kb, "--from", "113", "--to", "kitchen", "--door")
    assert code == 0
    assert "is the 3rd door on your left" in out
    assert "doors on the left of the last corridor in walking order:" in out


def test_why_bad_step_and_broken_rules(kb, capsys, tmp_path):
    from kbs.store import Store

    code, _, err = run(capsys, "why", "--db", kb, "--to", "113", "--step", "9")
    assert code == 2 and "steps 1..4" in err
    assert run(capsys, "why", "--db", kb, "--to", "113")[0] == 0     # stores one route
    before = len(Store(kb).routes("office", None, "walker"))
    assert before == 1
    d = tmp_path / "broken"
    shutil.copytree(default_rules_dir(), d)
    p = d / "directions.toml"
    p.write_text(p.read_text().replace("max_deg = 30", "max_deg = 40"))
    code, out, err = run(capsys, "why", "--db", kb, "--to", "kitchen", "--rules", str(d))
    assert code == 2 and "overlap" in err and "directions.toml:" in err
    assert "Traceback" not in err and out == ""
    assert len(Store(kb).routes("office", None, "walker")) == before
