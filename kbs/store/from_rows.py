"""From table rows back to the plan's facts and the engine's answers: pure functions.

The inverse of :mod:`kbs.store.to_rows`. A row is anything with the columns as attributes
(a ``sqlite3`` row of :func:`kbs.store.database.row_factory` or a SQLAlchemy ``Row``).
JSON text that does not decode raises ``ValueError`` (the reading methods turn it into
"the knowledge base holds damaged data"). Standard library only.
"""

from __future__ import annotations

import json
from typing import Any

import cognitive_map as pm
from kbs.answer import Candidate, Firing, RouteAnswer, Step, TargetDoor
from kbs.store.columns import points_of
from kbs.store.labels_png import decode_labels_and_obstacles_png
from kbs.store.values import PlanInfo


def plan_info(r: Any) -> PlanInfo:
    """A ``plans`` row as a :class:`PlanInfo`."""
    return PlanInfo(id=r.id, name=r.name, level=r.level, source=r.source,
                    image_path=r.image_path, shape=(r.rows, r.cols),
                    scale=pm.Scale(r.m_per_px, r.height_px, (r.origin_x, r.origin_y)),
                    robot_radius_m=r.robot_radius_m, rules_hash=r.rules_hash,
                    built_at=r.built_at, build_seconds=r.build_seconds,
                    profile=r.profile or "", building=r.building,
                    elevation_m=r.elevation_m)


def space(r: Any) -> pm.Space:
    """A ``spaces`` row as a :class:`cognitive_map.Space`."""
    return pm.Space(r.key, r.kind, r.name, r.label, (r.label_col, r.label_row), r.area_m2,
                    points_of(r.polygon_px), tuple(json.loads(r.aliases)), r.node)


def door(r: Any) -> pm.Door:
    """A ``doors`` row as a :class:`cognitive_map.Door`."""
    return pm.Door(r.key, (r.col, r.row), (r.x, r.y), r.width_m, (r.space_a, r.space_b),
                   r.node, r.edge, r.offset_m, r.side, r.name, frozenset(json.loads(r.tags)))


def node(r: Any) -> pm.Node:
    """A ``nodes`` row as a :class:`cognitive_map.Node`."""
    return pm.Node(r.key, r.kind, (r.col, r.row), (r.x, r.y), r.clearance_m, r.name, r.space)


def edge(r: Any) -> pm.Edge:
    """An ``edges`` row as a :class:`cognitive_map.Edge`."""
    return pm.Edge(r.key, r.u, r.v, r.length_m, r.min_clearance_m, points_of(r.polyline_px),
                   r.kind, r.corridor, frozenset(json.loads(r.tags)))


def corridor(r: Any) -> pm.Corridor:
    """A ``corridors`` row as a :class:`cognitive_map.Corridor`."""
    return pm.Corridor(r.key, tuple(json.loads(r.edges)), r.length_m, r.width_m, r.space)


def turning(r: Any) -> pm.Turning:
    """A ``turnings`` row as a :class:`cognitive_map.Turning`."""
    return pm.Turning(r.node, r.angle_deg, (r.from_node, r.to_node))


def junction(r: Any) -> pm.Junction:
    """A ``junctions`` row as a :class:`cognitive_map.Junction`."""
    return pm.Junction(r.node, r.degree)


def entrance(r: Any) -> pm.Entrance:
    """An ``entrances`` row as a :class:`cognitive_map.Entrance`."""
    return pm.Entrance(r.key, r.name, (r.col, r.row), r.node,
                       frozenset(json.loads(r.tags or "[]")), r.link)


def plan_model(info: PlanInfo, tables: dict[str, list],
               labels_png: bytes | None = None) -> pm.PlanModel:
    """The :class:`cognitive_map.PlanModel` of a plan from its rows by table (``nodes``,
    ``edges``, ``doors``, ``spaces``, ``corridors``, ``turnings``, ``junctions``,
    ``entrances``, each in id order) and its label image as PNG bytes (decoded, which needs
    numpy; None: the model has no labels)."""
    def keyed(table: str, fact) -> dict:
        return {r.key: fact(r) for r in tables[table]}

    labels, obstacles = (decode_labels_and_obstacles_png(bytes(labels_png))
                         if labels_png is not None else (None, None))
    return pm.PlanModel(
        name=info.name, source=info.source or "", shape=info.shape, scale=info.scale,
        robot_radius_m=info.robot_radius_m, nodes=keyed("nodes", node),
        edges=keyed("edges", edge), doors=keyed("doors", door),
        spaces=keyed("spaces", space), corridors=keyed("corridors", corridor),
        turnings=keyed("turnings", turning), junctions=keyed("junctions", junction),
        entrances=keyed("entrances", entrance),
        labels=labels, level=info.level, elevation_m=info.elevation_m, obstacles=obstacles)


def step(r: Any) -> Step:
    """A ``steps`` row as a :class:`kbs.answer.Step`."""
    return Step(r.text, r.direction, r.angle_deg, r.distance_m, r.node, r.level, r.kind or "",
                r.door)


def candidate(r: Any) -> Candidate:
    """A ``candidates`` row as a :class:`kbs.answer.Candidate`."""
    return Candidate(tuple(json.loads(r.nodes)), r.length_m, r.turns, bool(r.eligible),
                     bool(r.chosen), r.reason)


def firing(r: Any) -> Firing:
    """A ``firings`` row as a :class:`kbs.answer.Firing`."""
    return Firing(r.seq, r.rule, r.source, tuple(json.loads(r.matched)),
                  tuple(json.loads(r.asserted)), tuple(json.loads(r.retracted)), r.note)


def route_answer(plan_name: str, row: Any, steps: tuple[Step, ...],
                 candidates: tuple[Candidate, ...],
                 firings: tuple[Firing, ...] = ()) -> RouteAnswer:
    """A ``routes`` row with its steps, candidates and firings as a :class:`RouteAnswer`."""
    door_ = TargetDoor(row.door_side, row.door_ordinal, row.door_key, row.door_of) \
        if row.door_side is not None else None
    return RouteAnswer(plan=plan_name, origin=row.origin, target=row.target,
                       nodes=tuple(json.loads(row.nodes)),
                       waypoints_px=points_of(row.waypoints_px),
                       waypoints_m=points_of(row.waypoints_m), length_m=row.length_m,
                       turns=row.turns, steps=steps, target_door=door_, candidates=candidates,
                       rules_hash=row.rules_hash, firings=firings,
                       waypoint_levels=tuple(json.loads(row.waypoint_levels or "[]")))
