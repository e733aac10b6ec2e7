"""Why the ``suite`` case of ``bench directions`` misses: each miss in a class.

Run:  python -m bench.directions_suite [--seed S] [--seeds N]

For the generated ``suite`` plans at seeds S .. S+N-1 (default 101, 2: the seeds of
``python -m bench directions --seed S``) it perceives each plan as the benchmark does, answers
every route to a room inside a suite, and for each answer that misses the truth (turn count,
or target door side/ordinal; ``bench/directions_truth.py``) prints the steps and its classes:

* how perception read the suite's hall: ``room`` or ``corridor`` (the perceived space at
  the hall's centre line), and the front door's spaces;
* ``turns``: the answer has no turn where the truth has the door turn (and the turn inside
  an ``along`` hall): ``merged away`` (a zig-zag or U read as straight on), ``one hard turn``
  (the two 90 degree turns told as one of 130 degrees or more), ``one turn`` (one of the two
  kept, e.g. the door turn with the hall's turn dropped), ``door turn missing`` (one truth
  turn, none told);
* ``door``: ``counted from the corridor`` (the right side, a higher ordinal: doors before the
  door passed through counted), ``the door ahead told as a side door``, or ``other``;
* ``no route`` / ``room not perceived``.
"""

from __future__ import annotations

import argparse
import math


def _hall_kinds(m, tr) -> dict[str, str]:
    """Perceived kind of the space at each hall's centre line (``room``/``corridor``/-)."""
    by_label = {s.label: s for s in m.spaces.values()}
    out = {}
    for c in tr["corridors"][1:]:
        (x0, y0), (x1, y1) = c["centerline_px"][0], c["centerline_px"][-1]
        kinds = []
        for f in (0.25, 0.5, 0.75):
            x, y = x0 + (x1 - x0) * f, y0 + (y1 - y0) * f
            s = by_label.get(int(m.labels[int(round(y)), int(round(x))]))
            kinds.append(s.kind if s else "-")
        out[c["id"]] = max(set(kinds), key=kinds.count)
    return out


def hall_kind(tr, door: dict) -> str:
    """``across`` (the hall runs on from its front door) or ``along`` (beside the corridor:
    the walker turns inside it)."""
    c = next(x for x in tr["corridors"] if x["id"] == door["into"])
    (x0, y0), (x1, y1) = c["centerline_px"][0], c["centerline_px"][-1]
    (a0, b0), (a1, b1) = door["projection_px"], door["centre_px"]
    cos = ((x1 - x0) * (a1 - a0) + (y1 - y0) * (b1 - b0)) / (
        math.hypot(x1 - x0, y1 - y0) * math.hypot(a1 - a0, b1 - b0))
    return "across" if abs(cos) > 0.99 else "along"


def classify(want: dict, ans) -> list[str]:
    """The classes of one answer's miss against one truth route (empty: no miss)."""
    if ans is None:
        return ["no route"]
    cats = []
    turns = [s for s in ans.steps if s.kind == "turn"]
    if len(turns) != want["turns"]:
        if len(turns) > want["turns"]:
            cats.append("turns: an extra turn")
        elif want["turns"] == 2 and not turns:
            cats.append("turns: door turn and the turn inside merged away (straight on)")
        elif want["turns"] == 2 and abs(turns[0].angle_deg) >= 130:
            cats.append("turns: door turn and the turn inside told as one hard turn")
        elif want["turns"] == 2:
            cats.append("turns: one turn of the two (door turn, turn inside)")
        else:
            cats.append("turns: door turn missing")
    td = ans.target_door
    got = (td.side, td.ordinal) if td else None
    if got != (want["side"], want["ordinal_from_turn"]):
        if got and got[0] == want["side"] and got[1] > want["ordinal_from_turn"]:
            cats.append("door: counted from the corridor (doors before the door passed through)")
        elif want["side"] == "ahead":
            cats.append("door: the door ahead told as a side door")
        else:
            cats.append("door: other")
    return cats


def run(argv: list[str]) -> int:
    from bench.directions_truth import answer_all, optimal
    from kbs.rulebase import load_rules
    from perception.pipeline import perceive_array
    from perception.synth import generate

    ap = argparse.ArgumentParser(prog="python -m bench.directions_suite", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=101, help="first seed (default 101)")
    ap.add_argument("--seeds", type=int, default=2, help="how many seeds (default 2)")
    args = ap.parse_args(argv)
    rules = load_rules()
    classes: dict[tuple[str, str], list[str]] = {}
    total = 0
    per_hall: dict[str, list[int]] = {}
    for seed in range(args.seed, args.seed + args.seeds):
        plan = generate("suite", seed=seed)
        tr = plan.truth
        m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="bench")
        halls = _hall_kinds(m, tr)
        front = {d["id"]: d for d in tr["doors"] if d.get("into")}
        print(f"seed {seed}:")
        for d in front.values():
            c = next(x for x in tr["corridors"] if x["id"] == d["into"])
            near = min(m.doors.values(), key=lambda x: math.dist(x.centre_px, d["centre_px"]),
                       default=None)
            sp = [m.spaces[s].kind if s in m.spaces else s for s in near.spaces] if near else None
            print(f"  {c['name']} ({c['width_m']} x {c['length_m']} m): perceived as "
                  f"{halls[c['id']]} ({hall_kind(tr, d)}); front door {d['id']} {d['width_m']} m, perceived between {sp}")
        ent = next(e.node for e in m.entrances.values())
        rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
        routes = [r for r in tr["routes"] if r.get("doors_through")]
        for r in routes:
            if r["to"] not in rooms:
                classes.setdefault(("-", "room not perceived"), []).append(f"s{seed} {r['to']}")
        routes = [r for r in routes if r["to"] in rooms]
        answers = answer_all(m, [(ent, rooms[r["to"]]) for r in routes], rules)
        for r, ans in zip(routes, answers):
            total += 1
            want = optimal(r)
            cats = classify(want, ans)
            fd = front[r["doors_through"][-1]]
            hall = f"{hall_kind(tr, fd)} hall read as {halls[fd['into']]}"
            seen = per_hall.setdefault(hall, [0, 0])
            seen[0] += 1
            seen[1] += bool(cats)
            if not cats:
                continue
            print(f"    {r['to']}: truth {want['turns']} turns {want['turn_angles_deg']}, door "
                  f"{want['side']} {want['ordinal_from_turn']}; {hall}; "
                  f"{'; '.join(cats)}")
            if ans is not None:
                print("      " + " | ".join(s.text for s in ans.steps))
            for c in cats:
                classes.setdefault((hall, c), []).append(f"s{seed} {r['to']}")
    print(f"\n{total} routes into suites; routes missed / routes, by hall:")
    for hall, (n, bad) in sorted(per_hall.items()):
        print(f"  {hall}: {bad}/{n}")
    print("misses by (hall, class):")
    for (hall, c), v in sorted(classes.items()):
        print(f"  {hall}: {c}: {len(v)} ({' '.join(v)})")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(run(sys.argv[1:]))
