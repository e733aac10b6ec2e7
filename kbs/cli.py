"""The ``cogmap`` command line: one sub-command a module in ``kbs/commands/``.

Each command module exposes ``register(subparsers)`` (adds its parser and sets
``func``) and keeps heavy imports (OpenCV, scipy, experta) inside the function that runs,
so ``cogmap ask`` and ``cogmap --help`` stay fast. User errors print one line and exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from kbs import __version__

# Order is the order of `cogmap --help`.
COMMANDS = ("demo", "build", "ask", "route", "places", "why", "rules", "render", "export",
            "synth", "serve")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cogmap",
        description="Read a floor plan, build its cognitive map (corridors, turnings, doors, "
                    "rooms) in a knowledge base and answer 'how do I reach room X?'.",
    )
    parser.add_argument("--version", action="version", version=f"cogmap {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"kbs.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"kbs.commands.{name}":
                raise
            continue  # not built yet
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from kbs.errors import UserError
    from perception.errors import PlanError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (UserError, PlanError) as exc:
        print(f"cogmap {args.command}: error: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 2)
    except KeyboardInterrupt:
        print(f"cogmap {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `cogmap ... | head`: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
