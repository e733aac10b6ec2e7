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
and wall time per part.

Baseline, same run: every request is also answered by :func:`bare_route`, the graph
functions the rules call run in rule order by a plain program (no facts, agenda or trace),
interleaved with the engine request by request so that load on the machine hits both alike;
the table gives its time and the engine's overhead factor (engine / baseline), and the
answers of the two are compared.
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

def bare_route(model, rules, origin: str, target: str, profile: str | None = None):
    """The same answer as ``RouteEngine.ask`` computed by a plain program: the graph
    functions the rules call (``kbs.routing``, ``kbs.doors``, ``kbs.directions``) run in
    rule order, with no facts, agenda or trace. The baseline the engine's overhead factor is
    measured against; ``RouteAnswer.firings`` is empty and the candidates' reasons short."""
    from kbs import building as bld
    from kbs import directions as dirs
    from kbs import doors as doormod
    from kbs import routing
    from kbs.answer import Candidate, RouteAnswer, TargetDoor
    from kbs.engine import _better, _waypoints, candidate_walk, walk_clearance, walked_of

    g = routing.graph_of(model)
    profile = profile or rules.default_profile
    costs = routing.Costs.of(g)
    routing.close_narrow(g, model, costs, rules.profiles[profile].min_clear_width_m)
    for pol in rules.policies:
        if pol.for_profile(profile):
            routing.apply_policy(g, model, costs, pol)
    dg = routing.digraph(g, costs)
    paths = routing.k_shortest_paths(dg, g.index[origin], g.index[target], rules.k)
    if not paths:
        raise ValueError(f"no route {origin} -> {target}")
    thr, tol = rules.turning_threshold_deg, rules.tolerance
    clear = walk_clearance(model, rules, profile)
    cands = []                       # (path, edges, nodes, length, cost, walk, at)
    for path, cost in paths:
        edges = routing.path_edges(dg, path)
        nodes = [g.ids[i] for i in path]
        walk = candidate_walk(model, rules, g, path, edges, clear)
        at = [x.index for x in walk.instructions if x.kind == "turn"]
        length = float(g.length[edges].sum()) if edges else 0.0
        cands.append((path, edges, nodes, round(length, 3), round(cost, 3), walk, at))
    c1 = cands[0][4]
    eligible = [(c[4] / c1 if c1 > 0 else 1.0) <= tol + 1e-9 for c in cands]
    ranks = [q for q in range(len(cands)) if eligible[q]]
    best = ranks[0]
    for q in ranks[1:]:
        if _better(rules.prefer, len(cands[q][6]), cands[q][4], q + 1,
                   len(cands[best][6]), cands[best][4], best + 1):
            best = q
    path, edges, nodes, length, _, walk, at = cands[best]
    end = doormod.approach_end(model, nodes)
    found = [dirs.Direction(index=x.index, node=x.node, word=rules.band_for(x.angle_deg).word(x.angle_deg),
                            angle_deg=x.angle_deg, merge=rules.band_for(x.angle_deg).merge,
                            kind=x.kind, decision=x.decision) for x in walk.instructions]
    wpath = walked_of(model, g, path, edges, clear)
    cum = wpath.node_m.tolist() if wpath is not None else walk.cum_m
    d = rules.doors
    door = doormod.target_door(model, nodes, end)
    start = doormod.last_corridor_start(model, nodes, end, at, d["last_corridor"])
    seen = doormod.seen_doors(model, nodes, cum, start, end, door, d.get("ignore_tags", ()))
    ahead = doormod.doors_ahead(model, nodes, end, thr, d.get("ignore_tags", ())) \
        if door is not None else []
    side = next((x.side for x in seen if x.target), None)
    origin_node, t = model.nodes[nodes[0]], model.nodes[target]
    kinds, within = rules.landmarks
    ends = {model.nodes[n].space for n in (nodes[0], nodes[-1])} - {None}
    turn_nodes = [f.node for f in found if f.kind == "turn" and not f.merge]
    marks = dirs.landmarks_near(model, turn_nodes, kinds, within, ends) \
        if kinds and turn_nodes else {}
    steps = dirs.compose_steps(nodes, cum, end, found, rules, origin_node.name or origin_node.id,
                               marks)
    td = None
    if door is not None and side is not None:
        walked = [x for x in seen if x.side == side]
        pos = next(x.position_m for x in seen if x.target)
        ordinal = 1 + sum(1 for x in walked if x.position_m < pos)
        of = len(walked) + sum(1 for x in ahead if x.side == side)
        steps.append(dirs.arrival_step(rules, t.id, t.name or t.id, side=side, ordinal_n=ordinal,
                                       door=door.name or door.id, of=of))
        td = TargetDoor(side=side, ordinal=ordinal, door=door.id, of=of)
    else:
        steps.append(dirs.arrival_step(rules, t.id, t.name or t.id))
    if wpath is not None:
        wp = [(round(float(c), 3), round(float(r), 3)) for c, r in wpath.px]
        length = round(wpath.length_m, 3)
    else:
        wp = _waypoints(model, nodes, [g.edge_ids[j] for j in edges])[0]
    out_cands = tuple(Candidate(nodes=tuple(c[2]), length_m=c[3], turns=len(c[6]),
                                eligible=eligible[q], chosen=q == best,
                                reason="chosen" if q == best else
                                "not eligible" if not eligible[q] else "beaten")
                      for q, c in enumerate(cands))
    return RouteAnswer(
        plan=model.name, origin=origin, target=target, nodes=tuple(nodes),
        waypoints_px=tuple(wp),
        waypoints_m=tuple(tuple(round(v, 3) for v in model.scale.to_m(p)) for p in wp),
        length_m=length, turns=len(at), steps=tuple(bld.step_kinds(model, steps)),
        target_door=td,
        candidates=out_cands, rules_hash=rules.hash, firings=())


