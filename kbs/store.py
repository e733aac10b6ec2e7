"""The knowledge base: the cognitive map of every plan, its routes and their reasons, in SQL.

SQLAlchemy 2.0 models (:mod:`kbs.models`, one class a table, listed in
``docs/knowledge-base.md``) over any SQLAlchemy URL; by default the SQLite file
``./knowledge.db`` (or ``$COGMAP_DB``). The schema is versioned by :mod:`kbs.migrations`:
opening an older knowledge base upgrades it in place, in one transaction.

Guarantees the CLI relies on:

* :meth:`Store.save_plan` writes a whole plan (graph, facts, names, routes, firings,
  distances, label image) in ONE transaction, replacing any plan of the same name (with
  ``replace=False``, as ``cogmap build`` without ``--replace``, only one built from the
  same file). A build
  that raises or is killed before the commit leaves the previous knowledge base exactly as
  it was (SQLite's write-ahead log; nothing is written until everything is computed).
* Every read (:meth:`get_route`, :meth:`load_model`, ...) runs inside one read
  transaction, so a reader sees the plan before or after a concurrent rebuild, never a mix.
  SQLite runs in WAL mode, so readers are not blocked while a rebuild writes.
* Every value reaches SQL as a bound parameter: names with quotes, ``;`` or ``%`` are data.
* Nothing is written to a database that is not a cogmap knowledge base (refused before any
  write, so not even the WAL switch changes it), nor through a ``?mode=ro`` URL. A writer
  waits :data:`LOCK_TIMEOUT_S` for another writer, then says "another build is writing".
  Stored data that does not decode is reported as a damaged knowledge base, a constraint a
  write breaks as a cogmap bug (docs/reliability.md).

Writes go through SQLAlchemy Core on the models' tables. Reads are plain SQL with named
parameters, run by the standard library's ``sqlite3`` for a SQLite file (so answering a
question never imports SQLAlchemy, OpenCV, scipy or experta and ``cogmap ask`` stays fast)
and by SQLAlchemy for any other URL.

Coordinates as in :mod:`perception.model`: ``col``/``row`` pixels (origin top-left),
``x``/``y`` map metres (y up). Lengths in metres, angles in degrees (positive right).
Lists (polylines, node sequences, tags, matched facts) are stored as JSON text.
"""

from __future__ import annotations

import datetime as _dt
import difflib
import functools
import json
import os
import sqlite3
import struct
import threading
import zlib
from collections import namedtuple
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from kbs import migrations
from kbs.answer import Candidate, Firing, RouteAnswer, Step, TargetDoor
from kbs.errors import UserError
from kbs.names import normalize, tokens
from perception import model as pm

DEFAULT_DB = "knowledge.db"
ENV_DB = "COGMAP_DB"

_MODEL_NAMES = {"Base", "T", "CHILD_TABLES", "RuleSet", "Plan", "Space", "PlaceName", "Door",
                "Node", "Edge", "Corridor", "Turning", "Junction", "Entrance", "Route",
                "RouteStep", "RouteCandidate", "RuleFiring", "Distance", "Image"}


def __getattr__(name: str):
    # The models live in kbs.models (importing SQLAlchemy); kbs.store.Plan etc. still work.
    if name in _MODEL_NAMES:
        from kbs import models
        return getattr(models, name)
    raise AttributeError(f"module 'kbs.store' has no attribute {name!r}")


# ---------------------------------------------------------------------------------------
# Public value types
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PlanInfo:
    """A plan in the knowledge base (without its graph)."""
    id: int
    name: str
    level: str | None
    source: str | None
    image_path: str | None
    shape: tuple[int, int]
    scale: pm.Scale
    robot_radius_m: float
    rules_hash: str | None
    built_at: str
    build_seconds: float | None
    profile: str = ""
    #: the building this plan is a level of (None: a plan on its own) and its elevation
    building: str | None = None
    elevation_m: float | None = None


@dataclass(frozen=True)
class Place:
    """A named place of a plan matched by :meth:`Store.find_places`.

    ``kind``: room, corridor, entrance, door or node; ``key`` its id in the plan; ``node``
    the graph node routes start or end at (None when it has none); ``px``/``m`` its
    position; ``match``: ``exact`` (name or alias), ``id``, ``partial`` (the words asked
    for are part of the name) or ``close`` (a spelling suggestion only, never used
    without asking); ``matched`` the name or alias that matched."""
    kind: str
    key: str
    name: str
    node: str | None
    px: pm.Point | None
    m: pm.Point | None
    match: str
    matched: str


@dataclass(frozen=True)
class GraphNode:
    """A node's position (pixels and metres), kind and space, for nearest-node queries."""
    key: str
    kind: str
    px: pm.Point
    m: pm.Point
    space: str | None


# ---------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------

def _j(obj: Any) -> str:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False)


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")


def _pts(seq: Iterable) -> list[list[float]]:
    return [[float(p[0]), float(p[1])] for p in seq]


def _tup_pts(text: str) -> tuple[tuple[float, float], ...]:
    return tuple((float(a), float(b)) for a, b in json.loads(text))


def database_url(url: str | None = None) -> str:
    """The SQLAlchemy URL to use: ``url``, else ``$COGMAP_DB``, else ``./knowledge.db``.
    A plain path (no ``://``) is a SQLite file."""
    url = url or os.environ.get(ENV_DB) or DEFAULT_DB
    if "://" not in url:
        url = "sqlite:///" + os.path.abspath(os.path.expanduser(url))
    return url


KIND_ORDER = {"room": 0, "entrance": 1, "corridor": 2, "door": 3, "node": 4}

#: Seconds a writer waits for another writer's lock before it gives up with "another
#: build is writing; retry" (a build's write transaction takes seconds, not minutes).
LOCK_TIMEOUT_S = 20.0


def _text(value: str | None) -> str | None:
    """Text SQLite can store: a file name that is not UTF-8 (Python keeps its bytes as
    surrogates) with those bytes written as ``\\xNN``."""
    if value is None:
        return None
    return value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def _decoded(method):
    """A reading method that decodes stored JSON or PNG: data that does not decode (a
    damaged or hand-edited knowledge base) is a :class:`UserError` saying so, not a
    traceback."""
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except UserError:
            raise
        except UnicodeEncodeError as e:  # text from outside that is not UTF-8, not our data
            raise UserError(f"a name asked for is not UTF-8 text ({e.reason}); give it in "
                            "UTF-8") from None
        except (ValueError, TypeError, KeyError, IndexError, AttributeError, zlib.error,
                struct.error) as e:
            if type(e).__name__ == "PlanError":
                raise
            raise UserError(f"{self.path or self.url}: the knowledge base holds damaged data "
                            f"({type(e).__name__}: {str(e)[:200]}); rebuild the plan with "
                            "`cogmap build` or pass another --db") from None
    return wrapper


# ---------------------------------------------------------------------------------------
# Store
# ---------------------------------------------------------------------------------------

# ---------------------------------------------------------------------------------------
# Reading: plain SQL on sqlite3 (SQLite files) or SQLAlchemy (any other URL)
# ---------------------------------------------------------------------------------------

_ROW_TYPES: dict[tuple[str, ...], type] = {}


def _row_factory(cursor: sqlite3.Cursor, row: tuple) -> Any:
    """sqlite3 rows with attribute access by column name, like SQLAlchemy's Row."""
    fields = tuple(c[0] for c in cursor.description)
    cls = _ROW_TYPES.get(fields)
    if cls is None:
        cls = _ROW_TYPES[fields] = namedtuple("Row", fields, rename=True)
    return cls(*row)


