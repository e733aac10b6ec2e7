"""``cogmap route --from P --to P``: the optimal route between two places of a plan.

    cogmap route --from entrance --to 101
    cogmap route --from "px:34,157" --to kitchen --json
    cogmap route --from m:1.7,18.4 --to "meeting room" --trace --png route.png

A place is a room or place name (matched forgivingly), ``px:COL,ROW`` (image pixels, origin
top-left) or ``m:X,Y`` (map metres, y up): the nearest graph node in the same space.
The answer comes from the knowledge base while the rule set's hash is the one it was derived
with; otherwise (edited rules, another profile, a pair not precomputed) the rule engine
derives it and the knowledge base stores it. The answering is :mod:`kbs.wayfinding` (the
web server's too); this command parses its arguments and prints (also for ``cogmap ask``).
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


def print_firings(answer, source: str, rules) -> None:
    """``--trace`` of an answer read from the knowledge base: the firings stored with it
    (a derived one's were printed as they happened)."""
    if source == "knowledge base":
        print(f"# firings stored with this answer (rule set {rules.hash[:12]}):",
              file=sys.stderr)
        for f in answer.firings:
            print(f.format(), file=sys.stderr)


def live_firings(trace: bool):
    """The engine's ``watch`` of ``--trace``: each firing printed as it happens."""
    if not trace:
        return None

    def watch(f):
        print(f.format(), file=sys.stderr, flush=True)
    return watch


def answer_and_print(store, ends, args, rules):
    """Find the answer to ``ends`` (read, else derived), print it as ``args`` say (text or
    ``--json``, ``--png``, ``--trace``) and store a derived one: what ``cogmap route`` and
    ``cogmap ask`` do once the ends are resolved. Call inside ``store.snapshot()``; the
    answer is stored after it (:func:`kbs.wayfinding.keep`). ``(answer, source)``."""
    from kbs import wayfinding

    answer, source = wayfinding.find(store, ends, rules=rules, profile=args.profile,
                                     firings=args.trace, watch=live_firings(args.trace))
    if args.trace:
        print_firings(answer, source, rules)
    print_answer(store, ends, answer, source, as_json=args.json, png=args.png)
    return answer, source


def door_sentence(answer) -> str:
    td = answer.target_door
    if td is None:
        return "The target is not behind a door on a corridor."
    if td.side == "ahead":
        return "Target door: the door ahead, in the wall facing you where the walk ends."
    of = f" (of {td.of} on that side)" if td.of else ""
    return f"Target door: the {ordinal_word(td.ordinal)} door on your {td.side}{of}."


def print_notes(store, ends, answer) -> None:
    """One line under the answer for each door it goes through that the plan's source
    declares and the drawing does not show (:func:`kbs.wayfinding.route_notes`): a person
    holding the drawing would see a wall there. The wording is here, not in a rule file:
    it is no rule's conclusion, and a rule file's words are hashed with the rules, so
    editing them would make every stored route stale."""
    from kbs.wayfinding import route_notes

    for n in route_notes(store, ends, answer):
        print(n.text())


def print_answer(store, ends, answer, source: str, *, as_json: bool, png: str | None) -> int:
    """Print a route answer as text or JSON (:func:`kbs.wayfinding.answer_json`); draw it
    when ``png`` is given."""
    from kbs.wayfinding import answer_json, origin_choice

    note = draw_png(png, store, ends.origin.info, answer) if png else None
    origin, target, info = ends.origin.place, ends.target.place, ends.origin.info
    if as_json:
        out: dict[str, Any] = answer_json(store, ends, answer, source)
        if png:
            out["png"] = png
        print(json.dumps(out, ensure_ascii=False, indent=1))
    elif ends.between:
        print(f"From {origin.name} on {info.level} to {target.name} on "
              f"{ends.target.info.level} (building {info.building}):")
        print(answer.text())
        print(door_sentence(answer))
        print_notes(store, ends, answer)
        if png:
            print(f"Route picture: {png}")
    else:
        why_origin = origin_choice(store, ends)
        chose = f" ({why_origin})" if why_origin else ""
        print(f"From {origin.name}{chose} to {target.name} (plan {info.name}):")
        print(answer.text())
        print(door_sentence(answer))
        print_notes(store, ends, answer)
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
    from kbs.commands.export import check_output
    from kbs.errors import UserError
    from kbs.render import building_route_png, route_png

    check_output(path)  # the same rule as render -o: a missing directory is not created
    try:
        if answer.waypoint_levels:
            return building_route_png(path, store, answer)
        return route_png(path, store, info, answer)
    except OSError as e:
        raise UserError(f"{path}: cannot write the route picture: {e.strerror or e}") from None


def run(args) -> int:
    from kbs import wayfinding
    from kbs.store import Store

    if args.png:
        from kbs.commands.export import check_output
        check_output(args.png)
    rules = wayfinding.load_rules(args.rules)
    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base for the whole answer
        ends = wayfinding.route_ends(store, args.plan, args.origin, args.target)
        answer, source = answer_and_print(store, ends, args, rules)
    wayfinding.keep(store, ends, answer, source, rules=rules, profile=args.profile)
    return 0
