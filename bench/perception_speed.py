"""Speed: cogmap's perception against the plain skimage + skan + networkx peer (bench/peer.py).

Run:  python -m bench perception [--data DIR] [--repeat N] [--only A,B] [--furnished]
                                  [--big SIZE | --no-big]

For every ipa map, in one process, both pipelines run on the same grey image; each figure is
the best of ``--repeat`` runs (after one warm-up run, which also compiles skan's numba code).
The repetitions are interleaved (peer, cogmap (a), cogmap (b), peer, ...) so a burst of load
on the shared machine hits both sides alike; no run reuses work of an earlier one (cogmap
keeps no cache between calls but constant sample patterns, perception.wall_gaps._pattern):

(a) the stages the peer also does: free space, skeleton (cogmap: walkable region + medial
    axis), skeleton graph, 3 shortest paths between the graph nodes nearest to the same two
    plan ends (cogmap: scipy.sparse.csgraph.yen on the medial-axis branch graph)
    -- target: cogmap <= 0.5 x the peer;
(b) cogmap's whole perception (perception.pipeline.perceive_array: free space, region,
    rooms and doorways, medial axis, turnings, junctions, doors on the graph) plus the 3
    shortest paths on its graph -- target: <= 1.0 x the peer's (a).

Then a generated 16000 x 16000 plan (perception.synth, layout "floor") is perceived in a
child process whose wall time and peak RSS (resource.getrusage) are reported
-- targets < 60 s and < 8 GiB.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "ipa"
M_PER_PX = 0.05


def machine() -> str:
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
        mem = next(int(x.split()[1]) for x in open("/proc/meminfo") if x.startswith("MemTotal"))
        ram = f"{mem / 2**20:.1f} GiB"
    except OSError:
        ram = "?"
    return f"{os.cpu_count()} cpus (nproc), {cpu}, {ram} RAM, Python {platform.python_version()}"


def _nearest(nodes_px: np.ndarray, p) -> int:
    return int(np.argmin(np.hypot(nodes_px[:, 0] - p[0], nodes_px[:, 1] - p[1])))


def _yen3(n: int, edges: list[tuple[int, int, float]], src: int, dst: int) -> list[float]:
    from scipy.sparse import coo_array
    from scipy.sparse.csgraph import yen

    if src == dst or not edges:
        return [0.0]
    best: dict[tuple[int, int], float] = {}  # parallel branches: keep the shortest
    for a, b, w in edges:
        key = (min(a, b), max(a, b))
        best[key] = min(w, best.get(key, np.inf))
    u = np.array([k[0] for k in best], np.int32)
    v = np.array([k[1] for k in best], np.int32)
    w = np.array(list(best.values()), float)
    g = coo_array((w, (u, v)), shape=(n, n)).tocsr()
    g.indices = g.indices.astype(np.int32)
    g.indptr = g.indptr.astype(np.int32)
    return [float(x) for x in yen(g, src, dst, 3, directed=False)]


def cogmap_peer_stages(gray: np.ndarray, m: float) -> dict:
    """cogmap's versions of the peer's stages, timed one by one (stage functions of
    perception.pipeline, by name)."""
    from bench.peer import endpoints
    from perception.pipeline import centre_lines, free_space, main_region

    t = {}
    t0 = time.perf_counter()
    free, passable, _ = free_space(gray, m, style="occupancy")
    t["free_space"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    region = main_region(free, m, 0.25, (), passable)
    node_px, node_deg, branches = centre_lines(region.walkable, m)
    t["skeleton+graph"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    a, b = endpoints(free)
    edges = []
    for pl, u, v in branches:
        if u != v:
            edges.append((u, v, float(np.hypot(*np.diff(pl, axis=0).T).sum())))
    lengths = _yen3(len(node_px), edges, _nearest(node_px, a), _nearest(node_px, b)) if len(node_px) else []
    t["paths"] = time.perf_counter() - t0
    # not part of (a): stage 3 alone on the same region, to see its share of (b)
    from perception.loading import parse_annotations
    from perception.pipeline import spaces

    free_main = region.free_main
    t0 = time.perf_counter()
    spaces(free_main, m, parse_annotations(None, None))
    rooms_s = time.perf_counter() - t0
    return {"times": t, "n_nodes": int(len(node_px)), "path_lengths_px": lengths, "rooms_s": rooms_s}


def cogmap_whole(gray: np.ndarray, m: float) -> dict:
    """perceive_array (every stage, rooms and doors included) + 3 shortest paths on its graph."""
    from bench.peer import endpoints
    from perception.pipeline import perceive_array
    t0 = time.perf_counter()
    model = perceive_array(gray, m, None, style="occupancy")
    ids = list(model.nodes)
    index = {k: i for i, k in enumerate(ids)}
    px = np.array([model.nodes[k].px for k in ids]) if ids else np.zeros((0, 2))
    a, b = endpoints(gray > 250)
    edges = [(index[e.u], index[e.v], e.length_m) for e in model.edges.values() if e.u != e.v]
    lengths = _yen3(len(ids), edges, _nearest(px, a), _nearest(px, b)) if ids else []
    dt = time.perf_counter() - t0
    return {"time": dt, "n_nodes": len(ids), "n_doors": len(model.doors),
            "n_spaces": len(model.spaces), "path_lengths_m": lengths}


def big_plan(size: int) -> dict:
    """Generate and perceive a size x size plan in a child process: wall time, peak RSS."""
    code = f"""
