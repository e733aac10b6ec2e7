"""Version 1: plans, their spaces, names, doors, graph, facts, rule sets and routes.

Frozen: this is the schema as first released; later versions only add to it.
"""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 1
TITLE = "initial: plans, spaces, place names, doors, nodes, edges, corridors, turnings, " \
        "junctions, entrances, rule sets, routes, steps, candidates"


def _tables(md: sa.MetaData) -> None:
    def plan_fk():
        return sa.Column("plan_id", sa.Integer, sa.ForeignKey("plans.id", ondelete="CASCADE"),
                         nullable=False, index=True)

    sa.Table("rule_sets", md,
             sa.Column("hash", sa.Text, primary_key=True),
             sa.Column("source", sa.Text),
             sa.Column("first_used_at", sa.Text, nullable=False))
    sa.Table("plans", md,
             sa.Column("id", sa.Integer, primary_key=True),
             sa.Column("name", sa.Text, nullable=False, unique=True),
             sa.Column("level", sa.Text),
             sa.Column("source", sa.Text),
             sa.Column("image_path", sa.Text),
             sa.Column("rows", sa.Integer, nullable=False),
             sa.Column("cols", sa.Integer, nullable=False),
             sa.Column("m_per_px", sa.Float, nullable=False),
             sa.Column("origin_x", sa.Float, nullable=False),
             sa.Column("origin_y", sa.Float, nullable=False),
             sa.Column("height_px", sa.Integer, nullable=False),
             sa.Column("robot_radius_m", sa.Float, nullable=False),
             sa.Column("rules_hash", sa.Text, sa.ForeignKey("rule_sets.hash")),
             sa.Column("built_at", sa.Text, nullable=False),
             sa.Column("build_seconds", sa.Float))
    sa.Table("spaces", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("kind", sa.Text, nullable=False),
             sa.Column("name", sa.Text, nullable=False),
             sa.Column("label", sa.Integer, nullable=False),
             sa.Column("label_col", sa.Float), sa.Column("label_row", sa.Float),
             sa.Column("area_m2", sa.Float),
             sa.Column("polygon_px", sa.Text, nullable=False, server_default="[]"),
             sa.Column("aliases", sa.Text, nullable=False, server_default="[]"),
             sa.Column("node", sa.Text),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("place_names", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("norm", sa.Text, nullable=False),
             sa.Column("name", sa.Text, nullable=False),
             sa.Column("display", sa.Text, nullable=False),
             sa.Column("how", sa.Text, nullable=False),
             sa.Column("kind", sa.Text, nullable=False),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("node", sa.Text),
             sa.Index("ix_place_names_plan_norm", "plan_id", "norm"))
    sa.Table("doors", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("name", sa.Text),
             sa.Column("col", sa.Float, nullable=False), sa.Column("row", sa.Float, nullable=False),
             sa.Column("x", sa.Float, nullable=False), sa.Column("y", sa.Float, nullable=False),
             sa.Column("width_m", sa.Float, nullable=False),
             sa.Column("space_a", sa.Text, nullable=False),
             sa.Column("space_b", sa.Text, nullable=False),
             sa.Column("node", sa.Text), sa.Column("edge", sa.Text),
             sa.Column("offset_m", sa.Float), sa.Column("side", sa.Text),
             sa.Column("tags", sa.Text, nullable=False, server_default="[]"),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("nodes", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("kind", sa.Text, nullable=False),
             sa.Column("col", sa.Float, nullable=False), sa.Column("row", sa.Float, nullable=False),
             sa.Column("x", sa.Float, nullable=False), sa.Column("y", sa.Float, nullable=False),
             sa.Column("clearance_m", sa.Float, nullable=False),
             sa.Column("name", sa.Text), sa.Column("space", sa.Text),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("edges", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("u", sa.Text, nullable=False), sa.Column("v", sa.Text, nullable=False),
             sa.Column("length_m", sa.Float, nullable=False),
             sa.Column("min_clearance_m", sa.Float, nullable=False),
             sa.Column("polyline_px", sa.Text, nullable=False),
             sa.Column("kind", sa.Text, nullable=False),
             sa.Column("corridor", sa.Text),
             sa.Column("tags", sa.Text, nullable=False, server_default="[]"),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("corridors", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("edges", sa.Text, nullable=False),
             sa.Column("length_m", sa.Float, nullable=False),
             sa.Column("width_m", sa.Float, nullable=False),
             sa.Column("space", sa.Text),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("turnings", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("node", sa.Text, nullable=False),
             sa.Column("angle_deg", sa.Float, nullable=False),
             sa.Column("from_node", sa.Text, nullable=False),
             sa.Column("to_node", sa.Text, nullable=False))
    sa.Table("junctions", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("node", sa.Text, nullable=False),
             sa.Column("degree", sa.Integer, nullable=False))
    sa.Table("entrances", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("key", sa.Text, nullable=False),
             sa.Column("name", sa.Text, nullable=False),
             sa.Column("col", sa.Float, nullable=False), sa.Column("row", sa.Float, nullable=False),
             sa.Column("node", sa.Text),
             sa.UniqueConstraint("plan_id", "key"))
    sa.Table("routes", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
             sa.Column("origin", sa.Text, nullable=False),
             sa.Column("target", sa.Text, nullable=False),
             sa.Column("rules_hash", sa.Text, sa.ForeignKey("rule_sets.hash"), nullable=False),
             sa.Column("profile", sa.Text, nullable=False, server_default=""),
             sa.Column("nodes", sa.Text, nullable=False),
             sa.Column("waypoints_px", sa.Text, nullable=False),
             sa.Column("waypoints_m", sa.Text, nullable=False),
             sa.Column("length_m", sa.Float, nullable=False),
             sa.Column("turns", sa.Integer, nullable=False),
             sa.Column("door_side", sa.Text), sa.Column("door_ordinal", sa.Integer),
             sa.Column("door_key", sa.Text), sa.Column("door_of", sa.Integer),
             sa.Column("computed_at", sa.Text, nullable=False),
             sa.UniqueConstraint("plan_id", "origin", "target", "rules_hash", "profile",
                                 name="uq_routes_request"))
    for name, cols in (
        ("steps", lambda: [sa.Column("text", sa.Text, nullable=False),
                           sa.Column("direction", sa.Text, nullable=False),
                           sa.Column("angle_deg", sa.Float, nullable=False),
                           sa.Column("distance_m", sa.Float, nullable=False),
                           sa.Column("node", sa.Text)]),
        ("candidates", lambda: [sa.Column("nodes", sa.Text, nullable=False),
                                sa.Column("length_m", sa.Float, nullable=False),
                                sa.Column("turns", sa.Integer, nullable=False),
                                sa.Column("eligible", sa.Boolean, nullable=False),
                                sa.Column("chosen", sa.Boolean, nullable=False),
                                sa.Column("reason", sa.Text, nullable=False)]),
    ):
        sa.Table(name, md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
                 sa.Column("route_id", sa.Integer,
                           sa.ForeignKey("routes.id", ondelete="CASCADE"), nullable=False,
                           index=True),
                 sa.Column("seq", sa.Integer, nullable=False), *cols())


def upgrade(conn: sa.Connection) -> None:
    md = sa.MetaData()
    _tables(md)
    md.create_all(conn)
