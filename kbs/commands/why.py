"""``cogmap why``: the chain of rule firings and facts behind a route, a direction or a door.

    cogmap why --to 119                       # why this route (from the entrance)
    cogmap why --from A --to B --step 3       # why step 3 says "turn normal right"
    cogmap why --to 119 --door                # why "the 2nd door on your left"
    cogmap why "how do I reach 119" --step 2  # or a question, as for `cogmap ask`

Uses the answer stored in the knowledge base with its firings under the current rule set
(and profile); when there is none, the rule engine derives it (and the knowledge base stores
it, as ``cogmap route`` does). Exit codes: 0 ok, 2 bad input (unknown place, bad rule file,
a step that does not exist).
"""

from __future__ import annotations

from kbs.commands import add_db_argument


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "why", help="why a route was chosen, why a step says what it says, why that door",
        description="Print the chain from perception facts through the rule firings to the "
                    "chosen route (default), one direction (--step N) or the target door's "
                    "ordinal (--door).")
    p.add_argument("question", nargs="?", default=None,
                   help='a question as for `cogmap ask`, e.g. "how do I reach 101" '
                        "(or use --from/--to)")
    p.add_argument("--from", dest="origin", metavar="PLACE",
                   help="where the route starts (default: the entrance)")
    p.add_argument("--to", dest="target", metavar="PLACE", help="where the route ends")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--route", action="store_true", help="why this route (the default)")
    what.add_argument("--step", type=int, metavar="N", help="why step N says what it says")
    what.add_argument("--door", action="store_true", help="why the target door's ordinal")
    p.add_argument("--plan", metavar="NAME", help="the plan, when the knowledge base has several")
    add_db_argument(p)
    p.add_argument("--profile", metavar="NAME", help="who walks (rules/profiles.toml)")
    from kbs.rulebase import add_rules_argument
    add_rules_argument(p)
    p.set_defaults(func=run)


def _ends(store, args):
    """The route's ends, as `cogmap ask` (a question) or `cogmap route` (--from/--to) reads
    them, on one plan or across a building's levels."""
    from kbs import wayfinding
    from kbs.errors import UserError

    if args.question:
        kind, ends = wayfinding.question_ends(store, args.plan, args.question)
        if kind != "route":
            raise UserError(f"{args.question!r} is not a route question; ask e.g. "
                            "\"how do I reach 101\"")
        return ends
    if args.target:
        return wayfinding.route_ends(store, args.plan, args.origin, args.target)
    raise UserError("say which route: `cogmap why --to PLACE [--from PLACE]` or "
                    "`cogmap why \"how do I reach PLACE\"`")


def run(args) -> int:
    from kbs import wayfinding
    from kbs.errors import UserError
    from kbs.explain import explain
    from kbs.store import Store

    rules = wayfinding.load_rules(args.rules)
    profile = wayfinding.check_profile(rules, args.profile)
    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base, even during a rebuild
        ends = _ends(store, args)
        answer, source = wayfinding.find_with_firings(store, ends, rules=rules, profile=profile)
        notes = wayfinding.route_notes(store, ends, answer)
    wayfinding.keep(store, ends, answer, source, rules=rules, profile=profile)
    what = "door" if args.door else f"step {args.step}" if args.step is not None else "route"
    try:
        text = explain(answer, what, notes)
    except ValueError as e:
        raise UserError(str(e)) from None
    print(wayfinding.why_heading(ends, source))
    print(answer.text())
    print()
    print(text)
    return 0
