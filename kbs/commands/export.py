"""``cogmap export``: the cognitive map of a plan in formats other tools read.

    cogmap export graph --format geojson -o office_graph.geojson   # Nav2 Route Server graph
    cogmap export graph --format graphml -o office.graphml         # graph tools
    cogmap export graph --format rmf -o nav.yaml                   # Open-RMF nav graph
    cogmap export rooms --format png -o office_rooms.png           # 16-bit label image
    cogmap export rooms --format geojson -o office_rooms.geojson   # room polygons

``--format`` defaults to the output file's suffix. ``-o -`` writes a text format to stdout.
Files are written whole or not at all (a temporary file renamed into place). Formats,
keys and coordinates: ``docs/exports.md``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from kbs.commands import add_db_argument

WHAT = {"graph": ("geojson", "graphml", "rmf"), "rooms": ("png", "geojson")}
_SUFFIX = {".geojson": "geojson", ".json": "geojson", ".graphml": "graphml", ".xml": "graphml",
           ".png": "png", ".yaml": "rmf", ".yml": "rmf"}


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """``--plan``/``--level`` and ``--db``, shared with ``cogmap render``."""
    p.add_argument("--plan", metavar="NAME",
                   help="the plan to use when the knowledge base holds several")
    p.add_argument("--level", metavar="NAME",
                   help="pick the plan by its level name (e.g. L2) instead of --plan")
    add_db_argument(p)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "export", help="write the cognitive map as Nav2 GeoJSON / GraphML, or the rooms "
                       "as a label PNG / GeoJSON",
        description="Write a plan's centre-line graph (Nav2 Route Server GeoJSON or GraphML) "
                    "or its spaces (16-bit label PNG or GeoJSON polygons). Coordinates in "
                    "map metres, x right, y up, ROS map_server origin. See docs/exports.md.")
    p.add_argument("what", choices=sorted(WHAT), help="graph: nodes and edges; rooms: spaces")
    p.add_argument("--format", "-f", choices=("geojson", "graphml", "rmf", "png"),
                   help="output format (default: from the suffix of -o)")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="file to write ('-' = stdout, text formats only)")
    add_plan_options(p)
    p.set_defaults(func=run)


def open_plan(args, *, labels: bool = False):
    """``(store, PlanInfo, PlanModel)`` for ``--plan``/``--level``/``--db``."""
    from kbs.errors import UserError
    from kbs.store import Store

    store = Store(args.db, create=False)
    level = getattr(args, "level", None)
    if level is not None and getattr(args, "plan", None) is None:
        hits = [p for p in store.plans() if (p.level or "").lower() == level.lower()]
        if not hits:
            levels = sorted({p.level for p in store.plans() if p.level})
            raise UserError(f"no plan of level {level!r} in the knowledge base; levels are: "
                            f"{', '.join(levels) or 'none (build with --level)'}")
        if len(hits) > 1:
            raise UserError(f"{len(hits)} plans have level {level!r} "
                            f"({', '.join(p.name for p in hits)}); pass --plan NAME")
        info = hits[0]
    else:
        info = store.plan(getattr(args, "plan", None))
    return store, info, store.load_model(info, labels=labels)


def _format(args) -> str:
    from kbs.errors import UserError

    fmt = args.format
    if fmt is None and args.output == "-":
        fmt = "geojson"  # the text format both exports have
    if fmt is None:
        fmt = _SUFFIX.get(Path(args.output).suffix.lower())
        if fmt is None:
            raise UserError(f"cannot tell the format from {args.output!r}; pass --format "
                            f"{' or --format '.join(WHAT[args.what])}")
    if fmt not in WHAT[args.what]:
        raise UserError(f"export {args.what} writes {' or '.join(WHAT[args.what])}, "
                        f"not {fmt}")
    return fmt


def check_output(path: str) -> None:
    """Refuse an output path before any work is done: its directory must exist (it is
    never created) and be writable, and the path must not be a directory. The same rule for
    ``export -o``, ``render -o`` and ``ask/route --png``."""
    from kbs.errors import UserError

    if path == "-":
        return
    target = Path(path)
    parent = target.parent
    if not parent.is_dir():
        what = "is not a directory" if parent.exists() else "does not exist"
        raise UserError(f"cannot write {path}: directory {parent} {what}; create it first "
                        "or write elsewhere")
    if target.is_dir():
        raise UserError(f"cannot write {path}: it is a directory; give a file name")
    if target.exists() and not target.is_file():
        raise UserError(f"cannot write {path}: it is not a regular file; give a file name")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"cannot write {path}: directory {parent} is not writable; write "
                        "elsewhere")


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all ('-' = stdout)."""
    from kbs.errors import UserError

    if path == "-":
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
        return
    check_output(path)
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    except OSError as e:  # a read-only file system, a full disk, ...
        raise UserError(f"cannot write {path}: {e.strerror or e}; write elsewhere") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as an ordinary new file, not mkstemp's 0600
        os.replace(tmp, target)
    except OSError as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise UserError(f"cannot write {path}: {e.strerror or e}") from None


def run(args) -> int:
    from kbs import export
    from kbs.errors import UserError

    fmt = _format(args)
    if fmt == "png" and args.output == "-":
        raise UserError("a PNG cannot go to stdout here; pass -o FILE.png")
    check_output(args.output)  # before the plan is loaded
    store, info, model = open_plan(args, labels=(args.what == "rooms"))
    args._store = store
    if args.what == "graph":
        if fmt == "geojson":
            data = export.dumps(export.to_geojson(model)).encode()
        elif fmt == "rmf":
            # a level of a building: the whole building (RMF joins its lifts' levels)
            levels = _building_models(args, info) or [model]
            data = export.rmf_yaml(export.to_rmf_nav_graph(levels, info.building or info.name)
                                   ).encode()
        else:
            data = export.to_graphml(model).encode()
        what = f"{len(model.nodes)} nodes, {len(model.edges)} edges"
        if fmt == "rmf" and len(levels) > 1:
            what = (f"building {info.building}, {len(levels)} levels, "
                    f"{sum(len(m.nodes) for m in levels)} vertices")
    else:
        if model.labels is None:
            raise UserError(f"plan {info.name!r} has no label image in the knowledge base; "
                            "rebuild it with `cogmap build`")
        if fmt == "png":
            data = export.rooms_label_png(model)
        else:
            data = export.dumps(export.rooms_geojson(model)).encode()
        what = (f"{len(model.rooms())} rooms, "
                f"{sum(s.kind == 'corridor' for s in model.spaces.values())} corridor spaces")
    write_atomic(args.output, data)
    if args.output != "-":
        print(f"wrote {args.output} ({fmt}, plan {info.name}: {what})", file=sys.stderr)
    return 0


def _building_models(args, info) -> list:
    """The models of every level of ``info``'s building, lowest first ([] for a plan that
    is no level of a building, or when --level picked one level)."""
    if not info.building or getattr(args, "level", None):
        return []
    store = args._store
    return [store.load_model(p) for p in store.levels(info.building)]
