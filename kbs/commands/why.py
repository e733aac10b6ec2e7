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


def _places(store, info, args):
    from kbs.errors import UserError
    from kbs.questions import (
        default_origin,
        parse_question,
        resolve_place,
        resolve_question,
    )

    if args.question:
        q = parse_question(args.question)
        if q.kind != "route":
            raise UserError(f"{args.question!r} is not a route question; ask e.g. "
                            "\"how do I reach 101\"")
        origin, target = resolve_question(store, info, q)
    elif args.target:
        target = resolve_place(store, info, args.target, "to")
        origin = (resolve_place(store, info, args.origin, "from", reachable_from=target.node,
                                near=target) if args.origin else None)
    else:
        raise UserError("say which route: `cogmap why --to PLACE [--from PLACE]` or "
                        "`cogmap why \"how do I reach PLACE\"`")
    if origin is None:
        origin = default_origin(store, info, target)
    return origin, target


def run(args) -> int:
    from kbs.errors import UserError
    from kbs.explain import explain
    from kbs.rulebase import load_rules
    from kbs.store import Store

    rules = load_rules(args.rules)
    store = Store(args.db, create=False)
    profile = args.profile or rules.default_profile
    if profile not in rules.profiles:
        raise UserError(f"unknown profile {profile!r}; the rule base defines "
                        + ", ".join(sorted(rules.profiles)))
    with store.snapshot():  # one version of the knowledge base, even during a rebuild
        info = store.plan(args.plan)
        origin, target = _places(store, info, args)
        answer = store.get_route(info, origin.node, target.node, rules.hash, profile,
                                 firings=True)
        source = "knowledge base"
        if answer is None or not answer.firings:
            from kbs.engine import infer_route

            model = store.load_model(info, labels=True)  # free space: the walked path
            answer = infer_route(model, origin.node, target.node, rules, profile=profile)
            source = "rule engine"
    if source == "rule engine":
        store.save_routes(info, [answer], profile, rules_source=str(rules.dir))
    what = "door" if args.door else f"step {args.step}" if args.step is not None else "route"
    try:
        text = explain(answer, what)
    except ValueError as e:
        raise UserError(str(e)) from None
    print(f"From {origin.name} to {target.name} (plan {info.name}; answer from the {source}):")
    print(answer.text())
    print()
    print(text)
    return 0
