"""``cogmap ask "QUESTION"``: answer a question about a plan from the knowledge base.

    cogmap ask "how do I reach room 101?"
    cogmap ask "how do I get to the kitchen from the lobby" --json
    cogmap ask "where is 112"
    cogmap ask "route to the meeting room from the entrance" --png route.png

Route questions start at the plan's entrance unless they say "from ..." (with several
entrances: the nearest one by the stored distances). Answers come from the knowledge base
while the rule set is unchanged; otherwise the rule engine derives and stores them (see
``cogmap route``). Reading an answer from the knowledge base imports no OpenCV, scipy or
experta, so it is fast. Exit codes: 0 ok, 2 a question or place it cannot use (with
"did you mean ...?"), 3 a part not built yet.
"""

from __future__ import annotations

import json
import sys

from kbs.commands.route import add_answer_options


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "ask", help='answer "how do I reach room X?" (or "where is X") from the knowledge base',
        description='Answer a question such as "how do I reach room 12?", "how do I get to '
                    'the kitchen from the lobby", "where is L2-12" or "route to room 12 from '
                    'the entrance" with the optimal route: steps, length, turnings and the '
                    "target door's side and ordinal.")
    p.add_argument("question", help="the question, in quotes")
    add_answer_options(p)
    p.set_defaults(func=run)


def where(store, info, place, as_json: bool) -> int:
    """Say where a place is: position, size, doors and distance from the entrances (the
    facts of :func:`kbs.answering.where_json`, as JSON or as lines of text)."""
    from kbs.answering import where_json

    facts = where_json(store, info, place)
    if as_json:
        print(json.dumps(facts, ensure_ascii=False, indent=1))
        return 0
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
    print("\n".join(lines))
    return 0

def run(args) -> int:
    from kbs.commands.route import current_rules, find_answer, print_answer, store_derived
    from kbs.questions import default_origin, parse_question, resolve_question
    from kbs.store import Store

    from kbs import building_answers as ba
    from kbs.answering import locate_question

    q = parse_question(args.question)
    if args.png:  # before anything is read: a missing directory is not created
        from kbs.commands.export import check_output
        check_output(args.png)
    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base for the whole answer
        plans = ba.scope(store, args.plan)
        if len(plans) == 1:
            info = plans[0]
            origin, target = resolve_question(store, info, q)
            located = None
        else:
            located = locate_question(store, plans, q)
            origin_at, target_at = located
            info, target = target_at.info, target_at.place
            origin = origin_at.place if origin_at else None
        if q.kind == "where":
            return where(store, info, target, args.json)
        rules = current_rules(args.rules)
        if located is not None:
            origin_at = located[0] or ba.building_origin(store, plans, located[1], default_origin)
            if ba.between_levels(origin_at, located[1]):
                answer, source = ba.building_answer(store, origin_at, located[1], rules=rules,
                                                    profile=args.profile, trace=args.trace)
                print_answer(answer, origin_at.place, target, origin_at.info, source,
                             as_json=args.json, png=args.png, store=store,
                             levels=(origin_at.info.level, located[1].info.level))
                store_building = (origin_at, answer, source)
            else:
                info, origin = origin_at.info, origin_at.place
                store_building = None
        else:
            store_building = None
        if store_building is None:
            if origin is None:
                origin = default_origin(store, info, target)
            if origin.node == target.node:
                print(f"You are at {target.name} already.", file=sys.stderr)
            answer, source = find_answer(store, info, origin, target, rules=rules,
                                         profile=args.profile, trace=args.trace)
            print_answer(answer, origin, target, info, source, as_json=args.json, png=args.png,
                         store=store)
    if store_building is not None:
        ba.store_building_answer(store, store_building[0], store_building[1],
                                 store_building[2], rules=rules, profile=args.profile)
    else:
        store_derived(store, info, answer, source, rules=rules, profile=args.profile)
    return 0

