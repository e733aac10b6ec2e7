"""Version 6: the door a step passes through (``steps.door``, issue 11): a step at a door on
the way from one space into another ("turn normal left through the door and go 2 m") keeps
the door's id, so an answer read back from the knowledge base says it as the rule engine's
does (``docs/json.md``, ``steps[].door``). Older steps have none (NULL)."""

from __future__ import annotations

import sqlalchemy as sa

VERSION = 6
TITLE = "steps: the door passed through"


def upgrade(conn: sa.Connection) -> None:
    # ADD COLUMN keeps every row; a step stored before passed no door through (NULL)
    conn.execute(sa.text("ALTER TABLE steps ADD COLUMN door TEXT"))
