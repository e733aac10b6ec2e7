"""Wayfinding, the application: a plan's knowledge built, and route and "where" questions
answered from it, for every front end (``cogmap build/ask/route/render/demo`` and the web
server :mod:`kbs.web.app`). Nothing here prints or parses a command line or a request: a
command parses its arguments, calls these functions and prints what they return; the web
handler parses the request and serialises the same values. Errors are
:class:`kbs.errors.UserError` with the message a user sees in both (the CLI prints it and
exits 2, the web answers 404/422 with it).

Building (:func:`build_plan`): perception reads the plan (or each level of a building), the rule
engine derives the route from every entrance to every room (:func:`derive`) and the walking
distances, and ONE transaction stores it all; nothing is written before everything is
computed.

Answering: :func:`route_ends` / :func:`question_ends` resolve the two ends of a route (names
forgiving, "did you mean", the nearest entrance when no start is given, the level of a
building a place is on), :func:`find` reads the answer from the knowledge base under the
rule set in force or derives it with the engine, :func:`keep` stores a derived one, and
:func:`answer_json` / :func:`where_json` are the JSON of ``docs/json.md``;
:func:`place_list` is what a question can name (``cogmap places``, the web's listing and
suggestions). Reading a stored answer imports no OpenCV, scipy, experta, numpy or
SQLAlchemy (the engine and perception are imported only when something must be derived or
built).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable

from kbs import building_answers as ba
from kbs.building_answers import Located
from kbs.errors import UserError


def load_rules(rules_dir: str | None):
    """The rule base in force (checked; a broken one raises RuleError, exit 2)."""
    from kbs.rulebase import load_rules as load

    return load(rules_dir)


def check_profile(rules, profile: str | None) -> str:
    """The profile to use (the rule base's default for None); a UserError otherwise."""
    profile = profile or rules.default_profile
    if profile not in rules.profiles:
        raise UserError(f"unknown profile {profile!r}; the rule base defines "
                        + ", ".join(sorted(rules.profiles)))
    return profile


# ============================================================================ building

class Silent:
    """Progress that says nothing (the interface of ``kbs.commands.build.Progress``)."""

    def stage(self, text: str) -> None:
        pass

    def count(self, what: str, i: int, n: int) -> None:
        pass

    def note(self, text: str) -> None:
        pass


# Above this many rooms and entrances the knowledge base keeps distances from the entrances
# only, not between every two places.
ALL_PAIRS_LIMIT = 1500
# Most entrance -> room routes a build derives ahead (the rule engine takes about 7.5 ms of
# cpu a route: 200 in 1.5 s, docs/benchmarks.md; 1000 are 7 s, 13 s on a loaded machine);
# the rest are derived and stored when first asked. 200 entrances x 16 rooms took 31 s.
MAX_PRECOMPUTED_ROUTES = 1000


def plan_inputs(plan: str, annotations: str | None, map_yaml: str | None):
    """``(plan, annotations, map_yaml)`` for perception: a map_server YAML (it has
    ``resolution``) or an Open-RMF building YAML is perceived as it is; any other YAML is an
    annotation file whose ``image`` names the picture."""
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


def derive(model, rules, progress=None):
    """Routes entrance -> room for every pair (at most :data:`MAX_PRECOMPUTED_ROUTES`, in
    entrance order), and all-pairs distances between rooms and entrances. Returns
    ``(answers, distances, unreachable, deferred)``; a room no route reaches (too narrow
    for the robot, a forbidding policy, no door) is listed, not fatal; ``deferred`` counts
    the pairs left to derive when asked."""
    from kbs.engine import RouteEngine, distances

    progress = progress or Silent()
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


@dataclass
class Built:
    """One plan built and stored: what ``cogmap build`` reports."""

    store: Any
    info: Any                      # the stored plan (kbs.store.PlanInfo)
    model: Any                     # the perceived map (cognitive_map.MapModel)
    report: dict                   # perception's report: the kind of image, the interior
    answers: list                  # the routes derived ahead
    unreachable: list              # (entrance, room, why) no route reaches
    deferred: int                  # entrance-room routes left to derive when asked
    rules: Any
    seconds: float
    building: Any = None           # of a building YAML: perception.rmf's building read
    building_name: str | None = None  # ... and its name as stored
    levels: list = field(default_factory=list)   # of a building: one Built per level


def _perceive(image, annotations, map_yaml, *, level, robot_radius, name, style, rules,
              progress):
    """Perception with the detected kind of image reported, and a drawing whose map is
    implausible refused (``perception.plausibility``): ``(model, report)``."""
    from perception.errors import PlanError
    from perception.pipeline import perceive
    from perception.plausibility import implausible

    progress.stage(f"perceiving {image}")
    extra = {"level": level} if level and image.endswith((".yaml", ".yml")) else {}
    style = None if style in (None, "auto") else style
    report: dict = {}
    try:
        model = perceive(image, annotations, robot_radius_m=robot_radius, map_yaml=map_yaml,
                         name=name.strip() if name else None, style=style,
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


def _sqlite_file(url: str | None) -> str | None:
    from kbs.store import _sqlite_path, database_url

    try:
        return _sqlite_path(database_url(url))
    except Exception:  # a bad URL is reported by Store itself
        return None


def _db_files(path: str) -> list[str]:
    return [path, path + "-journal", path + "-wal", path + "-shm"]


def check_build_options(*, robot_radius: float | None, name: str | None) -> None:
    """The checks of ``--robot-radius`` and ``--name`` (before anything is read)."""
    if robot_radius is not None and not (0.0 < robot_radius <= 5.0):
        raise UserError(f"--robot-radius {robot_radius}: give the radius in metres, "
                        "more than 0 and at most 5 (e.g. 0.25)")
    if name is not None and not name.strip():
        raise UserError("--name is empty; give the plan a name or leave it out")
    if name is not None and (not name.isprintable() or len(name) > 200):
        raise UserError(f"--name {name!r}: give a name of at most 200 printable "
                        "characters (no control characters)")


def build_plan(plan: str, *, db: str | None = None, annotations: str | None = None,
               map_yaml: str | None = None, name: str | None = None, replace: bool = False,
               level: str | None = None, building: str | None = None,
               robot_radius: float | None = None, style: str | None = None,
               rules_dir: str | None = None, progress=None) -> Built:
    """Perceive ``plan``, derive its routes and distances and store it all in ONE
    transaction (replacing a plan of the same name built from the same file; another
    file's only with ``replace``). A failed first build leaves no knowledge base behind.
    An Open-RMF building YAML is built level by level, as one building (``levels``)."""
    from kbs.store import Store, _text

    t0 = time.perf_counter()
    progress = progress or Silent()
    check_build_options(robot_radius=robot_radius, name=name)
    rules = load_rules(rules_dir)
    image, annotations, map_yaml = plan_inputs(plan, annotations, map_yaml)
    db_file = _sqlite_file(db)
    fresh = [f for f in _db_files(db_file) if not os.path.exists(f)] if db_file else []
    try:
        store = Store(db, create=True)  # a bad --db fails now, not after perception
        if store.in_memory:
            raise UserError(f"--db {store.url}: an in-memory database is gone when cogmap "
                            "exits, so a build would store nothing; pass --db FILE")
        if image.endswith(".building.yaml") or (image.endswith((".yaml", ".yml"))
                                                and _is_building(image)):
            return _build_building(image, annotations, rules, store, progress, t0,
                                   name=name, level=level, robot_radius=robot_radius,
                                   replace=replace)
        if name and not replace:  # a name taken by another file: refused now too
            taken = {p.name: p.image_path for p in store.plans()}
            if name.strip() in taken and taken[name.strip()] != _text(os.path.abspath(image)):
                raise UserError(f"{store.path or store.url} already holds a plan called "
                                f"{name.strip()!r}, built from {taken[name.strip()]}; "
                                "pass --replace to replace it, or another --name")
        from perception.text import engine as ocr_engine

        if ocr_engine() is None:
            progress.note("no OCR engine (tesseract) installed: names printed on the plan "
                          "are not read; install it with `make ocr` (Debian's tesseract-ocr)")
        model, report = _perceive(image, annotations, map_yaml, level=level,
                                  robot_radius=robot_radius, name=name, style=style,
                                  rules=rules, progress=progress)
        for d in model.doors.values():  # an annotated door on a wall or off the plan's spaces
            if None in d.spaces:
                raise UserError(f"door {d.name or d.id} at pixel ({d.centre_px[0]:.0f}, "
                                f"{d.centre_px[1]:.0f}) joins no two spaces: it is not on a "
                                "doorway between free spaces; move its centre_px onto the "
                                "opening", path=annotations or image)
        if _text(model.name) != model.name or not model.name.isprintable():
            # a name from a file name that is not UTF-8 or holds control characters
            from dataclasses import replace as renamed

            clean = "".join(c if c.isprintable() else f"\\x{ord(c):02x}"
                            for c in _text(model.name))
            model = renamed(model, name=clean)
        answers, dist, unreachable, deferred = derive(model, rules, progress)
        progress.stage(f"storing into {store.path or store.url}")
        if building and not level:
            raise UserError("--building needs --level: the level of the building this plan "
                            "shows")
        if level:
            from dataclasses import replace as with_level

            model = with_level(model, level=level)
        info = store.save_plans([dict(model=model, answers=answers, distances=dist,
                                      image_path=os.path.abspath(image), level=level,
                                      build_seconds=time.perf_counter() - t0)],
                                rules.hash, rules_source=str(rules.dir),
                                profile=rules.default_profile,
                                building=building.strip() if building else None,
                                replace=replace)[0]
    except BaseException:
        # a failed first build leaves no (empty) knowledge base behind
        for f in fresh:
            try:
                os.remove(f)
            except OSError:
                pass
        raise
    return Built(store, info, model, report, answers, unreachable, deferred, rules,
                 time.perf_counter() - t0)


def _is_building(path: str) -> bool:
    from pathlib import Path

    from perception.pipeline import _has_levels

    return _has_levels(Path(path))


def _build_building(path: str, annotations, rules, store, progress, t0: float, *,
                    name: str | None, level: str | None, robot_radius: float | None,
                    replace: bool = True) -> Built:
    """Every level (or ``level``) of an Open-RMF building YAML perceived from its geometry,
    its routes derived, and all stored as one building in ONE transaction; plans are named
    ``<building>_<level>``. The :class:`Built` of the building has one per level."""
    from perception.pipeline import perceive_level
    from perception.rmf import door_notes, read_building

    building = read_building(path)
    # name names the building, its plans <name>_<level>; with level it names that plan
    one = name.strip() if name and level else None
    bname = name.strip() if name and not level else building.name
    if level and level not in building.levels:
        raise UserError(f"{path}: has no level {level!r} (levels: "
                        f"{', '.join(building.levels)}); name one of them")
    levels = [level] if level else list(building.levels)
    todo = []
    for lv in levels:
        progress.stage(f"perceiving level {lv} of {bname}")
        # where the drawing and the YAML disagree on a door: one line each (docs/plan-formats.md)
        for line in door_notes(building, lv):
            progress.note(line)
        model = perceive_level(building, lv, annotations, robot_radius_m=robot_radius,
                               name=one or f"{bname}_{lv}", names=rules.names)
        progress.stage(f"{lv}: {len(model.rooms())} rooms, {len(model.doors)} doors, "
                       f"{len(model.nodes)} nodes; inferring routes")
        answers, dist, unreachable, deferred = derive(model, rules, progress)
        todo.append((model, answers, dist, unreachable, deferred))
    progress.stage(f"storing into {store.path or store.url}")
    infos = store.save_plans(
        [dict(model=m, answers=a, distances=d, image_path=building.levels[m.level].drawing,
              level=m.level, build_seconds=time.perf_counter() - t0) for m, a, d, _, _ in todo],
        rules.hash, rules_source=str(rules.dir), profile=rules.default_profile, building=bname,
        replace=replace)
    seconds = time.perf_counter() - t0
    built = [Built(store, info, m, {}, a, u, n, rules, seconds)
             for info, (m, a, _, u, n) in zip(infos, todo)]
    return Built(store, None, built[-1].model, {}, [x for b in built for x in b.answers],
                 [x for b in built for x in b.unreachable], sum(b.deferred for b in built),
                 rules, seconds, building=building, building_name=bname, levels=built)


# ============================================================================ answering

@dataclass(frozen=True)
class Ends:
    """The two ends of a route; ``between`` when they are on different levels."""

    origin: Located
    target: Located

    @property
    def between(self) -> bool:
        return ba.between_levels(self.origin, self.target)

    @property
    def here(self) -> bool:
        """The route starts where it ends ("You are at X already")."""
        return not self.between and self.origin.place.node == self.target.place.node


def _is_position(text: str | None) -> bool:
    from kbs.questions import parse_position

    return text is not None and parse_position(text) is not None


def plan_ends(store, info, origin_text: str | None, target_text: str) -> Ends:
    """The ends of a route between two places of one plan, as ``cogmap route --from O --to
    T`` reads them: ``--to exit`` of several entrances is the one nearest to the origin, an
    origin of several the one nearest to the target, a position the nearest node the other
    end reaches. ``origin_text`` None: where ``cogmap ask`` starts, the entrance."""
    from kbs.questions import AmbiguousPlace, default_origin, resolve_place

    try:
        target = resolve_place(store, info, target_text, "to")
    except AmbiguousPlace as e:  # "--to exit" of several: the nearest to the origin
        if origin_text is None or not all(p.kind == "entrance" for p in e.places):
            raise
        origin = resolve_place(store, info, origin_text, "from")
        target = resolve_place(store, info, target_text, "to", near=origin)
    if origin_text is None:
        origin = default_origin(store, info, target)
    else:
        origin = resolve_place(store, info, origin_text, "from", reachable_from=target.node,
                               near=target)
        if target.kind == "point":  # a position: the nearest node the origin reaches
            target = resolve_place(store, info, target_text, "to", reachable_from=origin.node)
    return Ends(Located(info, origin), Located(info, target))


def route_ends(store, plan: str | None, origin_text: str | None, target_text: str) -> Ends:
    """The ends ``cogmap route --from O --to T`` resolves on the knowledge base (``plan``:
    ``--plan``; on a building, the level each place is on). Call inside
    ``store.snapshot()``."""
    from kbs.questions import default_origin, resolve_place

    plans = ba.scope(store, plan)
    if len(plans) > 1 and not (_is_position(origin_text) or _is_position(target_text)):
        named = plans[0] if plan is not None else None  # --plan's level wins a tie
        target = ba.locate(store, plans, target_text, "to", resolve_place, prefer=named)
        if origin_text is None:
            origin = ba.building_origin(store, plans, target, default_origin)
        else:
            near = [target.info] + [p for p in plans if p.id != target.info.id]
            origin = ba.locate(store, near, origin_text, "from", resolve_place,
                               prefer=named or target.info)
        return Ends(origin, target)
    # one plan (or a position on a building's level: --plan names it)
    info = plans[0] if len(plans) == 1 or plan is not None else store.plan(plan)
    return plan_ends(store, info, origin_text, target_text)


def question_ends(store, plan: str | None, question) -> tuple[str, Ends | Located]:
    """``("route", Ends)`` or ``("where", Located)`` for a question (text, or the
    :class:`kbs.questions.Question` parsed from it) as ``cogmap ask`` reads it (a
    :class:`UserError` for one it cannot use, with "did you mean"). Call inside
    ``store.snapshot()``."""
    from kbs.questions import default_origin, parse_question, resolve_question

    q = parse_question(question) if isinstance(question, str) else question
    plans = ba.scope(store, plan)
    if len(plans) == 1:
        info = plans[0]
        origin, target = resolve_question(store, info, q)
        if q.kind == "where":
            return "where", Located(info, target)
        if origin is None:
            origin = default_origin(store, info, target)
        return "route", Ends(Located(info, origin), Located(info, target))
    origin_at, target_at = locate_question(store, plans, q)
    if q.kind == "where":
        return "where", target_at
    if origin_at is None:
        origin_at = ba.building_origin(store, plans, target_at, default_origin)
    if not ba.between_levels(origin_at, target_at):
        origin_at = Located(target_at.info, origin_at.place)
    return "route", Ends(origin_at, target_at)


def locate_question(store, plans, q) -> tuple[Located | None, Located]:
    """``(origin Located or None, target Located)`` of a question over a building's levels;
    tries each reading of the question, raising the first reading's error if none works."""
    from kbs.questions import resolve_place

    first = None
    for target_text, origin_text in q.readings:
        try:
            target = ba.locate(store, plans, target_text, "to", resolve_place)
            origin = None
            if origin_text is not None:
                near = [target.info] + [p for p in plans if p.id != target.info.id]
                try:
                    origin = ba.locate(store, [target.info], origin_text, "from", resolve_place)
                except UserError:
                    origin = ba.locate(store, near, origin_text, "from", resolve_place)
            return origin, target
        except UserError as e:
            first = first or e
    raise first


STORED = "knowledge base"
DERIVED = "rule engine"


def find(store, ends: Ends, *, rules, profile: str | None = None, firings: bool = False,
         watch: Callable | None = None):
    """``(RouteAnswer, source)``: from the knowledge base when it holds the route under the
    rule set in force and the profile (``source`` :data:`STORED`; with ``firings`` its
    stored firings too), else derived by the engine from the stored plan (:data:`DERIVED`;
    ``watch(firing)`` sees each firing as it happens). Not stored: see :func:`keep`, once
    the read snapshot is over. Call inside ``store.snapshot()``."""
    profile = check_profile(rules, profile)
    if ends.between:
        # building_answers prints a derivation's live firings itself when traced
        return ba.building_answer(store, ends.origin, ends.target, rules=rules,
                                  profile=profile, trace=firings or watch is not None)
    info = ends.origin.info
    o, t = ends.origin.place.node, ends.target.place.node
    answer = store.get_route(info, o, t, rules.hash, profile, firings=firings)
    if answer is not None:
        return answer, STORED
    from kbs.engine import infer_route

    model = store.load_model(info, labels=True)  # free space: the walked path
    return infer_route(model, o, t, rules, profile=profile, watch=watch), DERIVED


def find_with_firings(store, ends: Ends, *, rules, profile: str | None = None):
    """``(RouteAnswer with its firings, source)`` for ``why``: the stored answer when it
    kept its firings, else derived by the engine (not stored: see :func:`keep`)."""
    profile = check_profile(rules, profile)
    o, t = ends.origin, ends.target
    if ends.between:
        from kbs.building import qualify

        o_key, t_key = qualify(o.info.level, o.place.node), qualify(t.info.level, t.place.node)
    else:
        o_key, t_key = o.place.node, t.place.node
    answer = store.get_route(o.info, o_key, t_key, rules.hash, profile, firings=True)
    if answer is not None and answer.firings:
        return answer, STORED
    from kbs.engine import infer_route

    if ends.between:
        from kbs.building import join_levels

        levels = store.levels(o.info.building)
        model = join_levels(o.info.building,
                            [store.load_model(p, labels=True) for p in levels])  # walked per level
        return replace(infer_route(model, o_key, t_key, rules, profile=profile),
                       plan=o.info.name), DERIVED
    return infer_route(store.load_model(o.info, labels=True), o_key, t_key, rules,
                       profile=profile), DERIVED


def keep(store, ends: Ends, answer, source: str, *, rules, profile: str | None = None) -> None:
    """Store an answer the engine derived (nothing for one read from the knowledge base;
    nothing either when the plan was rebuilt meanwhile). Outside the read snapshot."""
    if source != DERIVED:
        return
    if ends.between:
        ba.store_building_answer(store, ends.origin, answer, source, rules=rules,
                                 profile=profile)
    else:
        store.save_routes(ends.origin.info, [answer], profile or rules.default_profile,
                          rules_source=str(rules.dir))


def why_heading(ends: Ends, source: str) -> str:
    """The first line of ``cogmap why`` (and the web's "why"): the route's ends, where they
    are and where the answer came from."""
    info = ends.origin.info
    where = f"building {info.building}" if ends.between else f"plan {info.name}"
    return (f"From {ends.origin.place.name} to {ends.target.place.name} ({where}; "
            f"answer from the {source}):")


def answer_route(store, ends: Ends, *, rules, profile: str | None = None):
    """:func:`find` in a snapshot then :func:`keep`: ``(RouteAnswer, source)``."""
    with store.snapshot():
        answer, source = find(store, ends, rules=rules, profile=profile)
    keep(store, ends, answer, source, rules=rules, profile=profile)
    return answer, source


def origin_choice(store, ends: Ends) -> str | None:
    """Why the route starts where it does when cogmap chose among several entrances (the
    JSON's ``from_choice``); None when the asker named the start or it is a building's."""
    if ends.between:
        return None
    from kbs.questions import origin_note

    return origin_note(store, ends.origin.info, ends.origin.place, ends.target.place)


def answer_json(store, ends: Ends, answer, source: str) -> dict[str, Any]:
    """The answer as ``cogmap ask/route --json`` prints it (``docs/json.md``). Call inside
    ``store.snapshot()``."""
    out: dict[str, Any] = answer.to_json()
    out.update(from_name=ends.origin.place.name, to_name=ends.target.place.name, source=source)
    if ends.between:
        out.update(from_level=ends.origin.info.level, to_level=ends.target.info.level,
                   building=ends.origin.info.building)
    why_origin = origin_choice(store, ends)
    if why_origin:
        out["from_choice"] = why_origin
    out["notes"] = [n.to_json() for n in route_notes(store, ends, answer)]
    return out


def route_notes(store, ends: Ends, answer) -> list:
    """The doors the route goes through (or starts or ends at) that the plan's source
    declares and its drawing does not show (tagged ``not drawn`` by perception: docs/
    plan-formats.md, "When the YAML and the drawing disagree"), in walking order, as
    :class:`kbs.explain.DoorNote`. Reads each level's graph nodes and the doors of the
    spaces the route is in from the knowledge base. Call inside ``store.snapshot()``."""
    from kbs.building import qualify, split
    from kbs.explain import NOT_DRAWN_TAG, DoorNote, doors_through

    if ends.between:
        plans = {p.level: p for p in store.levels(ends.origin.info.building)}
    else:
        plans = {None: ends.origin.info}
    td = answer.target_door.door if answer.target_door is not None else None
    td_level, td_key = split(td) if td and ends.between else (None, td)
    runs: list[tuple[str | None, list[str]]] = []   # the route's stretches, level by level
    for key in answer.nodes:
        level, local = split(key) if ends.between else (None, key)
        if runs and runs[-1][0] == level:
            runs[-1][1].append(local)
        else:
            runs.append((level, [local]))
    out: list = []
    for i, (level, local) in enumerate(runs):
        info = plans.get(level)
        if info is None:
            continue
        space_of = {g.key: g.space for g in store.graph_nodes(info)[0]}
        doors: dict = {}
        for s in {space_of.get(k) for k in local} - {None}:
            doors.update((d.id, d) for d in store.doors_of(info, s))
        target = td_key if i == len(runs) - 1 and td_level == level else None
        for d in doors_through(local, space_of, doors.values(), target):
            if NOT_DRAWN_TAG in d.tags:
                out.append(DoorNote(qualify(level, d.id) if ends.between else d.id, d.name,
                                    level if ends.between else info.level,
                                    target=d.id == target, between=ends.between))
    return out


def where_json(store, info, place) -> dict[str, Any]:
    """``cogmap ask "where is X" --json``: position, size, doors, distance from entrances."""
    space = store.space(info, place.key) if place.kind in ("room", "corridor") else None
    doors = store.doors_of(info, place.key) if space else []
    dist = {}
    if place.node:
        for e in store.entrances(info):
            d = store.distance(info, e.node, place.node) if e.node else None
            if d is not None:
                dist[e.name] = d
    sources = store.name_sources(info).get((place.kind, place.key), [])
    pos_px = space.label_px if space else place.px
    pos_m = info.scale.to_m(pos_px) if pos_px else place.m
    return {
        "plan": info.name, "place": place.name, "kind": place.kind, "id": place.key,
        "node": place.node, "px": list(pos_px) if pos_px else None,
        "m": [round(v, 3) for v in pos_m] if pos_m else None,
        "area_m2": space.area_m2 if space else None,
        "aliases": list(space.aliases) if space else [],
        "names": [{"name": n.name, "source": n.source, "confidence": n.confidence}
                  for n in sources],
        "doors": [{"id": d.id, "name": d.name, "spaces": list(d.spaces),
                   "px": list(d.centre_px), "m": list(d.centre_m), "width_m": d.width_m}
                  for d in doors],
        "distance_m": dist}


def where_text(store, info, place, facts: dict[str, Any] | None = None) -> str:
    """``cogmap ask "where is X"``: the facts of :func:`where_json` as lines of text."""
    facts = facts if facts is not None else where_json(store, info, place)
    what = f"{place.kind} {place.key}" if place.name != place.key else place.kind
    lines = [f"{place.name} ({what}, plan {info.name})"]
    if facts["m"]:
        (x, y), (c, r) = facts["m"], facts["px"] or (float("nan"), float("nan"))
        lines.append(f"  at x {x:.1f} m, y {y:.1f} m (pixel {c:.0f}, {r:.0f})")
    if facts["area_m2"]:
        lines.append(f"  area {facts['area_m2']:.1f} m2")
    also = list(facts["aliases"])
    also += [f"{n['name']} ({'printed' if n['source'] == 'ocr' else n['source']})"
             for n in facts["names"] if n["name"] != place.name and n["name"] not in also]
    if also:
        lines.append(f"  also called {', '.join(also)}")
    for d in facts["doors"]:
        other = d["spaces"][0] if d["spaces"][1] == place.key else d["spaces"][1]
        other_space = store.space(info, other)
        lines.append(f"  door {d['name'] or d['id']} ({d['width_m']:.2f} m wide) to "
                     f"{other_space.name if other_space else other}")
    for name, d in facts["distance_m"].items():
        lines.append(f"  {d:.1f} m walk from {name}")
    return "\n".join(lines)


# ============================================================================ places

def place_list(store, info) -> list[dict]:
    """The places of one plan: name, kind, id, node, aliases, tags, link (JSON-ready)."""
    tags = store.place_tags(info)
    sources = store.name_sources(info)
    by_key: dict[tuple[str, str], dict] = {}
    for pl in store.places(info):
        key = (pl.kind, pl.key)
        entry = by_key.get(key)
        if entry is None:
            if pl.kind == "node" and pl.match == "id":
                continue            # graph nodes are for developers (their ids still work)
            t, link = tags.get(pl.key, ([], None)) if pl.kind == "entrance" else ([], None)
            entry = by_key[key] = {
                "name": pl.name, "kind": _kind(pl.kind, t), "id": pl.key, "node": pl.node,
                "aliases": [], "tags": sorted(t), "link": link,
                "plan": info.name, "level": info.level, "building": info.building,
                "names": [{"name": n.name, "source": n.source, "confidence": n.confidence}
                          for n in sources.get((pl.kind, pl.key), [])]}
        if pl.matched not in (entry["name"], pl.key, "entrance") and pl.match != "id":
            entry["aliases"].append(pl.matched)
    return sorted(by_key.values(), key=lambda e: (_ORDER.get(e["kind"], 9), e["name"].lower()))


_ORDER = {"room": 0, "place": 1, "lift": 2, "stairs": 2, "door": 3, "corridor": 4, "node": 5}


def _kind(kind: str, tags: list[str]) -> str:
    if kind != "entrance":
        return kind
    return "lift" if "lift" in tags else "stairs" if "stairs" in tags else "place"


def plans_listed(store, plan: str | None = None, level: str | None = None) -> list:
    """The plans ``cogmap places [--plan P] [--level L]`` lists: every plan (the buildings'
    levels lowest first, then plans on their own), or ``plan``, narrowed to ``level``."""
    plans = [store.plan(plan)] if plan else _all_plans(store)
    if level:
        plans = [p for p in plans if ba.level_matches(p, level)]
        if not plans:
            have = sorted({p.level for p in _all_plans(store) if p.level})
            raise UserError(f"no level {level!r} in the knowledge base"
                            + (f"; levels are {', '.join(have)}" if have else
                               "; its plans are no levels of a building"))
    return plans


def _all_plans(store) -> list:
    """Every plan: the buildings' levels lowest first, then plans on their own."""
    plans = store.plans()
    out = []
    for b in sorted({p.building for p in plans if p.building}):
        out += store.levels(b)
    return out + [p for p in plans if not p.building]
