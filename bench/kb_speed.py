"""Knowledge-base speed: answers from the KB in-process and ``cogmap ask`` as a whole process.

    python -m bench kb [--rooms 200] [--runs 300] [--procs 15] [--write-docs]
    python -m bench.kb_speed ...

Generates a ``floor`` plan with ``--rooms`` rooms (perception.synth), builds it with
``cogmap build`` (timed), then measures

* in-process: ``Store.get_route`` alone, and the whole ask path (parse the question,
  match the room's name, pick the entrance, read the route) for random rooms, p50/p95/max;
* whole process: ``cogmap ask "how do I reach ROOM?"`` run ``--procs`` times, wall time
  p50/p95/max, with Python's bytecode cache as an installed cogmap has it (written to a
  private ``PYTHONPYCACHEPREFIX``, so the environment is not modified) and without it.

Targets (issue 5): p95 under 10 ms in-process, ``cogmap ask`` under 0.5 s. ``--write-docs``
replaces the "Knowledge base" section of ``docs/benchmarks.md`` with the figures.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import platform
import random
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "benchmarks.md")


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, max(0, int(round(q * (len(xs) - 1)))))]


def stats_ms(xs: list[float]) -> str:
    return (f"p50 {1000 * statistics.median(xs):.2f} ms, p95 {1000 * pct(xs, 0.95):.2f} ms, "
            f"max {1000 * max(xs):.2f} ms")


def build(rooms: int, workdir: str) -> tuple[str, str, float, dict]:
    from kbs.cli import main
    from perception.synth import generate

    plan = generate(layout="floor", style="blueprint", seed=0, n_rooms=rooms)
    files = plan.write(workdir, "floor")
    db = os.path.join(workdir, "knowledge.db")
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        rc = main(["build", files["image"], "--annotations", files["annotations"], "--db", db,
                   "-q"])
    seconds = time.perf_counter() - t0
    if rc != 0:
        raise SystemExit(f"build failed with exit code {rc}")
    from kbs.store import Store

    st = Store(db, create=False)
    counts = st.counts("floor")
    st.close()
    return db, f"{plan.image.shape[1]} x {plan.image.shape[0]} px", seconds, counts


def in_process(db: str, runs: int) -> tuple[list[float], list[float], int]:
    from kbs.commands.route import current_rules
    from kbs.questions import default_origin, parse_question, resolve_question
    from kbs.store import Store

    st = Store(db, create=False)
    info = st.plan()
    rules = current_rules(None)
    rooms = [p for p in st.places(info) if p.kind == "room" and p.match == "exact"]
    ent = st.entrances(info)[0]
    rng = random.Random(0)
    for p in rooms[:20]:  # warm SQLAlchemy's statement cache
        st.get_route(info, ent.node, p.node, rules.hash, rules.default_profile)
    get, ask = [], []
    for _ in range(runs):
        p = rng.choice(rooms)
        t0 = time.perf_counter()
        a = st.get_route(info, ent.node, p.node, rules.hash, rules.default_profile,
                         firings=False)
        get.append(time.perf_counter() - t0)
        assert a is not None, p
        t0 = time.perf_counter()
        q = parse_question(f"how do I reach room {p.name}?")
        origin, target = resolve_question(st, info, q)
        origin = origin or default_origin(st, info, target)
        a = st.get_route(info, origin.node, target.node, rules.hash, rules.default_profile,
                         firings=False)
        a.text()
        ask.append(time.perf_counter() - t0)
        assert a is not None and target.node == p.node
    return get, ask, len(rooms)


def whole_process(db: str, procs: int, cached: bool) -> list[float]:
    from kbs.store import Store

    st = Store(db, create=False)
    rooms = [p.name for p in st.places(st.plan()) if p.kind == "room" and p.match == "exact"]
    env = dict(os.environ)
    cache = tempfile.mkdtemp(prefix="cogmap-pyc-")
    if cached:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = cache
    else:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env.pop("PYTHONPYCACHEPREFIX", None)
    exe = os.path.join(os.path.dirname(sys.executable), "cogmap")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "kbs"]
    rng = random.Random(1)
    times = []
    for i in range(procs + (1 if cached else 0)):  # the first run fills the cache
        t0 = time.perf_counter()
        r = subprocess.run(cmd + ["ask", f"how do I reach {rng.choice(rooms)}?", "--db", db],
                           env=env, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if r.returncode != 0 or "Target door" not in r.stdout:
            raise SystemExit(f"cogmap ask failed: {r.stderr}")
        if i or not cached:
            times.append(dt)
    return times


def write_docs(section: str) -> None:
    text = open(DOC, encoding="utf-8").read() if os.path.exists(DOC) else "# Benchmarks\n"
    pat = re.compile(r"^## Knowledge base\n.*?(?=^## |\Z)", re.S | re.M)
    if pat.search(text):
        text = pat.sub(section.rstrip() + "\n\n", text)
    else:
        text = text.rstrip() + "\n\n" + section
    with open(DOC, "w", encoding="utf-8") as f:
        f.write(text.rstrip() + "\n")


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench kb", description=__doc__.splitlines()[0])
    ap.add_argument("--rooms", type=int, default=200)
    ap.add_argument("--runs", type=int, default=300, help="in-process answers to time")
    ap.add_argument("--procs", type=int, default=15, help="cogmap ask processes to time")
    ap.add_argument("--write-docs", action="store_true",
                    help="write the figures into docs/benchmarks.md")
    args = ap.parse_args(argv)
    work = tempfile.mkdtemp(prefix="cogmap-kb-bench-")
    db, size, build_s, counts = build(args.rooms, work)
    print(f"floor plan, {counts['rooms']} rooms ({size}): build {build_s:.1f} s; "
          f"{counts['nodes']} nodes, {counts['edges']} edges, {counts['routes']} routes, "
          f"{counts['steps']} steps, {counts['firings']} firings, "
          f"{counts['distances']} distances; KB {os.path.getsize(db) / 1e6:.1f} MB")
    get, ask, _ = in_process(db, args.runs)
    print(f"in-process Store.get_route ({len(get)}): {stats_ms(get)}")
    print(f"in-process ask path ({len(ask)}): {stats_ms(ask)}")
    warm = whole_process(db, args.procs, cached=True)
    cold = whole_process(db, max(3, args.procs // 3), cached=False)
    fmt = lambda xs: (f"p50 {statistics.median(xs):.2f} s, p95 {pct(xs, 0.95):.2f} s, "  # noqa: E731
                      f"max {max(xs):.2f} s")
    print(f"cogmap ask process, bytecode cached ({len(warm)}): {fmt(warm)}")
    print(f"cogmap ask process, no bytecode cache ({len(cold)}): {fmt(cold)}")
    ok = pct(ask, 0.95) < 0.010 and pct(warm, 0.95) < 0.5
    print("targets (p95 < 10 ms in-process, cogmap ask < 0.5 s):", "met" if ok else "NOT met")
    if args.write_docs:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        machine = (f"{platform.machine()}, {os.cpu_count()} cores, load average {load:.1f}, "
                   f"Python {platform.python_version()}")
        import sqlalchemy
        section = f"""## Knowledge base

