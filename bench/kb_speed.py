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

Each is measured next to a baseline in the same run, interleaved with it so that load on the
machine affects both alike, and reported as a ratio: in-process, a bare ``sqlite3`` SELECT of
the same stored route row by primary key on the same file; whole process, ``python -c pass``
and ``python -c "import sqlite3, json"`` started by the same interpreter in the same
environment (cogmap's cost above bare interpreter start-up).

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

from bench.engine_speed import machine

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "benchmarks.md")


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, max(0, int(round(q * (len(xs) - 1)))))]


def stats_ms(xs: list[float]) -> str:
    return (f"p50 {1000 * statistics.median(xs):.3f} ms, p95 {1000 * pct(xs, 0.95):.3f} ms, "
            f"max {1000 * max(xs):.3f} ms")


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


def in_process(db: str, runs: int) -> tuple[list[float], list[float], list[float], int]:
    """Times of ``Store.get_route``, the whole ask path and the baseline (a bare ``sqlite3``
    SELECT of the same stored route row by primary key, on its own connection to the same
    file), each run doing all three for one random room in rotating order."""
    import sqlite3

    from kbs.rulebase import load_rules as current_rules
    from kbs.questions import default_origin, parse_question, resolve_question
    from kbs.store import Store

    st = Store(db, create=False)
    info = st.plan()
    rules = current_rules(None)
    rooms = [p for p in st.places(info) if p.kind == "room" and p.match == "exact"]
    ent = st.entrances(info)[0]
    rng = random.Random(0)
    for p in rooms[:20]:  # warm the statement caches
        st.get_route(info, ent.node, p.node, rules.hash, rules.default_profile)
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    route_id = {node: rid for node, rid in con.execute(
        "SELECT r.target, r.id FROM routes r JOIN plans p ON p.id = r.plan_id WHERE p.name = ? "
        "AND r.origin = ? AND r.rules_hash = ? AND r.profile = COALESCE(?, p.profile)",
        (info.name, ent.node, rules.hash, rules.default_profile))}
    for p in rooms[:20]:
        con.execute("SELECT * FROM routes WHERE id = ?", (route_id[p.node],)).fetchone()

    def do_get(p):
        a = st.get_route(info, ent.node, p.node, rules.hash, rules.default_profile,
                         firings=False)
        assert a is not None, p

    def do_ask(p):
        q = parse_question(f"how do I reach room {p.name}?")
        origin, target = resolve_question(st, info, q)
        origin = origin or default_origin(st, info, target)
        a = st.get_route(info, origin.node, target.node, rules.hash, rules.default_profile,
                         firings=False)
        a.text()
        assert a is not None and target.node == p.node

    def do_bare(p):
        row = con.execute("SELECT * FROM routes WHERE id = ?", (route_id[p.node],)).fetchone()
        assert row is not None, p

    times: dict = {do_get: [], do_ask: [], do_bare: []}
    order = list(times)
    for i in range(runs):
        p = rng.choice(rooms)
        for f in order[i % 3:] + order[:i % 3]:   # rotate: load and caches hit all alike
            t0 = time.perf_counter()
            f(p)
            times[f].append(time.perf_counter() - t0)
    con.close()
    return times[do_get], times[do_ask], times[do_bare], len(rooms)


BASELINES = {"python -c pass": ["-c", "pass"],
             'python -c "import sqlite3, json"': ["-c", "import sqlite3, json"]}


