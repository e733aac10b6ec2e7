"""Every firing is recorded (rule, rule-file line, facts matched, asserted), printed as it
happens for --trace, and `explain` turns the record into the chain behind a route choice,
a direction and a door."""

from __future__ import annotations

import io
import re

import pytest

from helpers_truth_graph import entrance_node, model_from_truth, room_node
from kbs.engine import infer_route
from kbs.explain import explain
from kbs.rulebase import load_rules
from kbs.trace import format_firing, watch_printer
from perception.synth import generate


@pytest.fixture(scope="module")
def loop_answer():
    m = model_from_truth(generate(layout="loop", seed=0).truth)
    seen = []
    ans = infer_route(m, entrance_node(m), room_node(m, "119"), load_rules(), watch=seen.append)
    return ans, seen


def test_watch_sees_every_firing_in_order(loop_answer):
    ans, seen = loop_answer
    assert tuple(seen) == ans.firings
    assert [f.order for f in ans.firings] == list(range(1, len(ans.firings) + 1))
    rules = [f.rule for f in ans.firings]
    for before, after in [("apply_profile", "k_shortest"), ("k_shortest", "count_turnings"),
                          ("judge_length", "choose"), ("count_turnings", "choose"),
                              ("costs_ready", "k_shortest"), ("choose", "classify_turn"),
                              ("classify_turn", "compose_steps"),
                          ("count_doors", "arrival"), ("compose_steps", "arrival")]:
        assert rules.index(before) < rules.index(after)


def test_matched_facts_were_asserted_before_or_given(loop_answer):
    ans, _ = loop_answer
    asserted = {}
    for f in ans.firings:
        for m in f.matched:
            fid = int(re.match(r"f-(\d+) ", m).group(1))
            assert fid in asserted or fid < ans.firings[0].order + 20, m  # given facts first
            if fid in asserted:
                assert asserted[fid] < f.order
        for a in f.asserted:
            fid = int(re.match(r"f-(\d+) ", a).group(1))
            assert fid not in asserted
            asserted[fid] = f.order


def test_sources_point_at_the_rule_file_lines(loop_answer):
    ans, _ = loop_answer
    rb = load_rules()
    for f in ans.firings:
        assert f.source, f.rule
        path, _, line = f.source.partition(":")
        name = path.rsplit("/", 1)[-1]
        assert name in rb.files
        if line:
            text = rb.files[name].read_text().splitlines()[int(line) - 1]
            key = {"k_shortest": "k =", "judge_length": "tolerance =",
                   "count_turnings": "turning_threshold_deg =", "choose": "prefer =",
                   "classify_turn": "[[band]]", "apply_policy": "[[policy]]"}.get(f.rule)
            if key:
                assert text.startswith(key), (f.rule, text)


def test_trace_printer_is_clips_like(loop_answer):
    ans, _ = loop_answer
    out = io.StringIO()
    printer = watch_printer(out)
    for f in ans.firings[:6]:
        printer(f)
    text = out.getvalue()
    assert re.search(r"^FIRE   1 apply_profile \[rules/profiles.toml:\d+\]: f-\d+ Request", text, re.M)
    assert "     ==> f-" in text
    assert format_firing(ans.firings[0]) in text


def test_explain_route_choice(loop_answer):
    ans, _ = loop_answer
    text = explain(ans, "route")
    assert text.splitlines()[0] == ("Route 2 chosen: 2 turnings against 4 for route 1 (the "
                                    "shortest, 11 % shorter).")
    assert "route 2 beats route 1: 2 turnings against 4" in text
    assert re.search(r"count_turnings \[rules/routing.toml:\d+\]: route 1: 4 turnings", text)
    assert "Given at the start" in text and "Request(origin=E1" in text


def test_explain_one_direction(loop_answer):
    ans, _ = loop_answer
    step = next(i for i, s in enumerate(ans.steps, 1) if s.direction == "normal right")
    text = explain(ans, f"step {step}")
    line = load_rules().line("directions.toml", "band[2]")
    node = ans.steps[step - 1].node
    assert (f"normal right: angle 90 degrees at turning {node} lies in band [30, 135) of "
            f"rules/directions.toml line {line}") in text
    assert "Turn(index=" in text and f"node={node}" in text
    assert "choose" in text   # back to the route choice


def test_explain_door(loop_answer):
    ans, _ = loop_answer
    text = explain(ans, "door")
    td = ans.target_door
    assert text.startswith(f"The target door {td.door} is the 1st door on your {td.side}")
    assert "last_corridor" in text and "count_doors" in text


def test_explain_rejects_unknown_requests(loop_answer):
    ans, _ = loop_answer
    with pytest.raises(ValueError, match="steps 1.."):
        explain(ans, "step 99")
    with pytest.raises(ValueError, match="'route', 'step N' or 'door'"):
        explain(ans, "everything")


def _chain_orders(text: str) -> tuple[list[int], list[int]]:
    """The firings listed in an explanation's chain, and those its facts point back to."""
    listed = [int(m) for m in re.findall(r"^\s+(\d+)\. \w+", text, re.M)]
    cited = [int(m) for m in re.findall(r"<- (\d+)\. \w+", text)]
    return listed, cited


@pytest.mark.parametrize("what", ["door", "step"])
def test_explanation_is_the_whole_chain_back_to_the_given_facts(loop_answer, what):
    ans, _ = loop_answer
    if what == "step":
        n = next(i for i, s in enumerate(ans.steps, 1) if s.direction == "normal right")
        what = f"step {n}"
    text = explain(ans, what)
    listed, cited = _chain_orders(text)
    # every fact a listed firing used is either given or asserted by a firing also listed:
    # the chain is closed, from the step (or door) back to the request's starting facts
    assert cited and set(cited) <= set(listed)
    by_order = {f.order: f for f in ans.firings}
    rules = {by_order[o].rule for o in listed}
    assert {"apply_profile", "costs_ready", "k_shortest", "count_turnings", "choose",
            "route_turns"} <= rules
    assert re.search(r"uses f-\d+ Request\(origin=E1, target=R20, profile=walker\)\s+\(given\)",
                     text)
    assert re.search(r"uses f-\d+ Policy\(name=staff only, .*\(given\)", text)
    for o in listed:   # each firing names its rule-file line
        assert by_order[o].source and re.search(rf"{o}\. {by_order[o].rule} \[rules/\w+\.toml", text)


def test_trace_shows_the_facts_each_firing_used(loop_answer):
    ans, _ = loop_answer
    f = next(f for f in ans.firings if f.rule == "classify_turn")
    text = f.format()
    assert re.search(r"^     uses f-\d+ Turn\(index=\d+, node=\w+, angle_deg=", text, re.M)
    assert re.search(r"^     uses f-\d+ Band\(name=\w+, lo=", text, re.M)
