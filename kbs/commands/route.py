"""``cogmap route --from P --to P``: the optimal route between two places of a plan.

    cogmap route --from entrance --to 101
    cogmap route --from "px:34,157" --to kitchen --json
    cogmap route --from m:1.7,18.4 --to "meeting room" --trace --png route.png

A place is a room or place name (matched forgivingly), ``px:COL,ROW`` (image pixels, origin
top-left) or ``m:X,Y`` (map metres, y up): the nearest graph node in the same space.
The answer comes from the knowledge base while the rule set's hash is the one it was derived
with; otherwise (edited rules, another profile, a pair not precomputed) the rule engine
derives it and the knowledge base stores it. Also the shared answering code of ``cogmap ask``.
Exit codes: 0 ok, 2 bad input (unknown place, bad rule file), 3 a part not built yet.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from kbs.commands import add_db_argument
from kbs.rulebase import add_rules_argument

ORDINALS = {1: "st", 2: "nd", 3: "rd"}


def add_answer_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``ask`` and ``route``."""
    p.add_argument("--plan", metavar="NAME",
                   help="the plan to ask about when the knowledge base holds several")
    add_db_argument(p)
    p.add_argument("--json", action="store_true",
                   help="print the answer as JSON (schema: docs/json.md)")
    p.add_argument("--png", metavar="FILE", help="also draw the route on the plan into FILE")
    p.add_argument("--trace", action="store_true",
                   help="print the rule firings behind the answer (as they happen when the "
                        "engine derives it; as stored when it comes from the knowledge base)")
    p.add_argument("--profile", metavar="NAME",
                   help="who walks (rules/profiles.toml), e.g. a wheelchair or a large robot")
    add_rules_argument(p)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "route", help="the optimal route between two places (names, px:COL,ROW or m:X,Y)",
        description="The optimal route between two places of a plan with turn-by-turn "
                    "steps, its length, turnings and the target door's side and ordinal. "
                    "A place is a room or place name, px:COL,ROW (image pixels) or m:X,Y "
                    "(map metres).")
    p.add_argument("--from", dest="origin", required=True, metavar="PLACE",
                   help="where the route starts")
    p.add_argument("--to", dest="target", required=True, metavar="PLACE",
                   help="where the route ends")
    add_answer_options(p)
    p.set_defaults(func=run)


# ----------------------------------------------------------------------------- answering

def ordinal_word(n: int) -> str:
    """1st, 2nd, 3rd, 4th, ... 11th, 12th, 13th, ... 21st."""
    if 10 <= n % 100 <= 20:
        return f"{n}th"
    return f"{n}{ORDINALS.get(n % 10, 'th')}"


def current_rules(rules_dir: str | None):
    """The rule base now in force (checked; a broken one raises RuleError, exit 2)."""
    from kbs.rulebase import load_rules

    return load_rules(rules_dir)


def find_answer(store, info, origin, target, *, rules, profile: str | None = None,
                trace: bool = False):
    """``(RouteAnswer, source)`` for two resolved places: from the knowledge base when it
    holds the route under the current rule set and profile (``source="knowledge base"``),
    else derived by the engine from the stored plan (``source="rule engine"``, not stored
    yet: call :func:`store_derived` once the read snapshot is over)."""
    from kbs.errors import UserError

    profile = profile or rules.default_profile
    if profile not in rules.profiles:
        raise UserError(f"unknown profile {profile!r}; the rule base defines "
                        + ", ".join(sorted(rules.profiles)))
    answer = store.get_route(info, origin.node, target.node, rules.hash, profile,
                             firings=trace)
    if answer is not None:
        if trace:
            print(f"# firings stored with this answer (rule set {rules.hash[:12]}):",
                  file=sys.stderr)
            for f in answer.firings:
                print(f.format(), file=sys.stderr)
        return answer, "knowledge base"
    from kbs.engine import infer_route

    watch = None
    if trace:
        def watch(f):  # as they happen
            print(f.format(), file=sys.stderr, flush=True)
    model = store.load_model(info)
    return infer_route(model, origin.node, target.node, rules, profile=profile,
                       watch=watch), "rule engine"


def store_derived(store, info, answer, source: str, *, rules, profile: str | None = None) -> None:
    """Store an answer the engine derived (nothing for one read from the knowledge base;
    nothing either when the plan was rebuilt meanwhile)."""
    if source == "rule engine":
        store.save_routes(info, [answer], profile or rules.default_profile,
                          rules_source=str(rules.dir))


def answer_route(store, info, origin, target, *, rules, profile: str | None = None,
                 trace: bool = False):
    """:func:`find_answer` then :func:`store_derived`: ``(RouteAnswer, source)``."""
    with store.snapshot():
        answer, source = find_answer(store, info, origin, target, rules=rules,
                                     profile=profile, trace=trace)
    store_derived(store, info, answer, source, rules=rules, profile=profile)
    return answer, source


def door_sentence(answer) -> str:
    td = answer.target_door
    if td is None:
        return "The target is not behind a door on a corridor."
    of = f" (of {td.of} on that side)" if td.of else ""
    return f"Target door: the {ordinal_word(td.ordinal)} door on your {td.side}{of}."


def print_answer(answer, origin, target, info, source: str, *, as_json: bool,
                 png: str | None, store, levels: tuple[str | None, str | None] | None = None
                 ) -> int:
    """Print a route answer as text or JSON; draw it when ``png`` is given. ``levels``:
    the origin's and the target's level of a route between levels of a building."""
    note = draw_png(png, store, info, answer) if png else None
    if as_json:
        out: dict[str, Any] = answer.to_json()
        out.update(from_name=origin.name, to_name=target.name, source=source)
        if levels:
            out.update(from_level=levels[0], to_level=levels[1], building=info.building)
        if png:
            out["png"] = png
        print(json.dumps(out, ensure_ascii=False, indent=1))
    elif levels:
        print(f"From {origin.name} on {levels[0]} to {target.name} on {levels[1]} "
              f"(building {info.building}):")
        print(answer.text())
        print(door_sentence(answer))
        if png:
            print(f"Route picture: {png}")
    else:
        print(f"From {origin.name} to {target.name} (plan {info.name}):")
        print(answer.text())
        print(door_sentence(answer))
        if png:
            print(f"Route picture: {png}")
    if source == "rule engine" and not as_json:
        print(f"note: derived now by the rule engine (rule set {answer.rules_hash[:12]}) and "
              "stored; the knowledge base had no answer for it under this rule set",
              file=sys.stderr)
    if note:
        print(f"note: {note}", file=sys.stderr)
    return 0


def draw_png(path: str, store, info, answer) -> str | None:
    """Draw the route with kbs.render (helper of ``--png``; imports OpenCV only then)."""
    from kbs.errors import UserError
    from kbs.render import building_route_png, route_png

    try:
        if answer.waypoint_levels:
            return building_route_png(path, store, answer)
        return route_png(path, store, info, answer)
    except OSError as e:
        raise UserError(f"{path}: cannot write the route picture: {e}") from None


def run(args) -> int:
    from kbs import answering
    from kbs.store import Store

    rules = current_rules(args.rules)
    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base for the whole answer
        ends = answering.route_ends(store, args.plan, args.origin, args.target)
        answer, source = answering.find(store, ends, rules=rules, profile=args.profile,
                                        trace=args.trace)
        print_answer(answer, ends.origin.place, ends.target.place, ends.origin.info, source,
                     as_json=args.json, png=args.png, store=store,
                     levels=(ends.origin.info.level, ends.target.info.level)
                     if ends.between else None)
    answering.keep(store, ends, answer, source, rules=rules, profile=args.profile)
    return 0