class _Reader:
    """Runs the read queries of one transaction: ``all``/``first``/``scalar`` with named
    parameters (``:name``); ``in_(name, values)`` expands a list parameter."""

    def __init__(self, run):
        self._run = run

    def all(self, sql: str, **params: Any) -> list:
        return self._run(sql, params)

    def first(self, sql: str, **params: Any) -> Any:
        rows = self._run(sql, params)
        return rows[0] if rows else None

    def scalar(self, sql: str, **params: Any) -> Any:
        row = self.first(sql, **params)
        return None if row is None else row[0]

    @staticmethod
    def in_(name: str, values: list, params: dict) -> str:
        keys = [f"{name}{i}" for i in range(len(values))]
        params.update(zip(keys, values))
        return "(" + ", ".join(f":{k}" for k in keys) + ")" if keys else "(NULL)"


class Store:
    """The knowledge base at ``url`` (see :func:`database_url`).

    ``create=False`` (readers: ask, route) refuses to create a missing SQLite file and
    says to build first; ``create=True`` (build) creates it. Opening upgrades an older
    schema in place (:mod:`kbs.migrations`); a newer one is refused. SQLAlchemy is imported
    only to write, to migrate, or for a database other than a SQLite file.
    """

    def __init__(self, url: str | None = None, *, create: bool = True):
        self.url = database_url(url)
        self.create = create
        self._engine = None
        self._con: sqlite3.Connection | None = None
        self._lock = threading.RLock()
        self._snap: _Reader | None = None   # the reader of an open snapshot()
        self._snap_thread: int | None = None
        self.path = _sqlite_path(self.url)
        self.is_sqlite = self.path is not None or self.url.startswith("sqlite")
        query = self.url.split("?", 1)[1] if "?" in self.url else ""
        params = dict(kv.partition("=")[::2] for kv in query.split("&") if kv)
        #: ``?mode=ro`` (or ``immutable=1``): never written, not even a derived route
        self.read_only = params.get("mode") == "ro" or params.get("immutable") == "1"
        #: an in-memory SQLite database (gone when the process ends)
        self.in_memory = self.is_sqlite and self.path is None
        if create and self.read_only:
            raise UserError(f"{self.url}: the URL opens the knowledge base read-only "
                            "(mode=ro), so a build cannot store into it; drop '?mode=ro'")
        if self.path and os.path.isdir(self.path):
            raise UserError(f"{self.path} is a directory, not a knowledge base; pass --db FILE")
        if self.path and os.path.exists(self.path) and not os.path.isfile(self.path):
            raise UserError(f"{self.path} is not a regular file (a FIFO or device), not a "
                            "knowledge base; pass --db FILE")
        if self.path and not create and not os.path.exists(self.path):
            raise UserError(f"no knowledge base at {self.path}; run `cogmap build PLAN` first "
                            f"(or pass --db / set {ENV_DB})")
        if self.path and create:
            try:
                os.makedirs(os.path.dirname(self.path) or ".", exist_ok=True)
            except OSError as e:
                raise UserError(f"cannot create the knowledge base at {self.path}: "
                                f"{e.strerror}; pass another --db") from None
        with self._errors():
            self._migrate()

    # -- connections -------------------------------------------------------------------

    @property
    def engine(self):
        """The SQLAlchemy engine (created on first use)."""
        if self._engine is None:
            import sqlalchemy as sa
            from sqlalchemy import exc as sa_exc

            kwargs: dict[str, Any] = {}
            if self.is_sqlite:
                kwargs["connect_args"] = {"timeout": LOCK_TIMEOUT_S}
            try:
                self._engine = sa.create_engine(self.url, **kwargs)
            except (sa_exc.ArgumentError, sa_exc.NoSuchModuleError, ImportError) as e:
                raise UserError(f"cannot use database URL {self.url!r}: {e}") from None
            if self.is_sqlite:
                _sqlite_transactions(self._engine)
        return self._engine

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sqlite3.DatabaseError as e:
            raise self._unusable(e) from None
        except UnicodeDecodeError as e:  # text that is not UTF-8: a damaged database
            raise UserError(f"{self.path or self.url}: the knowledge base holds damaged text "
                            f"({e.reason} at byte {e.start}); rebuild it with `cogmap build` "
                            "or pass another --db") from None
        except Exception as e:  # SQLAlchemy's DatabaseError, without importing it here
            if type(e).__module__.startswith("sqlalchemy") and \
                    type(e).__name__ in ("DatabaseError", "OperationalError", "ProgrammingError",
                                         "InterfaceError", "IntegrityError"):
                raise self._unusable(getattr(e, "orig", e)) from None
            raise

    def _unusable(self, e: BaseException) -> UserError:
        where = self.path or self.url
        text = str(e)
        if "locked" in text or "busy" in text:
            return UserError(f"{where}: another build is writing this knowledge base (waited "
                             f"{LOCK_TIMEOUT_S:g} s); retry when it has finished")
        if "constraint failed" in text:  # a write the models refuse: not a broken database
            return UserError(f"{where}: cannot store the plan: {text}; the knowledge base is "
                             "unchanged (this is a cogmap bug: please report it with the plan)")
        if "readonly" in text or "read-only" in text:
            return UserError(f"{where}: cannot write the knowledge base ({text}); check its "
                             "permissions or pass another --db")
        return UserError(f"{where}: cannot use this knowledge base: {e}; pass "
                         "another --db or rebuild it")

    def _sqlite(self) -> sqlite3.Connection:
        if self._con is None:
            # isolation_level=None: we say BEGIN ourselves, so a read is one snapshot.
            # mode=ro: opened read-only, so reading can never change a byte of the file.
            target, uri = self.path, False
            if self.read_only:
                from urllib.parse import quote
                target, uri = f"file:{quote(os.path.abspath(self.path))}?mode=ro", True
            self._con = sqlite3.connect(target, timeout=LOCK_TIMEOUT_S, isolation_level=None,
                                        check_same_thread=False, uri=uri)
            self._con.row_factory = _row_factory
        return self._con

    @contextmanager
    def _read(self) -> Iterator[_Reader]:
        """One read transaction (a consistent snapshot); inside :meth:`snapshot`, that one."""
        if self._snap is not None and self._snap_thread == threading.get_ident():
            yield self._snap
            return
        with self._errors():
            if self.path is not None:
                with self._lock:
                    con = self._sqlite()
                    con.execute("BEGIN")
                    try:
                        yield _Reader(lambda sql, p: con.execute(sql, p).fetchall())
                    finally:
                        con.execute("COMMIT")
            else:
                import sqlalchemy as sa

                with self.engine.connect() as conn, conn.begin():
                    yield _Reader(lambda sql, p: conn.execute(sa.text(sql), p).all())

    @contextmanager
    def snapshot(self) -> Iterator["Store"]:
        """Make every read inside one read transaction: an answer that takes several reads
        (the plan, the place names, the entrance, the route) sees one version of the
        knowledge base even while a rebuild commits. Do not write inside it (store what it
        derived after it ends)."""
        if self._snap is not None and self._snap_thread == threading.get_ident():
            yield self
            return
        with self._read() as q:
            self._snap, self._snap_thread = q, threading.get_ident()
            try:
                yield self
            finally:
                self._snap, self._snap_thread = None, None

    @contextmanager
    def _write(self):
        """One SQLAlchemy write transaction; SQLite takes the write lock up front."""
        with self._errors(), \
                self.engine.connect().execution_options(cogmap_begin="IMMEDIATE") as conn, \
                conn.begin():
            yield conn

    def _migrate(self) -> None:
        have, count = None, 0
        if self.path is not None:
            try:
                with self._read() as q:
                    r = q.first("SELECT max(version) AS v, count(*) AS n FROM schema_version")
                    have, count = (r.v, r.n) if r is not None else (None, 0)
            except UserError as e:
                if "no such table" not in str(e):
                    raise
        if have == migrations.HEAD and count == len(migrations.MODULES):
            return
        if have is not None and have > migrations.HEAD:
            raise UserError(str(migrations.too_new(have)), path=self.path or self.url)
        if have is None and self.path is not None:
            with self._read() as q:
                tables = [r[0] for r in q.all("SELECT name FROM sqlite_master WHERE "
                                              "type = 'table'")]
            if tables:  # someone else's database: refused before anything is written
                raise UserError(f"{self.path}: this database is not a cogmap knowledge base "
                                f"(it has tables {', '.join(sorted(tables)[:5])} but no "
                                "schema_version); it is left unchanged; pass another --db")
            if not self.create:
                raise UserError(f"no knowledge base at {self.path} (an empty database); run "
                                "`cogmap build PLAN` first")
        if self.read_only:
            raise UserError(f"{self.path or self.url}: the knowledge base has schema version "
                            f"{have or 0} and needs upgrading to {migrations.HEAD}, which a "
                            "read-only URL (mode=ro) does not allow; open it once without "
                            "'?mode=ro'")
        with self._write() as conn:
            migrations.upgrade(conn)  # refuses a newer schema or a foreign database

    def close(self) -> None:
        with self._lock:
            if self._con is not None:
                self._con.close()
                self._con = None
        if self._engine is not None:
            self._engine.dispose()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def schema_version(self) -> int:
        with self._read() as q:
            return int(q.scalar("SELECT max(version) FROM schema_version") or 0)

    def integrity_check(self) -> str:
        """SQLite's ``PRAGMA integrity_check`` (``"ok"`` when sound); ``"ok"`` elsewhere."""
        if not self.is_sqlite:
            return "ok"
        with self._read() as q:
            return "\n".join(r[0] for r in q.all("PRAGMA integrity_check"))

    # -- plans -------------------------------------------------------------------------

    @staticmethod
    def _plan_info(r: Any) -> PlanInfo:
        return PlanInfo(id=r.id, name=r.name, level=r.level, source=r.source,
                        image_path=r.image_path, shape=(r.rows, r.cols),
                        scale=pm.Scale(r.m_per_px, r.height_px, (r.origin_x, r.origin_y)),
                        robot_radius_m=r.robot_radius_m, rules_hash=r.rules_hash,
                        built_at=r.built_at, build_seconds=r.build_seconds,
                        profile=r.profile or "", building=r.building,
                        elevation_m=r.elevation_m)

    def plans(self) -> list[PlanInfo]:
        """Every plan, by name."""
        with self._read() as q:
            return [self._plan_info(r) for r in q.all("SELECT * FROM plans ORDER BY name")]

    def buildings(self) -> list[str]:
        """The names of the buildings whose levels the knowledge base holds."""
        with self._read() as q:
            return [r[0] for r in q.all("SELECT DISTINCT building FROM plans WHERE building "
                                        "IS NOT NULL ORDER BY building")]

    def levels(self, building: str) -> list[PlanInfo]:
        """The plans of a building's levels, lowest first (by elevation, then name)."""
        with self._read() as q:
            return [self._plan_info(r) for r in q.all(
                "SELECT * FROM plans WHERE building = :b ORDER BY COALESCE(elevation_m, 0), "
                "name", b=building)]

    def plan(self, name: str | None = None) -> PlanInfo:
        """The plan called ``name`` (forgiving match), or the only plan when ``name`` is
        None. :class:`UserError` when there is none, several, or no such plan."""
        plans = self.plans()
        where = self.path or self.url
        if not plans:
            raise UserError(f"the knowledge base {where} holds no plan yet; run "
                            "`cogmap build PLAN` first")
        if name is None:
            if len(plans) == 1:
                return plans[0]
            raise UserError(f"the knowledge base holds {len(plans)} plans "
                            f"({', '.join(p.name for p in plans)}); pass --plan NAME")
        for p in plans:
            if p.name == name:
                return p
        hits = [p for p in plans if normalize(p.name) == normalize(name)]
        if len(hits) == 1:
            return hits[0]
        close = difflib.get_close_matches(name, [p.name for p in plans], n=5, cutoff=0.5)
        hint = f"did you mean {' or '.join(close)}?" if close else \
            f"plans are: {', '.join(p.name for p in plans)}"
        raise UserError(f"no plan called {name!r} in the knowledge base; {hint}")

    @staticmethod
    def _pid(q: _Reader, plan: str | PlanInfo) -> int:
        name = plan.name if isinstance(plan, PlanInfo) else plan
        pid = q.scalar("SELECT id FROM plans WHERE name = :name", name=name)
        if pid is None:
            raise UserError(f"no plan called {name!r} in the knowledge base; see "
                            "`cogmap ask --help` for --plan")
        return pid

    def _plan_id(self, conn, plan: str | PlanInfo) -> int:
        """The plan's id inside a SQLAlchemy write transaction."""
        import sqlalchemy as sa

        from kbs.models import T
        name = plan.name if isinstance(plan, PlanInfo) else plan
        pid = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)).scalar()
        if pid is None:
            raise UserError(f"no plan called {name!r} in the knowledge base")
        return pid

    def delete_plan(self, name: str) -> bool:
        """Remove a plan and everything derived from it; False when there was none."""
        import sqlalchemy as sa

        from kbs.models import T
        with self._write() as conn:
            pid = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)
                               ).scalar()
            if pid is None:
                return False
            self._delete_plan_rows(conn, pid)
            return True

    @staticmethod
    def _delete_plan_rows(conn, pid: int) -> None:
        from kbs.models import CHILD_TABLES, T
        for name in CHILD_TABLES:
            conn.execute(T[name].delete().where(T[name].c.plan_id == pid))
        conn.execute(T["plans"].delete().where(T["plans"].c.id == pid))

    # -- writing -----------------------------------------------------------------------

    def save_plan(self, model: pm.PlanModel, answers: Iterable[RouteAnswer] = (),
                  distances: Any = None, rules_hash: str = "", *,
                  rules_source: str | None = None, profile: str | None = None,
                  image_path: str | None = None, labels_png: bytes | None = None,
                  level: str | None = None, build_seconds: float | None = None,
                  replace: bool = True) -> PlanInfo:
        """Store ``model`` with its precomputed routes and distances, replacing any plan of
        the same name, in ONE transaction. ``replace=False``: a plan of that name built
        from another file (``image_path``) is kept and :class:`UserError` says to pass
        ``--replace`` or another ``--name``; the same file rebuilds it.

        ``answers``: RouteAnswers (from the engine) for this plan; ``distances``: all-pairs
        walking distances in metres as a mapping ``{(a, b): metres}``, an iterable of
        ``(a, b, metres)`` or ``(names, matrix)``; ``rules_hash``: the rule set they were
        derived with, ``profile`` the walking profile; ``labels_png``: the rooms label image
        as PNG bytes, else encoded from ``model.labels`` (16-bit PNG). Everything is
        prepared before the transaction opens, so the write lock is held only while rows
        are inserted.
        """
        return self.save_plans([dict(
            model=model, answers=answers, distances=distances, image_path=image_path,
            labels_png=labels_png, level=level, build_seconds=build_seconds)],
            rules_hash, rules_source=rules_source, profile=profile, replace=replace)[0]

    def save_plans(self, plans: list[dict], rules_hash: str = "", *,
                   rules_source: str | None = None, profile: str | None = None,
                   building: str | None = None, replace: bool = True) -> list[PlanInfo]:
        """:meth:`save_plan` for several plans (a building's levels) in ONE transaction:
        each dict holds ``model`` and optionally ``answers``, ``distances``,
        ``image_path``, ``labels_png``, ``level``, ``build_seconds``. With ``building``
        every plan is stored as a level of it (``level`` defaults to the model's level), and
        the building's routes between levels (derived under the old levels) are dropped.
        ``replace``: as :meth:`save_plan`'s, for each plan."""
        import sqlalchemy as sa

        from kbs.models import T
        prepared = [self._plan_rows(rules_hash=rules_hash, profile=profile, building=building,
                                    **p) for p in plans]
        with self._write() as conn:
            if rules_hash:
                self._ensure_rule_set(conn, rules_hash, rules_source)
            out = []
            for plan_row, rows, dist_rows, image, answers in prepared:
                pid = self._insert_plan(conn, plan_row, rows, dist_rows, image, replace)
                self._insert_routes(conn, pid, answers, profile)
                out.append(self._plan_info(conn.execute(sa.select(T["plans"]).where(
                    T["plans"].c.id == pid)).one()))
            if building:
                self._drop_routes_between_levels(conn, building)
            return out

    @staticmethod
    def _drop_routes_between_levels(conn, building: str) -> None:
        """Routes between levels (their nodes are level-qualified ``L3/N5``) of a building
        whose levels changed: they would mix old and new graphs."""
        import sqlalchemy as sa

        pids = [r[0] for r in conn.execute(sa.text(
            "SELECT id FROM plans WHERE building = :b"), {"b": building})]
        for pid in pids:
            rids = [r[0] for r in conn.execute(sa.text(
                "SELECT id FROM routes WHERE plan_id = :p AND origin LIKE '%/%'"), {"p": pid})]
            for rid in rids:
                for t in ("firings", "steps", "candidates"):
                    conn.execute(sa.text(f"DELETE FROM {t} WHERE route_id = :r"), {"r": rid})
                conn.execute(sa.text("DELETE FROM routes WHERE id = :r"), {"r": rid})

    def _plan_rows(self, *, model: pm.PlanModel, answers: Iterable[RouteAnswer] = (),
                   distances: Any = None, rules_hash: str = "", profile: str | None = None,
                   image_path: str | None = None, labels_png: bytes | None = None,
                   level: str | None = None, build_seconds: float | None = None,
                   building: str | None = None):
        answers = list(answers)
        for a in answers:
            if a.plan != model.name:
                raise ValueError(f"answer for plan {a.plan!r} saved with plan {model.name!r}")
        rows = _model_rows(model)
        rows["name_sources"] = _name_source_rows(model)
        dist_rows = list(_distance_rows(distances, rules_hash, profile))
        image = None
        if labels_png is None and getattr(model, "labels", None) is not None:
            labels_png = encode_labels_png(model.labels)
        if labels_png is not None:
            w, h = png_size(labels_png)
            image = dict(kind="labels", media_type="image/png", width=w, height=h,
                         data=labels_png)
        level = level if level is not None else getattr(model, "level", None)
        elevation = getattr(model, "elevation_m", None)
        plan_row = dict(name=model.name, level=level, source=_text(model.source),
                        building=building, elevation_m=elevation,
                        image_path=_text(image_path or model.source),
                        rows=int(model.shape[0]), cols=int(model.shape[1]),
                        m_per_px=float(model.scale.m_per_px),
                        origin_x=float(model.scale.origin_m[0]),
                        origin_y=float(model.scale.origin_m[1]),
                        height_px=int(model.scale.height_px),
                        robot_radius_m=float(model.robot_radius_m),
                        rules_hash=rules_hash or None, built_at=_now(),
                        build_seconds=build_seconds, profile=profile or "")
        return plan_row, rows, dist_rows, image, answers

    def _insert_plan(self, conn, plan_row: dict, rows: dict, dist_rows: list,
                     image: dict | None, replace: bool = True) -> int:
        """Replace the plan called ``plan_row['name']`` by these rows; its new id.
        ``replace=False``: a plan of that name built from another file is kept and
        :class:`UserError` says what to do (the transaction then writes nothing)."""
        import sqlalchemy as sa

        from kbs.models import T
        old = conn.execute(sa.select(T["plans"].c.id, T["plans"].c.image_path).where(
            T["plans"].c.name == plan_row["name"])).first()
        if old is not None and not replace and old.image_path != plan_row["image_path"]:
            raise UserError(f"{self.path or self.url} already holds a plan called "
                            f"{plan_row['name']!r}, built from {old.image_path}; pass --replace "
                            "to replace it, or --name to store this one beside it")
        if old is not None:
            self._delete_plan_rows(conn, old.id)
        pid = conn.execute(T["plans"].insert().values(**plan_row)).inserted_primary_key[0]
        for table, trows in rows.items():
            if trows:
                conn.execute(T[table].insert(), [dict(r, plan_id=pid) for r in trows])
        if dist_rows:
            conn.execute(T["distances"].insert(), [dict(r, plan_id=pid) for r in dist_rows])
        if image:
            conn.execute(T["images"].insert().values(plan_id=pid, **image))
        return pid

    @staticmethod
    def _ensure_rule_set(conn, rules_hash: str, source: str | None) -> None:
        import sqlalchemy as sa

        from kbs.models import T
        rs = T["rule_sets"]
        if conn.execute(sa.select(rs.c.hash).where(rs.c.hash == rules_hash)).first() is None:
            conn.execute(rs.insert().values(hash=rules_hash, source=source,
                                            first_used_at=_now()))

    def save_routes(self, plan: str | PlanInfo, answers: Iterable[RouteAnswer],
                    profile: str | None = None, *, rules_source: str | None = None) -> int:
        """Store (or replace) routes of an existing plan in one transaction, e.g. after a
        rule set changed; ``profile`` None: the profile the plan was built with. Given a
        :class:`PlanInfo` of a plan rebuilt since, nothing is stored (the answers were
        derived from a version that is gone). Returns how many were stored (none through
        a read-only URL)."""
        if self.read_only:  # mode=ro: nothing is ever written
            return 0
        import sqlalchemy as sa

        from kbs.models import T
        answers = list(answers)
        with self._write() as conn:
            pid = self._plan_id(conn, plan)
            if isinstance(plan, PlanInfo):
                # SQLite reuses ids: a rebuild is told by its build time (microseconds)
                built = conn.execute(sa.select(T["plans"].c.built_at).where(
                    T["plans"].c.id == pid)).scalar()
                if (pid, built) != (plan.id, plan.built_at):
                    return 0  # rebuilt since these answers were derived from it
            if profile is None:
                profile = conn.execute(sa.select(T["plans"].c.profile).where(
                    T["plans"].c.id == pid)).scalar() or ""
            for h in {a.rules_hash for a in answers}:
                self._ensure_rule_set(conn, h, rules_source)
            r = T["routes"]
            for a in answers:
                ids = [i for (i,) in conn.execute(sa.select(r.c.id).where(
                    r.c.plan_id == pid, r.c.origin == a.origin, r.c.target == a.target,
                    r.c.rules_hash == a.rules_hash, r.c.profile == (profile or "")))]
                if ids:
                    for name in ("firings", "steps", "candidates"):
                        conn.execute(T[name].delete().where(T[name].c.route_id.in_(ids)))
                    conn.execute(r.delete().where(r.c.id.in_(ids)))
            self._insert_routes(conn, pid, answers, profile)
        return len(answers)

    def save_distances(self, plan: str | PlanInfo, distances: Any, rules_hash: str,
                       profile: str | None = None) -> int:
        """Store (or replace) all-pairs distances of a plan under a rule set."""
        from kbs.models import T
        rows = list(_distance_rows(distances, rules_hash, profile))
        d = T["distances"]
        with self._write() as conn:
            pid = self._plan_id(conn, plan)
            conn.execute(d.delete().where(d.c.plan_id == pid, d.c.rules_hash == rules_hash,
                                          d.c.profile == (profile or "")))
            if rows:
                conn.execute(d.insert(), [dict(r, plan_id=pid) for r in rows])
        return len(rows)

    @staticmethod
    def _insert_routes(conn, pid: int, answers: list[RouteAnswer],
                       profile: str | None) -> None:
        from kbs.models import T
        if not answers:
            return
        now = _now()
        r = T["routes"]
        route_rows = []
        for a in answers:
            td = a.target_door
            route_rows.append(dict(
                plan_id=pid, origin=a.origin, target=a.target, rules_hash=a.rules_hash,
                profile=profile or "", nodes=_j(list(a.nodes)),
                waypoints_px=_j(_pts(a.waypoints_px)), waypoints_m=_j(_pts(a.waypoints_m)),
                length_m=float(a.length_m), turns=int(a.turns),
                door_side=td.side if td else None, door_ordinal=td.ordinal if td else None,
                door_key=td.door if td else None, door_of=td.of if td else None,
                computed_at=now, waypoint_levels=_j(list(a.waypoint_levels))))
        ids = [row[0] for row in conn.execute(
            r.insert().returning(r.c.id, sort_by_parameter_order=True), route_rows)]
        steps, cands, fires = [], [], []
        for rid, a in zip(ids, answers):
            for i, s in enumerate(a.steps):
                steps.append(dict(plan_id=pid, route_id=rid, seq=i, text=s.text,
                                  direction=s.direction, angle_deg=float(s.angle_deg),
                                  distance_m=float(s.distance_m), node=s.node,
                                  level=s.level, kind=s.kind or ""))
            for i, c in enumerate(a.candidates):
                cands.append(dict(plan_id=pid, route_id=rid, seq=i, nodes=_j(list(c.nodes)),
                                  length_m=float(c.length_m), turns=int(c.turns),
                                  eligible=bool(c.eligible), chosen=bool(c.chosen),
                                  reason=c.reason))
            for f in a.firings:
                fires.append(dict(plan_id=pid, route_id=rid, seq=int(f.order), rule=f.rule,
                                  source=f.source, matched=_j(list(f.matched)),
                                  asserted=_j(list(f.asserted)),
                                  retracted=_j(list(f.retracted)), note=f.note or ""))
        for name, rows in (("steps", steps), ("candidates", cands), ("firings", fires)):
            if rows:
                conn.execute(T[name].insert(), rows)

    # -- routes ------------------------------------------------------------------------

    @_decoded
    def get_route(self, plan: str | PlanInfo, origin: str, target: str, rules_hash: str,
                  profile: str | None = None, *, firings: bool = True) -> RouteAnswer | None:
        """The stored route from node ``origin`` to node ``target`` derived with rule set
        ``rules_hash`` and ``profile`` (None: the profile the plan was built with), or None
        when it was not precomputed so. ``firings=False`` skips loading the rule firings."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        with self._read() as q:
            row = q.first(
                "SELECT r.* FROM routes r JOIN plans p ON p.id = r.plan_id WHERE p.name = :name "
                "AND r.origin = :o AND r.target = :t AND r.rules_hash = :h "
                "AND r.profile = COALESCE(:pr, p.profile)",
                name=name, o=origin, t=target, h=rules_hash, pr=profile)
            if row is None:
                return None
            return self._route_answer(q, name, row, firings)

    @_decoded
    def routes(self, plan: str | PlanInfo, rules_hash: str | None = None,
               profile: str | None = None) -> list[RouteAnswer]:
        """Every stored route of a plan (optionally of one rule set and one profile; None:
        every profile), by origin, target."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        with self._read() as q:
            params: dict[str, Any] = {"pid": self._pid(q, name)}
            sql = "SELECT * FROM routes WHERE plan_id = :pid"
            if profile is not None:
                sql += " AND profile = :pr"
                params["pr"] = profile
            if rules_hash is not None:
                sql += " AND rules_hash = :h"
                params["h"] = rules_hash
            rows = q.all(sql + " ORDER BY origin, target, rules_hash, profile", **params)
            return [self._route_answer(q, name, row, False) for row in rows]

    @staticmethod
    def _route_answer(q: _Reader, plan_name: str, row: Any, with_firings: bool) -> RouteAnswer:
        steps = tuple(Step(x.text, x.direction, x.angle_deg, x.distance_m, x.node, x.level,
                           x.kind or "") for x in
                      q.all("SELECT text, direction, angle_deg, distance_m, node, level, kind "
                            "FROM steps WHERE route_id = :r ORDER BY seq", r=row.id))
        cands = tuple(Candidate(tuple(json.loads(x.nodes)), x.length_m, x.turns,
                                bool(x.eligible), bool(x.chosen), x.reason) for x in
                      q.all("SELECT nodes, length_m, turns, eligible, chosen, reason FROM "
                            "candidates WHERE route_id = :r ORDER BY seq", r=row.id))
        fires: tuple[Firing, ...] = ()
        if with_firings:
            fires = tuple(Firing(x.seq, x.rule, x.source, tuple(json.loads(x.matched)),
                                 tuple(json.loads(x.asserted)), tuple(json.loads(x.retracted)),
                                 x.note) for x in
                          q.all("SELECT seq, rule, source, matched, asserted, retracted, note "
                                "FROM firings WHERE route_id = :r ORDER BY seq", r=row.id))
        door = TargetDoor(row.door_side, row.door_ordinal, row.door_key, row.door_of) \
            if row.door_side is not None else None
        return RouteAnswer(plan=plan_name, origin=row.origin, target=row.target,
                           nodes=tuple(json.loads(row.nodes)),
                           waypoints_px=_tup_pts(row.waypoints_px),
                           waypoints_m=_tup_pts(row.waypoints_m), length_m=row.length_m,
                           turns=row.turns, steps=steps, target_door=door, candidates=cands,
                           rules_hash=row.rules_hash, firings=fires,
                           waypoint_levels=tuple(json.loads(row.waypoint_levels or "[]")))

    def distance(self, plan: str | PlanInfo, a: str, b: str, rules_hash: str | None = None,
                 profile: str | None = None) -> float | None:
        """Stored walking distance in metres from node ``a`` to node ``b`` (the plan's
        build rule set and profile unless given), None when not stored."""
        return self.distances_from(plan, a, rules_hash, profile).get(b)

    def distances_from(self, plan: str | PlanInfo, a: str, rules_hash: str | None = None,
                       profile: str | None = None) -> dict[str, float]:
        """Stored distances in metres from node ``a`` to every other stored place node
        (the plan's build rule set and profile unless given)."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        with self._read() as q:
            p = q.first("SELECT id, rules_hash, profile FROM plans WHERE name = :name",
                        name=name)
            if p is None:
                return {}
            return {r.b: r.length_m for r in q.all(
                "SELECT b, length_m FROM distances WHERE plan_id = :pid AND a = :a AND "
                "rules_hash = :h AND profile = :pr", pid=p.id, a=a,
                h=rules_hash or p.rules_hash or "",
                pr=(p.profile if profile is None else profile) or "")}

    # -- places ------------------------------------------------------------------------

    @_decoded
    def places(self, plan: str | PlanInfo) -> list[Place]:
        """Every name of every place of a plan (names, aliases, ids)."""
        with self._read() as q:
            return self._places(q, self._pid(q, plan), None, "exact")

    def _places(self, q: _Reader, pid: int, norm: str | None, match: str,
                id_text: str | None = None) -> list[Place]:
        sql, params = "SELECT * FROM place_names WHERE plan_id = :pid", {"pid": pid}
        if id_text is not None:
            sql += (" AND ((how != 'id' AND norm = :norm) OR (how = 'id' AND norm = :idn))")
            params.update(norm=norm, idn=id_text)
        else:
            if match in ("partial", "close"):  # ids are matched exactly or not at all
                sql += " AND how != 'id'"
            if norm is not None:
                sql += " AND norm = :norm"
                params["norm"] = norm
        rows = q.all(sql + " ORDER BY id", **params)
        pos = self._positions(q, pid, rows)
        return [Place(r.kind, r.key, r.display, r.node, *pos.get(r.node, (None, None)),
                      "id" if (match == "exact" and r.how == "id") else match, r.name)
                for r in rows]

    @staticmethod
    def _positions(q: _Reader, pid: int, rows: list) -> dict:
        """node key -> ((col, row), (x, y)) for the nodes of ``rows``."""
        nodes = sorted({r.node for r in rows if r.node})
        if not nodes:
            return {}
        params: dict[str, Any] = {"pid": pid}
        if len(nodes) > 400:  # many: read the plan's nodes rather than a huge IN list
            where = ""
        else:
            where = " AND key IN " + _Reader.in_("k", nodes, params)
        return {r.key: ((r.col, r.row), (r.x, r.y)) for r in q.all(
            "SELECT key, col, row, x, y FROM nodes WHERE plan_id = :pid" + where, **params)}

    @_decoded
    def find_places(self, plan: str | PlanInfo, text: str) -> list[Place]:
        """The places ``text`` may name, best first, with how they matched.

        Exact matches of the normal form (:func:`kbs.names.normalize`: case, accents,
        punctuation, ``room``/``#`` prefixes, leading zeros) of a name or alias, or of an id
        as written, first; if none, the names that contain the words asked for (``12`` ->
        ``L2-12``, ``kitchen`` -> ``Staff kitchen``; a trailing number must be the name's
        trailing number); if none, spelling suggestions (``match="close"``). Callers must
        not take a ``close`` match without asking (see :mod:`kbs.questions`). Empty list:
        nothing like it.
        """
        norm = normalize(text)
        if not norm:
            return []
        with self._read() as q:
            pid = self._pid(q, plan)
            hits = self._places(q, pid, norm, "exact", id_norm(text))
            if hits:
                return _rank(hits)
            rows = q.all("SELECT norm, name FROM place_names WHERE plan_id = :pid AND "
                         "how != 'id'", pid=pid)
            names = sorted({r.norm for r in rows})
            want = tuple(norm.split(" "))
            part = [x for x in names if _contains_words(tuple(x.split(" ")), want)]
            if part:
                return _rank([p for x in part for p in self._places(q, pid, x, "partial")])
            # Spelling suggestions, against the normal form and the words as written
            # ("rom 3" is close to "room 3", not to "3").
            variants: dict[str, str] = {}
            for r in rows:
                variants.setdefault(r.norm, r.norm)
                variants.setdefault(" ".join(tokens(r.name)), r.norm)
            asked = " ".join(tokens(text))
            close = difflib.get_close_matches(asked, list(variants), n=6, cutoff=0.6) + \
                difflib.get_close_matches(norm, list(variants), n=6, cutoff=0.6)
            seen_norms = list(dict.fromkeys(variants[c] for c in close))
            return _rank([p for x in seen_norms for p in self._places(q, pid, x, "close")])

    def name_sources(self, plan: str | PlanInfo) -> dict[tuple[str, str], list[pm.NameSource]]:
        """Every name of every room, corridor, door and entrance of a plan with where it
        came from: ``{(kind, key): [NameSource(name, source, confidence), ...]}``, the name
        the place is called by first. ``source``: ``annotation``, ``yaml``, ``ocr``
        (``confidence`` 0..1) or ``generated``; a plan built before sources were kept
        has none (empty dict)."""
        with self._read() as q:
            pid = self._pid(q, plan)
            out: dict[tuple[str, str], list[pm.NameSource]] = {}
            for r in q.all("SELECT kind, key, name, source, confidence FROM name_sources "
                           "WHERE plan_id = :pid ORDER BY kind, key, seq", pid=pid):
                out.setdefault((r.kind, r.key), []).append(
                    pm.NameSource(r.name, r.source, r.confidence))
            return out

    def entrances(self, plan: str | PlanInfo) -> list[Place]:
        """The plan's entrances (start places) as places, in id order."""
        with self._read() as q:
            pid = self._pid(q, plan)
            rows = q.all("SELECT * FROM entrances WHERE plan_id = :pid ORDER BY key", pid=pid)
            pos = self._positions(q, pid, rows)
            return [Place("entrance", r.key, r.name, r.node,
                          *pos.get(r.node, ((r.col, r.row), None)), "exact", r.name)
                    for r in rows]

    def link_places(self, plan: str | PlanInfo) -> set[str]:
        """The keys of a plan's places that are a lift's or stairs' landing."""
        with self._read() as q:
            return {r.key for r in q.all("SELECT key FROM entrances WHERE plan_id = :pid AND "
                                         "link IS NOT NULL", pid=self._pid(q, plan))}

    def place_tags(self, plan: str | PlanInfo) -> dict[str, tuple[list[str], str | None]]:
        """``{place key: (tags, link)}`` of a plan's places (entrances, named spots)."""
        with self._read() as q:
            return {r.key: (json.loads(r.tags or "[]"), r.link) for r in q.all(
                "SELECT key, tags, link FROM entrances WHERE plan_id = :pid",
                pid=self._pid(q, plan))}

    @_decoded
    def graph_nodes(self, plan: str | PlanInfo) -> tuple[list[GraphNode], list[tuple[str, str]]]:
        """All nodes (positions, kind, space) and edges ``(u, v)`` of a plan's graph."""
        with self._read() as q:
            pid = self._pid(q, plan)
            nodes = [GraphNode(r.key, r.kind, (r.col, r.row), (r.x, r.y), r.space) for r in
                     q.all("SELECT key, kind, col, row, x, y, space FROM nodes WHERE "
                           "plan_id = :pid", pid=pid)]
            edges = [(r.u, r.v) for r in q.all("SELECT u, v FROM edges WHERE plan_id = :pid",
                                               pid=pid)]
        return nodes, edges

    @staticmethod
    def _space(r: Any) -> pm.Space:
        return pm.Space(r.key, r.kind, r.name, r.label, (r.label_col, r.label_row), r.area_m2,
                        _tup_pts(r.polygon_px), tuple(json.loads(r.aliases)), r.node)

    @staticmethod
    def _door(r: Any) -> pm.Door:
        return pm.Door(r.key, (r.col, r.row), (r.x, r.y), r.width_m, (r.space_a, r.space_b),
                       r.node, r.edge, r.offset_m, r.side, r.name, frozenset(json.loads(r.tags)))

    @_decoded
    def space(self, plan: str | PlanInfo, key: str) -> pm.Space | None:
        """One space (room or corridor) of a plan by id."""
        with self._read() as q:
            r = q.first("SELECT * FROM spaces WHERE plan_id = :pid AND key = :k",
                        pid=self._pid(q, plan), k=key)
        return None if r is None else self._space(r)

    @_decoded
    def doors_of(self, plan: str | PlanInfo, space_key: str) -> list[pm.Door]:
        """The doors joining space ``space_key`` to another, by id."""
        with self._read() as q:
            rows = q.all("SELECT * FROM doors WHERE plan_id = :pid AND (space_a = :k OR "
                         "space_b = :k) ORDER BY key", pid=self._pid(q, plan), k=space_key)
        return [self._door(r) for r in rows]

    def space_of_label(self, plan: str | PlanInfo, label: int) -> str | None:
        """The id of the space whose label-image value is ``label``."""
        with self._read() as q:
            return q.scalar("SELECT key FROM spaces WHERE plan_id = :pid AND label = :l",
                            pid=self._pid(q, plan), l=int(label))

    # -- whole model -------------------------------------------------------------------

    @_decoded
    def load_model(self, plan: str | PlanInfo, *, labels: bool = False) -> pm.PlanModel:
        """The :class:`perception.model.PlanModel` stored for ``plan``, as it was saved
        (``labels=True`` also decodes the label image, which needs numpy)."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        with self._read() as q:
            prow = q.first("SELECT * FROM plans WHERE name = :name", name=name)
            if prow is None:
                raise UserError(f"no plan called {name!r} in the knowledge base")
            info = self._plan_info(prow)

            def rows(table: str) -> list:
                return q.all(f"SELECT * FROM {table} WHERE plan_id = :pid ORDER BY id",
                             pid=info.id)

            nodes = {r.key: pm.Node(r.key, r.kind, (r.col, r.row), (r.x, r.y), r.clearance_m,
                                    r.name, r.space) for r in rows("nodes")}
            edges = {r.key: pm.Edge(r.key, r.u, r.v, r.length_m, r.min_clearance_m,
                                    _tup_pts(r.polyline_px), r.kind, r.corridor,
                                    frozenset(json.loads(r.tags))) for r in rows("edges")}
            doors = {r.key: self._door(r) for r in rows("doors")}
            spaces = {r.key: self._space(r) for r in rows("spaces")}
            corridors = {r.key: pm.Corridor(r.key, tuple(json.loads(r.edges)), r.length_m,
                                            r.width_m, r.space) for r in rows("corridors")}
            turnings = {r.key: pm.Turning(r.node, r.angle_deg, (r.from_node, r.to_node))
                        for r in rows("turnings")}
            junctions = {r.key: pm.Junction(r.node, r.degree) for r in rows("junctions")}
            entrances = {r.key: pm.Entrance(r.key, r.name, (r.col, r.row), r.node,
                                            frozenset(json.loads(r.tags or "[]")), r.link)
                         for r in rows("entrances")}
            png = q.scalar("SELECT data FROM images WHERE plan_id = :pid AND kind = 'labels'",
                           pid=info.id) if labels else None
        return pm.PlanModel(
            name=info.name, source=info.source or "", shape=info.shape, scale=info.scale,
            robot_radius_m=info.robot_radius_m, nodes=nodes, edges=edges, doors=doors,
            spaces=spaces, corridors=corridors, turnings=turnings, junctions=junctions,
            entrances=entrances, labels=decode_labels_png(bytes(png)) if png is not None
            else None, level=info.level, elevation_m=info.elevation_m)

    def labels_png(self, plan: str | PlanInfo) -> bytes | None:
        """The rooms label image of a plan as 16-bit PNG bytes (None when not stored)."""
        with self._read() as q:
            data = q.scalar("SELECT data FROM images WHERE plan_id = :pid AND kind = 'labels'",
                            pid=self._pid(q, plan))
        return None if data is None else bytes(data)

    @_decoded
    def label_at(self, plan: str | PlanInfo, col: float, row: float) -> int | None:
        """The label-image value at pixel ``(col, row)`` (0 = not free space), decoding
        only the rows up to ``row`` (stdlib only); None when no label image is stored or
        the pixel lies outside the image."""
        data = self.labels_png(plan)
        if data is None:
            return None
        return png16_pixel(data, int(round(col)), int(round(row)))

    def counts(self, plan: str | PlanInfo) -> dict[str, int]:
        """Rows per table for a plan: rooms, corridors, doors, nodes, edges, routes, ..."""
        with self._read() as q:
            pid = self._pid(q, plan)
            out = {kind + "s": q.scalar("SELECT count(*) FROM spaces WHERE plan_id = :pid AND "
                                        "kind = :k", pid=pid, k=kind)
                   for kind in ("room", "corridor")}
            for name in ("doors", "nodes", "edges", "entrances", "routes", "steps", "firings",
                         "distances"):
                out[name] = q.scalar(f"SELECT count(*) FROM {name} WHERE plan_id = :pid",
                                     pid=pid)
            return out

    def rule_sets(self) -> list[tuple[str, str | None, str]]:
        """``(hash, source, first_used_at)`` of every rule set results were derived with."""
        with self._read() as q:
            return [tuple(r) for r in q.all(
                "SELECT hash, source, first_used_at FROM rule_sets ORDER BY first_used_at")]


def _sqlite_path(url: str) -> str | None:
    """The file of a ``sqlite:///PATH`` URL (None for memory databases and other URLs)."""
    for prefix in ("sqlite:///", "sqlite+pysqlite:///"):
        if url.startswith(prefix):
            path = url[len(prefix):].split("?", 1)[0]
            return None if path in ("", ":memory:") else path
    return None


def id_norm(text: str) -> str:
    """How ids are matched: as written, case and surrounding blanks aside."""
    return str(text).strip().casefold()


def _rank(places: list[Place]) -> list[Place]:
    order = {"exact": 0, "id": 1, "partial": 2, "close": 3}
    seen, out = set(), []
    # Stable: suggestions keep their closeness order.
    for p in sorted(places, key=lambda p: (order.get(p.match, 9), KIND_ORDER.get(p.kind, 9))):
        if (p.kind, p.key) not in seen:
            seen.add((p.kind, p.key))
            out.append(p)
    return out


def _contains_words(name: tuple[str, ...], want: tuple[str, ...]) -> bool:
    """``want`` occurs as a contiguous run of words of ``name``; a trailing number of
    ``want`` must be the trailing word of ``name`` ("2" is not part of "l 2 12")."""
    n, k = len(name), len(want)
    if k == 0 or k >= n:
        return False
    ends = [n - k] if want[-1].isdigit() else range(n - k + 1)
    return any(name[i:i + k] == want for i in ends)


def _sqlite_transactions(engine) -> None:
    """Real transactions through SQLAlchemy too: pysqlite otherwise runs each SELECT on its
    own, and BEGIN IMMEDIATE for writers, so two builds never deadlock on the upgrade."""
    from sqlalchemy import event

    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn, _record):  # noqa: ANN001
        dbapi_conn.isolation_level = None  # we issue BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA foreign_keys=ON")
        # Persistent and a no-op once set: readers never wait for a rebuild's writer.
        cur.execute("PRAGMA journal_mode=WAL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn):  # noqa: ANN001
        mode = conn.get_execution_options().get("cogmap_begin", "")
        conn.exec_driver_sql(f"BEGIN {mode}".strip())


# ---------------------------------------------------------------------------------------
# PlanModel -> rows
# ---------------------------------------------------------------------------------------

def _model_rows(model: pm.PlanModel) -> dict[str, list[dict]]:
    """Rows (without plan_id) for every table a PlanModel fills, including the names."""
    rows: dict[str, list[dict]] = {k: [] for k in (
        "spaces", "doors", "nodes", "edges", "corridors", "turnings", "junctions",
        "entrances", "place_names")}
    for k, n in model.nodes.items():
        rows["nodes"].append(dict(key=k, kind=n.kind, col=float(n.px[0]), row=float(n.px[1]),
                                  x=float(n.m[0]), y=float(n.m[1]),
                                  clearance_m=float(n.clearance_m), name=n.name,
                                  space=n.space))
    for k, e in model.edges.items():
        rows["edges"].append(dict(key=k, u=e.u, v=e.v, length_m=float(e.length_m),
                                  min_clearance_m=float(e.min_clearance_m),
                                  polyline_px=_j(_pts(e.polyline_px)), kind=e.kind,
                                  corridor=e.corridor, tags=_j(sorted(e.tags))))
    for k, d in model.doors.items():
        rows["doors"].append(dict(key=k, name=d.name, col=float(d.centre_px[0]),
                                  row=float(d.centre_px[1]), x=float(d.centre_m[0]),
                                  y=float(d.centre_m[1]), width_m=float(d.width_m),
                                  space_a=d.spaces[0], space_b=d.spaces[1], node=d.node,
                                  edge=d.edge, offset_m=None if d.offset_m is None
                                  else float(d.offset_m), side=d.side,
                                  tags=_j(sorted(d.tags))))
    for k, s in model.spaces.items():
        rows["spaces"].append(dict(key=k, kind=s.kind, name=s.name, label=int(s.label),
                                   label_col=float(s.label_px[0]),
                                   label_row=float(s.label_px[1]),
                                   area_m2=float(s.area_m2), polygon_px=_j(_pts(s.polygon_px)),
                                   aliases=_j(list(s.aliases)), node=s.node))
    for k, c in model.corridors.items():
        rows["corridors"].append(dict(key=k, edges=_j(list(c.edges)),
                                      length_m=float(c.length_m), width_m=float(c.width_m),
                                      space=c.space))
    for k, t in model.turnings.items():
        rows["turnings"].append(dict(key=k, node=t.node, angle_deg=float(t.angle_deg),
                                     from_node=t.between[0], to_node=t.between[1]))
    for k, jn in model.junctions.items():
        rows["junctions"].append(dict(key=k, node=jn.node, degree=int(jn.degree)))
    for k, e in model.entrances.items():
        rows["entrances"].append(dict(key=k, name=e.name, col=float(e.px[0]),
                                      row=float(e.px[1]), node=e.node,
                                      tags=_j(sorted(e.tags)), link=e.link))
    rows["place_names"] = _name_rows(model)
    return rows


def _name_rows(model: pm.PlanModel) -> list[dict]:
    """Every name a place answers to: names, aliases, ids; entrances also 'entrance'."""
    out: list[dict] = []
    seen: set[tuple] = set()

    def add(name: str | None, how: str, kind: str, key: str, node: str | None,
            display: str | None = None) -> None:
        display = display or name
        if not name:
            return
        # Ids match as written (case aside): "NR3" must not become "3" like "Nr. 3" does.
        norm = id_norm(name) if how == "id" else normalize(name)
        if not norm or (norm, kind, key) in seen:
            return
        seen.add((norm, kind, key))
        out.append(dict(norm=norm, name=str(name), display=str(display), how=how, kind=kind,
                        key=key, node=node))

    for k, s in sorted(model.spaces.items()):
        node = s.node
        if node is None and s.kind == "room":  # a room reached through its door node
            node = next((d.node for d in model.doors.values() if k in d.spaces and d.node),
                        None)
        add(s.name, "name", s.kind, k, node)
        for a in s.aliases:
            add(a, "alias", s.kind, k, node, s.name)
        for ns in s.names[1:]:  # names from other sources answer too ("#L2-10" of a suite)
            add(ns.name, "alias", s.kind, k, node, s.name)
        add(k, "id", s.kind, k, node, s.name)
    for k, e in sorted(model.entrances.items()):
        add(e.name, "name", "entrance", k, e.node)
        add("entrance", "alias", "entrance", k, e.node, e.name)
        add(k, "id", "entrance", k, e.node, e.name)
    for k, d in sorted(model.doors.items()):
        add(d.name, "name", "door", k, d.node)
        add(k, "id", "door", k, d.node, d.name or f"door {k}")
    named_kinds = {"room", "door", "entrance", "lift"}  # a lift is named by its landing
    for k, n in sorted(model.nodes.items()):
        if n.name and n.kind not in named_kinds:
            add(n.name, "name", "node", k, k)
        add(k, "id", "node", k, k, n.name or f"node {k}")
    return out


def _name_source_rows(model: pm.PlanModel) -> list[dict]:
    """Rows of ``name_sources``: each space's, door's and entrance's names with their
    sources (a space that does not say: ``unknown``)."""
    out: list[dict] = []
    for k, s in sorted(model.spaces.items()):
        names = s.names or (pm.NameSource(s.name, "unknown"),)
        for i, ns in enumerate(names):
            out.append(dict(kind=s.kind, key=k, seq=i, name=ns.name, source=ns.source,
                            confidence=ns.confidence))
    for kind, items in (("door", model.doors), ("entrance", model.entrances)):
        for k, x in sorted(items.items()):
            for i, ns in enumerate(getattr(x, "names", ())):
                out.append(dict(kind=kind, key=k, seq=i, name=ns.name, source=ns.source,
                                confidence=ns.confidence))
    return out


def _distance_rows(distances: Any, rules_hash: str, profile: str | None) -> Iterator[dict]:
    if distances is None:
        return
    prof = profile or ""
    if isinstance(distances, Mapping):
        items = ((a, b, v) for (a, b), v in distances.items())
    elif isinstance(distances, tuple) and len(distances) == 2 and not isinstance(
            distances[0], str) and hasattr(distances[1], "__len__") and \
            len(distances[0]) == len(distances[1]):
        names, matrix = distances
        items = ((a, b, matrix[i][j]) for i, a in enumerate(names)
                 for j, b in enumerate(names))
    else:
        items = iter(distances)
    for a, b, v in items:
        v = float(v)
        if a != b and v == v and v != float("inf"):  # unreachable pairs are not stored
            yield dict(a=str(a), b=str(b), rules_hash=rules_hash, profile=prof, length_m=v)


# ---------------------------------------------------------------------------------------
# The label image as a 16-bit grayscale PNG (written and read without OpenCV)
# ---------------------------------------------------------------------------------------

def _chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + \
        struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)


