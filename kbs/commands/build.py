"""``cogmap build PLAN``: perceive a plan, infer its cognitive map and store it.

    cogmap build kbs/examples/office.png --annotations kbs/examples/office.yaml
    cogmap build kbs/examples/office.yaml              # an annotation file naming its image
    cogmap build map.yaml --name willow                # a ROS map_server map
    cogmap build plan.png --robot-radius 0.4 --db sqlite:///floors.db --name L2 --level L2

Stages: perception (free space, medial axis, doors, rooms, graph) -> the rule engine derives
the route from every entrance to every room (the paper's start-to-target) and the all-pairs
walking distances between rooms and entrances -> ONE transaction stores it all, replacing
any plan of the same name. Nothing is written before everything is computed, so a build that
fails or is killed leaves the knowledge base as it was. Progress goes to stderr; the summary
to stdout. Exit codes: 0 ok, 2 bad input (plan, annotations, rules, --db), 3 a part not
built yet. The work is :func:`kbs.wayfinding.build_plan`; this command parses its arguments
and prints.
"""

from __future__ import annotations

from collections import Counter

import sys
import time

from kbs.commands import add_db_argument
from kbs.rulebase import add_rules_argument


def _metres(text: str) -> float:
    """A finite number (argparse type): nan and inf are refused by the flag's parser."""
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of metres") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number of metres")
    return v


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "build", help="perceive a plan, infer its routes and store its cognitive map",
        description="Read a floor plan (blueprint image with optional annotations, or a ROS "
                    "map_server YAML), find its corridors, turnings, doors and rooms, derive "
                    "the route from every entrance to every room and the distances between "
                    "them, and store everything in the knowledge base in one transaction.")
    p.add_argument("plan", metavar="PLAN",
                   help="plan image (PNG, JPG, TIFF, PGM), a map_server YAML, or an "
                        "annotation YAML whose 'image' names the picture")
    p.add_argument("--annotations", metavar="FILE",
                   help="annotation YAML: scale, rooms, doors, entrances (docs/plan-formats.md)")
    p.add_argument("--map-yaml", metavar="FILE",
                   help="ROS map_server YAML of the image (resolution, origin, thresholds)")
    p.add_argument("--name", metavar="NAME",
                   help="the plan's name in the knowledge base (default: the file name); "
                        "building the same file again replaces its plan")
    p.add_argument("--replace", action="store_true",
                   help="replace a plan of the same name built from another file (without "
                        "it such a build is refused and the stored plan kept)")
    p.add_argument("--level", metavar="NAME",
                   help="the building level this plan shows; for an Open-RMF building YAML, "
                        "build only this level (default: every level)")
    p.add_argument("--building", metavar="NAME",
                   help="store the plan as a level of building NAME (with --level), so that "
                        "its lifts and stairs join the building's other levels")
    p.add_argument("--robot-radius", type=_metres, default=None, metavar="METRES",
                   help="radius of who walks, in metres: narrower passages are dropped "
                        "(default: the annotations' robot_radius_m, else 0.25)")
    p.add_argument("--style", choices=("auto", "blueprint", "lines", "occupancy"), default=None,
                   help="how to read a raster: blueprint (walls drawn thick and filled), "
                        "lines (walls drawn as thin lines or outlines), occupancy (white free, "
                        "black wall, grey unknown); default auto: detected and printed "
                        "(docs/plan-formats.md)")
    add_db_argument(p)
    add_rules_argument(p)
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


class Progress:
    """Stage and counter messages on stderr, at most a few a second."""

    def __init__(self, quiet: bool = False):
        self.quiet = quiet
        self.t0 = time.perf_counter()
        self.last = 0.0

    def stage(self, text: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:6.1f} s] {text}", file=sys.stderr,
                  flush=True)

    def count(self, what: str, i: int, n: int) -> None:
        now = time.perf_counter()
        if self.quiet or (now - self.last < 1.0 and i != n):
            return
        self.last = now
        self.stage(f"{what} {i}/{n}")

    def note(self, text: str) -> None:
        if not self.quiet:
            print(f"note: {text}", file=sys.stderr)


