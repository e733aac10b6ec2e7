"""Small hand-made PlanModels and RouteAnswers for the storage and question tests.

They exercise the knowledge base without perception or the engine: a straight corridor
(row 50, cols 0..) with an entrance at its west end and rooms alternately above (left when
walking east) and below (right), each behind a door node on the corridor. 0.1 m/px.
"""

from __future__ import annotations

import heapq

import numpy as np

from kbs.answer import Candidate, Firing, RouteAnswer, Step, TargetDoor
from cognitive_map import (Corridor, Door, Edge, Entrance, Junction, Node, PlanModel,
                              Scale, Space, Turning)

M_PER_PX = 0.1


def corridor_plan(names: list[str] | None = None, *, n_rooms: int = 6, name: str = "test",
                  aliases: dict[str, tuple[str, ...]] | None = None) -> PlanModel:
    """A corridor with ``len(names)`` rooms (default ``Room 1..n``); ids R1.., D1.., N*."""
    names = names or [f"Room {i}" for i in range(1, n_rooms + 1)]
    aliases = aliases or {}
    n = len(names)
    width = 20 * (n + 1) + 20
    shape = (101, width)
    scale = Scale(M_PER_PX, shape[0])
    nodes, edges, doors, spaces = {}, {}, {}, {}
    labels = np.zeros(shape, np.int32)
    labels[45:56, :] = 1
    spaces["C1"] = Space("C1", "corridor", "Main corridor", 1, (width / 2, 50),
                         width * 11 * M_PER_PX ** 2, ((0, 45), (width - 1, 45),
                                                      (width - 1, 55), (0, 55)))

    def node(key, kind, px, nm=None, space=None):
        nodes[key] = Node(key, kind, px, scale.to_m(px), 0.5, nm, space)

    def edge(key, u, v, kind="corridor"):
        a, b = nodes[u].px, nodes[v].px
        length = ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5 * M_PER_PX
        edges[key] = Edge(key, u, v, length, 0.5, (a, b), kind,
                          "K1" if kind == "corridor" else None)

    node("NE", "entrance", (0.0, 50.0), "Entrance", "C1")
    prev = "NE"
    corridor_edges = []
    for i, nm in enumerate(names, 1):
        col = 20.0 * i
        up = i % 2 == 1
        node(f"ND{i}", "door", (col, 50.0), None, "C1")
        ek = f"E{i}"
        edge(ek, prev, f"ND{i}")
        corridor_edges.append(ek)
        prev = f"ND{i}"
        row = 25.0 if up else 75.0
        node(f"NR{i}", "room", (col, row), nm, f"R{i}")
        edge(f"ER{i}", f"ND{i}", f"NR{i}", "doorway")
        if up:
            labels[10:45, int(col) - 8:int(col) + 8] = i + 1
        else:
            labels[56:91, int(col) - 8:int(col) + 8] = i + 1
        spaces[f"R{i}"] = Space(f"R{i}", "room", nm, i + 1, (col, row), 16 * 35 * 0.01,
                                ((col - 8, row - 17), (col + 8, row - 17), (col + 8, row + 17),
                                 (col - 8, row + 17)), aliases.get(nm, ()), f"NR{i}")
        doors[f"D{i}"] = Door(f"D{i}", (col, 44.0 if up else 56.0), scale.to_m((col, 44.0)),
                              0.9, ("C1", f"R{i}"), f"ND{i}", ek, 2.0,
                              "left" if up else "right")
    node("NX", "dead_end", (width - 10.0, 50.0), None, "C1")
    edge("EX", prev, "NX")
    corridor_edges.append("EX")
    length = sum(edges[e].length_m for e in corridor_edges)
    return PlanModel(
        name=name, source=f"/plans/{name}.png", shape=shape, scale=scale,
        robot_radius_m=0.25, nodes=nodes, edges=edges, doors=doors, spaces=spaces,
        corridors={"K1": Corridor("K1", tuple(corridor_edges), length, 1.1, "C1")},
        turnings={"T1": Turning("ND1", 0.0, ("NE", "ND2"))},
        junctions={"J1": Junction("ND1", 3)},
        entrances={"EN1": Entrance("EN1", "Entrance", (0.0, 50.0), "NE")},
        labels=labels)


def shortest(model: PlanModel, a: str, b: str) -> tuple[list[str], float]:
    """Dijkstra over the model's edges: (node path, metres)."""
    adj: dict[str, list[tuple[str, float]]] = {}
    for e in model.edges.values():
        adj.setdefault(e.u, []).append((e.v, e.length_m))
        adj.setdefault(e.v, []).append((e.u, e.length_m))
    dist, prev, heap = {a: 0.0}, {}, [(0.0, a)]
    while heap:
        d, u = heapq.heappop(heap)
        if u == b:
            break
        if d > dist[u]:
            continue
        for v, w in adj.get(u, ()):
            if d + w < dist.get(v, float("inf")):
                dist[v], prev[v] = d + w, u
                heapq.heappush(heap, (d + w, v))
    path = [b]
    while path[-1] != a:
        path.append(prev[path[-1]])
    return path[::-1], dist[b]


def fake_answer(model: PlanModel, origin: str, target: str, rules_hash: str = "h1",
                note: str = "") -> RouteAnswer:
    """A RouteAnswer along the shortest path, with one step per edge and firings."""
    path, length = shortest(model, origin, target)
    px = tuple(model.nodes[k].px for k in path)
    m = tuple(model.nodes[k].m for k in path)
    steps = [Step(f"Start at {origin}{note}", "start", 0.0, 0.0, origin)]
    for u, v in zip(path, path[1:]):
        d = ((model.nodes[u].m[0] - model.nodes[v].m[0]) ** 2 +
             (model.nodes[u].m[1] - model.nodes[v].m[1]) ** 2) ** 0.5
        steps.append(Step(f"go {d:.1f} m to {v}", "straight", 0.0, d, u))
    room = next((s for s in model.spaces.values() if s.node == target), None)
    door = next((d for d in model.doors.values() if room and room.id in d.spaces), None)
    td = TargetDoor(door.side, int(door.id[1:]) // 2 + 1, door.id, 3) if door else None
    cands = (Candidate(tuple(path), length, 0, True, True, "fewest turns (0)"),
             Candidate(tuple(path[:1] + path), length + 1.0, 2, True, False, "2 turns > 0"))
    fires = tuple(Firing(i, f"rule-{i}", f"rules/routing.toml:{i + 3}", (f"f-{i}",),
                         (f"g-{i}",), (), "") for i in range(1, 4))
    return RouteAnswer(model.name, origin, target, tuple(path), px, m, length, 0,
                       tuple(steps), td, cands, rules_hash, fires)


def all_answers(model: PlanModel, rules_hash: str = "h1") -> list[RouteAnswer]:
    """Entrance -> every room, as a build precomputes them."""
    return [fake_answer(model, e.node, s.node, rules_hash)
            for e in model.entrances.values() for s in model.rooms()]


def all_distances(model: PlanModel) -> dict[tuple[str, str], float]:
    places = [e.node for e in model.entrances.values()] + [s.node for s in model.rooms()]
    return {(a, b): shortest(model, a, b)[1] for a in places for b in places if a != b}
