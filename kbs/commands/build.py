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
built yet.
"""

from __future__ import annotations

import os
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


def plan_inputs(plan: str, annotations: str | None, map_yaml: str | None):
    """``(plan, annotations, map_yaml)`` for perception: a map_server YAML (it has
    ``resolution``) or an Open-RMF building YAML is perceived as it is; any other YAML is an
    annotation file whose ``image`` names the picture."""
    from kbs.errors import UserError

    from perception.loading import check_regular, yaml_load

    for what, path in (("plan", plan), ("annotation file", annotations), ("map YAML", map_yaml)):
        if path:  # a FIFO, device or directory is refused before it is opened
            check_regular(path, what)
    if not plan.lower().endswith((".yaml", ".yml")):
        return plan, annotations, map_yaml
    data = yaml_load(plan)  # bounded: size, nesting, aliases; UTF-8
    map_keys = ("resolution", "origin", "negate", "occupied_thresh", "free_thresh")
    if isinstance(data, dict) and (any(k in data for k in map_keys) or "levels" in data
                                   or plan.endswith(".building.yaml")):
        return plan, annotations, map_yaml
    if not isinstance(data, dict) or not isinstance(data.get("image"), str):
        raise UserError("a plan YAML must be a map_server map, an Open-RMF building or an "
                        "annotation file naming its picture in 'image'; or pass the image "
                        "itself", path=plan)
    if annotations and os.path.abspath(annotations) != os.path.abspath(plan):
        raise UserError("PLAN is an annotation file already; drop --annotations", path=plan)
    image = os.path.join(os.path.dirname(plan), data["image"])
    check_regular(image, "plan image")
    return image, plan, map_yaml


def _sqlite_file(url: str | None) -> str | None:
    from kbs.store import _sqlite_path, database_url

    try:
        return _sqlite_path(database_url(url))
    except Exception:  # a bad URL is reported by Store itself
        return None


def _db_files(path: str) -> list[str]:
    return [path, path + "-journal", path + "-wal", path + "-shm"]


def _perceive(args, image, annotations, map_yaml, rules, progress):
    """Perception with the detected kind of image printed, and a drawing whose map is
    implausible refused (``perception.plausibility``): ``(model, report)``."""
    from kbs.errors import UserError
    from perception.pipeline import perceive
    from perception.plausibility import implausible

    progress.stage(f"perceiving {image}")
    extra = {"level": args.level} if args.level and image.endswith((".yaml", ".yml")) else {}
    style = getattr(args, "style", None)
    style = None if style in (None, "auto") else style
    report: dict = {}
    from perception.errors import PlanError

    try:
        model = perceive(image, annotations, robot_radius_m=args.robot_radius, map_yaml=map_yaml,
                         name=args.name.strip() if args.name else None, style=style,
                         widest_door_m=rules.widest_door_m, report=report,
                         names=rules.names, **extra)
    except (PlanError, UserError, KeyboardInterrupt):
        raise
    except MemoryError:
        raise UserError("not enough memory to perceive this image; downscale it (the walls "
                        "need about 0.05 m per pixel)", path=image) from None
    except Exception as exc:  # noqa: BLE001 - no traceback for an image that loads
        if os.environ.get("COGMAP_DEBUG"):
            raise
        kind = f", read as {report['kind'].line()}" if report.get("kind") else ""
        first = (str(exc).splitlines() or [""])[0][:160]
        raise UserError(f"perception failed on this image ({type(exc).__name__}: {first}"
                        f"{kind}); a cogmap bug, please report it (COGMAP_DEBUG=1 shows where); "
                        "meanwhile try --style lines, blueprint or occupancy", path=image) from None
    if report.get("kind") is not None:
        progress.stage(f"read as {report['kind'].line()}")
    problem = implausible(model, report)
    if problem:
        raise UserError(problem, path=image)
    progress.stage(f"{len(model.rooms())} rooms, {len(model.doors)} doors, "
                   f"{len(model.nodes)} nodes, {len(model.edges)} edges; inferring routes")
    return model, report


# Above this many rooms and entrances the knowledge base keeps distances from the entrances
# only, not between every two places.
ALL_PAIRS_LIMIT = 1500
# Most entrance -> room routes a build derives ahead (the rule engine takes about 7.5 ms of
# cpu a route: 200 in 1.5 s, docs/benchmarks.md; 1000 are 7 s, 13 s on a loaded machine);
# the rest are derived and stored when first asked. 200 entrances x 16 rooms took 31 s.
MAX_PRECOMPUTED_ROUTES = 1000


def derive(model, rules, progress: Progress):
    """Routes entrance -> room for every pair (at most :data:`MAX_PRECOMPUTED_ROUTES`, in
    entrance order), and all-pairs distances between rooms and entrances. Returns
    ``(answers, distances, unreachable, deferred)``; a room no route reaches (too narrow
    for the robot, a forbidding policy, no door) is listed, not fatal; ``deferred`` counts
    the pairs left to derive when asked."""
    from kbs.engine import RouteEngine, distances
    from kbs.errors import UserError

    starts = [e for _, e in sorted(model.entrances.items()) if e.node]
    rooms = model.rooms()
    pairs = [(e, r) for e in starts for r in rooms]
    unreachable = [(e.name, r.name, "no graph node") for e in starts for r in rooms
                   if not r.node]
    engine = RouteEngine(model, rules)
    answers = []
    todo = [(e, r) for e, r in pairs if r.node]
    deferred = max(0, len(todo) - MAX_PRECOMPUTED_ROUTES)
    todo = todo[:MAX_PRECOMPUTED_ROUTES]
    for i, (e, r) in enumerate(todo, 1):
        try:
            answers.append(engine.ask(e.node, r.node, rules.default_profile))
        except UserError as exc:
            unreachable.append((e.name, r.name, str(exc)))
        progress.count("routes", i, len(todo))
    ids = list(dict.fromkeys([e.node for e in starts] + [r.node for r in rooms if r.node]))
    if len(ids) <= ALL_PAIRS_LIMIT:
        progress.stage(f"distances between {len(ids)} places")
        dist = distances(model, ids) if len(ids) > 1 else {}
    else:
        # n^2 pairs stop paying (4 M rows at 2000 places); keep entrance -> every place
        progress.stage(f"distances from {len(starts)} entrances to {len(ids)} places "
                       f"(more than {ALL_PAIRS_LIMIT} places: not all pairs)")
        dist = distances(model, ids, sources=[e.node for e in starts])
    return answers, dist, unreachable, deferred


def run(args) -> int:
    from kbs.errors import UserError

    t0 = time.perf_counter()
    progress = Progress(args.quiet)
    if args.robot_radius is not None and not (0.0 < args.robot_radius <= 5.0):
        raise UserError(f"--robot-radius {args.robot_radius}: give the radius in metres, "
                        "more than 0 and at most 5 (e.g. 0.25)")
    if args.name is not None and not args.name.strip():
        raise UserError("--name is empty; give the plan a name or leave it out")
    if args.name is not None and (not args.name.isprintable() or len(args.name) > 200):
        raise UserError(f"--name {args.name!r}: give a name of at most 200 printable "
                        "characters (no control characters)")
    from kbs.commands.route import current_rules
    from kbs.store import Store, _text

    rules = current_rules(args.rules)
    image, annotations, map_yaml = plan_inputs(args.plan, args.annotations, args.map_yaml)
    db_file = _sqlite_file(args.db)
    fresh = [f for f in _db_files(db_file) if not os.path.exists(f)] if db_file else []
    try:
        store = Store(args.db, create=True)  # a bad --db fails now, not after perception
        if store.in_memory:
            raise UserError(f"--db {store.url}: an in-memory database is gone when cogmap "
                            "exits, so a build would store nothing; pass --db FILE")
        replace = bool(getattr(args, "replace", False))
        if image.endswith(".building.yaml") or (image.endswith((".yaml", ".yml"))
                                                and _is_building(image)):
            return run_building(args, image, annotations, rules, store, progress, t0, replace)
        if args.name and not replace:  # a name taken by another file: refused now too
            taken = {p.name: p.image_path for p in store.plans()}
            if args.name.strip() in taken and \
                    taken[args.name.strip()] != _text(os.path.abspath(image)):
                raise UserError(f"{store.path or store.url} already holds a plan called "
                                f"{args.name.strip()!r}, built from {taken[args.name.strip()]}; "
                                "pass --replace to replace it, or another --name")
        from perception.text import engine as ocr_engine

        if ocr_engine() is None and not args.quiet:
            print("note: no OCR engine (tesseract) installed: names printed on the plan are "
                  "not read; install it with `make ocr` (Debian's tesseract-ocr)",
                  file=sys.stderr)
        model, report = _perceive(args, image, annotations, map_yaml, rules, progress)
        for d in model.doors.values():  # an annotated door on a wall or off the plan's spaces
            if None in d.spaces:
                where = annotations or image
                raise UserError(f"door {d.name or d.id} at pixel ({d.centre_px[0]:.0f}, "
                                f"{d.centre_px[1]:.0f}) joins no two spaces: it is not on a "
                                "doorway between free spaces; move its centre_px onto the "
                                "opening", path=where)
        if _text(model.name) != model.name or not model.name.isprintable():
            # a name from a file name that is not UTF-8 or holds control characters
            import dataclasses

            clean = "".join(c if c.isprintable() else f"\\x{ord(c):02x}"
                            for c in _text(model.name))
            model = dataclasses.replace(model, name=clean)
        answers, dist, unreachable, deferred = derive(model, rules, progress)
        progress.stage(f"storing into {store.path or store.url}")
        if args.building and not args.level:
            raise UserError("--building needs --level: the level of the building this plan "
                            "shows")
        if args.level:
            from dataclasses import replace as with_level
            model = with_level(model, level=args.level)
        info = store.save_plans([dict(model=model, answers=answers, distances=dist,
                                      image_path=os.path.abspath(image), level=args.level,
                                      build_seconds=time.perf_counter() - t0)],
                                rules.hash, rules_source=str(rules.dir),
                                profile=rules.default_profile,
                                building=args.building.strip() if args.building else None,
                                replace=replace)[0]
    except BaseException:
        # a failed first build leaves no (empty) knowledge base behind
        for f in fresh:
            try:
                os.remove(f)
            except OSError:
                pass
        raise
    seconds = time.perf_counter() - t0
    n_dist = store.counts(info)["distances"]
    n_ent = sum(1 for e in model.entrances.values() if e.node)
    print(f"Built plan {info.name} from {_text(args.plan)} into {store.path or store.url} "
          f"in {seconds:.1f} s:")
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
    # room from another
    plan_opt = f" --plan {info.name}" if len(store.plans()) > 1 else ""
    rooms = [s for s in model.rooms() if s.name]
    room_of = {s.node: s.name for s in rooms if s.node}
    reached = [room_of[a.target] for a in answers if a.target in room_of]
    rooms = [s.name for s in rooms]
    if reached:
        print(f"Ask: cogmap ask \"how do I reach {reached[0]}?\"{plan_opt}")
    elif not n_ent and len(rooms) >= 2:
        print(f"Ask: cogmap ask \"how do I get to {rooms[1]} from {rooms[0]}?\"{plan_opt}")
    return 0


def _is_building(path: str) -> bool:
    from perception.pipeline import _has_levels
    from pathlib import Path

    return _has_levels(Path(path))


def run_building(args, path: str, annotations, rules, store, progress: Progress, t0: float,
                 replace: bool = True) -> int:
    """``cogmap build X.building.yaml``: every level (or ``--level``) perceived from the
    YAML's geometry, its routes derived, and all stored as one building in ONE
    transaction; plans are named ``<building>_<level>``."""
    from kbs.errors import UserError
    from perception.pipeline import perceive_level
    from perception.rmf import read_building

    building = read_building(path)
    # --name names the building, its plans <name>_<level>; with --level it names that plan
    one = args.name.strip() if args.name and args.level else None
    name = args.name.strip() if args.name and not args.level else building.name
    if args.level and args.level not in building.levels:
        raise UserError(f"{path}: has no level {args.level!r} (levels: "
                        f"{', '.join(building.levels)}); name one of them")
    levels = [args.level] if args.level else list(building.levels)
    todo = []
    for lv in levels:
        progress.stage(f"perceiving level {lv} of {name}")
        model = perceive_level(building, lv, annotations, robot_radius_m=args.robot_radius,
                               name=one or f"{name}_{lv}", names=rules.names)
        progress.stage(f"{lv}: {len(model.rooms())} rooms, {len(model.doors)} doors, "
                       f"{len(model.nodes)} nodes; inferring routes")
        answers, dist, unreachable, deferred = derive(model, rules, progress)
        todo.append((model, answers, dist, unreachable, deferred))
    progress.stage(f"storing into {store.path or store.url}")
    infos = store.save_plans(
        [dict(model=m, answers=a, distances=d, image_path=building.levels[m.level].drawing,
              level=m.level, build_seconds=time.perf_counter() - t0) for m, a, d, _, _ in todo],
        rules.hash, rules_source=str(rules.dir), profile=rules.default_profile, building=name,
        replace=replace)
    seconds = time.perf_counter() - t0
    lifts = ", ".join(f"{lf.name} ({'-'.join(lf.levels)})" for lf in building.lifts.values())
    print(f"Built building {name} from {args.plan} into {store.path or store.url} in "
          f"{seconds:.1f} s: {len(infos)} level{'s' * (len(infos) != 1)}"
          + (f", lifts {lifts}" if lifts else ", no lifts"))
    for info, (m, answers, _, unreachable, deferred) in zip(infos, todo):
        n_ent = sum(1 for e in m.entrances.values() if e.node)
        print(f"  {m.level} (plan {info.name}, elevation {m.elevation_m:g} m): "
              f"{len(m.rooms())} rooms, {len(m.doors)} doors, {len(m.nodes)} nodes, "
              f"{n_ent} named places, {len(answers)} routes"
              + (f" ({len(unreachable)} unreachable)" if unreachable else "")
              + (f", {deferred} more derived when asked" if deferred else ""))
    print(f"  rules {rules.hash[:12]} ({rules.dir}), profile {rules.default_profile}")
    top = todo[-1][0]
    named = [e.name for e in top.entrances.values() if e.node and not e.link]
    if named:
        print(f"Ask: cogmap ask \"how do I reach {named[0]}?\"")
    return 0
