"""The knowledge base's schema history: an ordered list of migrations and a ``schema_version`` table.

Every migration is a module ``vNNNN_<what>.py`` with ``VERSION``, ``TITLE`` and
``upgrade(conn)``; ``upgrade(conn)`` receives a SQLAlchemy ``Connection`` inside the
transaction that applies it and must only *add* to the schema of the version before it
(its tables are frozen copies, never imported from :mod:`kbs.models`, so history does not
change when the models do). :func:`upgrade` applies the missing ones in order, each
recorded in ``schema_version``; a knowledge base is never deleted to upgrade it.

Why not alembic: the same ordered-scripts idea, but importing alembic (and mako) on every
``cogmap ask`` would cost more than the whole answer. :data:`HEAD` is known without
importing SQLAlchemy (readers compare it with the stored version and go on when equal).
"""

from __future__ import annotations

from importlib import import_module

from kbs.errors import UserError

# Order matters: each entry is a module of this package named vNNNN_<what>, NNNN its
# version; versions increase along the tuple.
MODULES = ("v0001_initial", "v0002_firings_distances_images", "v0003_plan_profile",
           "v0004_buildings", "v0005_name_sources", "v0006_step_doors")
HEAD = int(MODULES[-1][1:5])


def migrations() -> tuple:
    """The migration modules, in order (imports SQLAlchemy)."""
    mods = tuple(import_module(f"{__name__}.{m}") for m in MODULES)
    versions = [m.VERSION for m in mods]
    assert versions == [int(m[1:5]) for m in MODULES] and versions == sorted(set(versions)), \
        "migrations must be numbered as their modules are named, increasing"
    return mods


def _version_table():
    import sqlalchemy as sa

    return sa.Table(
        "schema_version", sa.MetaData(),
        sa.Column("version", sa.Integer, primary_key=True),
        sa.Column("title", sa.Text, nullable=False),
        sa.Column("applied_at", sa.Text, nullable=False),
    )


def current_version(conn) -> int:
    """The schema version of the database behind SQLAlchemy ``conn``: 0 when empty.

    Raises :class:`UserError` for a database that holds tables but no ``schema_version``
    (not a cogmap knowledge base: it is left alone).
    """
    import sqlalchemy as sa

    names = set(sa.inspect(conn).get_table_names())
    if "schema_version" not in names:
        if names:
            raise UserError(f"this database is not a cogmap knowledge base (it has tables "
                            f"{', '.join(sorted(names)[:5])} but no schema_version); "
                            "pass another --db")
        return 0
    vt = _version_table()
    return int(conn.execute(sa.select(sa.func.max(vt.c.version))).scalar() or 0)


def too_new(have: int) -> UserError:
    return UserError(f"the knowledge base has schema version {have} but this cogmap knows "
                     f"only up to {HEAD}; upgrade cogmap (or pass another --db)")


def upgrade(conn, target: int = HEAD) -> list[int]:
    """Apply every migration not yet recorded, up to version ``target``, in order, on
    SQLAlchemy ``conn`` (the caller owns the transaction, so a failure leaves the old
    version). Returns the versions applied."""
    import datetime as _dt

    import sqlalchemy as sa

    have = current_version(conn)
    if have > HEAD:
        raise too_new(have)
    vt = _version_table()
    if have == 0:
        vt.create(conn, checkfirst=True)
    # by the versions recorded, not the highest: a migration merged in below one already
    # applied (version 4 arriving after 5) still runs
    done = set(conn.execute(sa.select(vt.c.version)).scalars()) if have else set()
    applied = []
    for m in migrations():
        if m.VERSION not in done and m.VERSION <= target:
            m.upgrade(conn)
            conn.execute(vt.insert().values(
                version=m.VERSION, title=m.TITLE,
                applied_at=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")))
            applied.append(m.VERSION)
    return applied
