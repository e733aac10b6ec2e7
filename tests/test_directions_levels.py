"""Directions between levels (issue 11): each level's stretch of a route is walked taut in
that level's free space, so `length_m` and the step distances are walked lengths; the lift
just left is no landmark of the turns after it; the lift wording comes from the rule file
(`text.leave_walk`, `text.leave_turn`, `text.take`), checked by `cogmap rules check`."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from test_building import HOTEL, cogmap, make_building

ASK = "how do I reach F1_east_room from G_west_room"


@pytest.fixture(scope="module")
def twofloor(tmp_path_factory):
    folder = tmp_path_factory.mktemp("levels")
    path = make_building(folder)
    db = f"sqlite:///{folder / 'kb.db'}"
    cogmap("build", str(path), "--db", db, "-q")
    return db


def _ask(db: str, q: str = ASK, *extra: str) -> dict:
    return json.loads(cogmap("ask", q, "--db", db, "--json", *extra).stdout)


def test_a_route_between_levels_is_walked_level_by_level(twofloor):
    from kbs.store import Store

    a = _ask(twofloor)
    # pulled taut on each level: shorter than the centre line, never shorter than the
    # straight lines between each level's ends, and the steps' distances are walked ones
    assert a["length_m"] < a["centreline_length_m"] - 1.0
    assert sum(s["distance_m"] for s in a["steps"]) <= a["length_m"] + 1e-6
    st = Store(twofloor, create=False)
    plans = {p.level: p for p in st.levels("twofloor")}
    wp, lv = np.asarray(a["waypoints_px"]), a["waypoint_levels"]
    assert set(lv) == {"G", "F1"} and lv == sorted(lv, key=["G", "F1"].index)
    straight = 0.0
    for level in ("G", "F1"):
        m = st.load_model(plans[level], labels=True)
        pts = wp[[i for i, x in enumerate(lv) if x == level]]
        lab = np.asarray(m.labels)
        # every vertex in that level's free space (a lift's landing may sit on its edge)
        inside = [lab[int(round(r)), int(round(c))] > 0 for c, r in pts[1:-1]]
        assert all(inside), level
        straight += float(np.hypot(*(pts[-1] - pts[0]))) * m.scale.m_per_px
    assert a["length_m"] >= straight - 1e-6


def test_the_lift_just_left_names_no_turn_and_the_lift_words_are_rules(twofloor, tmp_path):
    from kbs.rulebase import default_rules_dir

    a = _ask(twofloor)
    kinds = [s["kind"] for s in a["steps"]]
    after = a["steps"][kinds.index("lift") + 1:]
    assert after[0]["text"].startswith("Leave the lift")
    assert not any("at the LiftA" in s["text"] or "at LiftA" in s["text"] for s in after), \
        [s["text"] for s in after]
    # the wording of leaving is the rule file's
    rules = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), rules)
    p = rules / "directions.toml"
    text = p.read_text()
    assert 'leave_turn = "leave the {how}, {turn}"' in text
    p.write_text(text.replace('leave_turn = "leave the {how}, {turn}"',
                              'leave_turn = "step out of {name}; then {turn}"')
                 .replace('leave_walk = "leave the {how} and go {distance} m"',
                          'leave_walk = "step out of {name} and walk {distance} m"'))
    b = _ask(twofloor, ASK, "--rules", str(rules))
    kinds = [s["kind"] for s in b["steps"]]
    first = b["steps"][kinds.index("lift") + 1]["text"]
    assert first.startswith("Step out of LiftA"), first
    # a placeholder the key does not know is refused with file and line
    p.write_text(text.replace('leave_turn = "leave the {how}, {turn}"',
                              'leave_turn = "leave the {how}, {floors}"'))
    r = cogmap("rules", "check", "--rules", str(rules), check=False)
    assert r.returncode != 0
    assert "directions.toml" in r.stdout + r.stderr and "floors" in r.stdout + r.stderr


def test_a_lift_inside_one_plan_is_worded_by_the_take_text(tmp_path):
    import shutil as sh

    from helpers_graph import make_model
    from kbs.engine import infer_route
    from kbs.rulebase import default_rules_dir, load_rules

    d = tmp_path / "rules"
    sh.copytree(default_rules_dir(), d)
    p = d / "directions.toml"
    p.write_text(p.read_text().replace('take = "take the {how} and go {distance} m"',
                                       'take = "ride the {how}, then walk {distance} m"'))
    pts = {"A": (0, 100), "L1": (100, 100), "L2": (100, 100.5), "B": (300, 100)}
    m = make_model(pts, [("A", "L1"), ("L1", "L2", {"kind": "lift"}), ("L2", "B")],
                   m_per_px=0.05, kinds={"L1": "waypoint", "L2": "waypoint"})
    assert infer_route(m, "A", "B", load_rules()).steps[1].text == "Take the lift and go 10 m"
    assert infer_route(m, "A", "B", load_rules(d)).steps[1].text == "Ride the lift, then walk 10 m"


@pytest.mark.skipif(not HOTEL.exists(), reason="the public hotel is not beside the checkout")
def test_the_hotel_route_between_floors_is_walked(tmp_path):
    db = f"sqlite:///{tmp_path / 'hotel.db'}"
    cogmap("build", str(HOTEL), "--db", db, "-q")
    a = _ask(db, "how do I reach L3_room15 from the lobby")
    assert [s["kind"] for s in a["steps"]].count("lift") == 1
    # the walked length, level by level: well under the centre line's (61 m), over the sum
    # of the steps
    assert a["length_m"] < 0.9 * a["centreline_length_m"]
    assert sum(s["distance_m"] for s in a["steps"]) <= a["length_m"] + 1e-6
    assert set(a["waypoint_levels"]) == {"L1", "L3"}
    kinds = [s["kind"] for s in a["steps"]]
    assert not any("Lift2 and go" in s["text"] for s in a["steps"][kinds.index("lift") + 1:])
