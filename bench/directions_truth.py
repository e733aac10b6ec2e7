"""Directions against the generated truth on held-out plans (issue 11's bar).

Run:  python -m bench directions [--seed S] [--sample N] [--only CASE,...]

Generates plans with ``perception.synth`` at seeds the tests do not use (``--seed``, default
101, and the next one), perceives each (``perception.pipeline.perceive_array``), answers
routes with the rule engine (every generated route, or a seeded sample of ``--sample`` per
plan) and checks each answer against the generator's truth:

* ``words``: the direction word of every turn step is the word of the band
  (``rules/directions.toml``) the truth's corner angle lies in, counted per corner when the
  answer has the truth's number of turns (a route with another count is a ``turns`` miss);
* ``door``: the target door's side and ordinal (``ordinal_from_turn``) equal the truth's
  (side ``ahead``, ordinal 1, for the door in the wall straight ahead: the truth decides it
  from the drawn geometry by the rule of ``rules/doors.toml``, docs/angles.md; a line after
  the table counts those doors and the answers that say "ahead" where the truth does not);
* ``sum``: the summary's turnings = the turn steps = ``turns`` in ``--json`` (violations);
* ``rev``: steps or walked-path vertices reversing by 170 degrees or more (violations: no
  generated target needs one);
* ``steps``: on the straight concourse, the most steps of a walk of 200 m or more (bar <= 3).

The truth compared is the generator's route among its alternatives within 1.3x the shortest
with the fewest turns (as ``tests/test_engine_perceived.optimal``: the engine's profile
prefers fewer turnings within that tolerance).

Cases: every generated layout (``straight``: doors on both sides; ``T``/``cross``: doors
across a junction; ``L``/``office``/``floor``: target doors reached through a turn; rotated
and noisy variants; ``suite``: rooms behind a suite's front door and small hall, reached by a
door passed through, their door counted in the hall), wide halls (one and two rows of square pillars in 6 m and 8 m halls,
a plain 12 m hall), a 10 m concourse with staggered seating, a >= 200 m straight concourse,
single sharp corners of a 2 m corridor (perceived from a drawn polyline; the truth is the
drawn angle) and a two-level building (a generated floor twice, joined by a lift or stairs:
the upper floor's walk from the landing is the generator's route from its entrance).
"""

from __future__ import annotations

import argparse
import copy
import math
import platform
import random
import re
import time
from dataclasses import replace

import numpy as np

M_PER_PX = 0.05


def optimal(route: dict, tolerance: float = 1.3) -> dict:
    alts = route.get("alternatives") or [route]
    shortest = min(a["length_m"] for a in alts)
    ok = [a for a in alts if a["length_m"] <= tolerance * shortest + 1e-6]
    return min(ok, key=lambda a: (a["turns"], a["length_m"]))


# --------------------------------------------------------------------------- the plans

def _hall(seed: int, width_m: float, rows: int):
    from perception.synth.halls import pillared_hall

    return pillared_hall(seed, width_m, rows, m_per_px=M_PER_PX)


def _concourse(seed: int, rooms_per_side: int):
    from perception.synth.halls import seated_concourse

    return seated_concourse(seed, rooms_per_side, m_per_px=M_PER_PX)


def _layout(name: str, seed: int, **opts):
    from perception.synth import generate

    plan = generate(layout=name, seed=seed, **opts)
    return plan.image, plan


def plan_cases(seed: int) -> list[tuple[str, object]]:
    """(name, thunk -> (image, plan)) of the single-plan cases at ``seed``."""
    out = []
    for lay, opts in [("straight", {}), ("straight", {"rotation_deg": 33.0}),
                      ("L", {}), ("L", {"rotation_deg": -25.0, "noise": 0.3}),
                      ("T", {}), ("T", {"style": "occupancy"}), ("cross", {}),
                      ("cross", {"rotation_deg": 50.0}), ("loop", {}), ("oblique", {}),
                      ("widths", {}), ("office", {}), ("office", {"noise": 0.5}),
                      ("floor", {"n_rooms": 24}), ("suite", {})]:
        tag = ",".join(f"{k}={v}" for k, v in opts.items())
        out.append((f"{lay}[{tag}]" if tag else lay,
                    lambda lay=lay, opts=opts: _layout(lay, seed, **opts)))
    out += [("hall 6 m, pillars", lambda: _hall(seed, 6.0, 1)),
            ("hall 8 m, pillars", lambda: _hall(seed, 8.0, 1)),
            ("hall 8 m, two rows", lambda: _hall(seed, 8.0, 2)),
            ("hall 12 m, plain", lambda: _hall(seed, 12.0, 0)),
            ("concourse 10 m, seating", lambda: _concourse(seed, 20))]
    return out


