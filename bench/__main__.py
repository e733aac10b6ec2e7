"""``python -m bench`` lists the benchmarks; ``python -m bench NAME [args]`` runs one."""

from __future__ import annotations

import importlib
import sys

from bench import BENCHMARKS


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help", "list"):
        print("usage: python -m bench NAME [args]   (NAME --help for its options)\n")
        for name, (_, desc) in BENCHMARKS.items():
            print(f"  {name:12s} {desc}")
        return 0
    name, rest = argv[0], argv[1:]
    if name not in BENCHMARKS:
        print(f"unknown benchmark {name!r}; one of: {', '.join(BENCHMARKS)}", file=sys.stderr)
        return 2
    module = importlib.import_module(BENCHMARKS[name][0])
    return int(module.run(rest) or 0)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