`python -m bench kb --rooms {args.rooms} --runs {args.runs} --procs {args.procs} --write-docs`
({time.strftime('%Y-%m-%d')}, {machine}, SQLAlchemy {sqlalchemy.__version__}, SQLite file in WAL mode).

Plan: generated `floor` layout, {counts['rooms']} rooms, {size}. `cogmap build` (perception, the
routes from the entrance to all {counts['routes']} rooms through the rule engine, {counts['distances']}
all-pairs distances, one transaction): **{build_s:.1f} s**; the knowledge base holds
{counts['nodes']} nodes, {counts['edges']} edges, {counts['steps']} steps, {counts['firings']} rule
firings ({os.path.getsize(db) / 1e6:.1f} MB).

| measure | runs | p50 | p95 | max | target |
|---|---|---|---|---|---|
| `Store.get_route` (one stored answer) | {len(get)} | {1000 * statistics.median(get):.2f} ms | {1000 * pct(get, 0.95):.2f} ms | {1000 * max(get):.2f} ms | |
| ask path in-process (parse, match the room, pick the entrance, read the answer) | {len(ask)} | {1000 * statistics.median(ask):.2f} ms | {1000 * pct(ask, 0.95):.2f} ms | {1000 * max(ask):.2f} ms | p95 < 10 ms |
| `cogmap ask "how do I reach ROOM?"`, whole process, bytecode cached | {len(warm)} | {statistics.median(warm):.2f} s | {pct(warm, 0.95):.2f} s | {max(warm):.2f} s | < 0.5 s |
| the same without a bytecode cache (`PYTHONDONTWRITEBYTECODE=1`) | {len(cold)} | {statistics.median(cold):.2f} s | {pct(cold, 0.95):.2f} s | {max(cold):.2f} s | |

Answering from a SQLite knowledge base reads it with the standard library's `sqlite3` (plain
SQL, one read transaction an answer); the path imports `kbs.store`, `kbs.questions`,
`kbs.answer`, `perception.model` and the rule-base loader (to compare the rule set's hash), and
neither SQLAlchemy (used to write and migrate) nor OpenCV, scipy or experta
(`tests/test_build_ask.py::test_ask_from_the_kb_imports_no_opencv_scipy_or_experta`). Without a
bytecode cache Python recompiles the modules it imports on every run; an installed cogmap
does that once.
"""
        write_docs(section)
        print(f"wrote the 'Knowledge base' section of {DOC}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
