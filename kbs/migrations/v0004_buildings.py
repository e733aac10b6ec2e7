"""Version 4: buildings. A plan may be one level of a building (``plans.building``,
``plans.elevation_m``); places keep their tags and the lift or stairs they belong to
(``entrances.tags``, ``entrances.link``); a route's steps say their level and kind
(``steps.level``, ``steps.kind``) and a route between levels the level of each waypoint
(``routes.waypoint_levels``)."""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 4
TITLE = "buildings: plan levels, place tags and links, step levels and kinds"


def upgrade(conn: sa.Connection) -> None:
    # ADD COLUMN keeps every row: older plans are no level of a building, older places have
    # no tags, older steps no level or kind ('' is read as the kind their direction implies).
    for sql in ("ALTER TABLE plans ADD COLUMN building TEXT",
                "ALTER TABLE plans ADD COLUMN elevation_m FLOAT",
                "ALTER TABLE entrances ADD COLUMN tags TEXT NOT NULL DEFAULT '[]'",
                "ALTER TABLE entrances ADD COLUMN link TEXT",
                "ALTER TABLE steps ADD COLUMN level TEXT",
                "ALTER TABLE steps ADD COLUMN kind TEXT NOT NULL DEFAULT ''",
                "ALTER TABLE routes ADD COLUMN waypoint_levels TEXT NOT NULL DEFAULT '[]'"):
        conn.execute(sa.text(sql))
    conn.execute(sa.text("CREATE INDEX ix_plans_building ON plans (building)"))
