"""The knowledge base keeps what a build derived, whole, and never loses it on a failure."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from kbs.errors import UserError
from kbs.store import Store, decode_labels_png, encode_labels_png, png16_pixel, writes
from kb_plans import all_answers, all_distances, corridor_plan, fake_answer

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def db(tmp_path):
    return str(tmp_path / "kb.db")


def saved(db, model=None, rules_hash="h1", note=""):
    model = model or corridor_plan()
    answers = [fake_answer(model, e.node, s.node, rules_hash, note)
               for e in model.entrances.values() for s in model.rooms()]
    st = Store(db)
    st.save_plan(model, answers, all_distances(model), rules_hash)
    return st, model


def snapshot(st, plan="test"):
    """Everything a user can read about a plan, to compare before and after."""
    info = st.plan(plan)
    model = st.load_model(plan, labels=True)
    labels = model.labels
    model.labels = None
    return (info.id, model, labels.tobytes(), st.routes(plan), st.counts(plan),
            st.distances_from(plan, "NE"))


@pytest.mark.parametrize("backend", ["sqlite3 reads", "SQLAlchemy reads"])
def test_plan_round_trips_whole(db, backend):
    # a SQLite file is read through sqlite3; any other URL (here an in-memory database)
    # through SQLAlchemy: both give the same answers
    st, model = saved(db if backend == "sqlite3 reads" else "sqlite://")
    back = st.load_model("test", labels=True)
    assert np.array_equal(back.labels, model.labels)
    back.labels, model.labels = None, None
    assert back == model
    a = st.get_route("test", "NE", "NR4", "h1")
    want = fake_answer(model, "NE", "NR4", "h1")
    assert a == want and a.firings == want.firings and a.to_json() == want.to_json()
    assert st.get_route("test", "NE", "NR4", "another-rule-set") is None
    assert st.get_route("test", "NR4", "NE", "h1") is None
    assert st.distance("test", "NE", "NR4") == pytest.approx(all_distances(model)[("NE", "NR4")])
    c = st.counts("test")
    assert (c["rooms"], c["doors"], c["nodes"], c["edges"], c["routes"]) == (
        6, 6, len(model.nodes), len(model.edges), 6)
    assert st.integrity_check() == "ok"
    assert [p.name for p in st.find_places("test", "#4")] == ["Room 4"]


def test_rebuild_replaces_the_plan_whole_and_keeps_others(db):
    st, _ = saved(db)
    other = corridor_plan(["Lab A", "Lab B"], name="L2")
    st.save_plan(other, all_answers(other), all_distances(other), "h1", level="2")
    smaller = corridor_plan(["Only room"])
    st.save_plan(smaller, all_answers(smaller), None, "h1")
    c = st.counts("test")
    assert c["rooms"] == 1 and c["routes"] == 1 and c["distances"] == 0
    assert [p.name for p in st.find_places("test", "room 4")] == []
    assert st.get_route("test", "NE", "NR4", "h1") is None  # room 4 is gone with the old plan
    assert {p.name for p in st.plans()} == {"test", "L2"}
    assert st.counts("L2")["routes"] == 2 and st.plan("l2").level == "2"
    # nothing of the old plan is left behind in any table
    con = sqlite3.connect(db)
    pids = {r[0] for r in con.execute("SELECT id FROM plans")}
    for (table,) in con.execute("SELECT name FROM sqlite_master WHERE type='table'"):
        cols = [r[1] for r in con.execute(f"PRAGMA table_info({table})")]
        if "plan_id" in cols:
            stray = con.execute(f"SELECT count(*) FROM {table} WHERE plan_id NOT IN "
                                f"({','.join(map(str, pids))})").fetchone()[0]
            assert stray == 0, table


def test_save_routes_adds_a_new_rule_set_and_replaces_the_same(db):
    st, model = saved(db)
    new = fake_answer(model, "NE", "NR2", "h2", note=" (new rules)")
    st.save_routes("test", [new])
    assert st.get_route("test", "NE", "NR2", "h2") == new
    assert st.get_route("test", "NE", "NR2", "h1") == fake_answer(model, "NE", "NR2", "h1")
    again = fake_answer(model, "NE", "NR2", "h2", note=" (again)")
    st.save_routes("test", [again])
    assert st.get_route("test", "NE", "NR2", "h2") == again
    assert st.counts("test")["routes"] == 7
    assert {h for h, _, _ in st.rule_sets()} == {"h1", "h2"}


@pytest.mark.parametrize("name", [
    "Robert'); DROP TABLE plans;--", 'O"Brien\'s office', "50% off; sale", "Küche",
    "会议室", "Salle d'été", "a_b%c", "x' OR '1'='1"])
def test_hostile_and_non_ascii_names_are_data(db, name):
    model = corridor_plan([name, "Room 2"], name=name)
    st = Store(db)
    st.save_plan(model, all_answers(model), all_distances(model), "h1")
    assert st.plan(name).name == name
    hits = st.find_places(name, name)
    assert [(p.kind, p.name) for p in hits] == [("room", name)]
    assert st.get_route(name, "NE", hits[0].node, "h1").steps
    # a pattern character in a question must not match other rooms (no LIKE wildcards)
    assert all(p.name != "Room 2" for p in st.find_places(name, "%"))
    assert st.integrity_check() == "ok"
    assert {p.name for p in st.plans()} == {name}


def test_label_png_is_a_real_16_bit_png_and_a_pixel_is_read_without_decoding_all():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 70000 // 2, size=(37, 53)).astype(np.int32)
    data = encode_labels_png(a)
    assert np.array_equal(decode_labels_png(data), a)
    for c, r in [(0, 0), (52, 36), (10, 20)]:
        assert png16_pixel(data, c, r) == a[r, c]
    assert png16_pixel(data, 53, 0) is None
    cv2 = pytest.importorskip("cv2")
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint16 and np.array_equal(img.astype(np.int32), a)


def test_missing_or_foreign_databases_are_user_errors_and_left_alone(tmp_path):
    with pytest.raises(UserError, match="no knowledge base"):
        Store(str(tmp_path / "nope.db"), create=False)
    assert not (tmp_path / "nope.db").exists()
    (tmp_path / "a-file").write_text("x")
    with pytest.raises(UserError, match="cannot create the knowledge base"):
        Store(str(tmp_path / "a-file" / "kb.db"))
    with pytest.raises(UserError, match="is a directory, not a knowledge base"):
        Store(str(tmp_path))
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not sqlite at all" * 100)
    with pytest.raises(UserError, match="cannot use this knowledge base"):
        Store(str(junk))
    assert junk.read_bytes() == b"this is not sqlite at all" * 100
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE customers (id INTEGER, name TEXT)")
    con.commit()
    con.close()
    before = other.read_bytes()
    for create in (True, False):  # a build and a reader alike: not a byte changed, no WAL
        with pytest.raises(UserError, match="not a cogmap knowledge base"):
            Store(str(other), create=create)
        assert other.read_bytes() == before
        assert not (tmp_path / "other.db-wal").exists()
    con = sqlite3.connect(other)
    assert [r[0] for r in con.execute("SELECT name FROM sqlite_master")] == ["customers"]
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "delete"


def test_unknown_plan_suggests_the_known_ones(db):
    st, _ = saved(db)
    with pytest.raises(UserError, match="did you mean test"):
        st.plan("tset")
    with pytest.raises(UserError, match="holds no plan"):
        Store(db + "2").plan()


def test_a_build_that_raises_mid_transaction_leaves_the_old_kb(db, monkeypatch):
    st, _ = saved(db)
    before = snapshot(st)
    bigger = corridor_plan([f"New {i}" for i in range(9)])

    def boom(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(writes, "insert_routes", boom)
    with pytest.raises(RuntimeError):
        st.save_plan(bigger, all_answers(bigger), all_distances(bigger), "h2")
    monkeypatch.undo()
    assert Store(db).integrity_check() == "ok"
    assert snapshot(Store(db)) == before
    # bad input is rejected before anything is written
    with pytest.raises(ValueError):
        st.save_plan(bigger, [fake_answer(corridor_plan(name="elsewhere"), "NE", "NR1")], None, "h2")
    assert snapshot(Store(db)) == before


# A child process that saves a new version of plan "test" and stops inside the open write
# transaction (after the old plan's rows were deleted and new rows written), then commits.
WRITER = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {tests!r})
    from kb_plans import corridor_plan, fake_answer, all_distances
    from kbs.store import Store, writes
    st = Store({db!r})
    real = writes.insert_routes
    def slow(conn, pid, answers, profile):
        real(conn, pid, answers, profile)
        print("IN-TRANSACTION", flush=True)
        time.sleep({pause})
    writes.insert_routes = slow
    import dataclasses
    m = corridor_plan(["Room %d" % i for i in range(1, 7)] + ["Extra"])
    ans = [dataclasses.replace(fake_answer(m, "NE", s.node, "h1", " v2"), length_m=1000.0)
           for s in m.rooms()]
    st.save_plan(m, ans, all_distances(m), "h1")
    print("COMMITTED", flush=True)
""")


