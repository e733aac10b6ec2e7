"""The knowledge base: the cognitive map of every plan, its routes and their reasons, in SQL.

SQLAlchemy 2.0 models (one class a table, listed in ``docs/knowledge-base.md``) over any
SQLAlchemy URL; by default the SQLite file ``./knowledge.db`` (or ``$COGMAP_DB``). The
schema is versioned by :mod:`kbs.migrations`: opening an older knowledge base upgrades it
in place, in one transaction.

Guarantees the CLI relies on:

* :meth:`Store.save_plan` writes a whole plan (graph, facts, names, routes, firings,
  distances, label image) in ONE transaction, replacing any plan of the same name. A build
  that raises or is killed before the commit leaves the previous knowledge base exactly as
  it was (SQLite's write-ahead log; nothing is written until everything is computed).
* Every read (:meth:`get_route`, :meth:`load_model`, ...) runs inside one read
  transaction, so a reader sees the plan before or after a concurrent rebuild, never a mix.
  SQLite runs in WAL mode, so readers are not blocked while a rebuild writes.
* Every value reaches SQL as a bound parameter: names with quotes, ``;`` or ``%`` are data.

Coordinates as in :mod:`perception.model`: ``col``/``row`` pixels (origin top-left),
``x``/``y`` map metres (y up). Lengths in metres, angles in degrees (positive right).
Lists (polylines, node sequences, tags, matched facts) are stored as JSON text.

This module imports only the standard library, SQLAlchemy, :mod:`perception.model`,
:mod:`kbs.answer`, :mod:`kbs.names` and :mod:`kbs.migrations` (numpy only inside the
label-image helpers), never perception's pipeline, OpenCV, scipy or experta.
"""

from __future__ import annotations

import datetime as _dt
import difflib
import json
import os
import struct
import zlib
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Optional

import sqlalchemy as sa
from sqlalchemy import event, exc as sa_exc
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from kbs import migrations
from kbs.answer import Candidate, Firing, RouteAnswer, Step, TargetDoor
from kbs.errors import UserError
from kbs.names import normalize, tokens
from perception import model as pm

DEFAULT_DB = "knowledge.db"
ENV_DB = "COGMAP_DB"


# ---------------------------------------------------------------------------------------
# Models. They mirror kbs/migrations at HEAD (tests/test_store_migrations.py checks it).
# ---------------------------------------------------------------------------------------

class Base(DeclarativeBase):
    pass


def _plan_fk(pk: bool = False):
    return mapped_column(sa.ForeignKey("plans.id", ondelete="CASCADE"), nullable=False,
                         index=not pk, primary_key=pk)


class RuleSet(Base):
    """A rule set a result was derived with, by its hash (kbs.rulebase.RuleBase.hash)."""
    __tablename__ = "rule_sets"
    hash: Mapped[str] = mapped_column(sa.Text, primary_key=True)
    source: Mapped[Optional[str]] = mapped_column(sa.Text)
    first_used_at: Mapped[str] = mapped_column(sa.Text)


class Plan(Base):
    """One plan (a building or a level): its image, scale and the build that made it."""
    __tablename__ = "plans"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(sa.Text, unique=True)
    level: Mapped[Optional[str]] = mapped_column(sa.Text)
    source: Mapped[Optional[str]] = mapped_column(sa.Text)
    image_path: Mapped[Optional[str]] = mapped_column(sa.Text)
    rows: Mapped[int]
    cols: Mapped[int]
    m_per_px: Mapped[float] = mapped_column(sa.Float)
    origin_x: Mapped[float] = mapped_column(sa.Float)
    origin_y: Mapped[float] = mapped_column(sa.Float)
    height_px: Mapped[int]
    robot_radius_m: Mapped[float] = mapped_column(sa.Float)
    rules_hash: Mapped[Optional[str]] = mapped_column(sa.ForeignKey("rule_sets.hash"))
    built_at: Mapped[str] = mapped_column(sa.Text)
    build_seconds: Mapped[Optional[float]] = mapped_column(sa.Float)
    profile: Mapped[str] = mapped_column(sa.Text, server_default="")

    spaces: Mapped[list["Space"]] = relationship(cascade="all, delete-orphan",
                                                 passive_deletes=True)
    nodes: Mapped[list["Node"]] = relationship(cascade="all, delete-orphan",
                                               passive_deletes=True)
    edges: Mapped[list["Edge"]] = relationship(cascade="all, delete-orphan",
                                               passive_deletes=True)
    doors: Mapped[list["Door"]] = relationship(cascade="all, delete-orphan",
                                               passive_deletes=True)
    routes: Mapped[list["Route"]] = relationship(cascade="all, delete-orphan",
                                                 passive_deletes=True)


class Space(Base):
    """A room or corridor; ``label`` is its value in the rooms label image."""
    __tablename__ = "spaces"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    kind: Mapped[str] = mapped_column(sa.Text)
    name: Mapped[str] = mapped_column(sa.Text)
    label: Mapped[int]
    label_col: Mapped[Optional[float]] = mapped_column(sa.Float)
    label_row: Mapped[Optional[float]] = mapped_column(sa.Float)
    area_m2: Mapped[Optional[float]] = mapped_column(sa.Float)
    polygon_px: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    aliases: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    node: Mapped[Optional[str]] = mapped_column(sa.Text)


