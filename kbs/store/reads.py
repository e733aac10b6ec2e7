"""The knowledge base's read queries: plain SQL with named parameters on a
:class:`~kbs.store.database.Reader`, one function a question the store answers.

Each function runs inside the read transaction its caller opened (a
:meth:`kbs.store.Store.snapshot` or one ``Store`` method), so several reads see one
version of the knowledge base. Rows become facts through :mod:`kbs.store.from_rows`.
Standard library only: ``cogmap ask`` reads through here without SQLAlchemy, OpenCV,
scipy or experta.
"""

from __future__ import annotations

from dataclasses import replace

import json
from typing import Any

import cognitive_map as pm
from kbs.answer import RouteAnswer
from kbs.errors import UserError
from kbs.store import from_rows
from kbs.store.database import Reader
from kbs.store.values import GraphNode, Place, PlanInfo, plan_name

#: The tables a plan's model is read from, in the order they are decoded.
MODEL_TABLES = ("nodes", "edges", "doors", "spaces", "corridors", "turnings", "junctions",
                "entrances")


def plan_id(q: Reader, plan: str | PlanInfo) -> int:
    """The id of the plan called ``plan``; :class:`UserError` when there is none."""
    name = plan_name(plan)
    pid = q.scalar("SELECT id FROM plans WHERE name = :name", name=name)
    if pid is None:
        raise UserError(f"no plan called {name!r} in the knowledge base; see "
                        "`cogmap ask --help` for --plan")
    return pid


def plans(q: Reader) -> list[PlanInfo]:
    """Every plan, by name."""
    return [from_rows.plan_info(r) for r in q.all("SELECT * FROM plans ORDER BY name")]


def buildings(q: Reader) -> list[str]:
    """The names of the buildings whose levels the knowledge base holds."""
    return [r[0] for r in q.all("SELECT DISTINCT building FROM plans WHERE building "
                                "IS NOT NULL ORDER BY building")]


def levels(q: Reader, building: str) -> list[PlanInfo]:
    """The plans of a building's levels, lowest first (by elevation, then name)."""
    return [from_rows.plan_info(r) for r in q.all(
        "SELECT * FROM plans WHERE building = :b ORDER BY COALESCE(elevation_m, 0), "
        "name", b=building)]


# -- routes ------------------------------------------------------------------------------

def route(q: Reader, name: str, origin: str, target: str, rules_hash: str,
          profile: str | None, firings: bool) -> RouteAnswer | None:
    """The stored route of plan ``name`` from node ``origin`` to node ``target`` under
    ``rules_hash`` and ``profile`` (None: the plan's own), or None."""
    row = q.first(
        "SELECT r.* FROM routes r JOIN plans p ON p.id = r.plan_id WHERE p.name = :name "
        "AND r.origin = :o AND r.target = :t AND r.rules_hash = :h "
        "AND r.profile = COALESCE(:pr, p.profile)",
        name=name, o=origin, t=target, h=rules_hash, pr=profile)
    if row is None:
        return None
    return route_answer(q, name, row, firings)


def routes(q: Reader, name: str, rules_hash: str | None,
           profile: str | None) -> list[RouteAnswer]:
    """Every stored route of plan ``name`` (of one rule set and one profile when given),
    by origin, target, rule set and profile, without their firings."""
    params: dict[str, Any] = {"pid": plan_id(q, name)}
    sql = "SELECT * FROM routes WHERE plan_id = :pid"
    if profile is not None:
        sql += " AND profile = :pr"
        params["pr"] = profile
    if rules_hash is not None:
        sql += " AND rules_hash = :h"
        params["h"] = rules_hash
    rows = q.all(sql + " ORDER BY origin, target, rules_hash, profile", **params)
    return [route_answer(q, name, row, False) for row in rows]


