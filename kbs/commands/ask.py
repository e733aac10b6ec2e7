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


def run(args) -> int:
    from kbs import wayfinding
    from kbs.commands.route import answer_and_print
    from kbs.questions import parse_question
    from kbs.store import Store

    q = parse_question(args.question)  # an empty question is refused before any read
    if args.png:  # before anything is read: a missing directory is not created
        from kbs.commands.export import check_output
        check_output(args.png)
    store = Store(args.db, create=False)
    with store.snapshot():  # one version of the knowledge base for the whole answer
        kind, ends = wayfinding.question_ends(store, args.plan, q)
        if kind == "where":
            facts = wayfinding.where_json(store, ends.info, ends.place)
            print(json.dumps(facts, ensure_ascii=False, indent=1) if args.json else
                  wayfinding.where_text(store, ends.info, ends.place, facts))
            return 0
        rules = wayfinding.load_rules(args.rules)
        if ends.here:
            print(f"You are at {ends.target.place.name} already.", file=sys.stderr)
        answer, source = answer_and_print(store, ends, args, rules)
    wayfinding.keep(store, ends, answer, source, rules=rules, profile=args.profile)
    return 0