def start_writer(db, pause):
    code = WRITER.format(tests=os.path.join(ROOT, "tests"), db=db, pause=pause)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                         cwd=ROOT)
    line = p.stdout.readline()
    assert line.strip() == "IN-TRANSACTION", line
    return p


def test_a_build_killed_with_sigkill_leaves_the_old_kb(db):
    st, _ = saved(db)
    before = snapshot(st)
    st.close()
    p = start_writer(db, pause=60)
    os.kill(p.pid, 9)
    p.wait(10)
    assert p.returncode == -9
    after = Store(db)
    assert after.integrity_check() == "ok"
    assert snapshot(after) == before
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def test_readers_see_the_old_or_the_new_plan_never_a_mix(db):
    st, _ = saved(db, note=" v1")
    p = start_writer(db, pause=2.0)
    t0, reads = time.monotonic(), 0
    while time.monotonic() - t0 < 1.0:  # the writer holds its transaction open meanwhile
        a = st.get_route("test", "NE", "NR3", "h1")
        assert a.steps[0].text.endswith("v1") and a.length_m < 1000.0
        assert st.counts("test")["rooms"] == 6
        reads += 1
    while p.poll() is None:  # around the commit: each answer is one version, whole
        a = st.get_route("test", "NE", "NR3", "h1")
        assert a.steps[0].text.endswith("v2") == (a.length_m == 1000.0)
    assert p.wait(10) == 0
    a = st.get_route("test", "NE", "NR3", "h1")
    assert a.steps[0].text.endswith("v2") and a.length_m == 1000.0
    assert st.counts("test")["rooms"] == 7
    assert reads > 10
    assert Store(db).integrity_check() == "ok"


