"""Answering a route or a question without printing: what ``cogmap ask``/``route``/``why``
resolve and derive, for callers that are no terminal (the web server, :mod:`kbs.web`).

The steps are the CLI's own: :func:`kbs.building_answers.locate` finds which level a place
is on, :func:`kbs.questions.resolve_place` reads a name (forgiving, with "did you mean"),
:func:`kbs.questions.default_origin` / :func:`kbs.building_answers.building_origin` pick
the entrance when no start is given, and :func:`kbs.commands.route.find_answer` /
:func:`kbs.building_answers.building_answer` read the answer from the knowledge base or
derive it. Errors are the CLI's :class:`kbs.errors.UserError` with the same messages.
Reads only the knowledge base until an answer must be derived; storing a derived answer is
the caller's choice (:func:`keep`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from kbs import building_answers as ba
from kbs.building_answers import Located
from kbs.errors import UserError


@dataclass(frozen=True)
class Ends:
    """The two ends of a route; ``between`` when they are on different levels."""

    origin: Located
    target: Located

    @property
    def between(self) -> bool:
        return ba.between_levels(self.origin, self.target)


def _is_position(text: str | None) -> bool:
    from kbs.questions import parse_position

    return text is not None and parse_position(text) is not None


def route_ends(store, plan: str | None, origin_text: str | None, target_text: str) -> Ends:
    """The ends ``cogmap route --from O --to T`` resolves (``origin_text`` None: where
    ``cogmap ask`` starts, the entrance). Call inside ``store.snapshot()``."""
    from kbs.questions import default_origin, resolve_place

    plans = ba.scope(store, plan)
    if len(plans) > 1 and not (_is_position(origin_text) or _is_position(target_text)):
        target = ba.locate(store, plans, target_text, "to", resolve_place)
        if origin_text is None:
            return Ends(ba.building_origin(store, plans, target, default_origin), target)
        near = [target.info] + [p for p in plans if p.id != target.info.id]
        return Ends(ba.locate(store, near, origin_text, "from", resolve_place), target)
    info = store.plan(plan) if len(plans) > 1 or plan is not None else plans[0]
    target = resolve_place(store, info, target_text, "to")
    if origin_text is None:
        origin = default_origin(store, info, target)
    else:
        origin = resolve_place(store, info, origin_text, "from", reachable_from=target.node)
        if target.kind == "point":  # a position: the nearest node the origin reaches
            target = resolve_place(store, info, target_text, "to", reachable_from=origin.node)
    return Ends(Located(info, origin), Located(info, target))


def question_ends(store, plan: str | None, question: str) -> tuple[str, Ends | Located]:
    """``("route", Ends)`` or ``("where", Located)`` for a question as ``cogmap ask`` reads
    it. Call inside ``store.snapshot()``."""
    from kbs.questions import default_origin, parse_question, resolve_question

    q = parse_question(question)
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


def check_profile(rules, profile: str | None) -> str:
    """The profile to use (the rule base's default for None); the CLI's error otherwise."""
    profile = profile or rules.default_profile
    if profile not in rules.profiles:
        raise UserError(f"unknown profile {profile!r}; the rule base defines "
                        + ", ".join(sorted(rules.profiles)))
    return profile


def find(store, ends: Ends, *, rules, profile: str | None = None, trace: bool = False):
    """``(RouteAnswer, source)``: from the knowledge base, else derived (not stored: see
    :func:`keep`); ``trace`` prints the firings to stderr as the CLI's ``--trace``. Call
    inside ``store.snapshot()``."""
    from kbs.commands.route import find_answer

    if ends.between:
        return ba.building_answer(store, ends.origin, ends.target, rules=rules, profile=profile,
                                  trace=trace)
    return find_answer(store, ends.origin.info, ends.origin.place, ends.target.place,
                       rules=rules, profile=profile, trace=trace)


def find_with_firings(store, ends: Ends, *, rules, profile: str | None = None):
    """``(RouteAnswer with its firings, source)`` for ``cogmap why``: the stored answer when
    it kept its firings, else derived by the engine (not stored: see :func:`keep`)."""
    from dataclasses import replace

    profile = check_profile(rules, profile)
    o, t = ends.origin, ends.target
    if ends.between:
        from kbs.building import qualify

        o_key, t_key = qualify(o.info.level, o.place.node), qualify(t.info.level, t.place.node)
    else:
        o_key, t_key = o.place.node, t.place.node
    answer = store.get_route(o.info, o_key, t_key, rules.hash, profile, firings=True)
    if answer is not None and answer.firings:
        return answer, "knowledge base"
    from kbs.engine import infer_route

    if ends.between:
        from kbs.building import join_levels

        levels = store.levels(o.info.building)
        model = join_levels(o.info.building, [store.load_model(p, labels=True) for p in levels])
        return replace(infer_route(model, o_key, t_key, rules, profile=profile),
                       plan=o.info.name), "rule engine"
    return infer_route(store.load_model(o.info, labels=True), o_key, t_key, rules, profile=profile), \
        "rule engine"


def keep(store, ends: Ends, answer, source: str, *, rules, profile: str | None = None) -> None:
    """Store an answer the engine derived, as the CLI does (nothing for a stored one)."""
    from kbs.commands.route import store_derived

    if ends.between:
        ba.store_building_answer(store, ends.origin, answer, source, rules=rules,
                                 profile=profile)
    else:
        store_derived(store, ends.origin.info, answer, source, rules=rules, profile=profile)


def answer_json(ends: Ends, answer, source: str) -> dict[str, Any]:
    """The answer as ``cogmap ask/route --json`` prints it (``docs/json.md``)."""
    out: dict[str, Any] = answer.to_json()
    out.update(from_name=ends.origin.place.name, to_name=ends.target.place.name, source=source)
    if ends.between:
        out.update(from_level=ends.origin.info.level, to_level=ends.target.info.level,
                   building=ends.origin.info.building)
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
