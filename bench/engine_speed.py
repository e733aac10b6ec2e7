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
"""

from __future__ import annotations

import argparse
import math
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


def part_floor(n_rooms: int, rules) -> dict:
    from kbs.engine import RouteEngine

    model, e, shape, gen_s = _truth_model("floor", n_rooms=n_rooms)
    rooms = [n.id for n in model.nodes.values() if n.kind == "room"]
    t0 = time.perf_counter()
    eng = RouteEngine(model, rules)
    facts = fired = 0
    answers = []
    for r in rooms:
        answers.append(eng.ask(e, r))
        facts += eng.asserted_count
        fired += len(eng.firings)
    dt = time.perf_counter() - t0
    return {"part": f"entrance -> each of {len(rooms)} rooms", "plan_px": shape,
            "nodes": len(model.nodes), "edges": len(model.edges), "routes": len(answers),
            "facts": facts, "fired": fired, "seconds": dt, "target_s": 5.0,
            "generate_s": gen_s}


def part_perceived(n_rooms: int, rules) -> dict:
    """The same request set on the graph perception builds from the generated image."""
    from kbs.engine import RouteEngine
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate(layout="floor", seed=0, n_rooms=n_rooms)
    model = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations, name="floor")
    e = next(x.node for x in model.entrances.values())
    rooms = [s.node for s in model.spaces.values() if s.kind == "room" and s.node]
    t0 = time.perf_counter()
    eng = RouteEngine(model, rules)
    facts = fired = 0
    for r in rooms:
        eng.ask(e, r)
        facts += eng.asserted_count
        fired += len(eng.firings)
    dt = time.perf_counter() - t0
    return {"part": f"entrance -> each of {len(rooms)} rooms, perceived graph",
            "plan_px": plan.image.shape, "nodes": len(model.nodes), "edges": len(model.edges),
            "routes": len(rooms), "facts": facts, "fired": fired, "seconds": dt,
            "target_s": 5.0, "generate_s": 0.0}


def part_big(n_rooms: int, size: int, rules) -> dict:
    from kbs.engine import RouteEngine

    model, e, shape, gen_s = _truth_model("floor", n_rooms=n_rooms, size=size)
    ex, ey = model.nodes[e].px
    far = max((n for n in model.nodes.values() if n.kind == "room"),
              key=lambda n: math.hypot(n.px[0] - ex, n.px[1] - ey))
    t0 = time.perf_counter()
    eng = RouteEngine(model, rules)        # builds the graph arrays (first request)
    ans = eng.ask(e, far.id)
    cold = time.perf_counter() - t0
    t1 = time.perf_counter()
    ans = eng.ask(e, far.id)
    warm = time.perf_counter() - t1
    return {"part": f"one route, entrance -> farthest room ({far.name})", "plan_px": shape,
            "nodes": len(model.nodes), "edges": len(model.edges), "routes": 1,
            "facts": eng.asserted_count, "fired": len(eng.firings), "seconds": cold,
            "warm_s": warm, "target_s": 2.0, "generate_s": gen_s,
            "route": f"{len(ans.nodes)} nodes, {ans.length_m:.0f} m, {ans.turns} turnings, "
                     f"{len(ans.candidates)} candidates"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench engine", description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int, default=200, help="rooms of the first floor (200)")
    ap.add_argument("--big-rooms", type=int, default=20000,
                    help="rooms of the large floor (20000: ~40k graph nodes)")
    ap.add_argument("--size", type=int, default=16000, help="large floor's side in px (16000)")
    ap.add_argument("--skip-big", action="store_true", help="leave out the large floor")
    ap.add_argument("--skip-perceived", action="store_true",
                    help="leave out the 200-room floor as perception sees it")
    ap.add_argument("--rules", default=None, help="rule base directory (default: the bundled)")
    args = ap.parse_args(argv)

    import experta
    import scipy

    from kbs.rulebase import load_rules

    rules = load_rules(args.rules)
    results = [part_floor(args.rooms, rules)]
    if not args.skip_perceived:
        results.append(part_perceived(args.rooms, rules))
    if not args.skip_big:
        results.append(part_big(args.big_rooms, args.size, rules))
    print(f"experta {experta.__version__ if hasattr(experta, '__version__') else '1.9.4'}, "
          f"scipy {scipy.__version__}, Python {sys.version.split()[0]}")
    print("| part | plan (px) | graph nodes / edges | routes | facts asserted | rules fired "
          "| time | target |")
    print("|---|---|---|---|---|---|---|---|")
    ok = True
    for r in results:
        h, w = r["plan_px"]
        extra = f" (again: {r['warm_s']:.2f} s)" if "warm_s" in r else ""
        print(f"| {r['part']} | {w} x {h} | {r['nodes']} / {r['edges']} | {r['routes']} | "
              f"{r['facts']} | {r['fired']} | {r['seconds']:.2f} s{extra} | < {r['target_s']:g} s |")
        ok &= r["seconds"] < r["target_s"]
    for r in results:
        if "route" in r:
            print(f"\nlarge floor route: {r['route']}; generating the plan took "
                  f"{r['generate_s']:.1f} s (not counted)")
    print("\nall within target" if ok else "\nSLOWER THAN TARGET")
    return 0 if ok else 1


run = main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