def same_answer(a, b) -> bool:
    """Do the engine's and the baseline's answers agree (route, steps, door, candidates)?"""
    return (a.nodes == b.nodes and a.steps == b.steps and a.target_door == b.target_door
            and a.length_m == b.length_m and a.turns == b.turns
            and [(c.nodes, c.turns, c.eligible, c.chosen) for c in a.candidates]
            == [(c.nodes, c.turns, c.eligible, c.chosen) for c in b.candidates])


def fresh_caches() -> None:
    """Forget the per-plan caches (graph arrays, incidence, digraphs, door index), so the
    next request on a plan pays for building them, as the first request of a process does."""
    from kbs import doors, routing

    routing._CACHE.clear()
    doors._CACHES.clear()


def _requests(model, e: str, rooms: list[str], rules) -> dict:
    """Each request ``e -> room`` answered by the engine and by :func:`bare_route`,
    interleaved (the order alternating request by request) so that load on the machine hits
    both alike; their total times, the engine's facts and firings, and how many answers
    agree."""
    from kbs.engine import RouteEngine

    eng_s = bare_s = 0.0
    facts = fired = agree = 0
    eng = None
    for i, r in enumerate(rooms):
        for who in (("engine", "bare") if i % 2 == 0 else ("bare", "engine")):
            t0 = time.perf_counter()
            if who == "engine":
                if eng is None:
                    eng = RouteEngine(model, rules)
                a = eng.ask(e, r)
                eng_s += time.perf_counter() - t0
                facts += eng.asserted_count
                fired += len(eng.firings)
            else:
                b = bare_route(model, rules, e, r)
                bare_s += time.perf_counter() - t0
        agree += same_answer(a, b)
    return {"routes": len(rooms), "facts": facts, "fired": fired, "seconds": eng_s,
            "bare_s": bare_s, "agree": agree}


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
                    bare = bare_route(model, rules, e, far.id)
                t[key].append(time.perf_counter() - t0)
        agree += same_answer(ans, bare)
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
          "| time | target | baseline: bare graph algorithms, same run | engine / baseline |")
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
        print(f"\n{r['part']}: the baseline's answers equal the engine's in {r['agree']} of "
              f"{r.get('rounds', r['routes'])} {'rounds' if 'rounds' in r else 'routes'}"
              + (f" (medians of {r['rounds']} rounds)" if "rounds" in r else ""))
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
