"""Build a generated plan, then ask for every room: the answers are the ground truth's routes.

End to end through the CLI (perception -> rule engine -> knowledge base -> ask), on plans
from the project's generator whose truth says, for every entrance and room, the doors the
route passes, the target door, its side and its ordinal (docs/ground-truth.md).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from kbs.cli import main
from kbs.rulebase import default_rules_dir, load_rules
from kbs.store import Store
from perception.synth import generate

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLE = os.path.join(ROOT, "kbs", "examples")
# which truth ordinal the default rule base's door counting corresponds to (rules/doors.toml)
ORDINAL_KEY = {"since_last_turning": "ordinal_from_turn", "same_corridor": "ordinal_on_corridor"}


def cli(*args, cwd=None) -> tuple[int, str, str]:
    """Run the CLI in-process; (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    try:
        if cwd:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(list(args))
    finally:
        os.chdir(old)
    return rc, out.getvalue(), err.getvalue()


def copy_kb(src: str, dst) -> str:
    """A consistent copy of a knowledge base (its write-ahead log included)."""
    a, b = sqlite3.connect(src), sqlite3.connect(str(dst))
    a.backup(b)
    a.close()
    b.close()
    return str(dst)


def proc(*args, cwd=ROOT, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "kbs", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=120)


def build_generated(tmp_path, layout, style, seed=0, **opts):
    plan = generate(layout=layout, style=style, seed=seed, **opts)
    files = plan.write(tmp_path, f"{layout}_{style}")
    db = str(tmp_path / "kb.db")
    rc, out, err = cli("build", files.get("map_yaml", files["image"]), "--annotations",
                       files["annotations"], "--db", db, "--name", f"{layout}_{style}", "-q")
    assert rc == 0, err
    return plan.truth, db, f"{layout}_{style}"


def expected(route: dict, rules) -> dict:
    """The truth route the rule base should choose: where the truth lists alternatives (the
    loop), the fewest turnings among those within the length tolerance of the shortest,
    ties to the shorter (rules/routing.toml); else the one route it gives."""
    alts = route.get("alternatives")
    if not alts:
        return route
    shortest = min(a["length_m"] for a in alts)
    ok = [a for a in alts if a["length_m"] <= rules.tolerance * shortest]
    if rules.prefer == "shortest":
        return min(ok, key=lambda a: a["length_m"])
    return min(ok, key=lambda a: (a["turns"], a["length_m"]))


def truth_mismatches(truth, db, name):
    """Ask for every (entrance, room) route of the truth; the differences, one a route."""
    st = Store(db, create=False)
    model = st.load_model(name)
    rules = load_rules()
    key = ORDINAL_KEY[rules.doors["last_corridor"]]
    tdoors = truth["doors"]
    mpp = truth["m_per_px"]

    def truth_door(door_id):  # a perceived door is the truth door within 0.5 m of it
        c = model.doors[door_id].centre_px
        best = min(tdoors, key=lambda d: math.dist(d["centre_px"], c))
        return best["id"] if math.dist(best["centre_px"], c) * mpp <= 0.5 else f"?{door_id}"

    door_at = {d.node: k for k, d in model.doors.items() if d.node}
    wrong, n = [], 0
    for r in truth["routes"]:
        if r["from_kind"] != "entrance":
            continue
        n += 1
        rc, out, err = cli("ask", f"how do I reach {r['to']}?", "--db", db, "--plan", name,
                           "--json")
        assert rc == 0, err
        a = json.loads(out)
        assert a["to_name"] == r["to"] or r["to"] in a["to_name"]
        assert a["source"] == "knowledge base"  # precomputed by the build
        td = a["target_door"]
        end = a["nodes"].index(model.doors[td["door"]].node) if td else len(a["nodes"])
        got = {"target_door": truth_door(td["door"]) if td else None,
               "side": td and td["side"], "ordinal": td and td["ordinal"],
               "doors_passed": [truth_door(door_at[x]) for x in a["nodes"][1:end]
                                if x in door_at]}
        e = expected(r, rules)
        want = {"target_door": e["target_door"], "side": e["side"], "ordinal": e[key],
                "doors_passed": e["doors_passed"]}
        if got != want:
            wrong.append((r["to"], {k: (got[k], want[k]) for k in got if got[k] != want[k]}))
    assert n > 0
    return wrong


@pytest.mark.parametrize("layout", ["straight", "L", "T", "cross", "loop", "oblique"])
@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_every_room_answered_as_the_ground_truth_says(tmp_path, layout, style):
    truth, db, name = build_generated(tmp_path, layout, style)
    wrong = truth_mismatches(truth, db, name)
    assert not wrong, f"{len(wrong)} routes differ from the truth (got, want): {wrong[:3]}"


def test_bundled_example_answers_match_its_truth(tmp_path):
    db = str(tmp_path / "kb.db")
    rc, _, err = cli("build", os.path.join(EXAMPLE, "office.yaml"), "--db", db, "-q")
    assert rc == 0, err
    with open(os.path.join(EXAMPLE, "office.truth.json"), encoding="utf-8") as f:
        truth = json.load(f)
    assert not truth_mismatches(truth, db, "office")


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    """The bundled example built once into a knowledge base."""
    d = tmp_path_factory.mktemp("office")
    db = str(d / "knowledge.db")
    rc, out, err = cli("build", os.path.join(EXAMPLE, "office.png"), "--annotations",
                       os.path.join(EXAMPLE, "office.yaml"), "--db", db)
    assert rc == 0, err
    return db, out, err


def test_build_prints_a_summary_and_progress(office):
    db, out, err = office
    for word in ("rooms", "doors", "nodes", "edges", "routes", " s:"):
        assert word in out
    assert "perceiving" in err and "storing" in err
    c = Store(db).counts("office")
    assert f"{c['rooms']} rooms" in out and f"{c['routes']} routes" in out
    assert c["routes"] == c["rooms"] * c["entrances"]


def test_ask_answers_in_plain_words_with_length_turnings_and_door(office):
    db, _, _ = office
    rc, out, err = cli("ask", "How do I reach room 112?", "--db", db)
    assert rc == 0, err
    assert out.startswith("From entrance to 112")
    assert "Total " in out and " m, " in out and "turning" in out
    assert "Target door: the " in out and (" on your left" in out or " on your right" in out)


def test_a_number_that_is_only_part_of_a_door_name_is_not_taken_for_a_room(office):
    # the example has no room "3", but its doors are named D1, D2, ...: ask, don't guess
    db, _, _ = office
    rc, out, err = cli("ask", "how do I reach 3?", "--db", db)
    assert rc == 2 and out == ""
    assert "no room or place called '3'" in err and "did you mean" in err


def test_json_has_the_documented_keys(office):
    db, _, _ = office
    rc, out, _ = cli("route", "--from", "entrance", "--to", "kitchen", "--db", db, "--json")
    assert rc == 0
    a = json.loads(out)
    for k in ("waypoints_px", "waypoints_m", "length_m", "turns", "steps", "target_door",
              "candidates", "rules_hash"):
        assert k in a
    assert all(len(p) == 2 for p in a["waypoints_m"])
    assert {"text", "direction", "angle_deg", "distance_m"} <= set(a["steps"][0])
    assert a["target_door"]["side"] in ("left", "right") and a["target_door"]["ordinal"] >= 1
    assert all({"length_m", "turns", "reason"} <= set(c) for c in a["candidates"])
    assert a["rules_hash"] == load_rules().hash


def test_route_between_positions_and_names(office):
    db, _, _ = office
    st = Store(db)
    info = st.plan("office")
    model = st.load_model(info)
    kitchen = next(s for s in model.rooms() if s.name == "kitchen")
    x, y = info.scale.to_m(kitchen.label_px)
    rc, out, err = cli("route", "--from", "lobby", "--to", f"m:{x:.2f},{y:.2f}", "--db", db,
                       "--json")
    assert rc == 0, err
    a = json.loads(out)
    assert a["to"] == kitchen.node and a["source"] == "rule engine"  # not precomputed
    # asked again, the derived route now comes from the knowledge base
    rc, out, _ = cli("route", "--from", "lobby", "--to", f"m:{x:.2f},{y:.2f}", "--db", db,
                     "--json")
    assert json.loads(out)["source"] == "knowledge base"


@pytest.mark.parametrize("args,code,msg", [
    (("ask", "how do I reach room 999?"), 2, "no place called"),
    (("ask", "how do I reach the kitchn"), 2, 'did you mean "kitchen"'),
    (("ask", ""), 2, "empty"),
    (("route", "--from", "px:0,0", "--to", "kitchen"), 2, "not in free space"),
    (("route", "--from", "entrance", "--to", "kitchen", "--profile", "tank"), 2,
     "unknown profile"),
    (("ask", "how do I reach 101", "--plan", "nowhere"), 2, "no plan called"),
])
def test_bad_questions_are_one_line_errors_and_leave_the_kb_alone(office, args, code, msg):
    db, _, _ = office
    before = Store(db).counts("office")
    rc, out, err = cli(*args, "--db", db)
    assert rc == code and msg in err and "Traceback" not in err
    assert Store(db).counts("office") == before


def test_no_knowledge_base_yet(tmp_path):
    rc, _, err = cli("ask", "how do I reach 101", "--db", str(tmp_path / "none.db"))
    assert rc == 2 and "cogmap build" in err
    assert not (tmp_path / "none.db").exists()


def test_edited_rules_recompute_and_store_under_their_hash(office, tmp_path):
    db, _, _ = office
    rules = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), rules)
    doors = rules / "doors.toml"
    doors.write_text(doors.read_text().replace(
        'arrival = "the target is the {ordinal} door on your {side}"',
        'arrival = "look for door number {ordinal} on the {side}"'))
    new_hash = load_rules(rules).hash
    assert new_hash != load_rules().hash
    rc, out, err = cli("ask", "how do I reach 105", "--db", db, "--rules", str(rules), "--json")
    a = json.loads(out)
    assert a["source"] == "rule engine" and a["rules_hash"] == new_hash
    assert "look for door number" in a["steps"][-1]["text"].lower()
    rc, out, err = cli("ask", "how do I reach 105", "--db", db, "--rules", str(rules), "--json")
    assert json.loads(out)["source"] == "knowledge base"
    # the default rules' answer is still there, unchanged
    rc, out, _ = cli("ask", "how do I reach 105", "--db", db, "--json")
    a = json.loads(out)
    assert a["source"] == "knowledge base" and "look for" not in a["steps"][-1]["text"].lower()
    # a broken rule file is refused, nothing is stored
    doors.write_text(doors.read_text() + "\nnonsense_key = 3\n")
    before = Store(db).counts("office")
    rc, _, err = cli("ask", "how do I reach 106", "--db", db, "--rules", str(rules))
    assert rc == 2 and "doors.toml" in err
    assert Store(db).counts("office") == before