# --------------------------------------------------------------------------- checks

def expected_word(rules, angle: float) -> str:
    b = rules.band_for(abs(angle))
    return b.left if angle < 0 else b.right


def _summary_turnings(ans) -> int:
    m = re.search(r"(\d+) turnings?\.$", ans.text())
    return int(m.group(1)) if m else -1


def _reverses(px, levels=()) -> bool:
    """Does the polyline turn back by 170 degrees or more at a vertex (on one level)?"""
    px = np.asarray(px, dtype=float)
    lv = list(levels) or [None] * len(px)
    for i in range(1, len(px) - 1):
        if not (lv[i - 1] == lv[i] == lv[i + 1]):
            continue
        d1, d2 = px[i] - px[i - 1], px[i + 1] - px[i]
        if np.hypot(*d1) < 1e-9 or np.hypot(*d2) < 1e-9:
            continue
        a = math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2)))
        if abs(a) >= 170.0:
            return True
    return False


class Tally:
    def __init__(self, name: str):
        self.name = name
        self.routes = self.words = self.words_ok = self.doors = self.doors_ok = 0
        self.turns_bad = self.sum_bad = self.rev = 0
        self.ahead = self.ahead_ok = self.ahead_false = 0
        self.steps_max = 0
        self.misses: list[str] = []

    def check(self, ans, want: dict, rules, *, turn_steps=None, label: str = ""):
        """One answer against one truth route (``turn_steps``: the steps compared with the
        truth's turns, default all turn steps); None: no route found, every check missed."""
        self.routes += 1
        if ans is None:
            self.turns_bad += 1
            self.doors += "side" in want
            self.misses.append(f"{label}: no route found")
            return
        turns = [s for s in ans.steps if s.kind == "turn"]
        mine = turns if turn_steps is None else turn_steps
        if not (ans.turns == len(turns) == ans.to_json()["turns"] == _summary_turnings(ans)):
            self.sum_bad += 1
            self.misses.append(f"{label}: summary {_summary_turnings(ans)} / turns {ans.turns} "
                               f"/ turn steps {len(turns)}")
        if len(mine) != want["turns"]:
            self.turns_bad += 1
            self.misses.append(f"{label}: {len(mine)} turn steps, truth {want['turns']}: "
                               + " | ".join(s.text for s in ans.steps))
        else:
            for s, a in zip(mine, want.get("turn_angles_deg", [])):
                self.words += 1
                if s.direction == expected_word(rules, a):
                    self.words_ok += 1
                else:
                    self.misses.append(f"{label}: said {s.direction!r} at a {a:+.0f} deg corner")
        if "side" in want:
            self.doors += 1
            td = ans.target_door
            got = (td.side, td.ordinal) if td else None
            if got == (want["side"], want["ordinal_from_turn"]):
                self.doors_ok += 1
            else:
                self.misses.append(f"{label}: door {got}, truth "
                                   f"{(want['side'], want['ordinal_from_turn'])}")
            if want["side"] == "ahead":
                self.ahead += 1
                self.ahead_ok += got == ("ahead", 1)
            elif got is not None and got[0] == "ahead":
                self.ahead_false += 1
        # a hairpin the truth turns (a sharp corner of 170 degrees or more, within the
        # 10 degrees perception may read it off) is a reversal the target needs
        needed = any(abs(a) >= 160 for a in want.get("turn_angles_deg", []))
        if not needed and (any(abs(s.angle_deg) >= 170 for s in ans.steps) or
                           _reverses(ans.waypoints_px, ans.waypoint_levels)):
            self.rev += 1
            self.misses.append(f"{label}: a reversal of 170 degrees or more")

    def row(self) -> str:
        pct = lambda a, b: f"{a}/{b}" if b else "-"  # noqa: E731
        return (f"| {self.name} | {self.routes} | {pct(self.words_ok, self.words)} | "
                f"{pct(self.doors_ok, self.doors)} | {self.turns_bad} | {self.sum_bad} | "
                f"{self.rev} | {self.steps_max or ''} |")

    def perfect(self) -> bool:
        return (self.words_ok == self.words and self.doors_ok == self.doors
                and not (self.turns_bad or self.sum_bad or self.rev)
                and self.steps_max <= 3)


