"""The fact trace names the rule that merged or dropped each bend (issue 11, item 4): every
MergedBends and DroppedBends fact carries its bend rule (kbs.directions.BEND_RULES) and the
lines of the rule-file settings that rule reads, and ``cogmap why --step`` says it for the
bends of that step."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from helpers_graph import make_model
from kbs.directions import BEND_RULES, Instruction, fold_close_turns, fold_jog_through_door
from kbs.engine import infer_route
from kbs.explain import explain_step
from kbs.rulebase import default_rules_dir, load_rules

RULES = load_rules()
MPP = 0.05


def walk(legs):
    """A corridor centre line from A along ``legs`` ((heading degrees, positive right in
    image rows/cols, length metres), ...), a turning node at every bend."""
    pts, x, y = {"A": (0.0, 500.0)}, 0.0, 500.0
    for k, (heading, length) in enumerate(legs):
        x += length / MPP * np.cos(np.radians(heading))
        y += length / MPP * np.sin(np.radians(heading))
        pts[chr(66 + k)] = (x, y)
    names = list(pts)
    return make_model(pts, list(zip(names, names[1:])), m_per_px=MPP,
                      kinds={n: "turning" for n in names[1:-1]}), names[-1]


def facts(ans, kind: str) -> list[str]:
    return [a for f in ans.firings if f.rule == "route_turns" for a in f.asserted
            if f"{kind}(" in a]


def rule_of(fact: str) -> str:
    return re.search(r"rule=([\w-]+)", fact).group(1)


def test_a_corner_drawn_as_two_bends_names_the_corner_rule_and_its_settings():
    m, last = walk([(0, 10), (75, 1), (150, 10)])
    ans = infer_route(m, "A", last, RULES)
    (merged,) = facts(ans, "MergedBends")
    assert rule_of(merged) == "corner" and "B +75, C +75" in merged
    why = explain_step(ans, 2)
    assert "merged by the bend rule 'corner'" in why
    for key in ("decisions.settle_m", "decisions.merge_widths"):
        assert f"rules/directions.toml:{RULES.line('directions.toml', key)} {key}" in why


def test_without_a_merging_distance_nothing_is_merged(tmp_path):
    d = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), d)
    p = d / "directions.toml"
    p.write_text(p.read_text().replace("settle_m = 2.0", "settle_m = 0.5")
                 .replace("merge_widths = 1.0", "merge_widths = 0.0"))
    m, last = walk([(0, 10), (75, 1), (150, 10)])
    ans = infer_route(m, "A", last, load_rules(d))
    assert facts(ans, "MergedBends") == [] and ans.turns == 2


def test_a_jog_whose_heading_holds_under_settle_m_is_dropped_by_the_settle_rule():
    # right 20, right 20 1.5 m on, left 40 1.5 m further: the third bend lies past the
    # decision distance of the first, but the heading held only 1.5 m
    m, last = walk([(0, 10), (20, 1.5), (40, 1.5), (0, 10)])
    ans = infer_route(m, "A", last, RULES)
    assert ans.turns == 0
    (gone,) = facts(ans, "DroppedBends")
    assert rule_of(gone) == "settle"
    why = explain_step(ans, 1)
    assert "dropped B +20 C +20 D -40" in why and "by the bend rule 'settle'" in why
    assert "the heading held 1.5 m between B and D, under settle_m = 2 m" in why
    line = RULES.line("directions.toml", "decisions.settle_m")
    assert f"rules/directions.toml:{line} decisions.settle_m" in why


def test_a_small_bend_is_dropped_by_the_turning_threshold():
    m, last = walk([(0, 10), (5, 10), (95, 10)])
    ans = infer_route(m, "A", last, RULES)
    (gone,) = facts(ans, "DroppedBends")
    assert rule_of(gone) == "below-threshold"
    # said on the step whose stretch holds it, not on the turn after it
    assert "by the bend rule 'below-threshold'" in explain_step(ans, 1)
    assert "below-threshold" not in explain_step(ans, 2).split("Chain of firings")[0]
    line = RULES.line("routing.toml", "routing.turning_threshold_deg")
    assert f"rules/routing.toml:{line} routing.turning_threshold_deg" in explain_step(ans, 1)


def _turn(i, a, decision=""):
    return Instruction(index=i, node=f"N{i}", angle_deg=a, kind="turn",
                       bends=((f"N{i}", a),), decision=decision)


def test_two_turns_under_half_a_metre_apart_are_merged_by_close_turns():
    at = [0.0, 10.0, 10.3, 20.0]
    out, dropped = fold_close_turns([_turn(1, 50.0), _turn(2, 40.0)], [], lambda i: at[i],
                                    RULES.turning_threshold_deg,
                                    lambda a: RULES.band_for(a).merge)
    (x,) = out
    assert (x.angle_deg, x.rule) == (90.0, "close-turns") and "0.30 m apart" in x.why
    out, dropped = fold_close_turns([_turn(1, 50.0), _turn(2, -50.0)], [], lambda i: at[i],
                                    RULES.turning_threshold_deg,
                                    lambda a: RULES.band_for(a).merge)
    assert out == [] and [d.rule for d in dropped] == ["close-turns"]


def test_a_jog_through_a_door_is_merged_by_its_rule():
    at = [0.0, 10.0, 11.0, 20.0]
    out = fold_jog_through_door([_turn(1, 107.0, "door"), _turn(2, -66.0)], lambda i: at[i],
                                lambda *a: (-10.0, 36.0), RULES.turning_threshold_deg,
                                lambda a: RULES.band_for(a).merge, 2.0)
    (x,) = out
    assert x.rule == "jog-through-door" and "turns +36 across it" in x.why


@pytest.fixture(scope="module")
def concourse_routes():
    from test_directions_truth import concourse_walks

    return [ans for _, ans in concourse_walks()[1][:3]]


def test_every_bend_merged_or_dropped_on_a_seated_concourse_names_its_rule(concourse_routes):
    for ans in concourse_routes:
        got = facts(ans, "MergedBends") + facts(ans, "DroppedBends")
        assert got, "the weaving centre line has bends the walk does not turn at"
        assert all(rule_of(f) in BEND_RULES for f in got), got
        # the weave round the seating: the walked path says the walker turns at none
        rules = {rule_of(f) for f in facts(ans, "DroppedBends")}
        assert rules & {"walked-veto", "weave", "below-threshold", "settle"}, rules
        (f,) = [f for f in ans.firings if f.rule == "route_turns"]
        assert f.note.count(" by ") >= min(len(got), 12)
        said = "".join(explain_step(ans, n) for n in range(1, len(ans.steps)))
        assert "by the bend rule" in said