def test_routes_for_another_plan_are_refused(db):
    st, model = saved(db)
    with pytest.raises(UserError, match="no plan called"):
        st.save_routes("nowhere", [fake_answer(model, "NE", "NR1")])


def test_routes_are_kept_per_profile_and_default_to_the_builds(db):
    model = corridor_plan()
    st = Store(db)
    st.save_plan(model, all_answers(model), all_distances(model), "h1", profile="walker")
    assert st.plan("test").profile == "walker"
    assert st.get_route("test", "NE", "NR2", "h1") is not None          # the build's profile
    assert st.get_route("test", "NE", "NR2", "h1", "walker") is not None
    assert st.get_route("test", "NE", "NR2", "h1", "wheelchair") is None
    chair = fake_answer(model, "NE", "NR2", "h1", note=" (step-free)")
    st.save_routes("test", [chair], "wheelchair")
    assert st.get_route("test", "NE", "NR2", "h1", "wheelchair") == chair
    assert st.get_route("test", "NE", "NR2", "h1") == fake_answer(model, "NE", "NR2", "h1")
    assert st.distance("test", "NE", "NR2") is not None
    assert st.distance("test", "NE", "NR2", profile="wheelchair") is None


def test_a_snapshot_keeps_one_version_across_reads_while_a_rebuild_commits(db):
    st, model = saved(db, note=" v1")
    with st.snapshot():
        info = st.plan("test")
        p = start_writer(db, pause=0.2)
        assert p.wait(30) == 0  # the rebuild has committed
        # still the version the snapshot began with, in every read
        assert st.plan("test") == info
        assert st.get_route(info, "NE", "NR3", "h1").steps[0].text.endswith("v1")
        assert st.counts("test")["rooms"] == 6
        assert all(p.match == "close" for p in st.find_places(info, "Extra"))
    assert st.get_route("test", "NE", "NR3", "h1").steps[0].text.endswith("v2")
    assert st.counts("test")["rooms"] == 7
    assert [p.name for p in st.find_places("test", "Extra")] == ["Extra"]
    # an answer derived from the old version is not stored into the new one
    assert st.save_routes(info, [fake_answer(model, "NE", "NR1", "h9")]) == 0
    assert st.get_route("test", "NE", "NR1", "h9") is None