def test_answers_of_another_cogmap_are_derived_again(office, monkeypatch):
    """A knowledge base built by another release of the deriving code (the same rules) does
    not serve that code's answers: the rule set's hash covers the code
    (kbs.rulebase.derivation_code), so after an upgrade the answer is derived again and
    stored beside the old one, which stays."""
    import kbs.rulebase as rulebase

    db, _, _ = office
    rc, out, _ = cli("ask", "how do I reach 107", "--db", db, "--json")
    old = json.loads(out)
    assert old["source"] == "knowledge base"
    monkeypatch.setattr(rulebase, "derivation_code", lambda: "another release")
    assert load_rules().hash != old["rules_hash"]
    rc, out, _ = cli("ask", "how do I reach 107", "--db", db, "--json")
    new = json.loads(out)
    assert rc == 0 and new["source"] == "rule engine" and new["rules_hash"] == load_rules().hash
    assert new["steps"] == old["steps"]          # the same code here: the same answer
    monkeypatch.undo()
    rc, out, _ = cli("ask", "how do I reach 107", "--db", db, "--json")
    assert json.loads(out)["source"] == "knowledge base"


def test_trace_prints_firings_live_and_from_the_kb(office):
    db, _, _ = office
    rc, out, err = cli("route", "--from", "kitchen", "--to", "101", "--db", db, "--trace")
    assert rc == 0 and err.count("FIRE ") >= 5  # derived now: live firings
    rc, out, err2 = cli("route", "--from", "kitchen", "--to", "101", "--db", db, "--trace")
    assert "stored with this answer" in err2
    assert err2.count("FIRE ") == err.count("FIRE ")


