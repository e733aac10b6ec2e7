"""The graph under construction: nodes and edges as pixel polylines, before they become
:mod:`cognitive_map` records (:func:`perception.topology.assemble.finish`).
"""

from __future__ import annotations

import numpy as np

from cognitive_map import Scale
from perception.topology.geometry import _cum, _cut, _sample, value_at


class _Builder:
    """Accumulates nodes and edges (pixel polylines) before they become model records."""

    def __init__(self, scale: Scale, clearance_px: np.ndarray, free: np.ndarray,
                 labels: np.ndarray, space_ids: dict[int, str]):
        self.scale = scale
        self.s = scale.m_per_px
        self.clear = clearance_px
        self.free = free
        self.labels = labels
        self.space_ids = space_ids
        self.nodes: dict[str, dict] = {}
        self.edges: dict[str, dict] = {}
        #: clearance (px) sampled every pixel along each final edge (set by _finish)
        self.edge_clear: dict[str, np.ndarray] = {}
        self._n = 0
        self._e = 0

    def node(self, kind: str, px, name=None, space=None) -> str:
        self._n += 1
        nid = f"N{self._n}"
        self.nodes[nid] = {"kind": kind, "px": (float(px[0]), float(px[1])), "name": name, "space": space}
        return nid

    def edge(self, u: str, v: str, pts: np.ndarray, kind: str = "corridor",
             eid: str | None = None, tags=frozenset()) -> str:
        if eid is None:
            self._e += 1
            eid = f"E{self._e}"
        pts = np.asarray(pts, float)
        pts[0] = self.nodes[u]["px"]
        pts[-1] = self.nodes[v]["px"]
        if len(pts) > 2:  # no repeated vertices
            dp = pts[1:] - pts[:-1]
            step = np.hypot(dp[:, 0], dp[:, 1]) > 1e-9
            if step.all():  # the common case: the same vertices, in a new array
                pts = pts.copy()
            else:
                pts = np.vstack([pts[:1], pts[1:][step]]) if step.any() else pts[[0, -1]]
            if len(pts) == 1:
                pts = np.vstack([pts, pts])
            pts[-1] = self.nodes[v]["px"]
        # cap_u / cap_v: length (px) of an end-wall cap at that end, left out of clearance
        self.edges[eid] = {"u": u, "v": v, "pts": pts, "kind": kind, "cap_u": 0.0, "cap_v": 0.0,
                           "tags": tags}
        return eid

    def incident(self) -> dict[str, list[str]]:
        inc: dict[str, list[str]] = {n: [] for n in self.nodes}
        for eid, e in self.edges.items():
            inc[e["u"]].append(eid)
            inc[e["v"]].append(eid)
        return inc

    def split(self, eid: str, cuts: list[tuple[float, str]]) -> list[str]:
        """Split edge ``eid`` at arc lengths ``cuts`` [(s, node id)], in order; the first
        piece keeps ``eid``. Returns the piece ids in order u -> v."""
        e = self.edges[eid]
        pts = e["pts"]
        total = _cum(pts)[-1]
        pieces = []
        prev_node, prev_s, rest = e["u"], 0.0, pts
        for s, nid in sorted(cuts):
            first, rest, _ = _cut(rest, s - prev_s)
            pieces.append((prev_node, nid, first))
            prev_node, prev_s = nid, s
        pieces.append((prev_node, e["v"], rest))
        ids = []
        for k, (u, v, p) in enumerate(pieces):
            ids.append(self.edge(u, v, p, e["kind"], eid if k == 0 else None, e["tags"]))
        # the wall caps stay with the pieces at their ends
        self.edges[ids[0]]["cap_u"] = e["cap_u"]
        self.edges[ids[-1]]["cap_v"] = e["cap_v"]
        _ = total
        return ids

    def clearance_at(self, p) -> float:
        return value_at(self.clear, p)

    def space_of_edge(self, pts: np.ndarray) -> int:
        lab = _sample(self.labels, pts, 1.0)
        lab = lab[lab > 0]
        return int(np.bincount(lab).argmax()) if lab.size else 0