import json, resource, time
from perception.synth import generate
from perception.pipeline import perceive_array
t0 = time.perf_counter()
p = generate(layout="floor", size={size}, style="blueprint", seed=0)
tg = time.perf_counter() - t0
rss_gen = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
model = perceive_array(p.image, p.truth["m_per_px"], p.annotations)
tp = time.perf_counter() - t0
print(json.dumps(dict(shape=list(p.image.shape), m_per_px=p.truth["m_per_px"],
    generate_s=tg, perceive_s=tp, rss_after_generate_kib=rss_gen,
    peak_rss_kib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
    rooms=len(p.truth["rooms"]), doors_truth=len(p.truth["doors"]),
    spaces=len(model.spaces), doors=len(model.doors), nodes=len(model.nodes))))
"""
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1] if out.stderr else f"exit {out.returncode}"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def run(argv: list[str] | None = None) -> int:
    from bench.peer import run_peer

    ap = argparse.ArgumentParser(prog="python -m bench perception", description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--big", type=int, default=16000, help="side of the generated plan (px)")
    ap.add_argument("--no-big", action="store_true", help="skip the generated big plan")
    ap.add_argument("--only", help="comma-separated map names")
    ap.add_argument("--furnished", action="store_true",
                    help="the furnished variants (*_furnitures.png) instead")
    args = ap.parse_args(argv)

    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {machine()}")
    maps = sorted(p for p in args.data.glob("*.png")
                  if not p.name.endswith(("_furnitures.png", "_gt_segmentation.png")))
    if args.only:
        maps = [p for p in maps if p.stem in args.only.split(",")]
    if args.furnished:
        maps = [q for q in (p.with_name(p.stem + "_furnitures.png") for p in maps) if q.exists()]
    # warm-up: imports, numba compilation of skan, OpenCV's first calls
    g0 = cv2.imread(str(maps[0]), cv2.IMREAD_GRAYSCALE)
    run_peer(g0)
    cogmap_peer_stages(g0, M_PER_PX)
    cogmap_whole(g0, M_PER_PX)

    w = max([18] + [len(p.stem) for p in maps])
    print(f"{'map':{w}s} {'px':>9s} | {'peer s':>7s} {'cogmap(a) s':>11s} {'ratio a':>7s} | "
          f"{'cogmap(b) s':>11s} {'ratio b':>7s} | peer stages / cogmap stages")
    ra, rb = [], []
    for path in maps:
        gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        peers, cogs, wholes = [], [], []
        for _ in range(args.repeat):  # interleaved, best of each
            peers.append(run_peer(gray))
            cogs.append(cogmap_peer_stages(gray, M_PER_PX))
            wholes.append(cogmap_whole(gray, M_PER_PX))
        peer = min(peers, key=lambda r: sum(r["times"].values()))
        cog = min(cogs, key=lambda r: sum(r["times"].values()))
        cog["rooms_s"] = min(r["rooms_s"] for r in cogs)
        whole = min(wholes, key=lambda r: r["time"])
        tp, ta, tb = sum(peer["times"].values()), sum(cog["times"].values()), whole["time"]
        ra.append(ta / tp)
        rb.append(tb / tp)
        ps = " ".join(f"{k}={v * 1000:.0f}" for k, v in peer["times"].items())
        cs = " ".join(f"{k}={v * 1000:.0f}" for k, v in cog["times"].items())
        print(f"{path.stem:{w}s} {gray.size:9d} | {tp:7.3f} {ta:11.3f} {ta / tp:7.2f} | "
              f"{tb:11.3f} {tb / tp:7.2f} | {ps} ms / {cs} ms; rooms stage {cog['rooms_s'] * 1000:.0f} ms",
              flush=True)
    print(f"{'max ratio':{w}s} {'':9s} | {'':7s} {'':11s} {max(ra):7.2f} | {'':11s} {max(rb):7.2f}")
    print(f"{'mean ratio':{w}s} {'':9s} | {'':7s} {'':11s} {np.mean(ra):7.2f} | {'':11s} {np.mean(rb):7.2f}")
    ok_a, ok_b = max(ra) <= 0.5, max(rb) <= 1.0
    print(f"targets: (a) <= 0.5 on every map: {'met' if ok_a else 'MISSED'}; "
          f"(b) <= 1.0 on every map: {'met' if ok_b else 'MISSED'}")

    if not args.no_big:
        r = big_plan(args.big)
        print(f"big plan {args.big} px:", json.dumps(r))
        if "error" not in r:
            gib = r["peak_rss_kib"] / 2**20
            print(f"  perceive {r['perceive_s']:.1f} s (target < 60: {'met' if r['perceive_s'] < 60 else 'MISSED'}), "
                  f"peak RSS {gib:.2f} GiB incl. generation (target < 8: {'met' if gib < 8 else 'MISSED'})")
    return 0


if __name__ == "__main__":
    sys.exit(run())
