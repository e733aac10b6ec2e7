"""Policies and profiles from the rule files, without Python: staff-only doors, stairs,
one-way edges, a minimum clear width per profile."""

from __future__ import annotations

import pytest

from helpers_graph import make_model
from kbs.engine import infer_route
from kbs.errors import UserError
from kbs.rulebase import load_rules


def two_ways(short_opts=None, long_opts=None, rooms=None):
    """A -> B directly (10 m, the short way) or round by C and D (24 m)."""
    pts = {"A": (0, 100), "B": (100, 100), "C": (0, 170), "D": (100, 170)}
    return make_model(pts, [("A", "B", short_opts or {}), ("A", "C"), ("C", "D", long_opts or {}),
                            ("D", "B")], rooms=rooms)


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def test_stairs_penalised_for_walkers_forbidden_on_wheels(rules):
    m = two_ways({"tags": ["stairs"]})
    walker = infer_route(m, "A", "B", rules)               # 10 m x 2 = 20 < 24: still stairs
    assert walker.nodes == ("A", "B") and walker.length_m == pytest.approx(10.0)
    assert walker.candidates[0].length_m == pytest.approx(10.0)
    for profile in ("wheelchair", "large-robot"):
        ans = infer_route(m, "A", "B", rules, profile=profile)
        assert ans.nodes == ("A", "C", "D", "B"), profile
    # a cheaper detour (3 + 10 + 3 = 16 m against 2 x 10 m of stairs) with 2 turnings is
    # within the tolerance of the stairs, which have none: the stairs win on turnings
    pts = {"A": (0, 100), "B": (100, 100), "C": (0, 130), "D": (100, 130)}
    m3 = make_model(pts, [("A", "B", {"tags": ["stairs"]}), ("A", "C"), ("C", "D"), ("D", "B")])
    ans = infer_route(m3, "A", "B", rules)
    assert [c.nodes for c in ans.candidates] == [("A", "C", "D", "B"), ("A", "B")]
    assert ans.nodes == ("A", "B")
    assert ans.candidates[1].reason == ("chosen: 0 turnings against 2 for route 1 (the "
                                        "cheapest after penalties, 20 % cheaper)")


def test_staff_only_door(rules):
    pts = {"A": (0, 100), "B": (100, 100)}
    m = make_model(pts, [("A", "B")], rooms={"store": ("B", (100, 50), ["staff-only"])})
    with pytest.raises(UserError) as exc:
        infer_route(m, "A", "R:store", rules)
    assert "no walkable route" in str(exc.value) and "staff only" in str(exc.value)
    ans = infer_route(m, "A", "R:store", rules, profile="staff")
    assert ans.nodes == ("A", "B", "R:store")
    assert ans.target_door.door == "D:store"


def test_clear_width_per_profile(rules):
    m = two_ways({"clearance_m": 0.5})                     # 1.0 m wide
    assert infer_route(m, "A", "B", rules, profile="wheelchair").nodes == ("A", "B")
    robot = infer_route(m, "A", "B", rules, profile="large-robot")  # needs 1.2 m
    assert robot.nodes == ("A", "C", "D", "B")
    (f,) = [f for f in robot.firings if f.rule == "apply_profile"]
    assert f.note == "profile large-robot: 1 edges narrower than 1.2 m closed"
    narrow = two_ways({"clearance_m": 0.3}, {"clearance_m": 0.3})
    with pytest.raises(UserError, match="too narrow"):
        infer_route(narrow, "A", "B", rules, profile="wheelchair")


def test_one_way_edge(rules):
    m = two_ways({"tags": ["one-way"]})                    # walkable A -> B only
    assert infer_route(m, "A", "B", rules).nodes == ("A", "B")
    assert infer_route(m, "B", "A", rules).nodes == ("B", "D", "C", "A")


def test_unknown_profile_and_node(rules):
    m = two_ways()
    with pytest.raises(UserError, match="unknown profile 'hoverboard'.*walker"):
        infer_route(m, "A", "B", rules, profile="hoverboard")
    with pytest.raises(UserError, match="'Z' is not a node"):
        infer_route(m, "A", "Z", rules)


def test_doorways_are_judged_by_their_door_width(rules):
    """Perception's clearance along a doorway edge dips inside the room (furniture, labels);
    what a wheelchair must pass is the door: its clear width decides."""
    from dataclasses import replace

    pts = {"A": (0, 100), "B": (100, 100)}
    m = make_model(pts, [("A", "B")], rooms={"x": ("B", (100, 40))})
    m.edges["W:x"] = replace(m.edges["W:x"], min_clearance_m=0.1)      # 0.2 m "wide"
    assert infer_route(m, "A", "R:x", rules, profile="wheelchair").nodes == ("A", "B", "R:x")
    m.doors["D:x"] = replace(m.doors["D:x"], width_m=0.7)
    with pytest.raises(UserError, match="too narrow"):
        infer_route(m, "A", "R:x", rules, profile="wheelchair")
    assert infer_route(m, "A", "R:x", rules).nodes == ("A", "B", "R:x")   # walkers pass


def test_a_room_no_door_opens_onto_is_named_as_cut_off_not_blamed_on_the_policies():
    """hotel_L2 (a drawing) has three rooms whose doors the drawing closes: asking for one
    said "no walkable route ... policies: not through rooms (16 edges); try another profile
    or edit the policies", a wrong lead. The error names the room cut off and what to do;
    the same question asked the other way round names the same room."""
    pts = {"A": (0, 100), "B": (100, 100), "C": (200, 100), "Z": (600, 400)}
    m = make_model(pts, [("A", "B"), ("B", "C")],
                   rooms={"kitchen": ("B", (100, 50)), "store": ("Z", (600, 450))})
    rules = load_rules()
    for a, b in (("R:kitchen", "R:store"), ("R:store", "R:kitchen")):
        with pytest.raises(UserError) as exc:
            infer_route(m, a, b, rules)
        msg = str(exc.value)
        assert "no walkable route" in msg and "no way at all joins them" in msg, msg
        assert "store is cut off from the rest of the plan" in msg, msg
        assert "policies" not in msg and "doors:" in msg, msg
    # places that are joined are answered as before
    assert infer_route(m, "R:kitchen", "C", rules).nodes[-1] == "C"
