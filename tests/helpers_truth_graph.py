"""A PlanModel built from the generator's ground truth (``perception.synth``), not from the
image: corridor centre lines, their crossings, door projections, entrances and rooms become
nodes and edges, exactly as docs/ground-truth.md describes them. Lets the engine be tested
on exact graphs before and independently of perception.

Node ids: ``R<k>`` room centres (label points), ``E<k>`` entrances, ``N<k>`` centre-line
points (vertices, junctions, door projections). Pixels ``(col, row)``.
"""

from __future__ import annotations

import math

from cognitive_map import Corridor, Door, Edge, Entrance, Node, PlanModel, Scale, Space


def optimal(route: dict, tolerance: float = 1.3) -> dict:
    """The truth's route the engine's walker profile prefers: the fewest turns among the
    alternatives within ``tolerance`` x the shortest (rules/routing.toml's choice)."""
    alts = route.get("alternatives") or [route]
    shortest = min(a["length_m"] for a in alts)
    ok = [a for a in alts if a["length_m"] <= tolerance * shortest + 1e-6]
    return min(ok, key=lambda a: (a["turns"], a["length_m"]))


def _key(p) -> tuple[float, float]:
    return (round(float(p[0]), 2), round(float(p[1]), 2))


def _project(p, pts) -> tuple[float, float] | None:
    """(arc position px, distance px) of p's projection on polyline pts."""
    best = None
    at = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        dx, dy = b[0] - a[0], b[1] - a[1]
        L = math.hypot(dx, dy)
        t = 0.0 if L == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L / L))
        q = (a[0] + t * dx, a[1] + t * dy)
        d = math.dist(p, q)
        if best is None or d < best[1]:
            best = (at + t * L, d)
        at += L
    return best


