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


def place_list(store, info) -> list[dict]:
    """The places of one plan: name, kind, id, node, aliases, tags, link (JSON-ready)."""
    tags = store.place_tags(info)
    sources = store.name_sources(info)
    by_key: dict[tuple[str, str], dict] = {}
    for pl in store.places(info):
        key = (pl.kind, pl.key)
        entry = by_key.get(key)
        if entry is None:
            if pl.kind == "node" and pl.match == "id":
                continue            # graph nodes are for developers (their ids still work)
            t, link = tags.get(pl.key, ([], None)) if pl.kind == "entrance" else ([], None)
            entry = by_key[key] = {
                "name": pl.name, "kind": _kind(pl.kind, t), "id": pl.key, "node": pl.node,
                "aliases": [], "tags": sorted(t), "link": link,
                "plan": info.name, "level": info.level, "building": info.building,
                "names": [{"name": n.name, "source": n.source, "confidence": n.confidence}
                          for n in sources.get((pl.kind, pl.key), [])]}
        if pl.matched not in (entry["name"], pl.key, "entrance") and pl.match != "id":
            entry["aliases"].append(pl.matched)
    return sorted(by_key.values(), key=lambda e: (_ORDER.get(e["kind"], 9), e["name"].lower()))


_ORDER = {"room": 0, "place": 1, "lift": 2, "stairs": 2, "door": 3, "corridor": 4, "node": 5}


def _kind(kind: str, tags: list[str]) -> str:
    if kind != "entrance":
        return kind
    return "lift" if "lift" in tags else "stairs" if "stairs" in tags else "place"


def run(args) -> int:
    from kbs import building_answers as ba
    from kbs.errors import UserError
    from kbs.store import Store

    store = Store(args.db, create=False)
    with store.snapshot():
        plans = [store.plan(args.plan)] if args.plan else _all_plans(store)
        if args.level:
            plans = [p for p in plans if ba.level_matches(p, args.level)]
            if not plans:
                have = sorted({p.level for p in _all_plans(store) if p.level})
                raise UserError(f"no level {args.level!r} in the knowledge base"
                                + (f"; levels are {', '.join(have)}" if have else
                                   "; its plans are no levels of a building"))
        out = [(p, place_list(store, p)) for p in plans]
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


def _all_plans(store) -> list:
    """Every plan: the buildings' levels lowest first, then plans on their own."""
    plans = store.plans()
    out = []
    for b in sorted({p.building for p in plans if p.building}):
        out += store.levels(b)
    return out + [p for p in plans if not p.building]
