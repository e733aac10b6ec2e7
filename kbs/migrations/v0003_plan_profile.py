"""Version 3: the walking profile a build derived its routes and distances with
(``plans.profile``), so readers know which stored distances are the plan's own."""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 3
TITLE = "plans.profile"


def upgrade(conn: sa.Connection) -> None:
    # ADD COLUMN keeps every row; older plans get '' (the rule base's default profile then).
    conn.execute(sa.text("ALTER TABLE plans ADD COLUMN profile TEXT NOT NULL DEFAULT ''"))