def encode_labels_png(labels: Any, level: int = 3) -> bytes:
    """A label array (rows, cols) of non-negative ints < 65536 as 16-bit grayscale PNG
    bytes (filter 0 on every row, so :func:`png16_pixel` can seek a row cheaply)."""
    import numpy as np

    a = np.asarray(labels)
    if a.ndim != 2:
        raise ValueError(f"labels must be 2-D, got shape {a.shape}")
    if a.size and (int(a.min()) < 0 or int(a.max()) > 0xFFFF):
        raise ValueError("labels must lie in 0..65535 to fit a 16-bit PNG")
    h, w = a.shape
    comp = zlib.compressobj(level)
    parts = []
    step = max(1, (1 << 22) // max(1, 2 * w))  # about 4 MB of rows at a time
    zero = np.zeros((1, 1), np.uint8)
    for r0 in range(0, h, step):
        block = a[r0:r0 + step].astype(">u2").view(np.uint8).reshape(-1, 2 * w)
        rows = np.hstack([np.repeat(zero, block.shape[0], axis=0), block])
        parts.append(comp.compress(rows.tobytes()))
    parts.append(comp.flush())
    ihdr = struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"IDAT", b"".join(parts)) + \
        _chunk(b"IEND", b"")


def png_size(data: bytes) -> tuple[int, int]:
    """``(width, height)`` of PNG bytes."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        raise ValueError("not a PNG image")
    return struct.unpack(">II", data[16:24])


def _idat(data: bytes) -> tuple[int, int, int, int, bytes]:
    w, h = png_size(data)
    depth, ctype = data[24], data[25]
    pos, parts = 8, []
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag = data[pos + 4:pos + 8]
        if tag == b"IDAT":
            parts.append(data[pos + 8:pos + 8 + n])
        pos += 12 + n
    return w, h, depth, ctype, b"".join(parts)


def png16_pixel(data: bytes, col: int, row: int) -> int | None:
    """One pixel of a 16-bit grayscale PNG written by :func:`encode_labels_png`,
    decompressing only up to its row; None outside the image."""
    w, h, depth, ctype, z = _idat(data)
    if not (0 <= col < w and 0 <= row < h):
        return None
    if depth != 16 or ctype != 0:
        raise ValueError("label image is not 16-bit grayscale")
    stride = 1 + 2 * w
    need = (row + 1) * stride
    d = zlib.decompressobj()
    buf = bytearray()
    for i in range(0, len(z), 1 << 16):
        buf += d.decompress(z[i:i + (1 << 16)], max(0, need - len(buf)) or 1)
        if len(buf) >= need:
            break
        while d.unconsumed_tail and len(buf) < need:
            buf += d.decompress(d.unconsumed_tail, need - len(buf))
        if len(buf) >= need:
            break
    off = row * stride
    if buf[off] != 0:
        raise ValueError("label image uses PNG filters; store it with encode_labels_png")
    return int.from_bytes(buf[off + 1 + 2 * col: off + 3 + 2 * col], "big")


def decode_labels_png(data: bytes):
    """The label array (rows, cols) ``int32`` of PNG bytes written by
    :func:`encode_labels_png` (needs numpy)."""
    import numpy as np

    w, h, depth, ctype, z = _idat(data)
    if depth != 16 or ctype != 0:
        raise ValueError("label image is not 16-bit grayscale")
    raw = np.frombuffer(zlib.decompress(z), np.uint8).reshape(h, 1 + 2 * w)
    if raw[:, 0].any():
        raise ValueError("label image uses PNG filters; store it with encode_labels_png")
    return raw[:, 1:].copy().view(">u2").reshape(h, w).astype(np.int32)
