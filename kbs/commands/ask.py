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
    """Say where a place is: position, size, doors and distance from the entrances."""

    space = store.space(info, place.key) if place.kind in ("room", "corridor") else None
    doors = store.doors_of(info, place.key) if space else []
    dist = {}
    if place.node:
        for e in store.entrances(info):
            d = store.distance(info, e.node, place.node) if e.node else None
            if d is not None:
                dist[e.name] = d
    pos_px = space.label_px if space else place.px
    pos_m = info.scale.to_m(pos_px) if pos_px else place.m
    if as_json:
        from kbs.answering import where_json

        print(json.dumps(where_json(store, info, place), ensure_ascii=False, indent=1))
        return 0
    what = f"{place.kind} {place.key}" if place.name != place.key else place.kind
    lines = [f"{place.name} ({what}, plan {info.name})"]
    if pos_m:
        lines.append(f"  at x {pos_m[0]:.1f} m, y {pos_m[1]:.1f} m (pixel {pos_px[0]:.0f}, "
                     f"{pos_px[1]:.0f})")
    if space and space.area_m2:
        lines.append(f"  area {space.area_m2:.1f} m2")
    if space and space.aliases:
        lines.append(f"  also called {', '.join(space.aliases)}")
    for d in doors:
        other = d.spaces[0] if d.spaces[1] == place.key else d.spaces[1]
        other_space = store.space(info, other)
        lines.append(f"  door {d.name or d.id} ({d.width_m:.2f} m wide) to "
                     f"{other_space.name if other_space else other}")
    for name, d in dist.items():
        lines.append(f"  {d:.1f} m walk from {name}")
    print("\n".join(lines))
    return 0


def run(args) -> int:
    from kbs import answering
    from kbs.commands.route import current_rules, print_answer
    from kbs.store import Store

    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base for the whole answer
        kind, ends = answering.question_ends(store, args.plan, args.question)
        if kind == "where":
            return where(store, ends.info, ends.place, args.json)
        rules = current_rules(args.rules)
        origin, target = ends.origin.place, ends.target.place
        if not ends.between and origin.node == target.node:
            print(f"You are at {target.name} already.", file=sys.stderr)
        answer, source = answering.find(store, ends, rules=rules, profile=args.profile,
                                        trace=args.trace)
        print_answer(answer, origin, target, ends.origin.info, source, as_json=args.json,
                     png=args.png, store=store,
                     levels=(ends.origin.info.level, ends.target.info.level)
                     if ends.between else None)
    answering.keep(store, ends, answer, source, rules=rules, profile=args.profile)
    return 0


def _locate_question(store, plans, q):
    """See :func:`kbs.answering.locate_question` (shared with the web server)."""
    from kbs.answering import locate_question

    return locate_question(store, plans, q)