def test_ask_from_the_kb_imports_no_opencv_scipy_or_experta(office):
    # nor SQLAlchemy or numpy: a SQLite knowledge base is read with the stdlib sqlite3
    db, _, _ = office
    code = ("import sys, io, contextlib\n"
            "from kbs.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
            f"    rc = main(['ask', 'how do I reach 112?', '--db', {db!r}])\n"
            "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('cv2', 'scipy', 'experta', 'sqlalchemy', 'numpy') "
            "or m in ('kbs.engine', 'perception.pipeline', 'kbs.trace'))\n"
            "print(rc, heavy, 'Target door' in out.getvalue())\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       timeout=60)
    assert r.stdout.split() == ["0", "[]", "True"], r.stdout + r.stderr


def test_bad_plans_fail_cleanly_and_leave_the_kb_as_it_was(office, tmp_path):
    db, _, _ = office
    db = copy_kb(db, tmp_path / "kb.db")
    before = Store(db).routes("office")
    black = tmp_path / "black.png"
    import numpy as np
    import cv2
    cv2.imwrite(str(black), np.zeros((50, 50), np.uint8))
    garbage = tmp_path / "garbage.png"
    garbage.write_bytes(b"\x89PNG not really")
    for args in (["build", str(black), "--name", "office"],
                 ["build", str(garbage), "--name", "office"],
                 ["build", str(tmp_path / "missing.png")],
                 ["build", os.path.join(EXAMPLE, "office.png"), "--robot-radius", "-1"],
                 ["build", os.path.join(EXAMPLE, "office.png"), "--annotations",
                  str(garbage)]):
        rc, _, err = cli(*args, "--db", db, "-q")
        assert rc == 2 and "Traceback" not in err, (args, err)
    assert Store(db).routes("office") == before
    assert Store(db).integrity_check() == "ok"


def test_a_killed_rebuild_leaves_the_old_kb(office, tmp_path):
    db, _, _ = office
    db = copy_kb(db, tmp_path / "kb.db")
    before = Store(db).routes("office")
    # what a rebuild that completes leaves: the routes it precomputes (answers cached by
    # earlier questions, or under other rule sets, go with the old map)
    done = copy_kb(db, tmp_path / "done.db")
    r = proc("build", os.path.join(EXAMPLE, "office.yaml"), "--db", done, "-q")
    assert r.returncode == 0, r.stderr
    rebuilt = Store(done).routes("office")
    # kill a rebuild of the same plan at several moments of its run
    for delay in (0.3, 1.2, 2.0):
        p = subprocess.Popen([sys.executable, "-m", "kbs", "build",
                              os.path.join(EXAMPLE, "office.yaml"), "--db", db, "-q"],
                             cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        p.send_signal(signal.SIGKILL)
        p.wait(30)
        con = sqlite3.connect(db)
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        con.close()
        after = Store(db).routes("office")
        assert after in (before, rebuilt)  # the old plan or its whole rebuild, never a part


def test_several_plans_in_one_kb(office, tmp_path):
    db, _, _ = office
    db = copy_kb(db, tmp_path / "kb.db")
    plan = generate(layout="T", style="occupancy", seed=1)
    files = plan.write(tmp_path, "t")
    rc, out, err = cli("build", files["map_yaml"], "--annotations", files["annotations"],
                       "--db", db, "--name", "wing T", "--level", "2", "-q")
    assert rc == 0, err
    assert {p.name for p in Store(db).plans()} == {"office", "wing T"}
    rc, _, err = cli("ask", "how do I reach 101", "--db", db)
    assert rc == 2 and "--plan" in err
    rc, out, _ = cli("ask", "how do I reach 101", "--db", db, "--plan", "wing t")
    assert rc == 0 and "(plan wing T)" in out
    rc, out, _ = cli("ask", "how do I reach 101", "--db", db, "--plan", "office")
    assert rc == 0 and "(plan office)" in out


def test_env_var_names_the_kb(office, tmp_path):
    db, _, _ = office
    env = dict(os.environ, COGMAP_DB=db)
    r = proc("ask", "where is the kitchen", env=env, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "kitchen" in r.stdout and "m walk from entrance" in r.stdout


def test_demo_builds_answers_and_draws(tmp_path):
    r = proc("demo", cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "knowledge.db").exists()
    assert "Target door: the " in r.stdout
    pic = tmp_path / "out" / "demo_route.png"
    assert pic.exists() and pic.read_bytes()[:4] == b"\x89PNG"
    assert str(pic) in r.stdout


def test_demo_with_rules_that_allow_no_route_says_so(tmp_path):
    rules = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), rules)
    with open(rules / "policies.toml", "a", encoding="utf-8") as f:
        f.write('\n[[policy]]\nname = "no doorways"\napplies_to = "edge"\naction = "forbid"\n'
                'where = { kind = "doorway" }\n')
    r = proc("demo", cwd=str(tmp_path), env=dict(os.environ, COGMAP_RULES=str(rules)))
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "gives no route" in r.stderr and str(rules) in r.stderr and "COGMAP_RULES" in r.stderr
    assert "Target door" not in r.stdout


HOSTILE = ["Robert'); DROP TABLE plans;--", 'O"Brien\'s office', "50% off; sale", "Küche",
           "会议室", "x' OR '1'='1", "Salle d'été", "_%_"]


def test_hostile_room_names_build_and_answer(tmp_path):
    plan = generate(layout="straight", style="blueprint", seed=0)
    rooms = plan.annotations["rooms"]
    for r, name in zip(rooms, HOSTILE):
        r["name"], r["aliases"] = name, []
    files = plan.write(tmp_path, "hostile")
    db = str(tmp_path / "kb.db")
    rc, _, err = cli("build", files["image"], "--annotations", files["annotations"], "--db", db,
                     "-q")
    assert rc == 0, err
    for name in HOSTILE[:len(rooms)]:
        rc, out, err = cli("ask", f"how do I reach {name}?", "--db", db, "--json")
        assert rc == 0, (name, err)
        a = json.loads(out)
        assert a["to_name"] == name and a["target_door"] is not None
        rc, out, err = cli("ask", f"where is {name}", "--db", db)
        assert rc == 0 and out.startswith(name), (name, err)
    st = Store(db)
    assert st.integrity_check() == "ok"
    assert st.counts("hostile")["routes"] == len(rooms)
    assert {r.name for r in st.load_model("hostile").rooms()} >= set(HOSTILE[:len(rooms)])


def test_readers_get_whole_answers_while_a_real_rebuild_runs(office, tmp_path):
    db = copy_kb(office[0], tmp_path / "kb.db")
    # the rebuild replaces plan "office" by another building whose rooms are also 101...
    plan = generate(layout="L", style="blueprint", seed=0)
    files = plan.write(tmp_path, "l")
    other = str(tmp_path / "other.db")
    rc, _, err = cli("build", files["image"], "--annotations", files["annotations"], "--db",
                     other, "--name", "office", "-q")
    assert rc == 0, err

    def answer(path):
        rc, out, err = cli("ask", "how do I reach 101?", "--db", path, "--json")
        assert rc == 0, err
        return json.loads(out)

    old, new = answer(db), answer(other)
    assert old != new
    p = subprocess.Popen([sys.executable, "-m", "kbs", "build", files["image"], "--annotations",
                          files["annotations"], "--db", db, "--name", "office", "--replace", "-q"],
                         cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = []
    while p.poll() is None:
        a = answer(db)
        assert a in (old, new), {k: (a[k], new[k]) for k in a if a[k] != new.get(k)}
        seen.append(a == new)
    assert p.wait(60) == 0, p.stderr.read()
    assert answer(db) == new and seen and not seen[0]
    assert Store(db).integrity_check() == "ok"


def test_the_build_suggests_a_question_that_has_an_answer(tmp_path):
    # with an entrance: a room its stored routes reach; with no route at all: no suggestion
    db = str(tmp_path / "kb.db")
    rc, out, err = cli("build", os.path.join(EXAMPLE, "office.yaml"), "--db", db)
    assert rc == 0, err
    ask = [ln for ln in out.splitlines() if ln.startswith("Ask: cogmap ask ")]
    assert len(ask) == 1
    question = ask[0][len("Ask: cogmap ask "):].strip().strip('"')
    rc, out, err = cli("ask", question, "--db", db)
    assert rc == 0 and "Target door" in out, err
    rules = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), rules)
    with open(rules / "policies.toml", "a", encoding="utf-8") as f:
        f.write('\n[[policy]]\nname = "no doorways"\napplies_to = "edge"\naction = "forbid"\n'
                'where = { kind = "doorway" }\n')
    rc, out, err = cli("build", os.path.join(EXAMPLE, "office.yaml"), "--db",
                       str(tmp_path / "none.db"), "--rules", str(rules))
    assert rc == 0, err
    assert "unreachable" in out and "Ask: " not in out


