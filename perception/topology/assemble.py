"""The built graph as :mod:`cognitive_map` records: nodes with their clearance and
space, edges with length and clearance (end-wall caps left out), junctions, turnings,
doors, and the corridor runs (:mod:`perception.topology.corridors`).
"""

from __future__ import annotations

import numpy as np

from cognitive_map import Door, Edge, Junction, Node, Turning
from perception.topology.builder import _Builder
from perception.topology.corridors import corridor_runs
from perception.topology.geometry import _cum, _sample_many, _stations
from perception.topology.records import Topology


def finish(b: _Builder, door_recs, room_node, ent_nodes, turning_info, corridor_labels,
            straight_deg, robot_radius_m) -> Topology:
    sc, s = b.scale, b.s
    top = Topology()
    h, w = b.labels.shape
    for nid, n in b.nodes.items():
        cl = max(0.0, (b.clearance_at(n["px"]) - 0.5) * s)
        space = n["space"]
        if space is None:  # the space the node lies in
            r = min(max(int(round(n["px"][1])), 0), h - 1)
            c = min(max(int(round(n["px"][0])), 0), w - 1)
            space = b.space_ids.get(int(b.labels[r, c]))
        top.nodes[nid] = Node(nid, n["kind"], n["px"], sc.to_m(n["px"]), cl, n["name"], space)
    # every edge's clearance sampled in one look-up; the corridor runs' widths reuse it
    eids = list(b.edges)
    cums = [_cum(b.edges[eid]["pts"]) for eid in eids]
    b.edge_clear = dict(zip(eids, _sample_many(b.clear, [b.edges[eid]["pts"] for eid in eids],
                                               1.0, cums)))
    for eid, cum in zip(eids, cums):
        e = b.edges[eid]
        pts = e["pts"]
        cl = b.edge_clear[eid]
        if e["cap_u"] or e["cap_v"]:
            # leave the end-wall caps out of the edge's clearance
            total = cum[-1]
            ss = _stations(float(total), 1.0)
            inner = cl[(ss >= e["cap_u"] - 1e-6) & (ss <= total - e["cap_v"] + 1e-6)]
            # an edge that is all cap (a door right at a dead end): its open end counts
            cl = inner if inner.size else cl[:1] if e["cap_v"] else cl[-1:]
        min_cl = max(0.0, (float(cl.min()) - 0.5) * s) if cl.size else 0.0
        length = float(cum[-1]) * s
        top.edges[eid] = Edge(eid, e["u"], e["v"], length, min_cl,
                              tuple(map(tuple, np.asarray(pts, float).tolist())), e["kind"],
                              None, frozenset(e["tags"]))
    inc: dict[str, list[str]] = {n: [] for n in top.nodes}
    for eid, e in top.edges.items():
        inc[e.u].append(eid)
        inc[e.v].append(eid)
    # junctions: degree over corridor edges
    for nid, n in top.nodes.items():
        if n.kind == "junction":
            deg = sum(1 for e in inc[nid] if top.edges[e].kind == "corridor")
            top.junctions[nid] = Junction(nid, deg)
    # turnings: walking in along the edge that ends at the node, out along the one that starts
    for tid, ang in turning_info.items():
        ins = [e for e in inc[tid] if top.edges[e].v == tid and top.edges[e].kind == "corridor"]
        outs = [e for e in inc[tid] if top.edges[e].u == tid and top.edges[e].kind == "corridor"]
        if ins and outs:
            a, z = top.edges[ins[0]].u, top.edges[outs[0]].v
            top.turnings[tid] = Turning(tid, round(float(ang), 2), (a, z))
    # doors
    for rec in door_recs:
        d = rec["door"]
        sp = [b.space_ids.get(x) for x in d.labels]
        if rec["corr"] is not None and d.labels[0] != rec["corr"]:
            sp = sp[::-1]
        off = rec["offset"] * s if rec["offset"] is not None else None
        top.doors[rec["id"]] = Door(rec["id"], d.centre_px, sc.to_m(d.centre_px), float(d.width_m),
                                    (sp[0], sp[1]), rec["node"], rec["edge"], off, rec["side"],
                                    d.name, frozenset(d.tags))
    top.room_nodes = room_node
    top.entrance_nodes = ent_nodes
    corridor_runs(top, b, corridor_labels, straight_deg)
    return top
