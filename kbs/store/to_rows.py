"""From the plan's facts and the engine's answers to table rows: pure functions.

Each function returns plain dicts keyed by the columns of :mod:`kbs.models` (without
``plan_id``, which the writer adds); nothing here touches a database. Units as in the
models: pixels ``col``/``row`` (origin top-left), metres ``x``/``y`` (y up), lengths in
metres, angles in degrees (positive right); lists as JSON text (:mod:`kbs.store.columns`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from typing import Any

import cognitive_map as pm
from kbs.answer import RouteAnswer
from kbs.names import normalize
from kbs.store.columns import json_text, point_list
from kbs.store.columns import id_norm, sqlite_text, utc_now
from kbs.store.labels_png import encode_labels_png, png_size


def plan_rows(*, model: pm.PlanModel, answers: Iterable[RouteAnswer] = (),
              distances: Any = None, rules_hash: str = "", profile: str | None = None,
              image_path: str | None = None, labels_png: bytes | None = None,
              level: str | None = None, build_seconds: float | None = None,
              building: str | None = None):
    """Everything one plan writes, prepared before a transaction opens: ``(plan row, rows
    by table, distance rows, label image row or None, answers as a list)``. The plan row's
    ``built_at`` is the time of this call. ``ValueError`` for an answer of another plan."""
    answers = list(answers)
    for a in answers:
        if a.plan != model.name:
            raise ValueError(f"answer for plan {a.plan!r} saved with plan {model.name!r}")
    rows = model_rows(model)
    rows["name_sources"] = name_source_rows(model)
    dist_rows = list(distance_rows(distances, rules_hash, profile))
    image = None
    if labels_png is None and getattr(model, "labels", None) is not None:
        labels_png = encode_labels_png(model.labels, getattr(model, "obstacles", None))
    if labels_png is not None:
        w, h = png_size(labels_png)
        image = dict(kind="labels", media_type="image/png", width=w, height=h,
                     data=labels_png)
    level = level if level is not None else getattr(model, "level", None)
    elevation = getattr(model, "elevation_m", None)
    plan_row = dict(name=model.name, level=level, source=sqlite_text(model.source),
                    building=building, elevation_m=elevation,
                    image_path=sqlite_text(image_path or model.source),
                    rows=int(model.shape[0]), cols=int(model.shape[1]),
                    m_per_px=float(model.scale.m_per_px),
                    origin_x=float(model.scale.origin_m[0]),
                    origin_y=float(model.scale.origin_m[1]),
                    height_px=int(model.scale.height_px),
                    robot_radius_m=float(model.robot_radius_m),
                    rules_hash=rules_hash or None, built_at=utc_now(),
                    build_seconds=build_seconds, profile=profile or "")
    return plan_row, rows, dist_rows, image, answers


def model_rows(model: pm.PlanModel) -> dict[str, list[dict]]:
    """Rows (without plan_id) for every table a PlanModel fills, including the names."""
    rows: dict[str, list[dict]] = {k: [] for k in (
        "spaces", "doors", "nodes", "edges", "corridors", "turnings", "junctions",
        "entrances", "place_names")}
    for k, n in model.nodes.items():
        rows["nodes"].append(dict(key=k, kind=n.kind, col=float(n.px[0]), row=float(n.px[1]),
                                  x=float(n.m[0]), y=float(n.m[1]),
                                  clearance_m=float(n.clearance_m), name=n.name,
                                  space=n.space))
    for k, e in model.edges.items():
        rows["edges"].append(dict(key=k, u=e.u, v=e.v, length_m=float(e.length_m),
                                  min_clearance_m=float(e.min_clearance_m),
                                  polyline_px=json_text(point_list(e.polyline_px)),
                                  kind=e.kind, corridor=e.corridor, tags=json_text(sorted(e.tags))))
    for k, d in model.doors.items():
        rows["doors"].append(dict(key=k, name=d.name, col=float(d.centre_px[0]),
                                  row=float(d.centre_px[1]), x=float(d.centre_m[0]),
                                  y=float(d.centre_m[1]), width_m=float(d.width_m),
                                  space_a=d.spaces[0], space_b=d.spaces[1], node=d.node,
                                  edge=d.edge, offset_m=None if d.offset_m is None
                                  else float(d.offset_m), side=d.side,
                                  tags=json_text(sorted(d.tags))))
    for k, s in model.spaces.items():
        rows["spaces"].append(dict(key=k, kind=s.kind, name=s.name, label=int(s.label),
                                   label_col=float(s.label_px[0]),
                                   label_row=float(s.label_px[1]),
                                   area_m2=float(s.area_m2),
                                   polygon_px=json_text(point_list(s.polygon_px)),
                                   aliases=json_text(list(s.aliases)), node=s.node))
    for k, c in model.corridors.items():
        rows["corridors"].append(dict(key=k, edges=json_text(list(c.edges)),
                                      length_m=float(c.length_m), width_m=float(c.width_m),
                                      space=c.space))
    for k, t in model.turnings.items():
        rows["turnings"].append(dict(key=k, node=t.node, angle_deg=float(t.angle_deg),
                                     from_node=t.between[0], to_node=t.between[1]))
    for k, jn in model.junctions.items():
        rows["junctions"].append(dict(key=k, node=jn.node, degree=int(jn.degree)))
    for k, e in model.entrances.items():
        rows["entrances"].append(dict(key=k, name=e.name, col=float(e.px[0]),
                                      row=float(e.px[1]), node=e.node,
                                      tags=json_text(sorted(e.tags)), link=e.link))
    rows["place_names"] = name_rows(model)
    return rows


def name_rows(model: pm.PlanModel) -> list[dict]:
    """Every name a place answers to: names, aliases, ids; entrances also 'entrance'."""
    out: list[dict] = []
    seen: set[tuple] = set()

    def add(name: str | None, how: str, kind: str, key: str, node: str | None,
            display: str | None = None) -> None:
        display = display or name
        if not name:
            return
        # Ids match as written (case aside): "NR3" must not become "3" like "Nr. 3" does.
        norm = id_norm(name) if how == "id" else normalize(name)
        if not norm or (norm, kind, key) in seen:
            return
        seen.add((norm, kind, key))
        out.append(dict(norm=norm, name=str(name), display=str(display), how=how, kind=kind,
                        key=key, node=node))

    for k, s in sorted(model.spaces.items()):
        node = s.node
        if node is None and s.kind == "room":  # a room reached through its door node
            node = next((d.node for d in model.doors.values() if k in d.spaces and d.node),
                        None)
        add(s.name, "name", s.kind, k, node)
        for a in s.aliases:
            add(a, "alias", s.kind, k, node, s.name)
        for ns in s.names[1:]:  # names from other sources answer too ("#L2-10" of a suite)
            add(ns.name, "alias", s.kind, k, node, s.name)
        add(k, "id", s.kind, k, node, s.name)
    for k, e in sorted(model.entrances.items()):
        add(e.name, "name", "entrance", k, e.node)
        add("entrance", "alias", "entrance", k, e.node, e.name)
        add(k, "id", "entrance", k, e.node, e.name)
    for k, d in sorted(model.doors.items()):
        add(d.name, "name", "door", k, d.node)
        add(k, "id", "door", k, d.node, d.name or f"door {k}")
    named_kinds = {"room", "door", "entrance", "lift"}  # a lift is named by its landing
    for k, n in sorted(model.nodes.items()):
        if n.name and n.kind not in named_kinds:
            add(n.name, "name", "node", k, k)
        add(k, "id", "node", k, k, n.name or f"node {k}")
    return out


def name_source_rows(model: pm.PlanModel) -> list[dict]:
    """Rows of ``name_sources``: each space's, door's and entrance's names with their
    sources (a space that does not say: ``unknown``)."""
    out: list[dict] = []
    for k, s in sorted(model.spaces.items()):
        names = s.names or (pm.NameSource(s.name, "unknown"),)
        for i, ns in enumerate(names):
            out.append(dict(kind=s.kind, key=k, seq=i, name=ns.name, source=ns.source,
                            confidence=ns.confidence))
    for kind, items in (("door", model.doors), ("entrance", model.entrances)):
        for k, x in sorted(items.items()):
            for i, ns in enumerate(getattr(x, "names", ())):
                out.append(dict(kind=kind, key=k, seq=i, name=ns.name, source=ns.source,
                                confidence=ns.confidence))
    return out


def distance_rows(distances: Any, rules_hash: str, profile: str | None) -> Iterator[dict]:
    """Rows of ``distances`` (walking metres between node keys) from a mapping ``{(a, b):
    metres}``, a pair ``(names, matrix)`` or an iterable of ``(a, b, metres)``; a node to
    itself and unreachable pairs (inf, NaN) are not stored."""
    if distances is None:
        return
    prof = profile or ""
    if isinstance(distances, Mapping):
        items = ((a, b, v) for (a, b), v in distances.items())
    elif isinstance(distances, tuple) and len(distances) == 2 and not isinstance(
            distances[0], str) and hasattr(distances[1], "__len__") and \
            len(distances[0]) == len(distances[1]):
        names, matrix = distances
        items = ((a, b, matrix[i][j]) for i, a in enumerate(names)
                 for j, b in enumerate(names))
    else:
        items = iter(distances)
    for a, b, v in items:
        v = float(v)
        if a != b and v == v and v != float("inf"):  # unreachable pairs are not stored
            yield dict(a=str(a), b=str(b), rules_hash=rules_hash, profile=prof, length_m=v)


def route_row(answer: RouteAnswer, profile: str | None, computed_at: str) -> dict:
    """The ``routes`` row of an answer (its door, when the target has one, flattened)."""
    a, td = answer, answer.target_door
    return dict(
        origin=a.origin, target=a.target, rules_hash=a.rules_hash,
        profile=profile or "", nodes=json_text(list(a.nodes)),
        waypoints_px=json_text(point_list(a.waypoints_px)),
        waypoints_m=json_text(point_list(a.waypoints_m)),
        length_m=float(a.length_m), turns=int(a.turns),
        door_side=td.side if td else None, door_ordinal=td.ordinal if td else None,
        door_key=td.door if td else None, door_of=td.of if td else None,
        computed_at=computed_at, waypoint_levels=json_text(list(a.waypoint_levels)))


def route_detail_rows(answer: RouteAnswer) -> dict[str, list[dict]]:
    """The rows of an answer's ``steps``, ``candidates`` and ``firings`` (without
    ``plan_id`` and ``route_id``), each in its order (``seq``)."""
    a = answer
    steps = [dict(seq=i, text=s.text, direction=s.direction, angle_deg=float(s.angle_deg),
                  distance_m=float(s.distance_m), node=s.node, level=s.level,
                  kind=s.kind or "", door=s.door) for i, s in enumerate(a.steps)]
    cands = [dict(seq=i, nodes=json_text(list(c.nodes)), length_m=float(c.length_m),
                  turns=int(c.turns), eligible=bool(c.eligible), chosen=bool(c.chosen),
                  reason=c.reason) for i, c in enumerate(a.candidates)]
    fires = [dict(seq=int(f.order), rule=f.rule, source=f.source,
                  matched=json_text(list(f.matched)), asserted=json_text(list(f.asserted)),
                  retracted=json_text(list(f.retracted)),
                  note=f.note or "") for f in a.firings]
    return {"steps": steps, "candidates": cands, "firings": fires}
