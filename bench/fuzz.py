"""``python -m bench fuzz --minutes N``: the hostile corpus of ``tests/hostile.py`` for as long
as asked, a new seed each round (issue 16; docs/reliability.md).

Every case must exit 0 or 2 without a traceback, within 30 s, refuse nonsense naming the
file at fault, and leave the reference knowledge base (the bundled example, built once)
byte-identical and answering as before. Every ``--child-every``-th case runs as a child
process, whose peak RSS (its ``VmHWM``, read every 10 ms) must stay under the bound;
each round also SIGKILLs ``--kills`` rebuilds at random moments and checks the knowledge
base is whole. Prints a summary by family; exit 1 when any promise was broken. The
Open-RMF cases are counted apart (the reader is being rewritten: issue 10).
"""

from __future__ import annotations

import argparse
import collections
import json
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def _kill_round(hostile, ref, folder: Path, rng: random.Random, n: int) -> list[str]:
    """SIGKILL ``n`` rebuilds of a copy of the reference at random moments; after each
    the copy must pass integrity_check and answer as the reference does (the rebuild is of
    the same plan, so old and new answers agree)."""
    db = folder / "kill.db"
    shutil.copyfile(ref.db, db)
    problems = []
    for _ in range(n):
        p = subprocess.Popen([sys.executable, "-m", "kbs", "build",
                              str(hostile.EXAMPLE / "office.yaml"), "--db", str(db), "-q"],
                             cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.05, 3.0))
        p.send_signal(signal.SIGKILL)
        p.wait(30)
        con = sqlite3.connect(db)
        ok = con.execute("PRAGMA integrity_check").fetchone()[0]
        con.close()
        rc, out, err, _ = hostile.cli_inprocess(["ask", hostile.QUESTION, "--db", str(db),
                                                 "--json"])
        if ok != "ok" or rc != 0:
            problems.append(f"after a kill: integrity {ok!r}, ask exit {rc}: {err[-200:]}")
        elif json.loads(out)["steps"] != json.loads(ref.answer)["steps"]:
            problems.append("after a kill: a different answer")
    return problems


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench fuzz", description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=5.0, help="how long to run (default 5)")
    ap.add_argument("--seed", type=int, default=None, help="first seed (default: from the clock)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="cases a round, as a multiple of the test corpus (about 560)")
    ap.add_argument("--child-every", type=int, default=10,
                    help="run every N-th case as a child process and check its peak RSS")
    ap.add_argument("--kills", type=int, default=3, help="SIGKILLed rebuilds a round")
    ap.add_argument("--keep", action="store_true", help="keep the generated files")
    args = ap.parse_args(argv)

    import hostile

    seed = args.seed if args.seed is not None else int(time.time()) % 100000
    end = time.monotonic() + 60 * args.minutes
    work = Path(tempfile.mkdtemp(prefix="cogmap-fuzz-"))
    ref = hostile.Reference(work / "reference")
    stats: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    failures: list[str] = []
    known: list[str] = []
    slowest, peak, n, rounds = 0.0, 0.0, 0, 0
    t0 = time.monotonic()
    print(f"fuzz: seeds from {seed}, {args.minutes:g} min, files in {work}", flush=True)
    while time.monotonic() < end:
        round_seed = seed + rounds
        cases = hostile.corpus(work / f"round{rounds}", ref, round_seed, args.scale)
        random.Random(round_seed).shuffle(cases)
        for c in cases:
            if time.monotonic() >= end:
                break
            n += 1
            o = hostile.run_case(c, child=n % args.child_every == 0)
            problems = o.problems + ref.check()
            fam = c.kind.split("/")[0]
            stats[fam]["cases"] += 1
            stats[fam][f"exit {o.rc}"] += 1
            slowest = max(slowest, o.seconds)
            if o.peak_mib:
                peak = max(peak, o.peak_mib)
            if problems:
                line = f"seed {round_seed} {c.kind} {[a[:60] for a in c.argv]}: {problems}"
                (known if c.xfail else failures).append(line)
                stats[fam]["known" if c.xfail else "FAILED"] += 1
                if not c.xfail:
                    print("FAIL", line, flush=True)
                if any("reference" in p for p in problems):
                    print("the reference knowledge base changed: stopping", flush=True)
                    end = 0
                    break
        if time.monotonic() < end and args.kills:
            for p in _kill_round(hostile, ref, work, random.Random(round_seed), args.kills):
                failures.append(f"seed {round_seed} kill: {p}")
            stats["kill"]["cases"] += args.kills
        rounds += 1
        print(f"  round {rounds} (seed {round_seed}): {n} cases so far, "
              f"{len(failures)} failed, {time.monotonic() - t0:.0f} s", flush=True)
    print(f"\n{n} hostile cases + {stats['kill']['cases']} kills in {rounds} rounds, "
          f"{time.monotonic() - t0:.0f} s; slowest case {slowest:.1f} s (bound "
          f"{hostile.TIME_LIMIT_S:g} s); peak RSS of a child case {peak:.0f} MiB (bound "
          f"{hostile.MEMORY_LIMIT_MIB} MiB)")
    for fam, c in sorted(stats.items()):
        rest = ", ".join(f"{k} {v}" for k, v in sorted(c.items()) if k != "cases")
        print(f"  {fam:12s} {c['cases']:6d}  {rest}")
    print(f"broken promises: {len(failures)}; known (Open-RMF reader, issue 10): {len(known)}")
    for f in failures[:30]:
        print("  " + f)
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
