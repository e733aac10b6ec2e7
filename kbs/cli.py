"""The ``cogmap`` command line: one sub-command a module in ``kbs/commands/``.

Each command module exposes ``register(subparsers)`` (adds its parser and sets
``func``) and keeps heavy imports (OpenCV, scipy, experta) inside the function that runs,
so ``cogmap ask`` and ``cogmap --help`` stay fast. User errors print one line and exit 2.
"""

from __future__ import annotations

import argparse
import importlib
import io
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


# Control characters (C0 but newline and tab, DEL, C1) as \\xNN: a name or rule text holding
# ESC cannot drive the terminal.
_ESCAPES = {c: f"\\x{c:02x}" for c in [*range(0x20), *range(0x7F, 0xA0)] if c not in (9, 10)}

#: Longest error message printed, in characters (a message quoting a huge value is cut).
MAX_MESSAGE_CHARS = 2000


class _Printable(io.TextIOBase):
    """A text stream that writes control characters as ``\\xNN`` and bytes of a file name
    that is not UTF-8 as ``\\xNN`` instead of failing."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        text = text.translate(_ESCAPES)
        try:
            self._stream.write(text)
        except UnicodeEncodeError:
            enc = getattr(self._stream, "encoding", None) or "utf-8"
            self._stream.write(text.encode(enc, "backslashreplace").decode(enc))
        return len(text)

    def flush(self) -> None:
        self._stream.flush()

    # io.TextIOBase defines these (raising or answering for itself): the stream's own
    def fileno(self) -> int:
        return self._stream.fileno()

    def isatty(self) -> bool:
        return self._stream.isatty()

    def __getattr__(self, name: str):  # buffer, encoding, ...
        return getattr(self._stream, name)


def message(exc: BaseException) -> str:
    """An error's one-line text as printed: cut to :data:`MAX_MESSAGE_CHARS`."""
    text = str(exc)
    return text if len(text) <= MAX_MESSAGE_CHARS else text[:MAX_MESSAGE_CHARS] + " [...]"


# Arguments that are text (names, questions), not file names: they must be UTF-8. A file name
# may hold any bytes (Python keeps them as surrogates; they are shown as \\xNN).
_TEXT_ARGS = ("question", "origin", "target", "profile", "name", "level")


def _check_text_args(args) -> None:
    from kbs.errors import UserError

    names = _TEXT_ARGS + (("plan",) if args.command != "build" else ())
    for key in names:
        v = getattr(args, key, None)
        if isinstance(v, str):
            try:
                v.encode("utf-8")
            except UnicodeEncodeError as e:
                bad = v[e.start].encode("utf-8", "surrogateescape")[0]
                flag = key if key == "question" else "--" + {"origin": "from", "target": "to"}.get(key, key)
                raise UserError(f"{flag} is not UTF-8 text (byte 0x{bad:02x}); type it in a "
                                "UTF-8 terminal") from None


def main(argv: list[str] | None = None) -> int:
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Printable(out), _Printable(err)
    try:
        return _main(argv)
    finally:
        sys.stdout, sys.stderr = out, err


def _main(argv: list[str] | None) -> int:
    from kbs.errors import UserError
    from perception.errors import PlanError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        _check_text_args(args)
        return int(args.func(args) or 0)
    except (UserError, PlanError) as exc:
        print(f"cogmap {args.command}: error: {message(exc)}", file=sys.stderr)
        return getattr(exc, "exit_code", 2)
    except MemoryError:
        # the limits (docs/reliability.md) keep a build within its documented memory; a
        # machine with less than that ends here, with the knowledge base unchanged
        what = getattr(args, "plan", None)
        print(f"cogmap {args.command}: error: {what + ': ' if what else ''}out of memory; "
              "the knowledge base is unchanged; give a smaller plan or more memory",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cogmap {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `cogmap ... | head`: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
