"""Questions about a building: which level a place is on, and routes between levels.

A question needs no ``--plan`` when the knowledge base holds one building (or one plan) and
the place it names is found on exactly one of its levels; "on L3", "on level 3", "on floor
3" in the question narrows it to that level. A route whose two ends are on different levels
is derived on the building's graph (:func:`kbs.building.join_levels`) and stored with the
origin's level under level-qualified node ids (``L3/N12``), so asking again reads it back.
Reads only the knowledge base until a route must be derived (then the rule engine runs).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from kbs.building import qualify
from kbs.errors import UserError
from kbs.names import normalize
from kbs.store import Place, PlanInfo, Store

_ON_LEVEL = re.compile(r"\s+(?:on|at)\s+(?:the\s+)?(?:(?:level|floor|storey)\s+)?"
                       r"([A-Za-z0-9_\-]+)(?:\s+(?:level|floor))?\s*[?.!]*$", re.I)


@dataclass(frozen=True)
class Located:
    """A place on a plan (a level of a building, or a plan on its own)."""

    info: PlanInfo
    place: Place


def strip_level(text: str) -> tuple[str, str | None]:
    """``"room 12 on L2"`` -> ``("room 12", "L2")``; text without a level -> ``(text, None)``."""
    m = _ON_LEVEL.search(text)
    if not m:
        return text, None
    return text[:m.start()].strip(), m.group(1)


def level_matches(info: PlanInfo, want: str) -> bool:
    """Does level ``want`` ("L3", "3", "level 3") name ``info``'s level?"""
    if not info.level:
        return False
    a, b = normalize(info.level), normalize(want)
    return a == b or a.lstrip("l ") == b.lstrip("l ") or a.split()[-1:] == b.split()[-1:]


def scope(store: Store, plan: str | None) -> list[PlanInfo]:
    """The plans a question may be about: ``--plan`` (and, when it is a building's level,
    that building's other levels too), else every plan when they are the levels of one
    building, else the only plan (the caller's usual error when there are several)."""
    if plan is not None:
        info = store.plan(plan)
        return [info] + [p for p in store.levels(info.building) if p.id != info.id] \
            if info.building else [info]
    plans = store.plans()
    buildings = {p.building for p in plans}
    if len(plans) > 1 and len(buildings) == 1 and None not in buildings:
        return store.levels(plans[0].building)
    return [store.plan(None)]


def locate(store: Store, plans: list[PlanInfo], text: str, role: str, resolve,
           prefer: PlanInfo | None = None) -> Located:
    """The place ``text`` names on one of ``plans`` (``resolve(store, info, text, role)`` is
    :func:`kbs.questions.resolve_place`). On one plan: exactly as there. On a building: the
    level the place is on ("on L3" picks the level); a name found on several levels asks
    which one, unless one of them is on ``prefer`` (the level ``--plan`` named)."""
    bare, level = strip_level(text)
    if level is not None:
        on = [p for p in plans if level_matches(p, level)]
        if on:
            plans, text = on, bare
    if len(plans) == 1:
        return Located(plans[0], resolve(store, plans[0], text, role))
    found, errors = [], []
    for info in plans:
        try:
            found.append(Located(info, resolve(store, info, text, role)))
        except UserError as e:
            errors.append(e)
    exact = [f for f in found if f.place.match in ("exact", "id")]
    found = exact or found
    if len(found) > 1 and prefer is not None:
        found = [f for f in found if f.info.id == prefer.id] or found
    if len(found) == 1:
        return found[0]
    if not found:
        raise errors[0]
    levels = ", ".join(f"\"{f.place.name} on {f.info.level}\"" for f in found)
    raise UserError(f"{text!r} is on {len(found)} levels: say which, e.g. {levels}")


def building_origin(store: Store, plans: list[PlanInfo], target: Located, default_origin) -> Located:
    """Where a route starts when the question does not say: on the target's level its
    entrance (``default_origin``); on a building whose target is on an upper level, the
    first named place of the lowest level that is no lift or stairs (its lobby)."""
    lowest = plans[0] if plans[0].building else target.info
    if len(plans) == 1:
        return Located(target.info, default_origin(store, target.info, target.place))
    if target.info.id == lowest.id:
        # the nearest named place that is no lift landing (one does not start in a lift)
        links = store.link_places(lowest)
        own = normalize(target.place.name)
        ents = [e for e in store.entrances(lowest) if e.node and e.key not in links
                and normalize(e.name) != own and e.node != target.place.node]
        dist = {e.key: store.distance(lowest, e.node, target.place.node) for e in ents}
        known = [e for e in ents if dist[e.key] is not None]
        if known:
            return Located(lowest, min(known, key=lambda e: dist[e.key]))
        return Located(target.info, default_origin(store, target.info, target.place))
    links = store.link_places(lowest)
    ents = [e for e in store.entrances(lowest) if e.node and e.key not in links]
    if not ents:
        return Located(target.info, default_origin(store, target.info, target.place))
    return Located(lowest, ents[0])


def between_levels(origin: Located, target: Located) -> bool:
    return origin.info.id != target.info.id


def building_answer(store: Store, origin: Located, target: Located, *, rules, profile=None,
                    trace: bool = False):
    """``(RouteAnswer, source)`` for a route between two levels of a building: from the
    knowledge base when stored under the current rule set and profile, else derived on the
    building's graph (not stored yet: see :func:`store_building_answer`)."""
    import sys

    profile = profile or rules.default_profile
    if profile not in rules.profiles:
        raise UserError(f"unknown profile {profile!r}; the rule base defines "
                        + ", ".join(sorted(rules.profiles)))
    o = qualify(origin.info.level, origin.place.node)
    t = qualify(target.info.level, target.place.node)
    answer = store.get_route(origin.info, o, t, rules.hash, profile, firings=trace)
    if answer is not None:
        return answer, "knowledge base"
    from kbs.building import join_levels
    from kbs.engine import infer_route

    levels = store.levels(origin.info.building)
    # each level's free space: its stretch of the route is walked taut (kbs.building)
    model = join_levels(origin.info.building, [store.load_model(p, labels=True) for p in levels])
    watch = (lambda f: print(f.format(), file=sys.stderr, flush=True)) if trace else None
    answer = infer_route(model, o, t, rules, profile=profile, watch=watch)
    return replace(answer, plan=origin.info.name), "rule engine"


def store_building_answer(store: Store, origin: Located, answer, source: str, *, rules,
                          profile=None) -> None:
    if source == "rule engine":
        store.save_routes(origin.info, [answer], profile or rules.default_profile,
                          rules_source=str(rules.dir))
