"""Rules an expert adds (expert.toml): each worked example of docs/rules.md, copied verbatim
from the page, has its effect on the generated loop plan (checked against the generator's
ground truth), and `cogmap rules check` reports every unknown field, operator or kind as
file:line with a fix."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.cli import main
from kbs.engine import RouteEngine
from kbs.errors import RuleError
from kbs.rulebase import check_rules, default_rules_dir, load_rules
from perception.synth import generate

DOCS = Path(__file__).resolve().parents[1] / "docs" / "rules.md"


def examples() -> dict[str, str]:
    """kind -> the TOML of its worked example in docs/rules.md, verbatim."""
    text = DOCS.read_text(encoding="utf-8")
    return dict(re.findall(r"<!-- example: (\w+) -->\n```toml\n(.*?)```", text, re.S))


def rules_with(tmp_path: Path, expert: str, name: str = "r"):
    d = tmp_path / name
    shutil.copytree(default_rules_dir(), d)
    (d / "expert.toml").write_text(expert, encoding="utf-8")
    return d


@pytest.fixture(scope="module")
def loop():
    truth = generate(layout="loop", seed=0).truth
    m = model_from_truth(truth)
    route = next(r for r in truth["routes"] if r["to"] == "119")
    alts = {("shortest" if a["shortest"] else "fewest"): a for a in route["alternatives"]}
    return m, entrance_node(m), room_node(m, "119"), alts


def _corridors(m, nodes) -> set[str]:
    """Names of the corridors the route walks along."""
    on = set(zip(nodes, nodes[1:])) | set(zip(nodes[1:], nodes))
    return {m.spaces[e.corridor].name for e in m.edges.values()
            if e.corridor and (e.u, e.v) in on}


def _same(ans, alt) -> None:
    assert ans.length_m == pytest.approx(alt["length_m"], abs=0.05)
    assert ans.turns == alt["turns"]
    assert (ans.target_door.side, ans.target_door.ordinal) == (alt["side"], alt["ordinal"])


def test_every_kind_has_one_worked_example():
    assert set(examples()) == {"forbid", "penalise", "prefer", "say", "rename", "rename_place"}


def test_default_route_is_the_way_round(loop):
    m, e, t, alts = loop
    ans = RouteEngine(m, load_rules()).ask(e, t)
    _same(ans, alts["fewest"])
    assert "short cut" not in _corridors(m, ans.nodes)


def test_forbid_example(loop, tmp_path):
    m, e, t, alts = loop
    rules = load_rules(rules_with(tmp_path, examples()["forbid"]))
    eng = RouteEngine(m, rules)
    ans = eng.ask(e, t)
    _same(ans, alts["fewest"])
    assert all("short cut" not in _corridors(m, c.nodes) for c in ans.candidates)
    fired = [f for f in eng.firings if f.rule.startswith("forbid_")]
    assert fired and fired[0].source.endswith("expert.toml:1")
    assert "expert rule 'short cut closed'" in fired[0].note


@pytest.mark.parametrize("kind", ["penalise", "prefer"])
def test_penalise_and_prefer_examples_choose_the_short_cut(loop, tmp_path, kind):
    m, e, t, alts = loop
    ans = RouteEngine(m, load_rules(rules_with(tmp_path, examples()[kind]))).ask(e, t)
    _same(ans, alts["shortest"])           # the walked length, not the cost
    assert "short cut" in _corridors(m, ans.nodes)


def test_say_example(loop, tmp_path):
    m, e, t, alts = loop
    rules = load_rules(rules_with(tmp_path, examples()["say"]))
    eng = RouteEngine(m, rules)
    ans = eng.ask(e, t)
    said = [s for s in ans.steps if s.text.endswith("; mind the ramp")]
    assert len(said) == 1
    # it is the step that walks into the south corridor: the last turn's step
    turn_steps = [s for s in ans.steps if s.kind == "turn"]
    assert said[0] is turn_steps[-1] or said[0] == turn_steps[-1]
    plain = RouteEngine(m, load_rules()).ask(e, t)
    assert [s.text for s in ans.steps if s not in said] == \
        [s.text for s in plain.steps if not said[0].text.startswith(s.text)]
    # `why` on that step names the say rule and its line
    from kbs.explain import explain
    n = list(ans.steps).index(said[0]) + 1
    why = explain(ans, f"step {n}")
    assert re.search(r"said by say_0 \[\S+expert\.toml:1\]: expert rule 'mind the ramp'", why)
    assert re.search(r"==> f-\d+ Caution\(order=%d, text=mind the ramp" % n, why)
    # a room on the north corridor: the route never reaches the south corridor
    north = RouteEngine(m, rules).ask(e, room_node(m, "103"))
    assert "south corridor" not in _corridors(m, north.nodes)
    assert not any("mind the ramp" in s.text for s in north.steps)


def test_rename_example(loop, tmp_path):
    m, e, t, alts = loop
    eng = RouteEngine(m, load_rules(rules_with(tmp_path, examples()["rename"])))
    ans = eng.ask(e, t)
    _same(ans, alts["fewest"])
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert len(turns) == alts["fewest"]["turns"]
    assert all(s.text.startswith("Turn right and go") for s in turns)
    assert not any("normal" in s.text for s in ans.steps)
    note = next(f.note for f in eng.firings if f.rule == "classify_turn" and "right:" in f.note)
    assert "rename rule at" in note and "expert.toml:1" in note


def test_rename_place_example(tmp_path):
    """The lift beside a turn is called an elevator (the plan of
    test_directions_truth.test_a_turn_names_the_landmark_beside_it)."""
    from helpers_graph import make_model

    pts = {"A": (0, 500), "Q": (100, 500), "K": (190, 500), "B": (200, 500), "C": (200, 300),
           "L": (215, 285), "D": (400, 300)}
    m = make_model(pts, [("A", "Q"), ("Q", "K"), ("K", "B"), ("B", "C"), ("C", "D"),
                         ("C", "L")],
                   m_per_px=0.05, kinds={"B": "turning", "C": "junction", "L": "lift",
                                         "A": "entrance", "Q": "waypoint"},
                   rooms={"kitchen": ("K", (190, 600)), "meeting room": ("D", (400, 200))})
    plain = RouteEngine(m, load_rules()).ask("A", "R:meeting room")
    ans = RouteEngine(m, load_rules(rules_with(tmp_path, examples()["rename_place"]))).ask(
        "A", "R:meeting room")
    assert plain.steps[2].text.startswith("Turn normal right at the lift and go")
    assert ans.steps[2].text == plain.steps[2].text.replace("the lift", "the elevator")
    assert ans.steps[1].text == plain.steps[1].text      # the kitchen keeps its name


@pytest.mark.parametrize("toml,line,expect", [
    ('[[rule]]\nname = "x"\nkind = "forbid"\non = "edge"\nwhen = { tag = "ramp" }\n', 5,
     "unknown edge field 'tag'; did you mean 'tags'?"),
    ('[[rule]]\nname = "x"\nkind = "forbid"\non = "door"\nwhen = { width_m = { over = 1 } }\n',
     5, "unknown operator 'over' in `width_m`"),
    ('[[rule]]\nname = "x"\nkind = "forbidd"\non = "edge"\nwhen = { kind = "stairs" }\n', 3,
     "unknown kind 'forbidd'; did you mean 'forbid'?"),
    ('[[rule]]\nname = "x"\nkind = "say"\non = "floor"\nwhen = { kind = "stairs" }\ntext = "a"\n',
     4, 'write on = "edge" or on = "door"'),
    ('[[rule]]\nname = "x"\nkind = "prefer"\non = "edge"\nwhen = { kind = "stairs" }\n'
     'factor = 2.0\n', 6, 'write kind = "penalise"'),
    ('[[rule]]\nname = "x"\nkind = "rename"\nband = "nomal"\nright = "r"\n', 4,
     "unknown band 'nomal'; did you mean 'normal'?"),
    ('[[rule]]\nname = "x"\nkind = "say"\non = "edge"\nwhen = { kind = "stairs" }\n'
     'text = "mind {it}"\n', 6, "no {placeholders}"),
    ('[[rule]]\nname = "x"\nkind = "penalise"\non = "edge"\nwhen = { length_m = { has = 3 } }\n'
     'factor = 2\nfactr = 3\n', 7, "unknown key 'factr' for a penalise rule; did you mean 'factor'?"),
])
def test_check_reports_file_line_and_fix(tmp_path, capsys, toml, line, expect):
    d = rules_with(tmp_path, toml)
    problems = check_rules(d)
    assert any(f.endswith("expert.toml") and ln == line and expect in msg
               for f, ln, msg in problems), problems
    with pytest.raises(RuleError):
        load_rules(d)
    capsys.readouterr()
    assert main(["rules", "check", "--rules", str(d)]) == 2
    err = capsys.readouterr().err
    assert f"expert.toml:{line}: " in err and expect in err and "Traceback" not in err


def test_empty_expert_file_changes_nothing(tmp_path):
    d = rules_with(tmp_path, "# no rules\n")
    assert load_rules(d).hash == load_rules().hash
    assert load_rules(rules_with(tmp_path, examples()["say"], "s")).hash != load_rules().hash


def test_rules_list_names_the_expert_rules(tmp_path, capsys):
    d = rules_with(tmp_path, examples()["forbid"] + "\n" + examples()["say"])
    assert main(["rules", "list", "--rules", str(d)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"forbid +short cut closed +\[\S+expert\.toml:1\]", out)
    assert re.search(r"say +mind the ramp +\[\S+expert\.toml:\d+\]", out)


def test_rules_graph_shows_compiled_expert_rules(tmp_path, capsys):
    d = rules_with(tmp_path, examples()["forbid"] + "\n" + examples()["say"])
    out = tmp_path / "g.md"
    assert main(["rules", "graph", "-o", str(out), "--rules", str(d)]) == 0
    text = out.read_text()
    stage = len(load_rules(d).policies)  # expert cost rules are the stages after the policies
    assert re.search(rf"^\| `forbid_{stage}` \| Request, Costs \| ExpertApplied, Costs \|.*expert\.toml:1",
                     text, re.M)
    assert re.search(r"^\| `say_0` \| StepsDone, RouteWalk, gathers StepFact \| Caution \|", text,
                     re.M)