def _suggested_without_entrance(tmp_path, edit_rooms=None, edit_image=None):
    """Build a generated T (occupancy) with its entrances and doors left out of the
    annotations, after ``edit_image(img, plan)`` and ``edit_rooms(rooms)``; the build's output
    and the question it suggests, which is asked and must be answered."""
    import cv2
    import yaml

    plan = generate(layout="T", style="occupancy", seed=1)
    files = plan.write(tmp_path, "T")
    if edit_image is not None:
        img = cv2.imread(files["image"], cv2.IMREAD_UNCHANGED)
        edit_image(img, plan)
        cv2.imwrite(files["image"], img)
    with open(files["annotations"], encoding="utf-8") as f:
        ann = yaml.safe_load(f)
    if edit_rooms is not None:
        edit_rooms(ann["rooms"])
    ann.pop("entrances"), ann.pop("doors", None)      # no entrance; doors detected
    with open(files["annotations"], "w", encoding="utf-8") as f:
        yaml.safe_dump(ann, f)
    db = str(tmp_path / "kb.db")
    rc, out, err = cli("build", files["map_yaml"], "--annotations", files["annotations"],
                       "--db", db)
    assert rc == 0, err
    ask = [ln for ln in out.splitlines() if ln.startswith("Ask: cogmap ask ")]
    assert len(ask) == 1, out
    question = ask[0][len("Ask: cogmap ask "):].strip().strip('"')
    rc, answer, err = cli("ask", question, "--db", db)
    assert rc == 0 and "Target door" in answer, (question, err)
    return out, question


