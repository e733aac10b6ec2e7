"""Corridor runs: corridor edges chained through two-way nodes and straight on through
junctions (bends up to ``straight_deg``), each run with its length, typical width and space.
"""

from __future__ import annotations

import math

import numpy as np

from cognitive_map import Corridor, Edge
from perception.topology.builder import _Builder
from perception.topology.geometry import _cum, _median, _point_at
from perception.topology.records import Topology


def _heading(pts: tuple, at_start: bool, reach: float) -> np.ndarray:
    """Unit heading leaving the polyline's start (or arriving at its end), averaged over
    ``reach`` pixels."""
    p = np.asarray(pts, float)
    if not at_start:
        p = p[::-1]
    cum = _cum(p)
    q = _point_at(p, min(reach, cum[-1]))
    d = q - p[0]
    n = math.hypot(*d)
    return d / n if n > 0 else np.array([1.0, 0.0])


def corridor_runs(top: Topology, b: _Builder, corridor_labels, straight_deg) -> None:
    """Chain corridor edges into corridor runs and set ``Edge.corridor``."""
    cor_edges = [eid for eid, e in top.edges.items() if e.kind == "corridor"]
    inc: dict[str, list[str]] = {}
    for eid in cor_edges:
        e = top.edges[eid]
        inc.setdefault(e.u, []).append(eid)
        inc.setdefault(e.v, []).append(eid)
    # at every node pair the incident corridor edges that continue each other
    nxt: dict[tuple[str, str], str] = {}
    for nid, es in inc.items():
        if len(es) == 2:
            nxt[(nid, es[0])] = es[1]
            nxt[(nid, es[1])] = es[0]
        elif len(es) >= 3:
            n_px = np.asarray(top.nodes[nid].px)
            reach = max(4.0, 3.0 * (top.nodes[nid].clearance_m / b.s + 0.5))
            heads = {}
            for eid in es:
                e = top.edges[eid]
                heads[eid] = _heading(b.edges[eid]["pts"], e.u == nid, reach)
            pairs = []
            for i in range(len(es)):
                for j in range(i + 1, len(es)):
                    # walking in along es[i] means heading -heads[i]; out along heads[j]
                    a = -heads[es[i]]
                    z = heads[es[j]]
                    ang = abs(math.degrees(math.atan2(a[0] * z[1] - a[1] * z[0], a @ z)))
                    pairs.append((ang, es[i], es[j]))
            used = set()
            for ang, x, y in sorted(pairs):
                if ang > straight_deg or x in used or y in used:
                    continue
                used |= {x, y}
                nxt[(nid, x)] = y
                nxt[(nid, y)] = x
            _ = n_px
    seen: set[str] = set()
    k = 0
    for eid in cor_edges:
        if eid in seen:
            continue
        # walk back to the start of the chain
        chain = [eid]
        seen.add(eid)
        for direction in (0, 1):
            cur = eid
            node = top.edges[eid].u if direction == 0 else top.edges[eid].v
            while True:
                nx = nxt.get((node, cur))
                if nx is None or nx in seen:
                    break
                seen.add(nx)
                chain.insert(0, nx) if direction == 0 else chain.append(nx)
                e = top.edges[nx]
                node = e.u if e.v == node else e.v
                cur = nx
        k += 1
        cid = f"C{k}"
        length = sum(top.edges[x].length_m for x in chain)
        allc = np.concatenate([b.edge_clear[x] for x in chain])
        width = 2.0 * max(0.0, (_median(allc) - 0.5) * b.s) if allc.size else 0.0
        lab = b.space_of_edge(np.vstack([np.asarray(b.edges[x]["pts"], float) for x in chain]))
        top.corridors[cid] = Corridor(cid, tuple(chain), length, width, b.space_ids.get(lab))
        for x in chain:
            e = top.edges[x]
            top.edges[x] = Edge(e.id, e.u, e.v, e.length_m, e.min_clearance_m, e.polyline_px,
                                e.kind, cid, e.tags)
