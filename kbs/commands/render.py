"""``cogmap render``: a picture of a plan's cognitive map, a route on it, or a paper stage.

    cogmap render -o map.png                          # the cognitive map
    cogmap render -o route.png --from Entrance --to 12
    cogmap render -o fig7.png --stage labelled        # the paper's Fig. 7
    cogmap render -o fig2.png --stage freespace       # Fig. 2: free space, border pixels

What the pictures show: ``docs/pictures.md``. The plan image is read from the path the
knowledge base recorded at build time; without it the spaces are drawn on white.
"""

from __future__ import annotations

import sys

from kbs.commands.export import add_plan_options


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "render", help="draw the cognitive map, a route, or a stage of the paper as PNG",
        description="Draw a plan's cognitive map (medial axis, turnings, junctions, doors, "
                    "rooms), a route with its steps and doors, or a developer view of the "
                    "paper's stages, as a PNG. See docs/pictures.md.")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="PNG to write")
    p.add_argument("--from", dest="origin", metavar="PLACE",
                   help="draw the route from this place (needs --to)")
    p.add_argument("--to", dest="target", metavar="PLACE", help="draw the route to this place")
    p.add_argument("--stage", choices=("freespace", "centrelines", "turnings", "labelled"),
                   help="a developer view of one stage of the paper instead of the map")
    p.add_argument("--no-candidates", action="store_true",
                   help="do not draw the other candidate routes")
    p.add_argument("--zoom", type=int, metavar="N",
                   help="enlarge the plan N times (default: small plans 2-4x)")
    add_plan_options(p)
    p.set_defaults(func=run)


def find_route(store, info, origin: str, target: str):
    """The route between two places the user named (names, ``px:C,R`` or ``m:X,Y``), as
    ``cogmap route`` answers it: from the knowledge base under the rule set in force, else
    derived by the engine and stored. Without those modules: the stored route only."""
    try:
        from kbs import wayfinding
    except ModuleNotFoundError:
        return _stored_route(store, info, origin, target)
    ends = wayfinding.plan_ends(store, info, origin, target)
    return wayfinding.answer_route(store, ends, rules=wayfinding.load_rules(None))[0]


def _stored_route(store, info, origin: str, target: str):
    """The stored route between two places the user named, or a :class:`UserError` that
    says what to do."""
    from kbs.errors import UserError

    ends = []
    for text in (origin, target):
        hits = [p for p in store.find_places(info, text) if p.match != "close" and p.node]
        if not hits:
            close = [p.name for p in store.find_places(info, text) if p.match == "close"]
            hint = f"; did you mean {' or '.join(sorted(set(close))[:3])}?" if close else ""
            raise UserError(f"no place called {text!r} on plan {info.name}{hint}")
        ends.append(hits[0])
    # routes are stored under the names the engine gave them: node, place id or name
    answer = None
    for a in dict.fromkeys((ends[0].node, ends[0].key, ends[0].name)):
        for b in dict.fromkeys((ends[1].node, ends[1].key, ends[1].name)):
            answer = answer or store.get_route(info, a, b, info.rules_hash or "")
    if answer is None:
        raise UserError(f"no stored route from {origin!r} to {target!r} on plan {info.name}; "
                        f"draw it with `cogmap route --from {origin!r} --to {target!r} --png "
                        "FILE`, which derives it")
    return answer


def run(args) -> int:
    from kbs import render
    from kbs.commands.export import open_plan, write_atomic
    from kbs.errors import UserError

    if (args.origin is None) != (args.target is None):
        raise UserError("--from and --to go together: pass both to draw a route")
    if args.stage and args.origin:
        raise UserError("--stage draws a stage of the map, not a route; drop --from/--to")
    if args.zoom is not None and not 1 <= args.zoom <= 8:
        raise UserError(f"--zoom {args.zoom}: choose 1 to 8")
    from kbs.commands.export import check_output
    check_output(args.output)  # before anything is drawn
    store, info, model = open_plan(args, labels=True)
    image, note = render.plan_image([model.source, info.image_path], model)
    if args.stage:
        from kbs import stages
        picture = stages.stage_picture(args.stage, image, model, zoom=args.zoom)
    else:
        answer = find_route(store, info, args.origin, args.target) if args.origin else None
        picture = render.render_route(image, model, answer, candidates=not args.no_candidates,
                                      zoom=args.zoom)
        if answer is not None:
            print(answer.text())
    import cv2

    ok, buf = cv2.imencode(".png", picture, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise UserError(f"cannot encode the picture for {args.output}")
    write_atomic(args.output, buf.tobytes())
    if note:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {args.output} ({picture.shape[1]}x{picture.shape[0]})", file=sys.stderr)
    return 0