def test_without_an_entrance_the_suggested_question_is_one_with_an_answer(tmp_path):
    """No entrance, and the first room (101) sealed off: the build suggests two rooms the
    stored distances join, never "102 from 101" (hotel_L2 from look-at-real-plans suggested
    a pair with no walkable route)."""
    import cv2
    import numpy as np

    def seal_101(img, plan):
        door = next(d for d in plan.truth["doors"] if d["room"] == "R1")
        cv2.fillPoly(img, [np.round(np.array(door["opening_px"])).astype(np.int32)], 0)

    def first_is_101(rooms):
        assert rooms[0]["name"] == "101"

    out, question = _suggested_without_entrance(tmp_path, first_is_101, seal_101)
    assert "0 entrances" in out
    assert "101" not in question


def test_walked_path_and_one_count_stored_and_derived_alike(office, tmp_path):
    """The stored answer (derived at build from the perceived plan) and one derived now from
    the knowledge base's model (edited wording, so the engine runs again) walk the same
    taut path: the same length_m, waypoints and step distances; the centre line is at least
    as long; `turns` is the number of turn steps in both."""
    db, _, _ = office
    rules = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), rules)
    d = rules / "directions.toml"
    d.write_text(d.read_text().replace('turn = "turn {word} and go {distance} m"',
                                       'turn = "go {word}, then {distance} m"'))
    rc, out, _ = cli("ask", "how do I reach 112", "--db", db, "--json")
    stored = json.loads(out)
    rc2, out2, err2 = cli("ask", "how do I reach 112", "--db", db, "--rules", str(rules), "--json")
    assert rc == 0 and rc2 == 0, err2
    derived = json.loads(out2)
    assert stored["source"] == "knowledge base" and derived["source"] == "rule engine"
    for a in (stored, derived):
        assert a["length_m"] <= a["centreline_length_m"] + 1e-6
        assert a["turns"] == sum(s["kind"] == "turn" for s in a["steps"]) >= 1
        assert sum(s["distance_m"] for s in a["steps"]) <= a["length_m"] + 1e-6
    assert derived["length_m"] == pytest.approx(stored["length_m"], abs=1e-3)
    assert derived["centreline_length_m"] == pytest.approx(stored["centreline_length_m"])
    assert len(derived["waypoints_px"]) == len(stored["waypoints_px"])
    for p, q in zip(derived["waypoints_px"], stored["waypoints_px"]):
        assert p == pytest.approx(q, abs=1e-3)
    assert [s["distance_m"] for s in derived["steps"]] == \
        pytest.approx([s["distance_m"] for s in stored["steps"]])
    assert any(s["text"].startswith("Go normal") for s in derived["steps"])


def test_the_suggested_question_names_rooms_by_a_name_of_their_own(tmp_path):
    """Every flat of floor302 is printed "DEPTO": the build suggested "how do I get to DEPTO
    from 990?", which asks back which DEPTO is meant. Rooms sharing a name are not
    suggested; the suggestion is answered as it stands."""
    def all_but_two_depto(rooms):
        for r in rooms[:-2]:
            r["name"] = "DEPTO"

    _, question = _suggested_without_entrance(tmp_path, all_but_two_depto)
    assert "DEPTO" not in question, question