def model_from_truth(truth: dict, name: str = "synth") -> PlanModel:
    """The exact centre-line graph of a generated plan as a :class:`PlanModel`."""
    mpp = float(truth["m_per_px"])
    h, w = truth["shape"]
    scale = Scale(m_per_px=mpp, height_px=int(h), origin_m=tuple(truth.get("origin_m", (0, 0))))
    nodes: dict[str, Node] = {}
    by_key: dict[tuple, str] = {}
    kinds: dict[tuple, str] = {}
    names: dict[tuple, str] = {}
    for j in truth["junctions"]:
        kinds[_key(j["px"])] = "junction"
    for t in truth["turnings"]:
        kinds[_key(t["px"])] = "turning"
    for d in truth["doors"]:
        kinds[_key(d["projection_px"])] = "door"
    entrance_keys = {}
    for e in truth["entrances"]:
        entrance_keys[_key(e["px"])] = e
    corridors = truth["corridors"]
    half_width = {c["id"]: c["width_m"] / 2 for c in corridors}

    def node_at(p) -> str:
        k = _key(p)
        if k not in by_key:
            if k in entrance_keys:
                e = entrance_keys[k]
                nid, kind, nm = e["id"], "entrance", e["name"]
            else:
                nid, kind, nm = f"N{len(by_key) + 1}", kinds.get(k, "waypoint"), names.get(k)
            by_key[k] = nid
            nodes[nid] = Node(nid, kind, (float(p[0]), float(p[1])), scale.to_m(p), 1.0,
                              name=nm)
        return by_key[k]

    # every special point lies on some corridor's centre line
    specials = [j["px"] for j in truth["junctions"]] + [t["px"] for t in truth["turnings"]]
    specials += [e["px"] for e in truth["entrances"]]
    specials += [c["centerline_px"][0] for c in corridors] + [c["centerline_px"][-1] for c in corridors]
    edges: dict[str, Edge] = {}
    cor_edges: dict[str, list[str]] = {}
    for c in corridors:
        pts = [tuple(p) for p in c["centerline_px"]]
        on = [(0.0, pts[0])]
        at = 0.0
        for a, b in zip(pts[:-1], pts[1:]):
            at += math.dist(a, b)
            on.append((at, b))
        cand = specials + [d["projection_px"] for d in truth["doors"] if d["corridor"] == c["id"]]
        for p in cand:
            pr = _project(p, pts)
            if pr is not None and pr[1] < 0.5:
                on.append((pr[0], tuple(p)))
        on.sort(key=lambda t: t[0])
        ids = []
        for _, p in on:
            nid = node_at(p)
            if not ids or ids[-1] != nid:
                ids.append(nid)
        for a, b in zip(ids[:-1], ids[1:]):
            eid = f"E{len(edges) + 1}"
            pa, pb = nodes[a].px, nodes[b].px
            edges[eid] = Edge(eid, a, b, math.dist(pa, pb) * mpp, half_width[c["id"]], (pa, pb),
                              kind="corridor", corridor=c["id"],
                              tags=frozenset(c.get("tags", ())))
            cor_edges.setdefault(c["id"], []).append(eid)
    spaces: dict[str, Space] = {}
    doors: dict[str, Door] = {}
    for i, r in enumerate(truth["rooms"]):
        rid = r["id"]
        nodes[rid] = Node(rid, "room", tuple(r["label_px"]), scale.to_m(r["label_px"]), 1.0,
                          name=r["name"], space=rid)
        spaces[rid] = Space(rid, "room", r["name"], i + 2, tuple(r["label_px"]), r["area_m2"],
                            tuple(tuple(p) for p in r["polygon_px"]),
                            tuple(r.get("aliases", ())), node=rid)
    for d in truth["doors"]:
        dn = node_at(d["projection_px"])
        doors[d["id"]] = Door(d["id"], tuple(d["centre_px"]), scale.to_m(d["centre_px"]),
                              d["width_m"], tuple(d["spaces"]), node=dn, side=d["side"],
                              offset_m=d["offset_m"], name=d["id"],
                              tags=frozenset(d.get("tags", ())))
        room = d["room"]
        poly = (nodes[dn].px, tuple(d["centre_px"]), nodes[room].px)
        length = (math.dist(poly[0], poly[1]) + math.dist(poly[1], poly[2])) * mpp
        eid = f"E{len(edges) + 1}"
        edges[eid] = Edge(eid, dn, room, length, d["width_m"] / 2, poly, kind="doorway",
                          tags=frozenset(d.get("tags", ())))
    for c in corridors:
        spaces[c["id"]] = Space(c["id"], "corridor", c["name"], len(spaces) + 2,
                                tuple(c["centerline_px"][0]), c["length_m"] * c["width_m"],
                                tuple(tuple(p) for p in c.get("space_polygon_px", ())))
    cors = {c["id"]: Corridor(c["id"], tuple(cor_edges.get(c["id"], ())), c["length_m"],
                              c["width_m"], space=c["id"]) for c in corridors}
    ents = {e["id"]: Entrance(e["id"], e["name"], tuple(e["px"]), node=by_key[_key(e["px"])])
            for e in truth["entrances"]}
    return PlanModel(name=name, source="<truth>", shape=(int(h), int(w)), scale=scale,
                     robot_radius_m=0.25, nodes=nodes, edges=edges, doors=doors, spaces=spaces,
                     corridors=cors, entrances=ents)


def room_node(model: PlanModel, room_name: str) -> str:
    """The node id of the room called ``room_name``."""
    for n in model.nodes.values():
        if n.kind == "room" and n.name == room_name:
            return n.id
    raise KeyError(room_name)


def entrance_node(model: PlanModel, name: str = "entrance") -> str:
    for n in model.nodes.values():
        if n.kind == "entrance" and n.name == name:
            return n.id
    raise KeyError(name)


def truth_and_perceived(plan, name: str):
    """``(how, PlanModel)`` for a generated ``plan``: its truth's exact graph, then the plan
    perceived from its image (named ``name``), so a test asks both the same question."""
    from perception.pipeline import perceive_array

    tr = plan.truth
    yield "truth graph", model_from_truth(tr)
    yield "perceived", perceive_array(plan.image, tr["m_per_px"], plan.annotations, name=name)
