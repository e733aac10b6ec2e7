"""Hostile and broken input against every command (issue 16; docs/reliability.md).

The corpus of ``tests/hostile.py`` (about 560 generated cases of bad images, annotation and
map YAML, rule files, questions, outputs and databases) is run family by family: every case
exits 0 or 2 without a traceback, within 30 s, refuses nonsense naming the file at fault,
and leaves the reference knowledge base byte-identical and answering as before. Then the
cases a corpus cannot express: kills at random moments, a locked database, read-only and
in-memory URLs, replacing a plan, file names that are not UTF-8, control characters.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hostile
from hostile import EXAMPLE, QUESTION, ROOT, Case, cli_inprocess, run_case

SEED = 16
FAMILIES = ("image", "annotations", "map-yaml", "rules", "ask", "route", "output", "flags", "db")


@pytest.fixture(scope="module")
def ref(tmp_path_factory):
    return hostile.Reference(tmp_path_factory.mktemp("reference"))


@pytest.fixture(scope="module")
def cases(ref, tmp_path_factory):
    return hostile.corpus(tmp_path_factory.mktemp("corpus"), ref, SEED)


def _run(cases: list[Case], ref) -> list[str]:
    failures = []
    for i, c in enumerate(cases):
        o = run_case(c)
        problems = o.problems + ref.check()
        if problems:
            failures.append(f"{c.kind} {[a[:80] for a in c.argv]} -> exit {o.rc} "
                            f"{o.seconds:.1f} s: {problems}; {o.err.strip()[-300:]!r}")
            if "reference" in str(problems):
                break  # every case after would fail for the same reason
    return failures


def test_the_corpus_has_over_500_cases_of_every_kind(cases):
    kinds = {c.kind.split("/")[0] for c in cases}
    assert len([c for c in cases if not c.xfail]) >= 500
    assert set(FAMILIES) <= kinds | {"ask", "route"}, kinds


@pytest.mark.parametrize("family", FAMILIES)
def test_hostile_cases_are_refused_cleanly(family, cases, ref):
    mine = [c for c in cases if c.kind.split("/")[0] == family and not c.xfail]
    assert mine
    failures = _run(mine, ref)
    assert not failures, f"{len(failures)} of {len(mine)} failed:\n" + "\n".join(failures[:20])


def test_the_harness_sees_a_traceback_a_hang_and_nonsense_accepted():
    # the judge itself can fail: each promise broken once is reported
    c = Case("self", [], names="plan.yaml")
    assert any("traceback" in p for p in hostile.judge(c, 99, "", "Traceback (most recent call last):\nX", 1))
    assert any("hang" in p for p in hostile.judge(c, 98, "", "", 31))
    assert any("nonsense" in p for p in hostile.judge(c, 0, "", "", 1))
    assert any("name" in p for p in hostile.judge(c, 2, "", "cogmap build: error: x", 1))
    assert any("ESC" in p for p in hostile.judge(Case("x", [], expect="any"), 0, "\x1b[2J", "", 1))
    assert not hostile.judge(c, 2, "", "cogmap build: error: plan.yaml: bad", 1)


# ----------------------------------------------------------------------------- bounds

def test_an_alias_bomb_of_466_bytes_fails_fast_without_printing_its_value(tmp_path, ref):
    bomb = hostile.alias_bomb(9, 9)
    p = tmp_path / "bomb.yaml"
    p.write_text(bomb)
    t0 = time.perf_counter()
    rc, out, err, _ = cli_inprocess(["build", str(p), "--db", ref.db, "-q"])
    assert rc == 2 and time.perf_counter() - t0 < 2.0
    assert str(p) in err and "alias" in err and "lol" not in err and len(err) < 400
    assert not ref.check()


def test_a_16_bit_rgba_bomb_is_refused_from_its_header(tmp_path):
    from perception.errors import PlanError
    from perception.loading import read_image

    p = tmp_path / "bomb.png"
    p.write_bytes(hostile.png_header(12000, 12000, 16, 6))
    with pytest.raises(PlanError, match=r"decodes to 1\.07 GiB \(12000 x 12000 px, 4 channels of 16 bits\)"):
        read_image(p)
    rc, _, err, s, rss = hostile.cli_child_rss(["build", str(p), "--annotations",
                                                str(EXAMPLE / "office.yaml"), "--db",
                                                str(tmp_path / "kb.db"), "-q"])
    assert rc == 2 and str(p) in err and s < 30, err
    assert rss < 400, rss  # the interpreter and its libraries, not 1.15 GB of pixels


def test_a_fifo_is_refused_without_blocking(tmp_path):
    from perception.errors import PlanError
    from perception.loading import read_image, yaml_load

    f = tmp_path / "plan.png"
    os.mkfifo(f)
    t0 = time.perf_counter()
    for read in (read_image, yaml_load):
        with pytest.raises(PlanError, match="FIFO"):
            read(f)
    assert time.perf_counter() - t0 < 1.0


def test_a_locked_database_ends_with_another_build_is_writing(tmp_path, ref, monkeypatch):
    import kbs.store.transactions

    db = str(tmp_path / "kb.db")
    shutil.copyfile(ref.db, db)
    monkeypatch.setattr(kbs.store.transactions, "LOCK_TIMEOUT_S", 0.5)
    holder = sqlite3.connect(db, isolation_level=None)
    holder.execute("BEGIN IMMEDIATE")  # another writer holds the lock
    try:
        rc, _, err, s = cli_inprocess(["build", str(EXAMPLE / "office.yaml"), "--db", db, "-q"])
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    assert rc == 2 and "another build is writing" in err and "retry" in err, err
    assert "rebuild" not in err


# ----------------------------------------------------------------------------- nothing else changed

def _copy(ref, tmp_path, name="kb.db") -> str:
    db = str(tmp_path / name)
    shutil.copyfile(ref.db, db)
    return db


def test_mode_ro_is_honoured_and_in_memory_builds_refused(tmp_path, ref):
    db = _copy(ref, tmp_path)
    before = hostile._sha(db)
    url = f"sqlite:///{db}?mode=ro"
    # a route the knowledge base does not hold: derived, answered, not stored
    rc, out, err, _ = cli_inprocess(["route", "--from", "101", "--to", "102", "--db", url])
    assert rc == 0, err
    assert hostile._sha(db) == before
    assert not os.path.exists(db + "-wal") or os.path.getsize(db + "-wal") == 0
    for bad in (url, "sqlite://", "sqlite:///:memory:"):
        rc, _, err, _ = cli_inprocess(["build", str(EXAMPLE / "office.yaml"), "--db", bad, "-q"])
        assert rc == 2 and ("read-only" in err or "in-memory" in err), err
    assert hostile._sha(db) == before


def test_a_build_replaces_a_plan_of_the_same_name_only_when_told(tmp_path, ref):
    db = _copy(ref, tmp_path)
    before = hostile._sha(db)
    other = tmp_path / "office.png"  # another file, the same default name
    shutil.copyfile(EXAMPLE / "office.png", other)
    args = ["build", str(other), "--annotations", str(EXAMPLE / "office.yaml"), "--db", db, "-q"]
    rc, _, err, _ = cli_inprocess(args)
    assert rc == 2 and "--replace" in err and "office" in err, err
    assert hostile._sha(db) == before
    rc, _, err, _ = cli_inprocess(args + ["--replace"])
    assert rc == 0, err
    rc, _, err, _ = cli_inprocess(args)  # the same file again rebuilds it
    assert rc == 0, err


def test_missing_directories_are_refused_alike_by_png_render_and_export(tmp_path, ref):
    target = str(tmp_path / "no" / "dir" / "x.png")
    for cmd in (["ask", QUESTION, "--png", target], ["route", "--from", "entrance", "--to", "101",
                                                     "--png", target],
                ["render", "-o", target], ["export", "rooms", "-o", target]):
        rc, _, err, _ = cli_inprocess(cmd + ["--db", ref.db])
        assert rc == 2 and "does not exist" in err, (cmd, err)
    assert not (tmp_path / "no").exists()
    assert not ref.check()


def test_a_file_name_that_is_not_utf8_builds(tmp_path):
    name = os.fsdecode(b"caf\xe9 plan.png")
    img = tmp_path / name
    shutil.copyfile(EXAMPLE / "office.png", img)
    db = str(tmp_path / "kb.db")
    rc, out, err, _ = cli_inprocess(["build", str(img), "--annotations", str(EXAMPLE / "office.yaml"),
                                     "--db", db, "-q"])
    assert rc == 0, err
    assert "caf\\xe9" in out
    rc, out, err, _ = cli_inprocess(["ask", QUESTION, "--db", db])
    assert rc == 0 and "lobby" in out, err


def test_control_characters_in_stored_names_reach_the_terminal_escaped(tmp_path):
    from kb_plans import all_answers, corridor_plan
    from kbs.store import Store

    db = str(tmp_path / "kb.db")
    st = Store(db)
    m = corridor_plan(["\x1b[2Jred", "ok"])
    st.save_plan(m, all_answers(m), None, "h1")
    st.close()
    rc, out, err, _ = cli_inprocess(["ask", "where is red", "--db", db])
    assert "\x1b" not in out + err
    assert "\\x1b[2Jred" in out + err


def test_annotated_points_outside_the_image_name_the_point(tmp_path, ref):
    import yaml

    for key, value in (("entrances", [{"name": "e", "px": [-50, 100000]}]),
                       ("rooms", [{"name": "r", "label_px": [-100, -100]}]),
                       ("doors", [{"centre_px": [900, 10]}])):
        doc = yaml.safe_load((EXAMPLE / "office.yaml").read_text())
        doc[key] = value
        p = tmp_path / f"{key}.yaml"
        p.write_text(yaml.safe_dump(doc))
        rc, _, err, _ = cli_inprocess(["build", str(EXAMPLE / "office.png"), "--annotations",
                                       str(p), "--db", ref.db, "-q"])
        assert rc == 2 and str(p) in err and "outside the image (749 x 612 px" in err, err
        assert "knowledge base" not in err
    assert not ref.check()


# ----------------------------------------------------------------------------- kills

def _kill_at_random(args, db, rng, n, ok_answers):
    """Run ``cogmap ARGS`` n times, each SIGKILLed after a random delay; after each the
    knowledge base is sound and answers one of ``ok_answers``."""
    for _ in range(n):
        p = subprocess.Popen([sys.executable, "-m", "kbs", *args], cwd=ROOT,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.05, 2.5))
        p.send_signal(signal.SIGKILL)
        p.wait(30)
        con = sqlite3.connect(db)
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        con.close()
        rc, out, err, _ = cli_inprocess(["ask", QUESTION, "--db", db, "--json"])
        assert rc == 0, err
        assert json.loads(out) in ok_answers


def test_sigkill_during_build_leaves_the_old_or_the_new_knowledge_base(tmp_path, ref):
    from perception.synth import generate

    db = _copy(ref, tmp_path)
    plan = generate(layout="L", style="blueprint", seed=0)
    files = plan.write(tmp_path, "l")
    doc = __import__("yaml").safe_load(Path(files["annotations"]).read_text())
    doc["rooms"][0]["name"] = "lobby"  # the new plan answers the same question differently
    Path(files["annotations"]).write_text(__import__("yaml").safe_dump(doc))
    old = json.loads(ref.answer)
    new_db = str(tmp_path / "new.db")
    rc, _, err, _ = cli_inprocess(["build", files["image"], "--annotations", files["annotations"],
                                   "--db", new_db, "--name", "office", "-q"])
    assert rc == 0, err
    new = json.loads(cli_inprocess(["ask", QUESTION, "--db", new_db, "--json"])[1])
    assert new != old
    args = ["build", files["image"], "--annotations", files["annotations"], "--db", db,
            "--name", "office", "--replace", "-q"]
    _kill_at_random(args, db, random.Random(SEED), 5, [old, new])


def test_sigkill_during_a_cached_route_write_leaves_a_sound_knowledge_base(tmp_path, ref):
    db = _copy(ref, tmp_path)
    old = json.loads(ref.answer)
    rng = random.Random(SEED + 1)
    for _ in range(4):
        a, b = rng.sample(["101", "102", "103", "105", "106", "kitchen", "112"], 2)
        args = ["route", "--from", a, "--to", b, "--db", db]
        _kill_at_random(args, db, rng, 1, [old])
        rc, out, err, _ = cli_inprocess(args + ["--json"])  # whole, whether stored or not
        assert rc == 0 and json.loads(out)["to_name"] == b, err
