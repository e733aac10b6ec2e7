"""Version 2: the rule firings behind each route, the cognitive map's all-pairs distances,
and images of a plan (the rooms label image) so pictures and exports need only the KB."""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 2
TITLE = "firings, distances, images"


def upgrade(conn: sa.Connection) -> None:
    md = sa.MetaData()
    # Reflect only what the new tables refer to.
    sa.Table("plans", md, autoload_with=conn)
    sa.Table("routes", md, autoload_with=conn)
    def plan_fk(pk: bool = False) -> sa.Column:
        return sa.Column("plan_id", sa.Integer, sa.ForeignKey("plans.id", ondelete="CASCADE"),
                         nullable=False, index=not pk, primary_key=pk)

    new = [
        sa.Table("firings", md, sa.Column("id", sa.Integer, primary_key=True), plan_fk(),
                 sa.Column("route_id", sa.Integer,
                           sa.ForeignKey("routes.id", ondelete="CASCADE"), index=True),
                 sa.Column("seq", sa.Integer, nullable=False),
                 sa.Column("rule", sa.Text, nullable=False),
                 sa.Column("source", sa.Text),
                 sa.Column("matched", sa.Text, nullable=False, server_default="[]"),
                 sa.Column("asserted", sa.Text, nullable=False, server_default="[]"),
                 sa.Column("retracted", sa.Text, nullable=False, server_default="[]"),
                 sa.Column("note", sa.Text, nullable=False, server_default="")),
        sa.Table("distances", md, plan_fk(pk=True),
                 sa.Column("a", sa.Text, primary_key=True),
                 sa.Column("b", sa.Text, primary_key=True),
                 sa.Column("rules_hash", sa.Text, primary_key=True),
                 sa.Column("profile", sa.Text, primary_key=True, server_default=""),
                 sa.Column("length_m", sa.Float, nullable=False)),
        sa.Table("images", md, plan_fk(pk=True),
                 sa.Column("kind", sa.Text, primary_key=True),
                 sa.Column("media_type", sa.Text, nullable=False),
                 sa.Column("width", sa.Integer, nullable=False),
                 sa.Column("height", sa.Integer, nullable=False),
                 sa.Column("data", sa.LargeBinary, nullable=False)),
    ]
    for t in new:
        t.create(conn)
