"""Issue 11's checks that need no ground truth, on real plans' knowledge bases: does every
answer keep its own promises?

Run:  python -m bench real DIR [--routes N] [--seed S] [--only NAME,...] [--show K]

``DIR`` holds knowledge bases (``*.db``) built from real plans, e.g. by
``../shared/tools/look-at-real-plans .venv/bin/cogmap DIR``. For every plan (every level of a
building) in each, pick ``--routes`` seeded pairs of rooms, derive each route again with the
rule engine under the rule set in force (``kbs.engine.infer_route`` on the stored plan: the
knowledge base is only read, never written) and count the answers that break

* ``sum``: the summary's turnings = the turn steps = ``turns`` in ``--json``;
* ``rev``: a step turning by 170 degrees or more, or a walked-path vertex reversing that much
  (the bar allows one only where the target needs it; without a truth every one is listed:
  look at its picture with ``cogmap route ... --png``);
* ``0 m``: a step that says "go 0 m";
* ``flip``: a turn step followed, a metre or less on, by a turn the other way (a jog across a
  door the walker walks straight through, or one corner told as two);
* ``untold``: a corner of the walked path (``kbs.walked.corners``: ``walked_corner_deg`` or
  more, held ``settle_m`` both sides) that no turn step the same way within ``merge_max_m``
  tells, nor the start step's turn out of the door, nor (the last corner) the arrival's
  side, before the last ``settle_m`` to the arrival (the veer into the target's door); a
  walk between levels is not asked.

Pairs with no route between them (a room perception left without a door) are counted apart.
Prints a table and, per plan, up to ``--show`` offending pairs by graph node id (``cogmap
route --db ... --from N12 --to N40`` asks one again). Generated plans with a truth are
``bench directions``'s; this one is for the plans no truth comes with.
"""

from __future__ import annotations

import argparse
import platform
import random
import re
import time
from pathlib import Path

from bench.directions_truth import _reverses, _summary_turnings

GO = re.compile(r"go (\d+) m")
CHECKS = ("sum", "rev", "0 m", "flip", "untold")   # the table's columns, in order
FLIP_M = 1          # metres (as the step says it, rounded): "go 1 m" between two opposite turns


def untold_corners(ans, m_per_px: float, rules) -> list[tuple[float, float]]:
    """The walked path's corners (metres along it, degrees) no step of ``ans`` tells: no
    turn step the same way starts within ``merge_max_m`` of it, the start step's turn (out
    of the origin's door) tells only the first corner its way within its walk, and the
    arrival's side the last corner its way. The steps' stations are their distances
    summed, as the walker counts them."""
    import numpy as np

    from kbs.walked import Walked, corners

    if len(set(ans.waypoint_levels)) > 1 or len(ans.waypoints_px) < 3:
        return []
    settle, near = rules.decision("settle_m"), rules.decision("merge_max_m")
    w = Walked(px=np.asarray(ans.waypoints_px, dtype=float), length_m=ans.length_m,
               node_m=np.zeros(0), node_px=np.zeros((0, 2)))
    found = corners(w, m_per_px, settle, rules.decision("walked_corner_deg"))
    at, turns, lead = 0.0, [], None
    for k, x in enumerate(ans.steps):
        if k == 0 and abs(x.angle_deg) > 1e-6:
            lead = (x.distance_m, x.angle_deg)
        elif x.kind == "turn":
            turns.append((at, x.angle_deg))
        at += x.distance_m
    # the last corner before the arrival, turning the way the arrival's side says ("the
    # 4th door on your right" after a right): the walk's approach to a door in the wall
    # alongside (kbs.walked.door_alongside), told by the arrival step
    td = ans.target_door
    side = {"left": -1.0, "right": 1.0}.get(td.side, 0.0) if td else 0.0
    last = max((c for c in found if c[0] <= at - settle), default=None)
    out = []
    for s, a in found:
        if s > at - settle or ((s, a) == last and side * a > 0):
            continue
        if lead and s <= lead[0] + settle and lead[1] * a > 0:
            lead = None
            continue
        if not any(abs(t - s) <= near and b * a > 0 for t, b in turns):
            out.append((s, a))
    return out


