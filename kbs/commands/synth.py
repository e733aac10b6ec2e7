"""``cogmap synth``: generate a floor plan with exact ground truth (docs/synth.md)."""

from __future__ import annotations

import argparse

LAYOUT_NAMES = ("straight", "L", "T", "cross", "loop", "oblique", "widths", "office", "floor")
ROOM_LAYOUT_NAMES = ("openings", "hall", "suite")  # perception.synth.ROOM_LAYOUTS (room segmentation)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "synth",
        help="generate a floor plan (blueprint or occupancy map) with exact ground truth",
        description="Generate a seeded, deterministic floor plan with its ground truth "
                    "(STEM.truth.json) and annotations. blueprint writes STEM.png + STEM.yaml "
                    "(annotations); occupancy writes STEM.pgm + STEM.yaml (ROS map_server) + "
                    "STEM.annotations.yaml. Prints the paths written.",
        epilog="example: cogmap synth office --seed 1 -o kbs/examples --stem office",
    )
    p.add_argument("layout", metavar="LAYOUT", help="one of: " + ", ".join(LAYOUT_NAMES + ROOM_LAYOUT_NAMES))
    p.add_argument("-o", "--out", metavar="DIR", required=True, help="directory to write into")
    p.add_argument("--style", choices=("blueprint", "occupancy", "lines", "filled", "rgba"),
                   default="blueprint",
                   help="drawing style (default blueprint; lines, filled, rgba: real-looking "
                        "drawings with a scale bar and title block, docs/synth.md)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--rotation", type=float, default=0.0, metavar="DEG",
                   help="rotate the whole plan, degrees counter-clockwise (default 0)")
    p.add_argument("--noise", type=float, default=0.0, metavar="X",
                   help="scan noise, 0 = none .. 1 = a poor scan (default 0)")
    p.add_argument("--scale", type=float, default=0.05, metavar="M_PER_PX",
                   help="metres per pixel (default 0.05; ignored with --size)")
    p.add_argument("--size", type=int, default=None, metavar="PX",
                   help="longer image side in pixels (up to 16000); the scale follows")
    p.add_argument("--rooms", type=int, default=None, metavar="N",
                   help="number of rooms (floor, straight)")
    p.add_argument("--rooms-per-side", type=int, default=None, metavar="N",
                   help="rooms per side of each corridor stretch (straight, L, T, cross)")
    p.add_argument("--corridor-width", type=float, default=None, metavar="M",
                   help="corridor width in metres (default 2.0)")
    p.add_argument("--door-width", type=float, default=None, metavar="M",
                   help="door width in metres (default 0.9)")
    p.add_argument("--lettering", action="store_true",
                   help="blueprint: print the rooms' names and numbers in several fonts, "
                        "sizes (8-60 px) and orientations, with text that is no name (N, "
                        "scale, title, a dimension); STEM.truth.json 'texts' says which "
                        "room each belongs to")
    p.add_argument("--line-px", type=int, default=None, metavar="N",
                   help="lines/rgba: wall line width in pixels, 1-3 (default 1)")
    p.add_argument("--jpeg", type=int, default=None, metavar="QUALITY",
                   help="lines/filled/rgba: pass the image through JPEG at this quality")
    p.add_argument("--no-extras", action="store_true",
                   help="lines/filled/rgba: no dimension line, scale bar or title block")
    p.add_argument("--no-furniture", action="store_true", help="lines/filled/rgba: no furniture")
    p.add_argument("--no-door-arcs", action="store_true", help="no door leaves and swings")
    p.add_argument("--stem", default=None, metavar="NAME",
                   help="file name stem (default: the layout name)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from kbs.errors import UserError
    from perception.synth import LAYOUTS, ROOM_LAYOUTS, generate

    if args.layout not in LAYOUTS + ROOM_LAYOUTS:
        raise UserError(f"unknown layout {args.layout!r}; choose one of "
                        f"{', '.join(LAYOUTS + ROOM_LAYOUTS)}")
    opts = {"rotation_deg": args.rotation, "noise": args.noise}
    if args.lettering:
        if args.style != "blueprint":
            raise UserError("--lettering prints text on a blueprint; drop it or use "
                            "--style blueprint")
        opts["lettering"] = True
    for name, key in (("rooms", "n_rooms"), ("rooms_per_side", "rooms_per_side"),
                      ("corridor_width", "corridor_width_m"), ("door_width", "door_width_m")):
        if getattr(args, name) is not None:
            opts[key] = getattr(args, name)
    if args.line_px is not None:
        if not 1 <= args.line_px <= 3:
            raise UserError(f"--line-px {args.line_px}: give 1, 2 or 3")
        opts["line_px"] = args.line_px
    if args.jpeg is not None:
        if not 1 <= args.jpeg <= 100:
            raise UserError(f"--jpeg {args.jpeg}: give a JPEG quality 1..100")
        opts["jpeg"] = args.jpeg
    if args.no_extras:
        opts["extras"] = False
    if args.no_furniture:
        opts["furniture"] = False
    if args.no_door_arcs:
        opts["door_arcs"] = False
    plan = generate(args.layout, style=args.style, seed=args.seed, m_per_px=args.scale,
                    size=args.size, **opts)
    paths = plan.write(args.out, args.stem or args.layout)
    for role, path in paths.items():
        print(f"{role}: {path}")
    return 0
