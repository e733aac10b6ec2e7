"""Version 5: where each name of a place came from (``name_sources``): an annotation file,
a map or Open-RMF YAML, the plan's own printed text (OCR, with its confidence), or
generated for a place nobody named. ``cogmap places`` shows them.

It only adds its own table, referring to ``plans`` alone, so it applies on top of whatever
version 4 adds (written while version 4 was being made elsewhere): to chain it after
another migration, only its position in ``kbs.migrations.MODULES`` matters.
"""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 5
TITLE = "name_sources"


def upgrade(conn: sa.Connection) -> None:
    md = sa.MetaData()
    sa.Table("plans", md, autoload_with=conn)  # what the new table refers to
    t = sa.Table(
        "name_sources", md,
        sa.Column("id", sa.Integer, primary_key=True),
        sa.Column("plan_id", sa.Integer, sa.ForeignKey("plans.id", ondelete="CASCADE"),
                  nullable=False, index=True),
        sa.Column("kind", sa.Text, nullable=False),
        sa.Column("key", sa.Text, nullable=False),
        sa.Column("seq", sa.Integer, nullable=False),
        sa.Column("name", sa.Text, nullable=False),
        sa.Column("source", sa.Text, nullable=False),
        sa.Column("confidence", sa.Float),
    )
    t.create(conn)