def route_answer(q: Reader, name: str, row: Any, with_firings: bool) -> RouteAnswer:
    """A ``routes`` row with its steps and candidates (and firings) read."""
    steps = tuple(from_rows.step(x) for x in q.all(
        "SELECT text, direction, angle_deg, distance_m, node, level, kind, door "
        "FROM steps WHERE route_id = :r ORDER BY seq", r=row.id))
    cands = tuple(from_rows.candidate(x) for x in q.all(
        "SELECT nodes, length_m, turns, eligible, chosen, reason FROM "
        "candidates WHERE route_id = :r ORDER BY seq", r=row.id))
    fires: tuple = ()
    if with_firings:
        fires = tuple(from_rows.firing(x) for x in q.all(
            "SELECT seq, rule, source, matched, asserted, retracted, note "
            "FROM firings WHERE route_id = :r ORDER BY seq", r=row.id))
    return from_rows.route_answer(name, row, steps, cands, fires)


def distances_from(q: Reader, name: str, a: str, rules_hash: str | None,
                   profile: str | None) -> dict[str, float]:
    """Stored walking distances in metres from node ``a`` of plan ``name`` (the plan's
    build rule set and profile unless given); empty when there is no such plan."""
    p = q.first("SELECT id, rules_hash, profile FROM plans WHERE name = :name", name=name)
    if p is None:
        return {}
    return {r.b: r.length_m for r in q.all(
        "SELECT b, length_m FROM distances WHERE plan_id = :pid AND a = :a AND "
        "rules_hash = :h AND profile = :pr", pid=p.id, a=a,
        h=rules_hash or p.rules_hash or "",
        pr=(p.profile if profile is None else profile) or "")}


# -- places ------------------------------------------------------------------------------

def positions(q: Reader, pid: int, rows: list) -> dict:
    """node key -> ((col, row), (x, y)) for the nodes of ``rows``."""
    nodes = sorted({r.node for r in rows if r.node})
    if not nodes:
        return {}
    params: dict[str, Any] = {"pid": pid}
    if len(nodes) > 400:  # many: read the plan's nodes rather than a huge IN list
        where = ""
    else:
        where = " AND key IN " + Reader.in_("k", nodes, params)
    return {r.key: ((r.col, r.row), (r.x, r.y)) for r in q.all(
        "SELECT key, col, row, x, y FROM nodes WHERE plan_id = :pid" + where, **params)}


def name_sources(q: Reader, pid: int) -> dict[tuple[str, str], list[pm.NameSource]]:
    """``{(kind, key): [NameSource, ...]}`` of plan ``pid``, each place's names in order."""
    out: dict[tuple[str, str], list[pm.NameSource]] = {}
    for r in q.all("SELECT kind, key, name, source, confidence FROM name_sources "
                   "WHERE plan_id = :pid ORDER BY kind, key, seq", pid=pid):
        out.setdefault((r.kind, r.key), []).append(
            pm.NameSource(r.name, r.source, r.confidence))
    return out


def entrances(q: Reader, pid: int) -> list[Place]:
    """The entrances of plan ``pid`` as places, in id order (at their node's position,
    else their own pixel)."""
    rows = q.all("SELECT * FROM entrances WHERE plan_id = :pid ORDER BY key", pid=pid)
    pos = positions(q, pid, rows)
    return [Place("entrance", r.key, r.name, r.node,
                  *pos.get(r.node, ((r.col, r.row), None)), "exact", r.name)
            for r in rows]


def link_places(q: Reader, pid: int) -> set[str]:
    """The keys of plan ``pid``'s places that are a lift's or stairs' landing."""
    return {r.key for r in q.all("SELECT key FROM entrances WHERE plan_id = :pid AND "
                                 "link IS NOT NULL", pid=pid)}


def place_tags(q: Reader, pid: int) -> dict[str, tuple[list[str], str | None]]:
    """``{place key: (tags, link)}`` of plan ``pid``'s places."""
    return {r.key: (json.loads(r.tags or "[]"), r.link) for r in q.all(
        "SELECT key, tags, link FROM entrances WHERE plan_id = :pid", pid=pid)}


# -- the graph and the spaces ------------------------------------------------------------

