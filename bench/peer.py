"""The peer: a plain scikit-image + skan + networkx pipeline, as a competent user would write it.

    free  = gray > threshold                      (threshold: 250 for occupancy-style maps)
    skel  = skimage.morphology.skeletonize(free)
    graph = skan.Skeleton(skel) -> summarize -> networkx.Graph (branch length in px as weight)
    paths = the 3 shortest simple paths (networkx.shortest_simple_paths) between the graph
            nodes nearest to two ends of the plan (see :func:`endpoints`)

Bench-only (scikit-image, skan and networkx are the ``bench`` dependency group); perception/
never imports it. Each stage is timed separately by :func:`run_peer`.
"""

from __future__ import annotations

import itertools
import time

import numpy as np


def endpoints(free: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    """Two far-apart free pixels ``(col, row)``: smallest and largest col + row. Both
    pipelines route between the graph nodes nearest to these."""
    rr, cc = np.nonzero(free)
    s = rr + cc
    i, j = int(np.argmin(s)), int(np.argmax(s))
    return (float(cc[i]), float(rr[i])), (float(cc[j]), float(rr[j]))


def run_peer(gray: np.ndarray, threshold: int = 250, k: int = 3) -> dict:
    """Run the peer on a grey image; returns stage times (s) and results."""
    import networkx as nx
    from skan import Skeleton, summarize
    from skimage.morphology import skeletonize

    times = {}
    t0 = time.perf_counter()
    free = gray > threshold
    times["free_space"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    skel = skeletonize(free)
    times["skeleton"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    sk = Skeleton(skel)
    df = summarize(sk, separator="_")
    g = nx.Graph()
    for u, v, w in zip(df["node_id_src"], df["node_id_dst"], df["branch_distance"]):
        u, v = int(u), int(v)
        if u == v:
            continue
        if not g.has_edge(u, v) or g[u][v]["weight"] > w:
            g.add_edge(u, v, weight=float(w))
    times["graph"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    a, b = endpoints(free)
    nodes = np.array(list(g.nodes))
    coords = sk.coordinates[nodes]  # (row, col)
    # the graph nodes nearest the two ends, within the component of the first one
    ia = nodes[int(np.argmin(np.hypot(coords[:, 0] - a[1], coords[:, 1] - a[0])))]
    comp = nx.node_connected_component(g, int(ia))
    in_comp = np.array([n in comp for n in nodes])
    d_b = np.hypot(coords[:, 0] - b[1], coords[:, 1] - b[0])
    d_b[~in_comp] = np.inf
    ib = nodes[int(np.argmin(d_b))]
    paths = list(itertools.islice(nx.shortest_simple_paths(g, int(ia), int(ib), weight="weight"), k))
    lengths = [nx.path_weight(g, p, weight="weight") for p in paths]
    times["paths"] = time.perf_counter() - t0
    return {"times": times, "n_nodes": g.number_of_nodes(), "n_edges": g.number_of_edges(),
            "path_lengths_px": lengths}
