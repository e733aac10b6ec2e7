"""The medial axis' branches cleaned before they become edges: junctions moved to where
their corridors' straight stretches meet, a doorway's spur off a junction dropped, the two
branches at a node of degree 2 joined.
"""

from __future__ import annotations

import math

import numpy as np

from perception.topology.geometry import _cum, _fit_line, _sample, value_at


def refine_junctions(branches, node_px: np.ndarray, node_degree: np.ndarray,
                     clearance_px: np.ndarray, free: np.ndarray):
    """Move each junction to where its branches' straight stretches meet (least squares
    over lines fitted to each branch from 1.5 to 3.5 clearances out), and let the branches
    run straight into it. The medial axis itself bends into the wider crossing area (a
    T's centre lines meet a quarter width off the crossing), which this undoes. A move
    is kept only when short (< 1.5 clearances) and free of walls."""
    node_px = np.asarray(node_px, float).copy()
    branches = [(np.asarray(p, float).copy(), u, v) for p, u, v in branches]
    for j in np.flatnonzero(np.asarray(node_degree) >= 3):
        pj = node_px[j]
        cj = value_at(clearance_px, pj)
        if cj < 2.0:
            continue
        lines, ends = [], []
        for bi, (p, u, v) in enumerate(branches):
            for end in ("u", "v"):
                if (u if end == "u" else v) != j:
                    continue
                q = p if end == "u" else p[::-1]
                cum = _cum(q)
                a0, a1 = 1.5 * cj, 3.5 * cj
                ends.append((bi, end))
                if cum[-1] < a1:
                    continue
                sel = q[(cum >= a0) & (cum <= a1)]
                if len(sel) >= 3:
                    lines.append(_fit_line(sel))
        if len(lines) < 2:
            continue
        A = np.zeros((2, 2))
        rhs = np.zeros(2)
        for m, d in lines:
            P = np.eye(2) - np.outer(d, d)
            A += P
            rhs += P @ m
        # lines nearly parallel (a corridor's two sides, its side branch left out as bent)
        # fix no point along them: their least-squares meeting point slides along the
        # corridor by the pixel zig-zag of their fits (1 m, seed 2's suite D door)
        if float(np.linalg.eigvalsh(A)[0]) < 1.0 - math.cos(math.radians(MIN_CROSS_DEG)):
            continue
        x = np.linalg.solve(A, rhs)
        if np.hypot(*(x - pj)) > 1.5 * cj:
            continue
        new = []
        ok = True
        for bi, end in ends:
            p, u, v = branches[bi]
            q = p if end == "u" else p[::-1]
            far = np.hypot(q[:, 0] - x[0], q[:, 1] - x[1]) >= cj
            far[-1] = True
            k = int(np.argmax(far))
            q2 = np.vstack([x[None], q[k:]])
            if not _sample(free, q2[:2]).all():
                ok = False
                break
            new.append((bi, end, q2))
        if not ok:
            continue
        node_px[j] = x
        for bi, end, q2 in new:
            p, u, v = branches[bi]
            if u == v == j:
                continue
            branches[bi] = (q2 if end == "u" else q2[::-1], u, v)
    return branches, node_px


