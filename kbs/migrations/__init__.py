"""The knowledge base's schema history: an ordered list of migrations and a ``schema_version`` table.

Every migration is a module ``vNNNN_<what>.py`` with ``VERSION``, ``TITLE`` and
``upgrade(conn)``; ``upgrade(conn)`` receives a SQLAlchemy ``Connection`` inside the
transaction that applies it and must only *add* to the schema of the version before it
(its tables are frozen copies, never imported from ``kbs/store.py``, so history does not
change when the models do). :func:`upgrade` applies the missing ones in order, each
recorded in ``schema_version``; a knowledge base is never deleted to upgrade it.

Why not alembic: the same ordered-scripts idea, but importing alembic (and mako) on every
``cogmap ask`` would cost more than the whole answer; this module imports only SQLAlchemy.
"""

from __future__ import annotations

import datetime as _dt
from importlib import import_module

import sqlalchemy as sa

from kbs.errors import UserError

# Order matters: each entry is a module of this package.
_MODULES = ("v0001_initial", "v0002_firings_distances_images", "v0003_plan_profile")

MIGRATIONS = tuple(import_module(f"{__name__}.{m}") for m in _MODULES)
HEAD = MIGRATIONS[-1].VERSION
assert [m.VERSION for m in MIGRATIONS] == list(range(1, HEAD + 1)), "migrations must be 1..N"

version_table = sa.Table(
    "schema_version", sa.MetaData(),
    sa.Column("version", sa.Integer, primary_key=True),
    sa.Column("title", sa.Text, nullable=False),
    sa.Column("applied_at", sa.Text, nullable=False),
)


def current_version(conn: sa.Connection) -> int:
    """The schema version of the database behind ``conn``: 0 for an empty database.

    Raises :class:`UserError` for a database that holds tables but no ``schema_version``
    (not a cogmap knowledge base: it is left alone).
    """
    names = set(sa.inspect(conn).get_table_names())
    if "schema_version" not in names:
        if names:
            raise UserError(f"this database is not a cogmap knowledge base (it has tables "
                            f"{', '.join(sorted(names)[:5])} but no schema_version); "
                            "pass another --db")
        return 0
    return int(conn.execute(sa.select(sa.func.max(version_table.c.version))).scalar() or 0)


def upgrade(conn: sa.Connection, target: int = HEAD) -> list[int]:
    """Apply every migration above the current version up to ``target``, in order, on
    ``conn`` (the caller owns the transaction, so a failure leaves the old version).
    Returns the versions applied."""
    have = current_version(conn)
    if have > HEAD:
        raise UserError(f"the knowledge base has schema version {have} but this cogmap knows "
                        f"only up to {HEAD}; upgrade cogmap (or pass another --db)")
    if have == 0:
        version_table.create(conn, checkfirst=True)
    applied = []
    for m in MIGRATIONS:
        if have < m.VERSION <= target:
            m.upgrade(conn)
            conn.execute(version_table.insert().values(
                version=m.VERSION, title=m.TITLE,
                applied_at=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")))
            applied.append(m.VERSION)
    return applied