def graph(q: Reader, pid: int) -> tuple[list[GraphNode], list[tuple[str, str]]]:
    """All nodes and edges ``(u, v)`` of plan ``pid``'s graph."""
    nodes = [GraphNode(r.key, r.kind, (r.col, r.row), (r.x, r.y), r.space) for r in
             q.all("SELECT key, kind, col, row, x, y, space FROM nodes WHERE "
                   "plan_id = :pid", pid=pid)]
    edges = [(r.u, r.v) for r in q.all("SELECT u, v FROM edges WHERE plan_id = :pid",
                                       pid=pid)]
    return nodes, edges


def space(q: Reader, pid: int, key: str) -> pm.Space | None:
    """Space ``key`` of plan ``pid``, or None."""
    r = q.first("SELECT * FROM spaces WHERE plan_id = :pid AND key = :k", pid=pid, k=key)
    return None if r is None else from_rows.space(r)


def doors_of(q: Reader, pid: int, space_key: str) -> list[pm.Door]:
    """The doors of plan ``pid`` joining space ``space_key`` to another, by id."""
    rows = q.all("SELECT * FROM doors WHERE plan_id = :pid AND (space_a = :k OR "
                 "space_b = :k) ORDER BY key", pid=pid, k=space_key)
    return [from_rows.door(r) for r in rows]


def space_of_label(q: Reader, pid: int, label: int) -> str | None:
    """The id of plan ``pid``'s space whose label-image value is ``label``."""
    return q.scalar("SELECT key FROM spaces WHERE plan_id = :pid AND label = :l",
                    pid=pid, l=int(label))


def plan_model(q: Reader, name: str, labels: bool) -> pm.PlanModel:
    """The whole stored model of plan ``name`` (with its decoded label image when
    ``labels``); :class:`UserError` when there is no such plan."""
    prow = q.first("SELECT * FROM plans WHERE name = :name", name=name)
    if prow is None:
        raise UserError(f"no plan called {name!r} in the knowledge base")
    info = from_rows.plan_info(prow)
    tables = {t: q.all(f"SELECT * FROM {t} WHERE plan_id = :pid ORDER BY id", pid=info.id)
              for t in MODEL_TABLES}
    png = q.scalar("SELECT data FROM images WHERE plan_id = :pid AND kind = 'labels'",
                   pid=info.id) if labels else None
    model = from_rows.plan_model(info, tables, png)
    # each space's names with their sources (an OCR name's confidence decides whether it is
    # a landmark: directions.toml [landmarks] min_ocr_confidence); a space saved without
    # any (stored as its name from source "unknown") comes back without, as it was saved
    sources = name_sources(q, info.id)
    for k, sp in model.spaces.items():
        names = sources.get((sp.kind, k))
        if names and any(n.source != "unknown" for n in names):
            model.spaces[k] = replace(sp, names=tuple(names))
    return model


def labels_png(q: Reader, pid: int) -> bytes | None:
    """Plan ``pid``'s rooms label image as PNG bytes, or None."""
    data = q.scalar("SELECT data FROM images WHERE plan_id = :pid AND kind = 'labels'",
                    pid=pid)
    return None if data is None else bytes(data)


def counts(q: Reader, pid: int) -> dict[str, int]:
    """Rows per table for plan ``pid`` (rooms and corridors counted apart)."""
    out = {kind + "s": q.scalar("SELECT count(*) FROM spaces WHERE plan_id = :pid AND "
                                "kind = :k", pid=pid, k=kind)
           for kind in ("room", "corridor")}
    for table in ("doors", "nodes", "edges", "entrances", "routes", "steps", "firings",
                  "distances"):
        out[table] = q.scalar(f"SELECT count(*) FROM {table} WHERE plan_id = :pid", pid=pid)
    return out


def rule_sets(q: Reader) -> list[tuple[str, str | None, str]]:
    """``(hash, source, first_used_at)`` of every rule set, oldest first."""
    return [tuple(r) for r in q.all(
        "SELECT hash, source, first_used_at FROM rule_sets ORDER BY first_used_at")]
