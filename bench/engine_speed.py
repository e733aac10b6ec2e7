"""Inference speed: the rule engine on generated floors (results in docs/benchmarks.md,
section "Inference").

    python -m bench engine                 # both parts
    python -m bench engine --rooms 200 --big-rooms 20000 --size 16000
    python -m bench.engine_speed --skip-big

1. Routes from the entrance to every room of a generated 200-room floor (layout "floor"),
   one engine reset per request; target: all of them in under 5 s.
2. One route from the entrance to the farthest room of a generated 16000 x 16000 px floor
   (tens of thousands of graph nodes) through the engine; target: under 2 s.

The plan model is the generator's exact centre-line graph (``tests/helpers_truth_graph.py``),
so the figures measure inference alone, not perception. Reports facts asserted, rules fired
and wall time per part, and for the 200-room parts the CPU time of engine and baseline too
(on a shared machine it varies less than wall time).

Baseline, same run: for every request :func:`bare_graph_calls` calls the graph functions
the engine's rules call (``kbs.routing``, ``kbs.route_walk``, ``kbs.doors``,
``kbs.directions``), as often as the rules call them, with no facts, agenda or trace and no
copy of the rules' decisions (the route to word is the engine's answer, found in an
untimed first pass); interleaved with the engine request by request so that load on the
machine hits both alike. The table gives its time and the engine's overhead factor
(engine / baseline).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path


def _truth_model(layout: str, **opts):
    here = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(here / "tests"))
    from helpers_truth_graph import entrance_node, model_from_truth

    from perception.synth import generate

    t0 = time.perf_counter()
    plan = generate(layout=layout, seed=0, **opts)
    truth, shape = plan.truth, plan.image.shape
    del plan
    gen_s = time.perf_counter() - t0
    model = model_from_truth(truth, name=f"{layout}-{opts.get('n_rooms')}")
    return model, entrance_node(model), shape, gen_s


# --------------------------------------------------------------------------- the baseline

def bare_graph_calls(model, rules, origin: str, target: str, chosen: tuple[str, ...],
                     profile: str | None = None) -> int:
    """The graph functions the engine's rules call for one request, each as often as the
    rules call it, with no facts, agenda or trace: edge costs under the profile and its
    policies (``kbs.routing``), the digraph and Yen's k shortest paths, each candidate's walk
    (``kbs.route_walk.candidate_walk``), then for the route ``chosen`` (node ids: the
    engine's answer, since choosing is the rules' work, not a graph function's) the walked
    path, the band of each instruction, the last corridor's doors (``kbs.doors``), the steps
    and the arrival (``kbs.directions``). No decision of the rules is repeated here: this
    measures what the engine's answer costs without the engine, and returns the number of
    steps composed (so the work cannot be skipped)."""
    from kbs import building as bld
    from kbs import directions as dirs
    from kbs import doors as doormod
    from kbs import routing
    from kbs.route_walk import candidate_walk, walk_clearance, walked_of

    g = routing.graph_of(model)
    profile = profile or rules.default_profile
    costs = routing.Costs.of(g)
    routing.close_narrow(g, model, costs, rules.profiles[profile].min_clear_width_m)
    bld.vertical_costs(model, g.edge_ids, costs.fwd, costs.bwd, rules.vertical)
    for pol in rules.policies:
        if pol.for_profile(profile):
            costs = costs.copy()
            routing.apply_policy(g, model, costs, pol)
    dg = routing.digraph(g, costs)
    paths = routing.k_shortest_paths(dg, g.index[origin], g.index[target], rules.k)
    clear = walk_clearance(model, rules, profile)
    walks = {}
    for path, _ in paths:
        edges = routing.path_edges(dg, path)
        walks[tuple(g.ids[i] for i in path)] = (path, edges, candidate_walk(
            model, rules, g, path, edges, clear))
    path, edges, walk = walks[tuple(chosen)]
    nodes = list(chosen)
    end = doormod.approach_end(model, nodes)
    wpath = walk.walked if walk.walked is not False else walked_of(model, g, path, edges, clear)
    cum = wpath.node_m.tolist() if wpath is not None else walk.cum_m
    found = [dirs.Direction(index=x.index, node=x.node,
                            word=rules.band_for(x.angle_deg).word(x.angle_deg),
                            angle_deg=x.angle_deg, merge=rules.band_for(x.angle_deg).merge,
                            kind=x.kind, decision=x.decision) for x in walk.instructions]
    d = rules.doors
    at = [x.index for x in walk.instructions if x.kind == "turn"]
    door = doormod.target_door(model, nodes, end)
    start = doormod.last_corridor_start(model, nodes, end, at, d["last_corridor"])
    doormod.seen_doors(model, nodes, cum, start, end, door, d.get("ignore_tags", ()),
                       path=None if wpath is None else wpath.px.tolist())
    if door is not None:
        doormod.doors_ahead(model, nodes, end, rules.turning_threshold_deg,
                            d.get("ignore_tags", ()))
    kinds, within = rules.landmarks
    turn_nodes = [f.node for f in found if f.kind == "turn" and not f.merge]
    unique, min_conf = rules.landmark_names
    marks = dirs.landmarks_near(model, turn_nodes, kinds, within, (nodes[0], nodes[-1]),
                                rules.landmark_not_tags, unique=unique,
                                min_ocr_confidence=min_conf) \
        if kinds and turn_nodes else {}
    origin_node, t = model.nodes[nodes[0]], model.nodes[target]
    steps = dirs.compose_steps(nodes, cum, end, found, rules, origin_node.name or origin_node.id,
                               marks)
    steps.append(dirs.arrival_step(rules, t.id, t.name or t.id))
    return len(bld.step_kinds(model, steps))


def fresh_caches() -> None:
    """Forget the per-plan caches (graph arrays, incidence, digraphs, door index), so the
    next request on a plan pays for building them, as the first request of a process does."""
    from kbs import doors, routing

    routing._CACHE.clear()
    doors._CACHES.clear()


def _requests(model, e: str, rooms: list[str], rules) -> dict:
    """Each request ``e -> room`` answered by the engine and done by
    :func:`bare_graph_calls`, interleaved (the order alternating request by request) so that
    load on the machine hits both alike; their total times, the engine's facts and firings,
    and in how many requests both composed as many steps. An untimed first pass finds the
    route each request words (and builds the per-plan caches for both)."""
    from kbs.engine import RouteEngine, infer_routes

    chosen = {r: a.nodes for r, a in zip(rooms, infer_routes(model, [(e, r) for r in rooms],
                                                             rules))}
    eng_s = bare_s = eng_cpu = bare_cpu = 0.0
    facts = fired = agree = 0
    eng = None
    for i, r in enumerate(rooms):
        for who in (("engine", "bare") if i % 2 == 0 else ("bare", "engine")):
            t0, c0 = time.perf_counter(), time.process_time()
            if who == "engine":
                if eng is None:
                    eng = RouteEngine(model, rules)
                a = eng.ask(e, r)
                eng_s += time.perf_counter() - t0
                eng_cpu += time.process_time() - c0
                facts += eng.asserted_count
                fired += len(eng.firings)
            else:
                b = bare_graph_calls(model, rules, e, r, chosen[r])
                bare_s += time.perf_counter() - t0
                bare_cpu += time.process_time() - c0
        agree += len(a.steps) == b
    return {"routes": len(rooms), "facts": facts, "fired": fired, "seconds": eng_s,
            "bare_s": bare_s, "agree": agree, "cpu_s": eng_cpu, "bare_cpu_s": bare_cpu}


def part_floor(n_rooms: int, rules) -> dict:
    model, e, shape, gen_s = _truth_model("floor", n_rooms=n_rooms)
    rooms = [n.id for n in model.nodes.values() if n.kind == "room"]
    return {"part": f"entrance -> each of {len(rooms)} rooms", "plan_px": shape,
            "nodes": len(model.nodes), "edges": len(model.edges),
            **_requests(model, e, rooms, rules), "target_s": 5.0, "generate_s": gen_s}


def part_perceived(n_rooms: int, rules) -> dict:
    """The same request set on the graph perception builds from the generated image."""
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate(layout="floor", seed=0, n_rooms=n_rooms)
    model = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations, name="floor")
    e = next(x.node for x in model.entrances.values())
    rooms = [s.node for s in model.spaces.values() if s.kind == "room" and s.node]
    return {"part": f"entrance -> each of {len(rooms)} rooms, perceived graph",
            "plan_px": plan.image.shape, "nodes": len(model.nodes), "edges": len(model.edges),
            **_requests(model, e, rooms, rules), "target_s": 5.0, "generate_s": 0.0}


def part_big(n_rooms: int, size: int, rules, rounds: int = 3) -> dict:
    """One route on the large floor: the first request on the plan (caches fresh: graph
    arrays, incidence, digraph, door index built inside it) and a repeat on the same plan,
    engine and baseline alternating (engine first in even rounds) for ``rounds`` rounds;
    medians."""
    from kbs.engine import RouteEngine

    model, e, shape, gen_s = _truth_model("floor", n_rooms=n_rooms, size=size)
    ex, ey = model.nodes[e].px
    far = max((n for n in model.nodes.values() if n.kind == "room"),
              key=lambda n: math.hypot(n.px[0] - ex, n.px[1] - ey))
    t = {"engine": [], "bare": [], "engine_warm": [], "bare_warm": []}
    agree = 0
    chosen = RouteEngine(model, rules).ask(e, far.id).nodes     # untimed: the route to word
    for i in range(rounds):
        for who in (("engine", "bare") if i % 2 == 0 else ("bare", "engine")):
            fresh_caches()
            for key in (who, who + "_warm"):        # first request, then again
                t0 = time.perf_counter()
                if who == "engine":
                    if key == who:
                        eng = RouteEngine(model, rules)   # builds the graph arrays
                    ans = eng.ask(e, far.id)
                else:
                    bare = bare_graph_calls(model, rules, e, far.id, chosen)
                t[key].append(time.perf_counter() - t0)
        agree += len(ans.steps) == bare
    med = statistics.median
    return {"part": f"one route, entrance -> farthest room ({far.name})", "plan_px": shape,
            "nodes": len(model.nodes), "edges": len(model.edges), "routes": 1,
            "facts": eng.asserted_count, "fired": len(eng.firings),
            "seconds": med(t["engine"]), "warm_s": med(t["engine_warm"]),
            "bare_s": med(t["bare"]), "bare_warm_s": med(t["bare_warm"]),
            "agree": agree, "rounds": rounds, "target_s": 2.0, "generate_s": gen_s,
            "route": f"{len(ans.nodes)} nodes, {ans.length_m:.0f} m, {ans.turns} turnings, "
                     f"{len(ans.candidates)} candidates"}


def _t(seconds: float) -> str:
    return f"{seconds:.2f} s" if seconds >= 0.1 else f"{1000 * seconds:.1f} ms"


def machine() -> str:
    """Date (UTC), nproc, CPU model, RAM and load average: where the figures were taken."""
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                if ln.startswith("model name")), platform.processor() or platform.machine()) \
        if os.path.exists("/proc/cpuinfo") else platform.machine()
    ram = next((int(ln.split()[1]) / 2**20 for ln in open("/proc/meminfo")
                if ln.startswith("MemTotal")), float("nan")) \
        if os.path.exists("/proc/meminfo") else float("nan")
    return (f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cpus "
            f"(nproc {len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else '?'}), "
            f"{cpu}, {ram:.1f} GiB RAM, load average "
            + " ".join(f"{x:.2f}" for x in os.getloadavg()))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench engine", description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int, default=200, help="rooms of the first floor (200)")
    ap.add_argument("--big-rooms", type=int, default=20000,
                    help="rooms of the large floor (20000: ~40k graph nodes)")
    ap.add_argument("--size", type=int, default=16000, help="large floor's side in px (16000)")
    ap.add_argument("--skip-big", action="store_true", help="leave out the large floor")
    ap.add_argument("--skip-perceived", action="store_true",
                    help="leave out the 200-room floor as perception sees it")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds of the large-floor route, engine and baseline alternating (3)")
    ap.add_argument("--rules", default=None, help="rule base directory (default: the bundled)")
    args = ap.parse_args(argv)

    import experta
    import scipy

    from kbs.rulebase import load_rules

    rules = load_rules(args.rules)
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    results = [part_floor(args.rooms, rules)]
    if not args.skip_perceived:
        results.append(part_perceived(args.rooms, rules))
    if not args.skip_big:
        results.append(part_big(args.big_rooms, args.size, rules, args.rounds))
    print(machine())
    print(f"experta {experta.__version__ if hasattr(experta, '__version__') else '1.9.4'}, "
          f"scipy {scipy.__version__}, Python {sys.version.split()[0]}")
    print("| part | plan (px) | graph nodes / edges | routes | facts asserted | rules fired "
          "| time | target | baseline: the same graph functions bare, same run | engine / baseline |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ok = True
    for r in results:
        h, w = r["plan_px"]
        extra = f" (again: {_t(r['warm_s'])})" if "warm_s" in r else ""
        bextra = f" (again: {_t(r['bare_warm_s'])})" if "bare_warm_s" in r else ""
        ratio = f"{r['seconds'] / r['bare_s']:.1f}x" + (
            f" (again: {r['warm_s'] / r['bare_warm_s']:.1f}x)" if "warm_s" in r else "")
        print(f"| {r['part']} | {w} x {h} | {r['nodes']} / {r['edges']} | {r['routes']} | "
              f"{r['facts']} | {r['fired']} | {_t(r['seconds'])}{extra} | < {r['target_s']:g} s "
              f"| {_t(r['bare_s'])}{bextra} | {ratio} |")
        ok &= r["seconds"] < r["target_s"]
    for r in results:
        print(f"\n{r['part']}: the baseline composed as many steps as the engine in {r['agree']} of "
              f"{r.get('rounds', r['routes'])} {'rounds' if 'rounds' in r else 'routes'}"
              + (f" (medians of {r['rounds']} rounds)" if "rounds" in r else ""))
    for r in results:
        if "cpu_s" in r:     # on a shared machine CPU time varies less than wall time
            print(f"\n{r['part']}: CPU time (this process) engine {_t(r['cpu_s'])}, baseline "
                  f"{_t(r['bare_cpu_s'])}")
    for r in results:
        if "route" in r:
            print(f"\nlarge floor route: {r['route']}; generating the plan took "
                  f"{r['generate_s']:.1f} s (not counted)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("\nall within target" if ok else "\nSLOWER THAN TARGET")
    return 0 if ok else 1


run = main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
