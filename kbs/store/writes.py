"""The knowledge base's writes: SQLAlchemy Core on the models' tables (:mod:`kbs.models`).

Each function runs inside the one write transaction its caller opened
(:meth:`kbs.store.Store._write`) on rows prepared beforehand (:mod:`kbs.store.to_rows`),
so the write lock is held only while rows are inserted and a failure leaves the knowledge
base as it was. SQLAlchemy and the models are imported when a function runs, never by
reading.
"""

from __future__ import annotations

from kbs.answer import RouteAnswer
from kbs.errors import UserError
from kbs.store import to_rows
from kbs.store.columns import utc_now
from kbs.store.values import PlanInfo, plan_name

#: The tables whose rows hang off one route (``route_id``).
ROUTE_TABLES = ("firings", "steps", "candidates")


def plan_id(conn, plan: str | PlanInfo) -> int:
    """The plan's id inside a SQLAlchemy write transaction; :class:`UserError` when none."""
    import sqlalchemy as sa

    from kbs.models import T
    name = plan_name(plan)
    pid = conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)).scalar()
    if pid is None:
        raise UserError(f"no plan called {name!r} in the knowledge base")
    return pid


def find_plan_id(conn, name: str) -> int | None:
    """The id of the plan called ``name``, or None."""
    import sqlalchemy as sa

    from kbs.models import T
    return conn.execute(sa.select(T["plans"].c.id).where(T["plans"].c.name == name)).scalar()


def plan_info(conn, pid: int) -> PlanInfo:
    """The plan ``pid`` as written so far in this transaction."""
    import sqlalchemy as sa

    from kbs.models import T
    from kbs.store.from_rows import plan_info as info
    return info(conn.execute(sa.select(T["plans"]).where(T["plans"].c.id == pid)).one())


def delete_plan_rows(conn, pid: int) -> None:
    """Remove plan ``pid`` and every row derived from it."""
    from kbs.models import CHILD_TABLES, T
    for name in CHILD_TABLES:
        conn.execute(T[name].delete().where(T[name].c.plan_id == pid))
    conn.execute(T["plans"].delete().where(T["plans"].c.id == pid))


def insert_plan(conn, where: str, plan_row: dict, rows: dict, dist_rows: list,
                image: dict | None, replace: bool = True) -> int:
    """Replace the plan called ``plan_row['name']`` by these rows; its new id.
    ``replace=False``: a plan of that name built from another file is kept and
    :class:`UserError` says what to do (the transaction then writes nothing); ``where``
    names the knowledge base in that message."""
    import sqlalchemy as sa

    from kbs.models import T
    old = conn.execute(sa.select(T["plans"].c.id, T["plans"].c.image_path).where(
        T["plans"].c.name == plan_row["name"])).first()
    if old is not None and not replace and old.image_path != plan_row["image_path"]:
        raise UserError(f"{where} already holds a plan called "
                        f"{plan_row['name']!r}, built from {old.image_path}; pass --replace "
                        "to replace it, or --name to store this one beside it")
    if old is not None:
        delete_plan_rows(conn, old.id)
    pid = conn.execute(T["plans"].insert().values(**plan_row)).inserted_primary_key[0]
    for table, trows in rows.items():
        if trows:
            conn.execute(T[table].insert(), [dict(r, plan_id=pid) for r in trows])
    if dist_rows:
        conn.execute(T["distances"].insert(), [dict(r, plan_id=pid) for r in dist_rows])
    if image:
        conn.execute(T["images"].insert().values(plan_id=pid, **image))
    return pid


def ensure_rule_set(conn, rules_hash: str, source: str | None) -> None:
    """Record rule set ``rules_hash`` (read from ``source``) unless it is known already."""
    import sqlalchemy as sa

    from kbs.models import T
    rs = T["rule_sets"]
    if conn.execute(sa.select(rs.c.hash).where(rs.c.hash == rules_hash)).first() is None:
        conn.execute(rs.insert().values(hash=rules_hash, source=source,
                                        first_used_at=utc_now()))


def insert_routes(conn, pid: int, answers: list[RouteAnswer], profile: str | None) -> None:
    """Insert ``answers`` as routes of plan ``pid`` under ``profile``, with their steps,
    candidates and firings (all stamped with one ``computed_at``)."""
    from kbs.models import T
    if not answers:
        return
    now = utc_now()
    r = T["routes"]
    route_rows = [dict(to_rows.route_row(a, profile, now), plan_id=pid) for a in answers]
    ids = [row[0] for row in conn.execute(
        r.insert().returning(r.c.id, sort_by_parameter_order=True), route_rows)]
    detail: dict[str, list[dict]] = {"steps": [], "candidates": [], "firings": []}
    for rid, a in zip(ids, answers):
        for name, rows in to_rows.route_detail_rows(a).items():
            detail[name].extend(dict(row, plan_id=pid, route_id=rid) for row in rows)
    for name, rows in detail.items():
        if rows:
            conn.execute(T[name].insert(), rows)


def delete_routes(conn, pid: int, answer: RouteAnswer, profile: str | None) -> None:
    """Remove plan ``pid``'s stored routes between ``answer``'s ends under its rule set
    and ``profile`` (what a new answer replaces)."""
    import sqlalchemy as sa

    from kbs.models import T
    r = T["routes"]
    ids = [i for (i,) in conn.execute(sa.select(r.c.id).where(
        r.c.plan_id == pid, r.c.origin == answer.origin, r.c.target == answer.target,
        r.c.rules_hash == answer.rules_hash, r.c.profile == (profile or "")))]
    if ids:
        for name in ROUTE_TABLES:
            conn.execute(T[name].delete().where(T[name].c.route_id.in_(ids)))
        conn.execute(r.delete().where(r.c.id.in_(ids)))


def drop_routes_between_levels(conn, building: str) -> None:
    """Routes between levels (their nodes are level-qualified ``L3/N5``) of a building
    whose levels changed: they would mix old and new graphs."""
    import sqlalchemy as sa

    pids = [r[0] for r in conn.execute(sa.text(
        "SELECT id FROM plans WHERE building = :b"), {"b": building})]
    for pid in pids:
        rids = [r[0] for r in conn.execute(sa.text(
            "SELECT id FROM routes WHERE plan_id = :p AND origin LIKE '%/%'"), {"p": pid})]
        for rid in rids:
            for t in ROUTE_TABLES:
                conn.execute(sa.text(f"DELETE FROM {t} WHERE route_id = :r"), {"r": rid})
            conn.execute(sa.text("DELETE FROM routes WHERE id = :r"), {"r": rid})


def replace_distances(conn, pid: int, rows: list[dict], rules_hash: str,
                      profile: str | None) -> None:
    """Replace plan ``pid``'s distances under ``rules_hash`` and ``profile`` by ``rows``."""
    from kbs.models import T
    d = T["distances"]
    conn.execute(d.delete().where(d.c.plan_id == pid, d.c.rules_hash == rules_hash,
                                  d.c.profile == (profile or "")))
    if rows:
        conn.execute(d.insert(), [dict(r, plan_id=pid) for r in rows])