class PlaceName(Base):
    """Every name a place answers to, under its normal form (:func:`kbs.names.normalize`).

    ``name`` is the name or alias as written, ``display`` the place's own name (what an
    answer calls it); ``how`` is ``name``, ``alias`` or ``id``; ``kind`` the place's kind (room, corridor,
    entrance, door, node); ``key`` its id in the plan; ``node`` the graph node a route to
    it ends at."""
    __tablename__ = "place_names"
    __table_args__ = (sa.Index("ix_place_names_plan_norm", "plan_id", "norm"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    norm: Mapped[str] = mapped_column(sa.Text)
    name: Mapped[str] = mapped_column(sa.Text)
    display: Mapped[str] = mapped_column(sa.Text)
    how: Mapped[str] = mapped_column(sa.Text)
    kind: Mapped[str] = mapped_column(sa.Text)
    key: Mapped[str] = mapped_column(sa.Text)
    node: Mapped[Optional[str]] = mapped_column(sa.Text)


class Door(Base):
    """A doorway; ``side`` is for walking edge ``edge`` from its ``u`` end."""
    __tablename__ = "doors"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    name: Mapped[Optional[str]] = mapped_column(sa.Text)
    col: Mapped[float] = mapped_column(sa.Float)
    row: Mapped[float] = mapped_column(sa.Float)
    x: Mapped[float] = mapped_column(sa.Float)
    y: Mapped[float] = mapped_column(sa.Float)
    width_m: Mapped[float] = mapped_column(sa.Float)
    space_a: Mapped[str] = mapped_column(sa.Text)
    space_b: Mapped[str] = mapped_column(sa.Text)
    node: Mapped[Optional[str]] = mapped_column(sa.Text)
    edge: Mapped[Optional[str]] = mapped_column(sa.Text)
    offset_m: Mapped[Optional[float]] = mapped_column(sa.Float)
    side: Mapped[Optional[str]] = mapped_column(sa.Text)
    tags: Mapped[str] = mapped_column(sa.Text, server_default="[]")


class Node(Base):
    """A node of the centre-line graph."""
    __tablename__ = "nodes"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    kind: Mapped[str] = mapped_column(sa.Text)
    col: Mapped[float] = mapped_column(sa.Float)
    row: Mapped[float] = mapped_column(sa.Float)
    x: Mapped[float] = mapped_column(sa.Float)
    y: Mapped[float] = mapped_column(sa.Float)
    clearance_m: Mapped[float] = mapped_column(sa.Float)
    name: Mapped[Optional[str]] = mapped_column(sa.Text)
    space: Mapped[Optional[str]] = mapped_column(sa.Text)


class Edge(Base):
    """An undirected stretch of centre line; ``polyline_px`` is JSON ``[[col, row], ...]``."""
    __tablename__ = "edges"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    u: Mapped[str] = mapped_column(sa.Text)
    v: Mapped[str] = mapped_column(sa.Text)
    length_m: Mapped[float] = mapped_column(sa.Float)
    min_clearance_m: Mapped[float] = mapped_column(sa.Float)
    polyline_px: Mapped[str] = mapped_column(sa.Text)
    kind: Mapped[str] = mapped_column(sa.Text)
    corridor: Mapped[Optional[str]] = mapped_column(sa.Text)
    tags: Mapped[str] = mapped_column(sa.Text, server_default="[]")


class Corridor(Base):
    __tablename__ = "corridors"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    edges: Mapped[str] = mapped_column(sa.Text)
    length_m: Mapped[float] = mapped_column(sa.Float)
    width_m: Mapped[float] = mapped_column(sa.Float)
    space: Mapped[Optional[str]] = mapped_column(sa.Text)


class Turning(Base):
    __tablename__ = "turnings"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    node: Mapped[str] = mapped_column(sa.Text)
    angle_deg: Mapped[float] = mapped_column(sa.Float)
    from_node: Mapped[str] = mapped_column(sa.Text)
    to_node: Mapped[str] = mapped_column(sa.Text)


class Junction(Base):
    __tablename__ = "junctions"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    node: Mapped[str] = mapped_column(sa.Text)
    degree: Mapped[int]


class Entrance(Base):
    __tablename__ = "entrances"
    __table_args__ = (sa.UniqueConstraint("plan_id", "key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    key: Mapped[str] = mapped_column(sa.Text)
    name: Mapped[str] = mapped_column(sa.Text)
    col: Mapped[float] = mapped_column(sa.Float)
    row: Mapped[float] = mapped_column(sa.Float)
    node: Mapped[Optional[str]] = mapped_column(sa.Text)


class Route(Base):
    """The optimal route for one request (origin node, target node, rule set, profile)."""
    __tablename__ = "routes"
    __table_args__ = (sa.UniqueConstraint("plan_id", "origin", "target", "rules_hash",
                                          "profile", name="uq_routes_request"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    origin: Mapped[str] = mapped_column(sa.Text)
    target: Mapped[str] = mapped_column(sa.Text)
    rules_hash: Mapped[str] = mapped_column(sa.ForeignKey("rule_sets.hash"))
    profile: Mapped[str] = mapped_column(sa.Text, server_default="")
    nodes: Mapped[str] = mapped_column(sa.Text)
    waypoints_px: Mapped[str] = mapped_column(sa.Text)
    waypoints_m: Mapped[str] = mapped_column(sa.Text)
    length_m: Mapped[float] = mapped_column(sa.Float)
    turns: Mapped[int]
    door_side: Mapped[Optional[str]] = mapped_column(sa.Text)
    door_ordinal: Mapped[Optional[int]]
    door_key: Mapped[Optional[str]] = mapped_column(sa.Text)
    door_of: Mapped[Optional[int]]
    computed_at: Mapped[str] = mapped_column(sa.Text)

    steps: Mapped[list["RouteStep"]] = relationship(order_by="RouteStep.seq",
                                                    cascade="all, delete-orphan",
                                                    passive_deletes=True)
    candidates: Mapped[list["RouteCandidate"]] = relationship(
        order_by="RouteCandidate.seq", cascade="all, delete-orphan", passive_deletes=True)
    firings: Mapped[list["RuleFiring"]] = relationship(
        order_by="RuleFiring.seq", cascade="all, delete-orphan", passive_deletes=True)


class RouteStep(Base):
    __tablename__ = "steps"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    route_id: Mapped[int] = mapped_column(sa.ForeignKey("routes.id", ondelete="CASCADE"),
                                          index=True)
    seq: Mapped[int]
    text: Mapped[str] = mapped_column(sa.Text)
    direction: Mapped[str] = mapped_column(sa.Text)
    angle_deg: Mapped[float] = mapped_column(sa.Float)
    distance_m: Mapped[float] = mapped_column(sa.Float)
    node: Mapped[Optional[str]] = mapped_column(sa.Text)


class RouteCandidate(Base):
    __tablename__ = "candidates"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    route_id: Mapped[int] = mapped_column(sa.ForeignKey("routes.id", ondelete="CASCADE"),
                                          index=True)
    seq: Mapped[int]
    nodes: Mapped[str] = mapped_column(sa.Text)
    length_m: Mapped[float] = mapped_column(sa.Float)
    turns: Mapped[int]
    eligible: Mapped[bool]
    chosen: Mapped[bool]
    reason: Mapped[str] = mapped_column(sa.Text)


class RuleFiring(Base):
    """One rule firing behind a route, in firing order (``seq``); JSON lists of facts."""
    __tablename__ = "firings"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    route_id: Mapped[Optional[int]] = mapped_column(
        sa.ForeignKey("routes.id", ondelete="CASCADE"), index=True)
    seq: Mapped[int]
    rule: Mapped[str] = mapped_column(sa.Text)
    source: Mapped[Optional[str]] = mapped_column(sa.Text)
    matched: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    asserted: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    retracted: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    note: Mapped[str] = mapped_column(sa.Text, server_default="")


class Distance(Base):
    """Shortest walking distance (metres) from place node ``a`` to ``b`` (rooms and
    entrances: the paper's all-pairs step), under a rule set and profile."""
    __tablename__ = "distances"
    plan_id: Mapped[int] = _plan_fk(pk=True)
    a: Mapped[str] = mapped_column(sa.Text, primary_key=True)
    b: Mapped[str] = mapped_column(sa.Text, primary_key=True)
    rules_hash: Mapped[str] = mapped_column(sa.Text, primary_key=True)
    profile: Mapped[str] = mapped_column(sa.Text, primary_key=True, server_default="")
    length_m: Mapped[float] = mapped_column(sa.Float)


class Image(Base):
    """An image of a plan; kind ``labels`` is the rooms label image as a 16-bit
    grayscale PNG (0 = not free, k = the space whose label is k)."""
    __tablename__ = "images"
    plan_id: Mapped[int] = _plan_fk(pk=True)
    kind: Mapped[str] = mapped_column(sa.Text, primary_key=True)
    media_type: Mapped[str] = mapped_column(sa.Text)
    width: Mapped[int]
    height: Mapped[int]
    data: Mapped[bytes] = mapped_column(sa.LargeBinary)


T = {name: table for name, table in Base.metadata.tables.items()}
# Children of a plan, deleted before it (foreign keys point at plans and routes).
_CHILD_TABLES = ("firings", "steps", "candidates", "routes", "distances", "images",
                 "place_names", "spaces", "doors", "nodes", "edges", "corridors", "turnings",
                 "junctions", "entrances")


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
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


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


# ---------------------------------------------------------------------------------------
# Store
# ---------------------------------------------------------------------------------------

class Store:
    """The knowledge base at ``url`` (see :func:`database_url`).

    ``create=False`` (readers: ask, route) refuses to create a missing SQLite file and
    says to build first; ``create=True`` (build) creates it. Opening upgrades an older
    schema in place (:mod:`kbs.migrations`); a newer one is refused.
    """

    def __init__(self, url: str | None = None, *, create: bool = True):
        self.url = database_url(url)
        u = sa.engine.make_url(self.url)
        self.is_sqlite = u.get_backend_name() == "sqlite"
        self.path = u.database if self.is_sqlite and u.database not in (None, "", ":memory:") \
            else None
        if self.path and not create and not os.path.exists(self.path):
            raise UserError(f"no knowledge base at {self.path}; run `cogmap build PLAN` first "
                            f"(or pass --db / set {ENV_DB})")
        if self.path and create:
            os.makedirs(os.path.dirname(self.path) or ".", exist_ok=True)
        kwargs: dict[str, Any] = {}
        if self.is_sqlite:
            kwargs["connect_args"] = {"timeout": 60}
        try:
            self.engine = sa.create_engine(self.url, **kwargs)
        except (sa_exc.ArgumentError, sa_exc.NoSuchModuleError, ImportError) as e:
            raise UserError(f"cannot use database URL {self.url!r}: {e}") from None
        if self.is_sqlite:
            _sqlite_transactions(self.engine)
        with self._errors():
            self._migrate()

    # -- connections -------------------------------------------------------------------

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sa_exc.DatabaseError as e:
            where = self.path or self.url
            orig = getattr(e, "orig", e)
            raise UserError(f"{where}: cannot use this knowledge base: {orig}; pass another "
                            "--db or rebuild it") from None

    @contextmanager
    def _read(self) -> Iterator[sa.Connection]:
        """One read transaction (a consistent snapshot)."""
        with self._errors(), self.engine.connect() as conn, conn.begin():
            yield conn

    @contextmanager
    def _write(self) -> Iterator[sa.Connection]:
        """One write transaction; SQLite takes the write lock up front (BEGIN IMMEDIATE)."""
        with self._errors(), \
                self.engine.connect().execution_options(cogmap_begin="IMMEDIATE") as conn, \
                conn.begin():
            yield conn

    def _migrate(self) -> None:
        with self.engine.connect() as conn:
            try:
                with conn.begin():
                    have = conn.execute(sa.text("SELECT max(version) FROM schema_version")
                                        ).scalar()
            except sa_exc.OperationalError:  # no schema_version table: new or foreign file
                have = None
        if have == migrations.HEAD:
            return
        with self._write() as conn:
            migrations.upgrade(conn)  # refuses a newer schema or a foreign database

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def schema_version(self) -> int:
        with self._read() as conn:
            return migrations.current_version(conn)

    def integrity_check(self) -> str:
        """SQLite's ``PRAGMA integrity_check`` (``"ok"`` when sound); ``"ok"`` elsewhere."""
        if not self.is_sqlite:
            return "ok"
        with self._read() as conn:
            return "\n".join(r[0] for r in conn.exec_driver_sql("PRAGMA integrity_check"))

    # -- plans -------------------------------------------------------------------------

    @staticmethod
    def _plan_info(r: Any) -> PlanInfo:
        return PlanInfo(id=r.id, name=r.name, level=r.level, source=r.source,
                        image_path=r.image_path, shape=(r.rows, r.cols),
                        scale=pm.Scale(r.m_per_px, r.height_px, (r.origin_x, r.origin_y)),
                        robot_radius_m=r.robot_radius_m, rules_hash=r.rules_hash,
                        built_at=r.built_at, build_seconds=r.build_seconds,
                        profile=r.profile or "")

    def plans(self) -> list[PlanInfo]:
        """Every plan, by name."""
        p = T["plans"]
        with self._read() as conn:
            return [self._plan_info(r) for r in conn.execute(sa.select(p).order_by(p.c.name))]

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

    def _plan_id(self, conn: sa.Connection, plan: str | PlanInfo) -> int:
        name = plan.name if isinstance(plan, PlanInfo) else plan
        pid = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)).scalar()
        if pid is None:
            raise UserError(f"no plan called {name!r} in the knowledge base; see "
                            "`cogmap ask --help` for --plan")
        return pid

    def delete_plan(self, name: str) -> bool:
        """Remove a plan and everything derived from it; False when there was none."""
        with self._write() as conn:
            pid = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)
                               ).scalar()
            if pid is None:
                return False
            self._delete_plan_rows(conn, pid)
            return True

    @staticmethod
    def _delete_plan_rows(conn: sa.Connection, pid: int) -> None:
        for name in _CHILD_TABLES:
            conn.execute(T[name].delete().where(T[name].c.plan_id == pid))
        conn.execute(T["plans"].delete().where(T["plans"].c.id == pid))

    def save_plan(self, model: pm.PlanModel, answers: Iterable[RouteAnswer] = (),
                  distances: Any = None, rules_hash: str = "", *,
                  rules_source: str | None = None, profile: str | None = None,
                  image_path: str | None = None, labels_png: bytes | None = None,
                  level: str | None = None, build_seconds: float | None = None) -> PlanInfo:
        """Store ``model`` with its precomputed routes and distances, replacing any plan of
        the same name, in ONE transaction.

        ``answers``: RouteAnswers (from the engine) for this plan; ``distances``: all-pairs
        walking distances in metres as a mapping ``{(a, b): metres}``, an iterable of
        ``(a, b, metres)`` or ``(names, matrix)``; ``rules_hash``: the rule set they were
        derived with; ``labels_png``: the rooms label image as PNG bytes, else encoded
        from ``model.labels`` (16-bit PNG). Everything is prepared before the transaction
        opens, so the write lock is held only while rows are inserted.
        """
        answers = list(answers)
        for a in answers:
            if a.plan != model.name:
                raise ValueError(f"answer for plan {a.plan!r} saved with plan {model.name!r}")
        rows = _model_rows(model)
        dist_rows = list(_distance_rows(distances, rules_hash, profile))
        image = None
        if labels_png is None and getattr(model, "labels", None) is not None:
            labels_png = encode_labels_png(model.labels)
        if labels_png is not None:
            w, h = png_size(labels_png)
            image = dict(kind="labels", media_type="image/png", width=w, height=h,
                         data=labels_png)
        plan_row = dict(name=model.name, level=level, source=model.source,
                        image_path=image_path or model.source,
                        rows=int(model.shape[0]), cols=int(model.shape[1]),
                        m_per_px=float(model.scale.m_per_px),
                        origin_x=float(model.scale.origin_m[0]),
                        origin_y=float(model.scale.origin_m[1]),
                        height_px=int(model.scale.height_px),
                        robot_radius_m=float(model.robot_radius_m),
                        rules_hash=rules_hash or None, built_at=_now(),
                        build_seconds=build_seconds, profile=profile or "")
        with self._write() as conn:
            if rules_hash:
                self._ensure_rule_set(conn, rules_hash, rules_source)
            old = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == model.name)
                               ).scalar()
            if old is not None:
                self._delete_plan_rows(conn, old)
            pid = conn.execute(T["plans"].insert().values(**plan_row)).inserted_primary_key[0]
            for table, trows in rows.items():
                if trows:
                    conn.execute(T[table].insert(), [dict(r, plan_id=pid) for r in trows])
            if dist_rows:
                conn.execute(T["distances"].insert(), [dict(r, plan_id=pid) for r in dist_rows])
            if image:
                conn.execute(T["images"].insert().values(plan_id=pid, **image))
            self._insert_routes(conn, pid, answers, profile)
            return self._plan_info(conn.execute(sa.select(T["plans"]).where(
                T["plans"].c.id == pid)).one())

    @staticmethod
    def _ensure_rule_set(conn: sa.Connection, rules_hash: str, source: str | None) -> None:
        rs = T["rule_sets"]
        if conn.execute(sa.select(rs.c.hash).where(rs.c.hash == rules_hash)).first() is None:
            conn.execute(rs.insert().values(hash=rules_hash, source=source,
                                            first_used_at=_now()))

    def save_routes(self, plan: str | PlanInfo, answers: Iterable[RouteAnswer],
                    profile: str | None = None, *, rules_source: str | None = None) -> int:
        """Store (or replace) routes of an existing plan in one transaction, e.g. after a
        rule set changed. Returns how many were stored."""
        answers = list(answers)
        with self._write() as conn:
            pid = self._plan_id(conn, plan)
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
    def _insert_routes(conn: sa.Connection, pid: int, answers: list[RouteAnswer],
                       profile: str | None) -> None:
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
                computed_at=now))
        ids = [row[0] for row in conn.execute(
            r.insert().returning(r.c.id, sort_by_parameter_order=True), route_rows)]
        steps, cands, fires = [], [], []
        for rid, a in zip(ids, answers):
            for i, s in enumerate(a.steps):
                steps.append(dict(plan_id=pid, route_id=rid, seq=i, text=s.text,
                                  direction=s.direction, angle_deg=float(s.angle_deg),
                                  distance_m=float(s.distance_m), node=s.node))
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

    def get_route(self, plan: str | PlanInfo, origin: str, target: str, rules_hash: str,
                  profile: str | None = None, *, firings: bool = True) -> RouteAnswer | None:
        """The stored route from node ``origin`` to node ``target`` derived with rule set
        ``rules_hash`` (and ``profile``), or None when it was not precomputed under that
        rule set. ``firings=False`` skips loading the rule firings."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        r, p = T["routes"], T["plans"]
        with self._read() as conn:
            row = conn.execute(
                sa.select(r).join(p, p.c.id == r.c.plan_id).where(
                    p.c.name == name, r.c.origin == origin, r.c.target == target,
                    r.c.rules_hash == rules_hash, r.c.profile == (profile or ""))).first()
            if row is None:
                return None
            return self._route_answer(conn, name, row, firings)

    def routes(self, plan: str | PlanInfo, rules_hash: str | None = None,
               profile: str | None = None) -> list[RouteAnswer]:
        """Every stored route of a plan (optionally of one rule set and one profile; None:
        every profile), by origin, target."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        r = T["routes"]
        with self._read() as conn:
            pid = self._plan_id(conn, name)
            q = sa.select(r).where(r.c.plan_id == pid)
            if profile is not None:
                q = q.where(r.c.profile == profile)
            if rules_hash is not None:
                q = q.where(r.c.rules_hash == rules_hash)
            rows = conn.execute(q.order_by(r.c.origin, r.c.target)).all()
            return [self._route_answer(conn, name, row, False) for row in rows]

    @staticmethod
    def _route_answer(conn: sa.Connection, plan_name: str, row: Any,
                      with_firings: bool) -> RouteAnswer:
        s, c, f = T["steps"], T["candidates"], T["firings"]
        steps = tuple(Step(x.text, x.direction, x.angle_deg, x.distance_m, x.node) for x in
                      conn.execute(sa.select(s.c.text, s.c.direction, s.c.angle_deg,
                                             s.c.distance_m, s.c.node)
                                   .where(s.c.route_id == row.id).order_by(s.c.seq)))
        cands = tuple(Candidate(tuple(json.loads(x.nodes)), x.length_m, x.turns,
                                bool(x.eligible), bool(x.chosen), x.reason) for x in
                      conn.execute(sa.select(c.c.nodes, c.c.length_m, c.c.turns, c.c.eligible,
                                             c.c.chosen, c.c.reason)
                                   .where(c.c.route_id == row.id).order_by(c.c.seq)))
        fires: tuple[Firing, ...] = ()
        if with_firings:
            fires = tuple(Firing(x.seq, x.rule, x.source, tuple(json.loads(x.matched)),
                                 tuple(json.loads(x.asserted)), tuple(json.loads(x.retracted)),
                                 x.note) for x in
                          conn.execute(sa.select(f).where(f.c.route_id == row.id)
                                       .order_by(f.c.seq)))
        door = TargetDoor(row.door_side, row.door_ordinal, row.door_key, row.door_of) \
            if row.door_side is not None else None
        return RouteAnswer(plan=plan_name, origin=row.origin, target=row.target,
                           nodes=tuple(json.loads(row.nodes)),
                           waypoints_px=_tup_pts(row.waypoints_px),
                           waypoints_m=_tup_pts(row.waypoints_m), length_m=row.length_m,
                           turns=row.turns, steps=steps, target_door=door, candidates=cands,
                           rules_hash=row.rules_hash, firings=fires)

    def distance(self, plan: str | PlanInfo, a: str, b: str, rules_hash: str | None = None,
                 profile: str | None = None) -> float | None:
        """Stored walking distance in metres from node ``a`` to node ``b`` (the plan's
        build rule set and profile unless given), None when not stored."""
        out = self.distances_from(plan, a, rules_hash, profile)
        return out.get(b)

    def distances_from(self, plan: str | PlanInfo, a: str, rules_hash: str | None = None,
                       profile: str | None = None) -> dict[str, float]:
        """Stored distances in metres from node ``a`` to every other stored place node
        (the plan's build rule set and profile unless given)."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        d, p = T["distances"], T["plans"]
        with self._read() as conn:
            prow = conn.execute(sa.select(p.c.id, p.c.rules_hash, p.c.profile).where(
                p.c.name == name)).first()
            if prow is None:
                return {}
            h = rules_hash or prow.rules_hash or ""
            prof = prow.profile if profile is None else profile
            return {b: length for b, length in conn.execute(
                sa.select(d.c.b, d.c.length_m).where(
                    d.c.plan_id == prow.id, d.c.a == a, d.c.rules_hash == h,
                    d.c.profile == (prof or "")))}

    # -- places ------------------------------------------------------------------------

    def places(self, plan: str | PlanInfo) -> list[Place]:
        """Every name of every place of a plan (names, aliases, ids)."""
        with self._read() as conn:
            return self._places(conn, self._plan_id(conn, plan), None, "exact")

    def _places(self, conn: sa.Connection, pid: int, norm: str | None,
                match: str, id_text: str | None = None) -> list[Place]:
        n = T["place_names"]
        q = sa.select(n).where(n.c.plan_id == pid)
        if match in ("partial", "close"):  # ids are matched exactly or not at all
            q = q.where(n.c.how != "id")
        if norm is not None:
            q = q.where(n.c.norm == norm)
        if id_text is not None:
            q = sa.select(n).where(n.c.plan_id == pid, sa.or_(
                sa.and_(n.c.how != "id", n.c.norm == norm),
                sa.and_(n.c.how == "id", n.c.norm == id_text)))
        rows = conn.execute(q).all()
        pos = self._positions(conn, pid, rows)
        out = []
        for r in rows:
            px, m = pos.get((r.kind, r.key), (None, None))
            out.append(Place(r.kind, r.key, r.display, r.node, px, m,
                             "id" if (match == "exact" and r.how == "id") else match, r.name))
        return out

    @staticmethod
    def _positions(conn: sa.Connection, pid: int, rows: list) -> dict:
        nodes = {r.node for r in rows if r.node}
        if not nodes:
            return {}
        t = T["nodes"]
        xy = {k: ((c, rr), (x, y)) for k, c, rr, x, y in conn.execute(
            sa.select(t.c.key, t.c.col, t.c.row, t.c.x, t.c.y).where(
                t.c.plan_id == pid, t.c.key.in_(sorted(nodes))))}
        return {(r.kind, r.key): xy[r.node] for r in rows if r.node in xy}

    def find_places(self, plan: str | PlanInfo, text: str) -> list[Place]:
        """The places ``text`` may name, best first, with how they matched.

        Exact matches of the normal form (:func:`kbs.names.normalize`: case, punctuation,
        ``room``/``#`` prefixes, leading zeros) of a name, alias or id first; if none, the
        names that contain the words asked for (``12`` -> ``L2-12``, ``kitchen`` ->
        ``Staff kitchen``; a trailing number must be the name's trailing number); if none,
        spelling suggestions (``match="close"``). Callers must not take a ``close`` match
        without asking (see :mod:`kbs.questions`). Empty list: nothing like it.
        """
        norm = normalize(text)
        if not norm:
            return []
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            hits = self._places(conn, pid, norm, "exact", id_norm(text))
            if hits:
                return _rank(hits)
            n = T["place_names"]
            rows = conn.execute(sa.select(n.c.norm, n.c.name).where(
                n.c.plan_id == pid, n.c.how != "id")).all()
            names = sorted({r.norm for r in rows})
            want = tuple(norm.split(" "))
            part = [x for x in names if _contains_words(tuple(x.split(" ")), want)]
            if part:
                return _rank([p for x in part for p in self._places(conn, pid, x, "partial")])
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
            return _rank([p for x in seen_norms for p in self._places(conn, pid, x, "close")])

    def entrances(self, plan: str | PlanInfo) -> list[Place]:
        """The plan's entrances (start places) as places, in id order."""
        e = T["entrances"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            rows = conn.execute(sa.select(e).where(e.c.plan_id == pid).order_by(e.c.key)).all()
            pos = self._positions(conn, pid, [_KindRow("entrance", r.key, r.node)
                                              for r in rows])
            out = []
            for r in rows:
                px, m = pos.get(("entrance", r.key), ((r.col, r.row), None))
                out.append(Place("entrance", r.key, r.name, r.node, px, m, "exact", r.name))
            return out

    def graph_nodes(self, plan: str | PlanInfo) -> tuple[list[GraphNode], list[tuple[str, str]]]:
        """All nodes (positions, kind, space) and edges ``(u, v)`` of a plan's graph."""
        t, e = T["nodes"], T["edges"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            nodes = [GraphNode(k, kind, (c, r), (x, y), sp) for k, kind, c, r, x, y, sp in
                     conn.execute(sa.select(t.c.key, t.c.kind, t.c.col, t.c.row, t.c.x, t.c.y,
                                            t.c.space).where(t.c.plan_id == pid))]
            edges = [(u, v) for u, v in conn.execute(
                sa.select(e.c.u, e.c.v).where(e.c.plan_id == pid))]
        return nodes, edges

    def space(self, plan: str | PlanInfo, key: str) -> pm.Space | None:
        """One space (room or corridor) of a plan by id."""
        s = T["spaces"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            r = conn.execute(sa.select(s).where(s.c.plan_id == pid, s.c.key == key)).first()
        if r is None:
            return None
        return pm.Space(r.key, r.kind, r.name, r.label, (r.label_col, r.label_row), r.area_m2,
                        _tup_pts(r.polygon_px), tuple(json.loads(r.aliases)), r.node)

    def doors_of(self, plan: str | PlanInfo, space_key: str) -> list[pm.Door]:
        """The doors joining space ``space_key`` to another, by id."""
        d = T["doors"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            rows = conn.execute(sa.select(d).where(
                d.c.plan_id == pid, sa.or_(d.c.space_a == space_key, d.c.space_b == space_key)
            ).order_by(d.c.key)).all()
        return [pm.Door(r.key, (r.col, r.row), (r.x, r.y), r.width_m, (r.space_a, r.space_b),
                        r.node, r.edge, r.offset_m, r.side, r.name, frozenset(json.loads(r.tags)))
                for r in rows]

    def space_of_label(self, plan: str | PlanInfo, label: int) -> str | None:
        """The id of the space whose label-image value is ``label``."""
        s = T["spaces"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            return conn.execute(sa.select(s.c.key).where(s.c.plan_id == pid,
                                                         s.c.label == int(label))).scalar()

    # -- whole model -------------------------------------------------------------------

    def load_model(self, plan: str | PlanInfo, *, labels: bool = False) -> pm.PlanModel:
        """The :class:`perception.model.PlanModel` stored for ``plan``, as it was saved
        (``labels=True`` also decodes the label image, which needs numpy)."""
        name = plan.name if isinstance(plan, PlanInfo) else plan
        with self._read() as conn:
            info = self._plan_info(conn.execute(sa.select(T["plans"]).where(
                T["plans"].c.name == name)).first() or _raise_no_plan(name))
            pid = info.id

            def rows(table: str):
                t = T[table]
                return conn.execute(sa.select(t).where(t.c.plan_id == pid).order_by(t.c.id))

            nodes = {r.key: pm.Node(r.key, r.kind, (r.col, r.row), (r.x, r.y), r.clearance_m,
                                    r.name, r.space) for r in rows("nodes")}
            edges = {r.key: pm.Edge(r.key, r.u, r.v, r.length_m, r.min_clearance_m,
                                    _tup_pts(r.polyline_px), r.kind, r.corridor,
                                    frozenset(json.loads(r.tags))) for r in rows("edges")}
            doors = {r.key: pm.Door(r.key, (r.col, r.row), (r.x, r.y), r.width_m,
                                    (r.space_a, r.space_b), r.node, r.edge, r.offset_m, r.side,
                                    r.name, frozenset(json.loads(r.tags))) for r in rows("doors")}
            spaces = {r.key: pm.Space(r.key, r.kind, r.name, r.label,
                                      (r.label_col, r.label_row), r.area_m2,
                                      _tup_pts(r.polygon_px), tuple(json.loads(r.aliases)),
                                      r.node) for r in rows("spaces")}
            corridors = {r.key: pm.Corridor(r.key, tuple(json.loads(r.edges)), r.length_m,
                                            r.width_m, r.space) for r in rows("corridors")}
            turnings = {r.key: pm.Turning(r.node, r.angle_deg, (r.from_node, r.to_node))
                        for r in rows("turnings")}
            junctions = {r.key: pm.Junction(r.node, r.degree) for r in rows("junctions")}
            entrances = {r.key: pm.Entrance(r.key, r.name, (r.col, r.row), r.node)
                         for r in rows("entrances")}
            png = None
            if labels:
                im = T["images"]
                png = conn.execute(sa.select(im.c.data).where(
                    im.c.plan_id == pid, im.c.kind == "labels")).scalar()
        return pm.PlanModel(
            name=info.name, source=info.source or "", shape=info.shape, scale=info.scale,
            robot_radius_m=info.robot_radius_m, nodes=nodes, edges=edges, doors=doors,
            spaces=spaces, corridors=corridors, turnings=turnings, junctions=junctions,
            entrances=entrances, labels=decode_labels_png(png) if png is not None else None)

    def labels_png(self, plan: str | PlanInfo) -> bytes | None:
        """The rooms label image of a plan as 16-bit PNG bytes (None when not stored)."""
        im = T["images"]
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            return conn.execute(sa.select(im.c.data).where(
                im.c.plan_id == pid, im.c.kind == "labels")).scalar()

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
        with self._read() as conn:
            pid = self._plan_id(conn, plan)
            s = T["spaces"]
            out = {
                "rooms": conn.execute(sa.select(sa.func.count()).where(
                    s.c.plan_id == pid, s.c.kind == "room")).scalar(),
                "corridors": conn.execute(sa.select(sa.func.count()).where(
                    s.c.plan_id == pid, s.c.kind == "corridor")).scalar(),
            }
            for name in ("doors", "nodes", "edges", "entrances", "routes", "steps", "firings",
                         "distances"):
                t = T[name]
                out[name] = conn.execute(sa.select(sa.func.count()).select_from(t)
                                         .where(t.c.plan_id == pid)).scalar()
            return out

    def rule_sets(self) -> list[tuple[str, str | None, str]]:
        """``(hash, source, first_used_at)`` of every rule set results were derived with."""
        rs = T["rule_sets"]
        with self._read() as conn:
            return [tuple(r) for r in conn.execute(sa.select(rs).order_by(rs.c.first_used_at))]


class _KindRow:
    __slots__ = ("kind", "key", "node")

    def __init__(self, kind: str, key: str, node: str | None):
        self.kind, self.key, self.node = kind, key, node


def id_norm(text: str) -> str:
    """How ids are matched: as written, case and surrounding blanks aside."""
    return str(text).strip().casefold()


def _raise_no_plan(name: str):
    raise UserError(f"no plan called {name!r} in the knowledge base")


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


def _sqlite_transactions(engine: sa.Engine) -> None:
    """Real transactions for reads too: pysqlite otherwise runs each SELECT on its own,
    so two SELECTs of one answer could straddle a concurrent rebuild's commit."""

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
                                      row=float(e.px[1]), node=e.node))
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
        add(k, "id", s.kind, k, node, s.name)
    for k, e in sorted(model.entrances.items()):
        add(e.name, "name", "entrance", k, e.node)
        add("entrance", "alias", "entrance", k, e.node, e.name)
        add(k, "id", "entrance", k, e.node, e.name)
    for k, d in sorted(model.doors.items()):
        add(d.name, "name", "door", k, d.node)
        add(k, "id", "door", k, d.node, d.name or f"door {k}")
    named_kinds = {"room", "door", "entrance"}
    for k, n in sorted(model.nodes.items()):
        if n.name and n.kind not in named_kinds:
            add(n.name, "name", "node", k, k)
        add(k, "id", "node", k, k, n.name or f"node {k}")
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