def offences(ans, m_per_px: float | None = None, rules=None) -> list[str]:
    """The checks ``ans`` (a :class:`kbs.answer.RouteAnswer`) breaks, by name (``untold``
    only given the plan's scale ``m_per_px`` and the ``rules``)."""
    out = []
    turns = [s for s in ans.steps if s.kind == "turn"]
    if not (ans.turns == len(turns) == ans.to_json()["turns"] == _summary_turnings(ans)):
        out.append("sum")
    if any(abs(s.angle_deg) >= 170 for s in ans.steps) or \
            _reverses(ans.waypoints_px, ans.waypoint_levels):
        out.append("rev")
    if any("go 0 m" in s.text for s in ans.steps):
        out.append("0 m")
    for x, y in zip(ans.steps, ans.steps[1:]):
        go = GO.search(x.text)
        if (x.kind in ("turn", "walk") and y.kind == "turn" and x.angle_deg * y.angle_deg < 0
                and abs(x.angle_deg) >= 1e-6 and go and int(go.group(1)) <= FLIP_M):
            out.append("flip")
            break
    if rules is not None and m_per_px and untold_corners(ans, m_per_px, rules):
        out.append("untold")
    return out


def check_plan(model, rules, n: int, seed: int):
    """``(pairs asked, pairs with no route, {check: [(origin, target), ...]})`` for ``n``
    seeded room pairs of ``model``."""
    from kbs.engine import infer_route
    from kbs.errors import UserError

    rooms = sorted(s.node for s in model.spaces.values() if s.kind == "room")
    if len(rooms) < 2:
        return 0, 0, {}
    rng = random.Random(seed)
    pairs = [tuple(rng.sample(rooms, 2)) for _ in range(n)]
    unreachable, bad = 0, {}
    for a, b in pairs:
        try:
            ans = infer_route(model, a, b, rules)
        except UserError:
            unreachable += 1
            continue
        for what in offences(ans, model.scale.m_per_px, rules):
            bad.setdefault(what, []).append((a, b))
    return len(pairs), unreachable, bad


def run(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m bench real", description=__doc__.split("\n")[0])
    p.add_argument("dir", help="directory of knowledge bases (*.db) built from real plans")
    p.add_argument("--routes", type=int, default=25, help="room pairs per plan (seeded)")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--only", default="", help="comma-separated .db file name prefixes")
    p.add_argument("--show", type=int, default=4, help="offending pairs listed per plan")
    a = p.parse_args(argv)
    from kbs import wayfinding
    from kbs.store import Store

    rules = wayfinding.load_rules(None)
    only = [x for x in a.only.split(",") if x]
    dbs = [d for d in sorted(Path(a.dir).glob("*.db"))
           if not only or any(d.name.startswith(x) for x in only)]
    if not dbs:
        print(f"no knowledge bases (*.db) in {a.dir}: build the real plans first "
              "(../shared/tools/look-at-real-plans .venv/bin/cogmap DIR)")
        return 2
    t0 = time.time()
    rows, notes, total = [], [], {"routes": 0, "none": 0}
    for db in dbs:
        store = Store(f"sqlite:///{db}", create=False)
        with store.snapshot():
            for info in store.plans():
                model = store.load_model(info, labels=True)
                n, none, bad = check_plan(model, rules, a.routes, a.seed)
                if not n:
                    continue
                total["routes"] += n
                total["none"] += none
                counts = {k: len(bad.get(k, ())) for k in CHECKS}
                for k, v in counts.items():
                    total[k] = total.get(k, 0) + v
                rows.append(f"| {db.stem} / {info.name} | {n} | {none} | " +
                            " | ".join(str(v) for v in counts.values()) + " |")
                for k, ps in bad.items():
                    for o, t in ps[:a.show]:
                        notes.append(f"  {k}: {db.name} --from {o} --to {t}")
    print(f"# issue 11 checks on real plans' knowledge bases in {a.dir}; "
          f"{platform.node()} ({platform.machine()}, {platform.python_version()}), "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {time.time() - t0:.0f} s")
    print("| plan | routes | no route | summary != turn steps | reversals >= 170 | go 0 m | "
          "opposite turns <= 1 m apart | untold walked corners |")
    print("|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print(f"| **all** | {total['routes']} | {total['none']} | " +
          " | ".join(str(total.get(k, 0)) for k in CHECKS)
          + " |")
    print("\n".join(notes))
    return 0