def whole_process(db: str, procs: int, cached: bool) -> dict[str, list[float]]:
    """Wall times of ``cogmap ask`` processes and, interleaved with them (order rotating run
    by run), of the baselines: the same interpreter starting ``python -c pass`` and
    ``python -c "import sqlite3, json"``, in the same environment. Keys: "cogmap ask" and
    those of :data:`BASELINES`."""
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
    jobs = {"cogmap ask": None, **BASELINES}
    times: dict[str, list[float]] = {k: [] for k in jobs}
    order = list(jobs)
    for i in range(procs + (1 if cached else 0)):  # the first run fills the cache
        for name in order[i % 3:] + order[:i % 3]:
            argv = (cmd + ["ask", f"how do I reach {rng.choice(rooms)}?", "--db", db]
                    if name == "cogmap ask" else [sys.executable] + jobs[name])
            t0 = time.perf_counter()
            r = subprocess.run(argv, env=env, capture_output=True, text=True)
            dt = time.perf_counter() - t0
            if r.returncode != 0 or (name == "cogmap ask" and "Target door" not in r.stdout):
                raise SystemExit(f"{name} failed: {r.stderr}")
            if i or not cached:
                times[name].append(dt)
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
    print(f"load average before: {_load()}")
    get, ask, bare, _ = in_process(db, args.runs)
    med = statistics.median
    print(f"in-process Store.get_route ({len(get)}): {stats_ms(get)}; "
          f"{med(get) / med(bare):.1f}x the baseline")
    print(f"in-process ask path ({len(ask)}): {stats_ms(ask)}; "
          f"{med(ask) / med(bare):.1f}x the baseline")
    print(f"baseline, bare sqlite3 SELECT of the route row by primary key ({len(bare)}): "
          f"{stats_ms(bare)}")
    warm = whole_process(db, args.procs, cached=True)
    cold = whole_process(db, max(3, args.procs // 3), cached=False)
    fmt = lambda xs: (f"p50 {statistics.median(xs):.3f} s, p95 {pct(xs, 0.95):.3f} s, "  # noqa: E731
                      f"max {max(xs):.3f} s")
    for label, t in (("bytecode cached", warm), ("no bytecode cache", cold)):
        c = t["cogmap ask"]
        print(f"cogmap ask process, {label} ({len(c)}): {fmt(c)}")
        for name in BASELINES:
            print(f"  baseline {name} ({len(t[name])}): {fmt(t[name])}; cogmap ask "
                  f"{med(c) / med(t[name]):.1f}x, +{1000 * (med(c) - med(t[name])):.0f} ms")
    print(f"load average after: {_load()}")
    ok = pct(ask, 0.95) < 0.010 and pct(warm["cogmap ask"], 0.95) < 0.5
    print("targets (p95 < 10 ms in-process, cogmap ask < 0.5 s):", "met" if ok else "NOT met")
    if args.write_docs:
        import sqlalchemy

        def ms_row(what, xs, target="", vs=""):
            return (f"| {what} | {len(xs)} | {1000 * med(xs):.3f} ms | "
                    f"{1000 * pct(xs, 0.95):.3f} ms | {1000 * max(xs):.3f} ms | {target} | {vs} |")

        def s_row(what, xs, target="", vs=""):
            return (f"| {what} | {len(xs)} | {med(xs):.3f} s | {pct(xs, 0.95):.3f} s | "
                    f"{max(xs):.3f} s | {target} | {vs} |")

        def above(t):
            c = t["cogmap ask"]
            return "; ".join(f"{med(c) / med(t[n]):.1f}x `{n}` (+{1000 * (med(c) - med(t[n])):.0f} ms)"
                             for n in BASELINES)

        bare_vs = f"{{:.1f}}x the bare SELECT"
        rows = "\n".join([
            ms_row("`Store.get_route` (one stored answer)", get,
                   vs=bare_vs.format(med(get) / med(bare))),
            ms_row("ask path in-process (parse, match the room, pick the entrance, read the "
                   "answer)", ask, "p95 < 10 ms", bare_vs.format(med(ask) / med(bare))),
            ms_row("baseline: bare `sqlite3` `SELECT * FROM routes WHERE id = ?` (the same "
                   "route row by primary key, same DB)", bare, vs="1"),
            s_row('`cogmap ask "how do I reach ROOM?"`, whole process, bytecode cached',
                  warm["cogmap ask"], "< 0.5 s", above(warm)),
            *[s_row(f"baseline: `{n}`, same interpreter, bytecode cached", warm[n], vs="1")
              for n in BASELINES],
            s_row("the same `cogmap ask` without a bytecode cache (`PYTHONDONTWRITEBYTECODE=1`)",
                  cold["cogmap ask"], vs=above(cold)),
            *[s_row(f"baseline: `{n}`, `PYTHONDONTWRITEBYTECODE=1`", cold[n], vs="1")
              for n in BASELINES]])
        section = f"""## Knowledge base

`python -m bench kb --rooms {args.rooms} --runs {args.runs} --procs {args.procs} --write-docs`
({machine()}, Python {platform.python_version()}, SQLAlchemy {sqlalchemy.__version__}, SQLite
file in WAL mode; machine shared with other jobs).

Plan: generated `floor` layout, {counts['rooms']} rooms, {size}. `cogmap build` (perception, the
routes from the entrance to all {counts['routes']} rooms through the rule engine, {counts['distances']}
all-pairs distances, one transaction): **{build_s:.1f} s**; the knowledge base holds
{counts['nodes']} nodes, {counts['edges']} edges, {counts['steps']} steps, {counts['firings']} rule
firings ({os.path.getsize(db) / 1e6:.1f} MB).

Each measure is taken next to its baseline in the same run, interleaved (each in-process run
times `Store.get_route`, the ask path and the bare SELECT for one random room, in rotating
order; each process round starts `cogmap ask` and the two bare interpreters, in rotating
order), so load on the machine affects both alike. "vs baseline" is the ratio of the p50s
(and, for the processes, the p50 difference: cogmap's cost above bare interpreter start-up).
The bare SELECT reads one row; `Store.get_route` also reads the route's steps and candidates
(one read transaction) and builds the `RouteAnswer`; the ask path first parses the question,
matches the room's name and picks the entrance.

| measure | runs | p50 | p95 | max | target | vs baseline (p50) |
|---|---|---|---|---|---|---|
{rows}

"""
        section += """Answering from a SQLite knowledge base reads it with the standard library's `sqlite3` (plain
SQL, one read transaction an answer); the path imports `kbs.store`, `kbs.questions`,
`kbs.answer`, `cognitive_map` and the rule-base loader (to compare the rule set's hash), and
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