def answer_all(model, pairs, rules) -> list:
    """The engine's answers to ``pairs``, None where it finds no route (a miss)."""
    from kbs.engine import infer_route, infer_routes
    from kbs.errors import UserError

    try:
        return infer_routes(model, pairs, rules)
    except UserError:
        out = []
        for o, t in pairs:
            try:
                out.append(infer_route(model, o, t, rules))
            except UserError:
                out.append(None)
        return out


def _pick(routes: list, sample: int, rng: random.Random) -> list:
    return routes if sample <= 0 or len(routes) <= sample else rng.sample(routes, sample)


def run_plan(name, thunk, rules, sample, rng) -> Tally:
    from perception.pipeline import perceive_array

    img, plan = thunk()
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="bench")
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    t = Tally(name)
    routes = [r for r in _pick(tr["routes"], sample, rng)]
    missing = [r["to"] for r in routes if r["to"] not in rooms]
    for x in missing:
        t.misses.append(f"{x}: room not perceived")
    routes = [r for r in routes if r["to"] in rooms]
    answers = answer_all(m, [(ent, rooms[r["to"]]) for r in routes], rules)
    for r, ans in zip(routes, answers):
        t.check(ans, optimal(r), rules, label=r["to"])
    return t


def run_long_concourse(seed, rules, sample, rng) -> Tally:
    """The >= 200 m concourse: every walk of 200 m or more (and the sample's others)."""
    from perception.pipeline import perceive_array

    img, plan = _concourse(seed, 50)
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="concourse")
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    far = [r for r in tr["routes"] if r["length_m"] >= 200 and r["to"] in rooms]
    t = Tally(f"concourse >= 200 m ({len(far)} walks of 200 m+)")
    answers = answer_all(m, [(ent, rooms[r["to"]]) for r in far], rules)
    for r, ans in zip(far, answers):
        t.check(ans, optimal(r), rules, label=r["to"])
        if ans is None:
            continue
        t.steps_max = max(t.steps_max, len(ans.steps))
        if len(ans.steps) > 3:
            t.misses.append(f"{r['to']}: {len(ans.steps)} steps on a {r['length_m']:.0f} m walk")
    return t


def sharp_corner(turn_deg: float):
    """A 2 m corridor (40 px at 0.05 m/px) drawn as one corner of ``turn_deg`` (positive =
    right in image coordinates, rows down) between two 30 m legs (longer past 174 degrees,
    below), perceived as an
    occupancy map: (plan model, id of the start's dead end, id of the far end's)."""
    import cv2

    from perception.pipeline import perceive_array

    th = math.radians(turn_deg)
    # legs of 30 m, longer at a hairpin: the legs of a 2 m corridor folded back by 176
    # degrees overlap for 29 m from the corner, one wedge-shaped hall whose two far ends are
    # 2 m apart (no corner to turn at: the truth's "hard right" is no walk); their far ends
    # are kept 3 m apart, centre to centre (a wall of 1 m between the two corridors)
    leg = max(600, int(math.ceil(60.0 / max(math.sin(math.pi - abs(th)), 1e-3))))
    img = np.zeros((900, leg + 400), np.uint8)
    a = np.array([100.0, 200.0] if turn_deg > 0 else [100.0, 700.0])
    b = a + [leg, 0]
    c = b + leg * np.array([math.cos(th), math.sin(th)])
    cv2.polylines(img, [np.array([a, b, c]).astype(np.int32)], False, 255, 40)
    m = perceive_array(img, M_PER_PX, None, style="occupancy", name="corner")
    ends = [n for n in m.nodes.values() if n.kind == "dead_end"]
    s = min(ends, key=lambda n: math.dist(n.px, a))
    e = min(ends, key=lambda n: math.dist(n.px, c))
    return m, s.id, e.id


