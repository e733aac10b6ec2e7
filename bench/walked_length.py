"""The walked path against the grid optimum (issue 11): how close to the shortest walk in the
same free space is the route a person is told to take?

Run:  python -m bench walked [--data DIR] [--pairs N] [--seed S] [--only A,B]

For every ipa map (``DIR`` default ``../shared/data/ipa``, 0.05 m/px, occupancy style), in
one run: perceive it (perception.pipeline.perceive_array), pick ``--pairs`` random pairs of
rooms (seeded), answer each with the rule engine (profile ``walker``) and compare

* ``walked``: the answer's ``length_m`` (the centre line pulled taut, kbs/walked.py),
* ``centre``: its ``centreline_length_m`` (the medial-axis route, the baseline),
* ``grid``: the 8-connected shortest path over the plan's pixels between the walked
  path's two ends, through pixels at least the same clearance from walls (the walked path's
  clearance: max(robot radius, half the profile's clear width)) -- Dijkstra of
  scipy.sparse.csgraph on the free pixels, step 1 or sqrt(2) pixels.

Prints per map the median of walked/grid and centre/grid, and the overall median and 90th
percentile; goal: walked/grid <= 1.05 at the median. Also per map: the median number of
steps, the routes with a step turning by 170 degrees or more ("rev"), with a walked-path
vertex reversing that much ("rev wp"), and whose ``turns`` differ from their turn steps. Pairs whose ends the grid cannot join
with that clearance (a doorway narrower than twice the clearance: the walked path may use
the centre line's own clearance there) are counted and left out.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

M_PER_PX = 0.05


def _grid_graph(ok: np.ndarray):
    """The 8-connected graph of the pixels where ``ok`` (rows x cols), weights in pixels."""
    from scipy.sparse import coo_array

    h, w = ok.shape
    idx = -np.ones(ok.shape, dtype=np.int64)
    idx[ok] = np.arange(int(ok.sum()))
    src, dst, wt = [], [], []
    for dr, dc, cost in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, 2 ** 0.5), (1, -1, 2 ** 0.5)):
        a = idx[0:h - dr, max(0, -dc):w - max(0, dc)]      # pixel (r, c)
        b = idx[dr:h, max(0, dc):w - max(0, -dc)]          # its neighbour (r + dr, c + dc)
        m = (a >= 0) & (b >= 0)
        src.append(a[m])
        dst.append(b[m])
        wt.append(np.full(int(m.sum()), cost))
    s, d, c = np.concatenate(src), np.concatenate(dst), np.concatenate(wt)
    n = int(ok.sum())
    g = coo_array((np.r_[c, c], (np.r_[s, d], np.r_[d, s])), shape=(n, n)).tocsr()
    return g, idx


def _reversals(px: np.ndarray) -> int:
    """Vertices of a polyline where the heading turns back by 170 degrees or more."""
    if len(px) < 3:
        return 0
    d1, d2 = px[1:-1] - px[:-2], px[2:] - px[1:-1]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ang = np.degrees(np.arctan2(cross, (d1 * d2).sum(axis=1)))
    return int((np.abs(ang) >= 170).sum())


def run(argv: list[str]) -> int:
    import cv2
    from scipy.ndimage import distance_transform_edt
    from scipy.sparse.csgraph import dijkstra

    from kbs.engine import RouteEngine
    from kbs.route_walk import walk_clearance
    from kbs.rulebase import load_rules
    from perception.pipeline import perceive_array

    ap = argparse.ArgumentParser(prog="python -m bench walked")
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "ipa"))
    ap.add_argument("--pairs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", default="")
    args = ap.parse_args(argv)
    data = Path(args.data)
    names = sorted(p for p in data.glob("*.png")
                   if "_furnitures" not in p.name and "_gt_" not in p.name)
    if args.only:
        keep = set(args.only.split(","))
        names = [p for p in names if p.stem in keep]
    if not names:
        print(f"no ipa maps in {data}")
        return 2
    rules = load_rules()
    print(f"walked path vs 8-connected grid optimum, {args.pairs} random room pairs per map "
          f"(seed {args.seed}); {platform.node()} {platform.processor() or platform.machine()}, "
          f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC")
    print(f"{'map':22s} {'pairs':>5s} {'no grid':>7s} {'walked/grid':>11s} {'centre/grid':>11s} "
          f"{'p90 walked':>10s} {'s/route':>7s} {'steps':>6s} {'rev':>5s} {'rev wp':>6s} "
          f"{'turns!=':>8s}")
    totals = [0, 0, 0]
    all_w, all_c = [], []
    for path in names:
        gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        model = perceive_array(gray, M_PER_PX, None, style="occupancy", name=path.stem)
        rooms = [s.node for s in model.spaces.values() if s.kind == "room" and s.node]
        rng = np.random.default_rng(args.seed)
        if len(rooms) < 2 or model.labels is None:
            print(f"{path.stem:22s} fewer than 2 rooms")
            continue
        eng = RouteEngine(model, rules)
        free = np.asarray(model.labels) > 0
        dist = distance_transform_edt(np.pad(free, 1))[1:-1, 1:-1]
        r_px = None
        graph = idx = None
        ws, cs, missing, t_eng = [], [], 0, 0.0
        bad_count = rev_steps = rev_walked = 0
        n_steps: list[int] = []
        tried = 0
        while len(ws) + missing < args.pairs and tried < args.pairs * 5:
            tried += 1
            a, b = rng.choice(len(rooms), 2, replace=False)
            t0 = time.perf_counter()
            try:
                ans = eng.ask(rooms[a], rooms[b])
            except Exception:  # noqa: BLE001 - no route between these rooms: pick others
                continue
            t_eng += time.perf_counter() - t0
            if r_px is None:
                r_px = walk_clearance(model, rules, rules.default_profile) / M_PER_PX
                graph, idx = _grid_graph(dist >= r_px)
            p0, p1 = (np.rint(ans.waypoints_px[0]).astype(int), np.rint(ans.waypoints_px[-1]).astype(int))
            s, t = idx[p0[1], p0[0]], idx[p1[1], p1[0]]
            if s < 0 or t < 0:
                missing += 1
                continue
            d = dijkstra(graph, indices=int(s), min_only=True, limit=np.inf)[int(t)]
            if not np.isfinite(d) or d <= 0:
                missing += 1
                continue
            grid_m = d * M_PER_PX
            turns = sum(1 for x in ans.steps if x.kind == "turn")
            bad_count += int(turns != ans.turns)
            rev_steps += int(any(abs(x.angle_deg) >= 170 for x in ans.steps))
            rev_walked += int(_reversals(np.asarray(ans.waypoints_px)) > 0)
            n_steps.append(len(ans.steps))
            ws.append(ans.length_m / grid_m)
            cs.append(ans.centreline_length_m / grid_m)
        all_w += ws
        all_c += cs
        if ws:
            print(f"{path.stem:22s} {len(ws):5d} {missing:7d} {np.median(ws):11.3f} "
                  f"{np.median(cs):11.3f} {np.percentile(ws, 90):10.3f} "
                  f"{t_eng / max(len(ws) + missing, 1):7.3f} {np.median(n_steps):6.0f} "
                  f"{rev_steps:5d} {rev_walked:6d} {bad_count:8d}")
        totals[0] += rev_steps
        totals[1] += rev_walked
        totals[2] += bad_count
    if all_w:
        print(f"{'all':22s} {len(all_w):5d} {'':7s} {np.median(all_w):11.3f} "
              f"{np.median(all_c):11.3f} {np.percentile(all_w, 90):10.3f}")
        print(f"routes with a step turning >= 170 deg: {totals[0]}; with a walked-path vertex "
              f"reversing >= 170 deg: {totals[1]}; whose turns differ from their turn steps: "
              f"{totals[2]}")
        print("goal walked/grid <= 1.05 at the median: "
              + ("met" if np.median(all_w) <= 1.05 else "NOT met"))
    return 0
