"""cogmap's routes against the navigation graph a person drew: an Open-RMF building's lanes.

Run:  python -m bench rmf [--building FILE ...] [--profile NAME]

For every level of each building (default: the public hotel in ``../shared/data/rmf_hotel``)
the level is perceived from the YAML's geometry as ``cogmap build`` does, and for every pair of
named places that the YAML's lanes join (all fleets' lanes, as one undirected graph, lengths
in metres at the level's scale) it compares, in one run:

* ``lanes``: the shortest path over the human-drawn lanes;
* ``cogmap``: the length of the route the rule engine chooses (fewest turnings among the k
  shortest within the tolerance), and ``shortest``: the shortest path on cogmap's graph.

It prints a line per level (pairs, median and worst ratio cogmap / lanes) and the totals; a
ratio under 1 means cogmap's centre line is shorter than the lanes (which often detour to
stay on a robot's usual way). Pairs cogmap cannot route are counted and listed.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

HOTEL = Path(__file__).resolve().parents[2] / "shared" / "data" / "rmf_hotel" / "hotel.building.yaml"


def lane_distances(level) -> dict[tuple[str, str], float]:
    """Shortest lane distance in metres between every two named lane vertices of a level."""
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    pts: dict[tuple[float, float], int] = {}
    names: dict[int, str] = {}
    rows, cols, w = [], [], []
    for (a, b, _bi), (na, nb) in zip(level.lanes, level.lane_names):
        ia, ib = pts.setdefault(a, len(pts)), pts.setdefault(b, len(pts))
        if na:
            names[ia] = na
        if nb:
            names[ib] = nb
        rows.append(ia)
        cols.append(ib)
        w.append(max(math.dist(a, b) * level.m_per_px, 1e-6))
    if not names:
        return {}
    g = coo_matrix((w, (rows, cols)), shape=(len(pts), len(pts))).tocsr()
    src = sorted(names)
    d = dijkstra(g, directed=False, indices=src)
    out = {}
    for i, s in enumerate(src):
        for t in src:
            if s < t and np.isfinite(d[i, t]):
                out[(names[s], names[t])] = float(d[i, t])
    return out


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench rmf", description=__doc__.split("\n\n")[0])
    ap.add_argument("--building", action="append", type=Path,
                    help="an Open-RMF *.building.yaml (repeatable; default the public hotel)")
    ap.add_argument("--profile", default=None, help="walking profile (rules/profiles.toml)")
    args = ap.parse_args(argv)

    from kbs import routing
    from kbs.engine import RouteEngine
    from kbs.errors import UserError
    from kbs.rulebase import load_rules
    from perception.pipeline import perceive_level
    from perception.rmf import read_building

    files = args.building or [HOTEL]
    rules = load_rules(None)
    all_ratios, all_short, failed = [], [], []
    t0 = time.perf_counter()
    for path in files:
        if not path.exists():
            print(f"{path}: not found", file=sys.stderr)
            return 2
        b = read_building(path)
        for name, level in b.levels.items():
            pairs = lane_distances(level)
            if not pairs:
                print(f"{b.name} {name}: no named places on its lanes")
                continue
            model = perceive_level(b, name)
            node = {e.name: e.node for e in model.entrances.values() if e.node and not e.link}
            engine = RouteEngine(model, rules)
            ids = sorted(set(node.values()))
            short = routing.distances(model, ids) if ids else {}
            ratios, shorts = [], []
            for (pa, pb), lanes_m in sorted(pairs.items()):
                if pa not in node or pb not in node:
                    failed.append((b.name, name, pa, pb, "no node"))
                    continue
                try:
                    ans = engine.ask(node[pa], node[pb], args.profile)
                except UserError as e:
                    failed.append((b.name, name, pa, pb, str(e)[:60]))
                    continue
                ratios.append(ans.length_m / lanes_m)
                shorts.append(short[(node[pa], node[pb])] / lanes_m)
            all_ratios += ratios
            all_short += shorts
            if ratios:
                print(f"{b.name} {name}: {len(ratios)} pairs; route / lanes median "
                      f"{statistics.median(ratios):.3f}, min {min(ratios):.3f}, max "
                      f"{max(ratios):.3f}; shortest / lanes median {statistics.median(shorts):.3f}")
    print(f"all: {len(all_ratios)} pairs in {time.perf_counter() - t0:.1f} s"
          + (f"; route / lanes median {statistics.median(all_ratios):.3f}, max "
             f"{max(all_ratios):.3f}; shortest / lanes median "
             f"{statistics.median(all_short):.3f}" if all_ratios else ""))
    for f in failed:
        print("  not routed:", *f)
    return 0