def run_corners(seed, rules) -> Tally:
    """One sharp corner of a 2 m corridor (:func:`sharp_corner`) at held-out angles (a seeded jitter
    of the band middles and edges, never within 3 degrees of a band edge)."""
    rng = random.Random(seed)
    edges = sorted({b.min_deg for b in rules.bands} | {b.max_deg for b in rules.bands})
    angles = []
    for base in (100, 125, 140, 155, 165, 172):
        for sign in (1, -1):
            a = base + rng.uniform(-4, 4)
            if all(abs(a - e) > 3 for e in edges):
                angles.append(sign * round(a, 1))
    t = Tally("sharp corners (2 m corridor)")
    for turn in angles:
        m, s, e = sharp_corner(turn)
        (ans,) = answer_all(m, [(s, e)], rules)
        t.check(ans, {"turns": 1, "turn_angles_deg": [turn]}, rules, label=f"{turn:+.1f} deg")
    return t


def two_level_building(layout: str, kind: str, thunk):
    """Two levels F0, F1 of one generated plan joined by a ``kind`` link (an annotation
    ``links`` entry with the same id on both): 3 m into the corridor on the ground floor, at
    the entrance on the upper floor. ``thunk()`` gives (image, generated plan). Returns
    (joined building model, [F0 model, F1 model], the upper floor's truth)."""
    from kbs.building import join_levels
    from perception.pipeline import perceive_array

    levels, truth = [], None
    for lv in ("F0", "F1"):
        img, plan = thunk()
        tr = plan.truth
        ann = copy.deepcopy(plan.annotations)
        e = tr["entrances"][0]["px"]
        (x0, y0), (x1, y1) = tr["corridors"][0]["centerline_px"][:2]
        k = (3.0 if lv == "F0" else 0.0) / tr["m_per_px"] / math.hypot(x1 - x0, y1 - y0)
        ann["links"] = [{"id": "S", "kind": kind, "name": kind,
                         "px": [e[0] + (x1 - x0) * k, e[1] + (y1 - y0) * k]}]
        m = perceive_array(img, tr["m_per_px"], ann, name=f"{layout}_{lv}")
        levels.append(replace(m, level=lv))
        truth = tr
    return join_levels("tower", levels), levels, truth


def run_building(seed, rules, sample, rng) -> Tally:
    from kbs.building import qualify

    t = Tally("building, 2 levels (lift / stairs)")
    for name, kind, thunk in [("straight", "lift", lambda: _layout("straight", seed)),
                              ("L", "stairs", lambda: _layout("L", seed)),
                              ("T", "lift", lambda: _layout("T", seed, rotation_deg=20.0)),
                              ("hall 8 m", "stairs", lambda: _hall(seed, 8.0, 1))]:
        model, levels, truth = two_level_building(name, kind, thunk)
        ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
        rooms = {s.name: qualify("F1", s.node) for s in levels[1].spaces.values()
                 if s.kind == "room"}
        routes = [r for r in _pick(truth["routes"], sample, rng) if r["to"] in rooms]
        answers = answer_all(model, [(ent, rooms[r["to"]]) for r in routes], rules)
        for r, ans in zip(routes, answers):
            if ans is None:
                t.check(None, optimal(r), rules, label=f"{name}/{r['to']}")
                continue
            kinds = [s.kind for s in ans.steps]
            upper = ans.steps[kinds.index(kind) + 1:] if kind in kinds else ans.steps
            t.check(ans, optimal(r), rules, label=f"{name}/{r['to']}",
                    turn_steps=[s for s in upper if s.kind == "turn"])
    return t


# a door nearer the corner than this (metres along the leg after it) opens onto the first
# leg: walked back, the walker leaving it already faces the way on and turns nowhere
LEG_BACK_M = 3.0