#: lines that cross at less than this (degrees; the smallest bend that is a turning)
#: meet at no point a junction can be moved to: along them it is unbounded (the smallest
#: eigenvalue of their projectors' sum is 1 - cos of the angle for two lines)
MIN_CROSS_DEG = 15.0
def _drop_doorway_spurs(branches, node_px, node_degree, doors, s, clearance_px):
    """Drop a branch from a junction to a dead end that ends in a doorway (the corridor's
    space reaching into a door opening): the doorway is reached through its door node on
    the corridor's own line, not by a side corridor. Returns the branches and the node
    degrees recounted."""
    if not doors or not branches:
        return branches, node_degree
    centres = np.array([d.centre_px for d in doors], float)
    reach = np.array([max(d.width_m, 0.6) / s for d in doors], float)
    keep = []
    for p, u, v in branches:
        du, dv = node_degree[u], node_degree[v]
        if (du <= 1) != (dv <= 1) and max(du, dv) >= 3:
            tip = np.asarray(node_px[u if du <= 1 else v], float)
            j = np.asarray(node_px[v if du <= 1 else u], float)
            cj = value_at(clearance_px, j)
            near = np.hypot(centres[:, 0] - tip[0], centres[:, 1] - tip[1]) <= reach
            if near.any() and _cum(np.asarray(p, float))[-1] <= 4.0 * max(cj, 1.0):
                continue
        keep.append((p, u, v))
    if len(keep) == len(branches):
        return branches, node_degree
    deg = np.zeros(len(node_degree), int)
    for _, u, v in keep:
        deg[u] += 1
        deg[v] += 1
    return keep, deg


def merge_two_way(branches, node_degree) -> list:
    """Join the two branches at every node of degree 2 (a cluster left by spur pruning, or
    a cut on a loop) into one, so corners are looked for along whole corridors. A loop
    keeps one node."""
    br = [(np.asarray(p, float), int(u), int(v)) for p, u, v in branches]
    alive = [True] * len(br)
    ends: dict[int, list[int]] = {}
    for i, (_, u, v) in enumerate(br):
        ends.setdefault(u, []).append(i)
        ends.setdefault(v, []).append(i)
    for n, deg in enumerate(node_degree):
        if deg != 2:
            continue
        inc = [i for i in ends.get(n, []) if alive[i]]
        if len(inc) != 2 or inc[0] == inc[1]:
            continue
        i, j = inc
        pi, ui, vi = br[i]
        pj, uj, vj = br[j]
        a = pi if vi == n else pi[::-1]          # ... -> n
        a_start = ui if vi == n else vi
        b_ = pj if uj == n else pj[::-1]          # n -> ...
        b_end = vj if uj == n else uj
        if a_start == n or b_end == n:
            continue
        merged = (np.vstack([a, b_[1:]]), a_start, b_end)
        br[i] = merged
        alive[j] = False
        for x in (a_start, b_end):
            lst = ends.setdefault(x, [])
            if j in lst:
                lst[lst.index(j)] = i
        ends[n] = []
    return [b for b, ok in zip(br, alive) if ok]


def merge_close_junctions(branches, node_px: np.ndarray, node_degree: np.ndarray,
                          clearance_px: np.ndarray, within: float = 0.5):
    """Junctions joined by a branch shorter than ``within`` x the smaller of their
    clearances are one junction at their midpoint (a cross drawn at an angle thins to two
    three-way nodes a few pixels apart; the route through them overshoots by that stub and
    comes back, two turns the walker never makes). Returns ``(branches, node_px,
    node_degree)``, copies; a merged-away node keeps its index but no branch."""
    node_px = np.asarray(node_px, float).copy()
    node_degree = np.asarray(node_degree).copy()

    def clear(i: int) -> float:
        return value_at(clearance_px, node_px[i])

    branches = list(branches)
    while True:
        short = next((k for k, (p, u, v) in enumerate(branches)
                      if u != v and node_degree[u] >= 3 and node_degree[v] >= 3
                      and _cum(np.asarray(p, float))[-1] < within * min(clear(u), clear(v))),
                     None)
        if short is None:
            return branches, node_px, node_degree
        _, u, v = branches.pop(short)
        mid = (node_px[u] + node_px[v]) / 2.0
        node_px[u] = mid
        node_degree[u] = node_degree[u] + node_degree[v] - 2
        node_degree[v] = 0
        out = []
        for p, a, b in branches:
            p = np.asarray(p, float).copy()
            if a in (u, v):
                p[0] = mid
                a = u
            if b in (u, v):
                p[-1] = mid
                b = u
            out.append((p, a, b))
        branches = out
