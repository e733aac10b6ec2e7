"""``cogmap places``: every place a question can name, level by level.

    cogmap places                       # every plan (a building's levels in order)
    cogmap places --level L2 --json
    cogmap places --plan hotel_L1

One line a place: its name, what it is (room, corridor, a named place and its tags, a door,
a lift or stairs landing), its id, where its name comes from (annotation, yaml, ocr with its
confidence, generated) and its other names; each asked as written resolves to
that place (``cogmap ask "how do I reach NAME"``, with "on LEVEL" where a name is on several
levels). Reads only the knowledge base. Exit codes: 0 ok, 2 bad input.
"""

from __future__ import annotations

import json

from kbs.commands import add_db_argument


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "places", help="list every place a question can name (rooms, named places, doors)",
        description="List the places of the knowledge base that a question can name: rooms "
                    "and corridors, named places (with their tags), doors with a name, lift "
                    "and stairs landings; per plan, a building's levels lowest first.")
    p.add_argument("--plan", metavar="NAME", help="only this plan")
    p.add_argument("--level", metavar="LEVEL", help="only this level of a building")
    p.add_argument("--json", action="store_true", help="print a JSON list (docs/json.md)")
    add_db_argument(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from kbs.store import Store
    from kbs.wayfinding import place_list, plans_listed

    store = Store(args.db, create=False)
    with store.snapshot():
        out = [(p, place_list(store, p)) for p in plans_listed(store, args.plan, args.level)]
    if args.json:
        print(json.dumps([e for _, entries in out for e in entries], ensure_ascii=False, indent=1))
        return 0
    for info, entries in out:
        where = f"level {info.level} of {info.building}" if info.building else "plan"
        print(f"{info.name} ({where}): {len(entries)} places")
        for e in entries:
            extra = []
            if e["names"]:
                extra.append(e["names"][0]["source"] + (
                    f" {e['names'][0]['confidence']:.2f}" if e["names"][0]["confidence"] else ""))
            if e["tags"] and e["kind"] == "place":
                extra.append(", ".join(e["tags"]))
            if e["aliases"]:
                extra.append("also " + ", ".join(f'"{a}"' for a in e["aliases"]))
            print(f"  {e['name']:<28} {e['kind']:<9} {e['id']:<8}"
                  + (f"  ({'; '.join(extra)})" if extra else ""))
    return 0