def run_building_back(seed, rules, sample, rng) -> Tally:
    """The building's routes walked back: from each upper-floor room down to the ground
    floor's entrance. Before the ride the walk is the truth's route reversed (each turn the
    other way round, in reverse order); rooms round a corner within LEG_BACK_M of it are
    left out. Checks the words of the corners walked from a room to a lift."""
    from kbs.building import qualify

    t = Tally("building, walked back from an upper room")
    for name, kind, thunk in [("L", "stairs", lambda: _layout("L", seed)),
                              ("T", "lift", lambda: _layout("T", seed, rotation_deg=20.0))]:
        model, levels, truth = two_level_building(name, kind, thunk)
        ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
        rooms = {s.name: qualify("F1", s.node) for s in levels[1].spaces.values()
                 if s.kind == "room"}
        routes = [r for r in _pick(truth["routes"], sample, rng) if r["to"] in rooms
                  and not (r["turns"] and r["leg_length_m"] < LEG_BACK_M)]
        answers = answer_all(model, [(rooms[r["to"]], ent) for r in routes], rules)
        for r, ans in zip(routes, answers):
            back = {"turns": r["turns"],
                    "turn_angles_deg": [-a for a in reversed(r["turn_angles_deg"])]}
            kinds = [s.kind for s in ans.steps] if ans is not None else []
            upper = ans.steps[:kinds.index(kind)] if kind in kinds else \
                (ans.steps if ans is not None else [])
            t.check(ans, back, rules, label=f"{name}/{r['to']} back",
                    turn_steps=[s for s in upper if s.kind == "turn"])
    return t


def run(argv: list[str]) -> int:
    from kbs.rulebase import load_rules

    ap = argparse.ArgumentParser(prog="python -m bench directions", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=101,
                    help="first generator seed (held out: the tests use 0..5); two are run")
    ap.add_argument("--sample", type=int, default=0,
                    help="routes per plan, seeded sample (0: every route)")
    ap.add_argument("--only", default="", help="comma-separated case name prefixes")
    ap.add_argument("--misses", type=int, default=40, help="print at most this many misses")
    args = ap.parse_args(argv)
    rules = load_rules()
    rng = random.Random(args.seed)
    only = [x.strip() for x in args.only.split(",") if x.strip()]
    want = (lambda n: not only or any(n.startswith(o) for o in only))
    t0 = time.time()
    tallies: list[Tally] = []
    for seed in (args.seed, args.seed + 1):
        for name, thunk in plan_cases(seed):
            if want(name):
                tallies.append(run_plan(f"{name} s{seed}", thunk, rules, args.sample, rng))
    if want("concourse >= 200"):
        tallies.append(run_long_concourse(args.seed, rules, args.sample, rng))
    if want("sharp"):
        tallies.append(run_corners(args.seed, rules))
    if want("building"):
        tallies.append(run_building(args.seed, rules, args.sample, rng))
        tallies.append(run_building_back(args.seed, rules, args.sample, rng))
    print(f"# directions against the generated truth, seeds {args.seed},{args.seed + 1}; "
          f"{platform.node()} ({platform.machine()}, {platform.python_version()}), "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {time.time() - t0:.0f} s")
    print("| case | routes | corner words right | door side+ordinal right | turn-count "
          "misses | summary != turn steps | reversals >= 170 | steps (>= 200 m) |")
    print("|---|---|---|---|---|---|---|---|")
    for t in tallies:
        print(t.row())
    tot = Tally("all")
    for t in tallies:
        for k in ("routes", "words", "words_ok", "doors", "doors_ok", "turns_bad", "sum_bad",
                  "rev", "ahead", "ahead_ok", "ahead_false"):
            setattr(tot, k, getattr(tot, k) + getattr(t, k))
        tot.steps_max = max(tot.steps_max, t.steps_max)
    print(tot.row().replace("| all |", "| **all** |"))
    print(f"doors ahead (truth): {tot.ahead_ok}/{tot.ahead} told \"the door ahead\"; "
          f"{tot.ahead_false} side doors told \"ahead\"")
    misses = [f"{t.name}: {m}" for t in tallies for m in t.misses]
    for line in misses[:args.misses]:
        print("  miss:", line)
    if len(misses) > args.misses:
        print(f"  ... {len(misses) - args.misses} more")
    print("bar met" if all(t.perfect() for t in tallies) else "bar NOT met")
    return 0
