"""``cogmap demo``: the whole job on the bundled example plan, in one command.

Builds the knowledge base of ``kbs/examples/office.png`` (with ``office.yaml``, its
annotations) into ``./knowledge.db``, asks "how do I reach room X?" from the entrance for
the room whose route has the most turnings, prints the answer, draws the route and prints
where the picture is. A part of cogmap that is missing ends the demo with a message naming
it and exit code 3, never with a made-up answer.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from kbs.commands import add_db_argument

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "demo", help="build the bundled example plan, answer one question, draw the route",
        description="Build the knowledge base of the bundled example plan "
                    "(kbs/examples/office.png), answer 'how do I reach room X?' from the "
                    "entrance and write the route picture.")
    add_db_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", default=os.path.join("out", "demo_route.png"),
                   help="route picture to write (default out/demo_route.png)")
    p.set_defaults(func=run)


def pick_question(store, info, rules_hash: str):
    """The stored entrance route with the most turnings (then the longest): the most
    instructive one to show; ``(origin Place, target Place)``."""
    routes = store.routes(info, rules_hash)
    if not routes:
        return None
    best = max(routes, key=lambda a: (a.turns, a.length_m))
    names = {p.node: p for p in store.places(info) if p.kind == "room"}
    ents = {e.node: e for e in store.entrances(info)}
    if best.target not in names or best.origin not in ents:
        return None
    return ents[best.origin], names[best.target]


def run(args) -> int:
    from kbs.commands import build
    from kbs import wayfinding
    from kbs.building_answers import Located
    from kbs.commands.route import print_answer
    from kbs.errors import UserError
    from kbs.store import Store

    plan = EXAMPLES / "office.png"
    notes = EXAMPLES / "office.yaml"
    if not plan.is_file() or not notes.is_file():
        raise UserError(f"the bundled example ({plan} with {notes.name}) is missing from this "
                        "installation; reinstall cogmap (pip install --force-reinstall)")
    print(f"$ cogmap build {plan} --annotations {notes}", flush=True)
    bargs = argparse.Namespace(plan=str(plan), annotations=str(notes), map_yaml=None,
                               name="office", level=None, building=None, robot_radius=None, db=args.db,
                               rules=None, quiet=False)
    build.run(bargs)
    rules = wayfinding.load_rules(None)
    store = Store(args.db, create=False)
    info = store.plan("office")
    picked = pick_question(store, info, rules.hash)
    if picked is None:
        # the example always has routes under the bundled rules: edited ones forbid them
        raise UserError(f"the rule base in use ({rules.dir}) gives no route from the entrance "
                        "to any room of the example, so the demo has no question to answer; "
                        "check it with 'cogmap rules check', or unset COGMAP_RULES to use the "
                        "bundled rules")
    origin, target = picked
    if args.output == os.path.join("out", "demo_route.png"):
        os.makedirs("out", exist_ok=True)  # the demo's own default folder; any other must exist
    print(f"\n$ cogmap ask \"how do I reach {target.name}?\" --png {args.output}", flush=True)
    ends = wayfinding.Ends(Located(info, origin), Located(info, target))
    answer, source = wayfinding.answer_route(store, ends, rules=rules)
    print_answer(store, ends, answer, source, as_json=False, png=args.output)
    print(f"\nThe route picture is at {os.path.abspath(args.output)}")
    print(f"The knowledge base is {store.path or store.url}; try cogmap ask \"where is "
          f"{target.name}\" or cogmap why (see docs/cli.md).")
    sys.stdout.flush()
    return 0
