"""An older knowledge base is upgraded in place, never deleted; the models match the schema."""

from __future__ import annotations

import dataclasses
import sqlite3

import pytest
import sqlalchemy as sa

from kbs import migrations
from kbs.errors import UserError
from kbs.store import Base, Store, T, _model_rows, writes
from kb_plans import corridor_plan, fake_answer


def make_v1_kb(path: str):
    """A knowledge base as schema version 1 wrote it, holding one plan and its routes."""
    model = corridor_plan()
    answers = [dataclasses.replace(fake_answer(model, "NE", s.node, "h1"), firings=())
               for s in model.rooms()]
    eng = sa.create_engine(f"sqlite:///{path}")
    with eng.begin() as conn:
        assert migrations.upgrade(conn, target=1) == [1]
        conn.execute(T["rule_sets"].insert().values(hash="h1", source="rules",
                                                    first_used_at="2026-01-01T00:00:00"))
        pid = conn.execute(T["plans"].insert().values(
            name="test", source=model.source, image_path=model.source, rows=model.shape[0],
            cols=model.shape[1], m_per_px=model.scale.m_per_px, origin_x=0.0, origin_y=0.0,
            height_px=model.scale.height_px, robot_radius_m=model.robot_radius_m,
            rules_hash="h1", built_at="2026-01-01T00:00:00")).inserted_primary_key[0]
        old = _OldSchema(conn)
        for table, rows in _model_rows(model).items():
            old.execute(T[table].insert(), [dict(r, plan_id=pid) for r in rows])
        writes.insert_routes(old, pid, answers, None)
    eng.dispose()
    return model, answers


class _OldSchema:
    """A connection that writes today's rows into an older schema: the columns a later
    version added are left out, as that version's cogmap would have written them."""

    def __init__(self, conn):
        self.conn = conn
        self.cols = {t: {c["name"] for c in sa.inspect(conn).get_columns(t)}
                     for t in sa.inspect(conn).get_table_names()}

    def execute(self, stmt, rows=None):
        if rows is None:
            return self.conn.execute(stmt)
        keep = self.cols[stmt.table.name]
        return self.conn.execute(stmt, [{k: v for k, v in r.items() if k in keep} for r in rows])


def tables_of(path):
    con = sqlite3.connect(path)
    return {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}


def test_upgrade_from_the_first_version_keeps_every_answer(tmp_path):
    db = str(tmp_path / "old.db")
    model, answers = make_v1_kb(db)
    assert "firings" not in tables_of(db) and "distances" not in tables_of(db)
    st = Store(db, create=False)
    assert st.schema_version() == migrations.HEAD
    assert {"firings", "distances", "images"} <= tables_of(db)
    for a in answers:
        assert st.get_route("test", a.origin, a.target, "h1") == a
    back = st.load_model("test")
    model.labels = None
    assert back == model
    assert [p.name for p in st.find_places("test", "room 3")] == ["Room 3"]
    # and the upgraded knowledge base takes a new build
    st.save_plan(corridor_plan(["Lab"], name="L2"), [], None, "h1")
    assert {p.name for p in st.plans()} == {"test", "L2"}
    assert st.integrity_check() == "ok"
    con = sqlite3.connect(db)
    assert [r[0] for r in con.execute("SELECT version FROM schema_version ORDER BY 1")] == \
        [m.VERSION for m in migrations.migrations()]


def test_a_failing_migration_leaves_the_old_version(tmp_path, monkeypatch):
    db = str(tmp_path / "old.db")
    make_v1_kb(db)
    before = tables_of(db)

    def broken(conn):
        conn.execute(sa.text("CREATE TABLE half_done (x INTEGER)"))
        raise RuntimeError("migration bug")

    from kbs.migrations import v0002_firings_distances_images as v2
    monkeypatch.setattr(v2, "upgrade", broken)
    with pytest.raises(RuntimeError):
        Store(db)
    monkeypatch.undo()
    assert tables_of(db) == before
    assert Store(db).get_route("test", "NE", "NR1", "h1") is not None


def test_models_match_the_migrated_schema(tmp_path):
    db = str(tmp_path / "head.db")
    Store(db)
    insp = sa.inspect(sa.create_engine(f"sqlite:///{db}"))
    assert set(insp.get_table_names()) == set(Base.metadata.tables) | {"schema_version"}
    for name, table in Base.metadata.tables.items():
        got = {c["name"]: c for c in insp.get_columns(name)}
        assert set(got) == {c.name for c in table.columns}, name
        for c in table.columns:
            assert bool(got[c.name]["nullable"]) == bool(c.nullable) or c.primary_key, \
                (name, c.name)
        assert {tuple(u["column_names"]) for u in insp.get_unique_constraints(name)} == \
            {tuple(c.name for c in u.columns) for u in table.constraints
             if isinstance(u, sa.UniqueConstraint)}, name


def test_a_newer_knowledge_base_is_refused_untouched(tmp_path):
    db = str(tmp_path / "new.db")
    Store(db).close()
    con = sqlite3.connect(db)
    con.execute("INSERT INTO schema_version VALUES (99, 'from the future', 'later')")
    con.commit()
    con.close()
    with pytest.raises(UserError, match="schema version 99.*upgrade cogmap"):
        Store(db)
    con = sqlite3.connect(db)
    assert con.execute("SELECT max(version) FROM schema_version").fetchone()[0] == 99


def test_a_migration_merged_in_below_the_applied_ones_still_runs(tmp_path, monkeypatch):
    # version 4 is written on another branch while this one has 5: a knowledge base made
    # with 1, 2, 3, 5 gets 4 when the code that has it opens it
    import types

    db = str(tmp_path / "kb.db")
    Store(db).save_plan(corridor_plan(), [], None, "h1")
    ran = []
    v4 = types.SimpleNamespace(VERSION=4, TITLE="late",
                               upgrade=lambda conn: ran.append(4) or conn.execute(
                                   sa.text("CREATE TABLE late_one (x INTEGER)")))
    real = migrations.migrations()
    merged = tuple(sorted(real + (v4,), key=lambda m: m.VERSION))
    if 4 in [m.VERSION for m in real]:
        pytest.skip("version 4 is merged already")
    monkeypatch.setattr(migrations, "migrations", lambda: merged)
    monkeypatch.setattr(migrations, "MODULES", migrations.MODULES + ("v0004_late",))
    st = Store(db)
    assert ran == [4] and "late_one" in tables_of(db)
    con = sqlite3.connect(db)
    assert sorted(r[0] for r in con.execute("SELECT version FROM schema_version")) == \
        sorted(m.VERSION for m in merged)
    assert [p.name for p in st.plans()] == ["test"]