def run(args) -> int:
    from kbs.store import _text
    from kbs.wayfinding import MAX_PRECOMPUTED_ROUTES, build_plan

    built = build_plan(args.plan, db=args.db, annotations=args.annotations,
                       map_yaml=args.map_yaml, name=args.name,
                       replace=bool(getattr(args, "replace", False)), level=args.level,
                       building=args.building, robot_radius=args.robot_radius,
                       style=getattr(args, "style", None), rules_dir=args.rules,
                       progress=Progress(args.quiet))
    if built.levels:
        return _print_building(args, built)
    store, info, model, report, rules = built.store, built.info, built.model, built.report, \
        built.rules
    answers, unreachable, deferred = built.answers, built.unreachable, built.deferred
    n_dist = store.counts(info)["distances"]
    n_ent = sum(1 for e in model.entrances.values() if e.node)
    print(f"Built plan {info.name} from {_text(args.plan)} into {store.path or store.url} "
          f"in {built.seconds:.1f} s:")
    print(f"  read as {report['kind'].line()}" if report.get("kind") else "  read as a building")
    print(f"  {len(model.rooms())} rooms, {len(model.doors)} doors, {len(model.nodes)} nodes, "
          f"{len(model.edges)} edges, {n_ent} entrance{'s' if n_ent != 1 else ''}")
    interior = report.get("interior")
    if interior is not None and len(interior.buildings_m2) > 1:
        print(f"  {len(interior.buildings_m2)} buildings on the sheet, largest first: "
              + ", ".join(f"{a:.0f} m²" for a in interior.buildings_m2)
              + " (each mapped; routes stay inside one)")
    print(f"  {len(answers)} routes from the entrance{'s' if n_ent != 1 else ''} to every room"
          f"{f' ({len(unreachable)} unreachable)' if unreachable else ''}, "
          f"{n_dist} distances")
    if deferred:
        print(f"  {deferred} more entrance-room routes (over {MAX_PRECOMPUTED_ROUTES}) are "
              "derived and stored when first asked")
    for e, r, why in unreachable[:5]:
        print(f"  unreachable: {r} from {e}: {why}")
    if len(unreachable) > 5:
        print(f"  ... and {len(unreachable) - 5} more unreachable")
    print(f"  rules {rules.hash[:12]} ({rules.dir}), profile {rules.default_profile}")
    if not n_ent:
        print("  no entrance: ask with 'from', e.g. cogmap ask \"how do I get to X from Y\"")
    # a question that has an answer: a room with a stored route, else (no entrance) one
    # room from another that its stored distances say it reaches
    plan_opt = f" --plan {info.name}" if len(store.plans()) > 1 else ""
    rooms = [s for s in model.rooms() if s.name]
    # a name several rooms share ("DEPTO" on every flat of floor302) asks back which one
    # is meant: the suggestion names rooms by a name of their own
    shared = Counter(s.name.casefold() for s in rooms)
    room_of = {s.node: s.name for s in rooms if s.node and shared[s.name.casefold()] == 1}
    reached = [room_of[a.target] for a in answers if a.target in room_of]
    if reached:
        print(f"Ask: cogmap ask \"how do I reach {reached[0]}?\"{plan_opt}")
    elif not n_ent:
        pair = next(((a, b) for a in room_of for b in store.distances_from(info, a)
                     if b in room_of and b != a), None)
        if pair:
            print(f"Ask: cogmap ask \"how do I get to {room_of[pair[1]]} from "
                  f"{room_of[pair[0]]}?\"{plan_opt}")
    return 0


def _print_building(args, built) -> int:
    """The summary of an Open-RMF building's build: one line per level."""
    store, rules, name = built.store, built.rules, built.building_name
    lifts = ", ".join(f"{lf.name} ({'-'.join(lf.levels)})"
                      for lf in built.building.lifts.values())
    print(f"Built building {name} from {args.plan} into {store.path or store.url} in "
          f"{built.seconds:.1f} s: {len(built.levels)} level{'s' * (len(built.levels) != 1)}"
          + (f", lifts {lifts}" if lifts else ", no lifts"))
    for lv in built.levels:
        m = lv.model
        n_ent = sum(1 for e in m.entrances.values() if e.node)
        print(f"  {m.level} (plan {lv.info.name}, elevation {m.elevation_m:g} m): "
              f"{len(m.rooms())} rooms, {len(m.doors)} doors, {len(m.nodes)} nodes, "
              f"{n_ent} named places, {len(lv.answers)} routes"
              + (f" ({len(lv.unreachable)} unreachable)" if lv.unreachable else "")
              + (f", {lv.deferred} more derived when asked" if lv.deferred else ""))
    print(f"  rules {rules.hash[:12]} ({rules.dir}), profile {rules.default_profile}")
    named = [e.name for e in built.levels[-1].model.entrances.values() if e.node and not e.link]
    if named:
        print(f"Ask: cogmap ask \"how do I reach {named[0]}?\"")
    return 0
