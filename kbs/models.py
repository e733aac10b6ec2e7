"""The knowledge base's SQLAlchemy 2.0 models: one class a table (``docs/knowledge-base.md``).

They mirror the schema :mod:`kbs.migrations` builds at its head version
(``tests/test_store_migrations.py`` checks that they agree). :mod:`kbs.store` writes through
their tables (``T``) and reads with plain SQL, so answering from the knowledge base need not
import SQLAlchemy at all; use these classes for ORM queries of your own::

    from sqlalchemy import create_engine, select
    from sqlalchemy.orm import Session
    from kbs.models import Plan, Space
    with Session(create_engine("sqlite:///knowledge.db")) as s:
        for room in s.scalars(select(Space).where(Space.kind == "room")):
            print(room.name, room.area_m2)

Coordinates: ``col``/``row`` pixels (origin top-left), ``x``/``y`` map metres (y up); lengths
in metres, angles in degrees (positive right); lists are JSON text.
"""

from __future__ import annotations

from typing import Optional

import sqlalchemy as sa
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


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
    building: Mapped[Optional[str]] = mapped_column(sa.Text, index=True)
    elevation_m: Mapped[Optional[float]] = mapped_column(sa.Float)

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
    tags: Mapped[str] = mapped_column(sa.Text, server_default="[]")
    link: Mapped[Optional[str]] = mapped_column(sa.Text)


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
    waypoint_levels: Mapped[str] = mapped_column(sa.Text, server_default="[]")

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
    level: Mapped[Optional[str]] = mapped_column(sa.Text)
    kind: Mapped[str] = mapped_column(sa.Text, server_default="")
    door: Mapped[Optional[str]] = mapped_column(sa.Text)   # the door passed through (v6)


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


class NameSourceRow(Base):
    """One name of a place and where it came from (``cognitive_map.NameSource``):
    ``source`` annotation, yaml, ocr or generated; ``confidence`` the OCR's (0..1), else
    None; ``seq`` the name's rank (0 = the name the place is called by)."""
    __tablename__ = "name_sources"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = _plan_fk()
    kind: Mapped[str] = mapped_column(sa.Text)
    key: Mapped[str] = mapped_column(sa.Text)
    seq: Mapped[int]
    name: Mapped[str] = mapped_column(sa.Text)
    source: Mapped[str] = mapped_column(sa.Text)
    confidence: Mapped[Optional[float]] = mapped_column(sa.Float)


T = {name: table for name, table in Base.metadata.tables.items()}
# Children of a plan, deleted before it (foreign keys point at plans and routes).
CHILD_TABLES = ("firings", "steps", "candidates", "routes", "distances", "images",
                 "place_names", "name_sources", "spaces", "doors", "nodes", "edges", "corridors", "turnings",
                 "junctions", "entrances")
