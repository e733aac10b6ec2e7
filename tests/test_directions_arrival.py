"""The walk's end (issue 11, "directions a person can follow"): the step distances are the
walked distance to the target door, in whole metres rounded half up, and the walker's
heading near the arrival is measured over a stride of the walked path, not its last few
tenths of a metre.

* ``kbs.directions.metres``: 2.5 m is "go 3 m" (Python's ``round`` is half to even and
  said "go 2 m"), 0.5 m "go 1 m".
* The steps end where the walker reaches the target door (``kbs.walked.arrival_m``: where
  the walked path comes nearest the door's centre), not abreast of the door's node on the
  corridor's centre line: the taut path passes that node's foot before it angles into the
  doorway, so the last step fell short by up to half the corridor's width (a 2 m corridor:
  "go 1 m" for 1.9 m walked to the door) and in a hall by up to half the hall's width
  (a 12 m hall: "go 1 m" for 6.5 m). The steps' distances sum to the walked distance to the
  door (the generator's door centre), each said in whole metres rounded half up; on a
  straight corridor that walk is the straight line from the entrance to the door.
* ``kbs.walked.heading_change``: a chord after the last group that the arrival cuts short
  (under a stride) slides back towards the group to a stride (``STRIDE_M``); it was the
  last 0.25-1 m before the door's node, whose heading swung by 6-9 degrees as the arrival
  moved 10 cm in pillared 8 m halls (and jumped to the whole way from the group once under
  0.25 m). Generated seeds 0-3 (the bench's held-out seeds are 101 and up).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import kbs.walked as W
import perception.synth as synth
from kbs.directions import metres
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.pipeline import perceive_array
from perception.synth.halls import pillared_hall

M_PER_PX = 0.05


@pytest.fixture(scope="module")
def rules():
    return load_rules()


def _perceived(image, plan, name):
    tr = plan.truth
    return perceive_array(image, tr["m_per_px"], plan.annotations, name=name)


def _ends(m):
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    return ent, rooms


def _half_up(d: float) -> int:
    """Whole metres of ``d`` (metres, > 0) rounded half up, at least 1."""
    return max(1, math.floor(d + 0.5))


def _station(path_px, p, m_per_px: float) -> float:
    """Walked distance (metres) along the polyline ``path_px`` ((x, y) pixels) to its point
    nearest ``p`` (pixels)."""
    best, at, out = math.inf, 0.0, 0.0
    for a, b in zip(path_px[:-1], path_px[1:]):
        d = (b[0] - a[0], b[1] - a[1])
        L = math.hypot(*d)
        t = 0.0 if L == 0 else min(max(((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / L / L,
                                       0.0), 1.0)
        q = (a[0] + t * d[0], a[1] + t * d[1])
        if math.dist(q, p) < best - 1e-9:
            best, out = math.dist(q, p), at + t * L
        at += L
    return out * m_per_px


# ------------------------------------------------------------------- whole metres, half up

@pytest.mark.parametrize("whole", range(0, 41))
def test_a_distance_is_said_in_whole_metres_rounded_half_up(whole):
    for frac, up in ((0.0, 0), (0.25, 0), (0.4994, 0), (0.4996, 1), (0.5, 1), (0.75, 1)):
        d = whole + frac
        want = 0 if d <= 0 else max(1, whole + up)
        assert metres(d) == str(want), d


# ------------------------------------------------------------------- the walk to the door

def _plans():
    yield "straight", lambda: (lambda p: (p.image, p))(synth.generate(layout="straight",
                                                                      seed=3))
    yield "L rotated", lambda: (lambda p: (p.image, p))(synth.generate(layout="L", seed=2,
                                                                       rotation_deg=20.0))
    yield "T", lambda: (lambda p: (p.image, p))(synth.generate(layout="T", seed=1))
    yield "hall 12 m", lambda: pillared_hall(2, 12.0, 0, m_per_px=M_PER_PX)


@pytest.mark.parametrize("name,thunk", list(_plans()), ids=[n for n, _ in _plans()])
def test_the_steps_are_the_walk_to_the_target_door(rules, name, thunk):
    img, plan = thunk()
    tr = plan.truth
    m = _perceived(img, plan, name)
    ent, rooms = _ends(m)
    doors = {d["id"]: d for d in tr["doors"]}
    entrance = tr["entrances"][0]["px"]
    routes = [r for r in tr["routes"] if r["to"] in rooms and r.get("target_door")]
    assert len(routes) >= 6
    for r in routes:
        ans = infer_route(m, ent, rooms[r["to"]], rules)
        walk = [s for s in ans.steps if s.kind != "arrive"]
        said = []
        for s in walk:
            got = re.search(r"go (\d+) m", s.text)
            assert got, s.text
            # each step's whole metres: its walked distance rounded half up
            assert int(got.group(1)) == _half_up(s.distance_m), (r["to"], s.text, s.distance_m)
            said.append(int(got.group(1)))
        total = sum(s.distance_m for s in walk)
        door = doors[r["target_door"]]["centre_px"]
        to_door = _station(ans.waypoints_px, door, tr["m_per_px"])
        # the steps sum to the walked distance to the target door (the generator's door
        # centre; the perceived door lies within a few centimetres of it) ...
        assert abs(total - to_door) <= 0.15, (name, r["to"], total, to_door, ans.text())
        # ... the whole metres said to it within the rounding of each step ...
        assert abs(sum(said) - total) <= 0.5 * len(said) + 1e-9, (r["to"], said, total)
        # ... and the walk on into the room is the rest of the walked length
        assert ans.length_m >= total - 1e-6
        if name == "straight":
            # a straight corridor: the taut walk to a door is the straight line from the
            # walk's start (the entrance's node, within a few centimetres of the generator's
            # entrance) to it, a little longer where it keeps its clearance at the jamb
            start = ans.waypoints_px[0]
            assert math.dist(start, entrance) * tr["m_per_px"] <= 0.25
            line = math.dist(start, door) * tr["m_per_px"]
            assert line - 0.05 <= total <= line + 0.3, (r["to"], total, line, ans.text())


# ------------------------------------------------------------------- heading near the arrival

def _calls_near_arrival(monkeypatch, m, ent, rooms, names, rules):
    """The engine's walked-veto calls (kbs.walked.heading_change) whose chord after the
    group runs into the arrival, per target name."""
    calls = {}
    orig = W.heading_change
    here = {}

    def spy(walked, m_per_px, a_m, b_m, away_m, chord_m, lo_m, hi_m, *args, **kw):
        if walked.length_m > 0 and b_m + away_m + chord_m > min(hi_m, walked.length_m):
            calls.setdefault(here["to"], []).append(
                (walked, m_per_px, a_m, b_m, away_m, chord_m, lo_m, hi_m))
        return orig(walked, m_per_px, a_m, b_m, away_m, chord_m, lo_m, hi_m, *args, **kw)

    monkeypatch.setattr(W, "heading_change", spy)
    answers = {}
    for n in names:
        here["to"] = n
        answers[n] = infer_route(m, ent, rooms[n], rules)
    monkeypatch.setattr(W, "heading_change", orig)
    return calls, answers


@pytest.mark.parametrize("seed", [0, 1])
def test_the_heading_before_the_arrival_holds_when_the_door_moves_a_few_centimetres(
        monkeypatch, rules, seed):
    img, plan = pillared_hall(seed, 8.0, 1, m_per_px=M_PER_PX)
    tr = plan.truth
    m = _perceived(img, plan, "hall")
    ent, rooms = _ends(m)
    routes = [r for r in tr["routes"] if r["to"] in rooms]
    calls, answers = _calls_near_arrival(monkeypatch, m, ent, rooms,
                                         [r["to"] for r in routes], rules)
    # the answers are the truth's: a straight walk along the hall, the door's side and
    # ordinal
    for r in routes:
        ans = answers[r["to"]]
        td = ans.target_door
        assert ans.turns == r["turns"], (r["to"], ans.text())
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), (r["to"], ans.text())
    checked = 0
    for to, cs in calls.items():
        for walked, mpp, a_m, b_m, away_m, chord_m, lo_m, hi_m in cs:
            hi = min(hi_m, walked.length_m)
            if hi - b_m < W.STRIDE_M + 0.1:
                continue          # less than a stride after the group: all there is
            # the walked turn as the arrival (the target door's node on the walked path)
            # moves by 5 cm, as perception may place it: a chord a stride long whose end
            # moves 5 cm turns by at most atan(0.05 / STRIDE_M) = 2.9 degrees (the last
            # 0.25-1 m turned by 6-7 degrees here, into the doorway)
            turns = [W.heading_change(walked, mpp, a_m, b_m, away_m, chord_m, lo_m, hi + e)
                     for e in (-0.05, 0.0, 0.05)]
            assert all(t is not None for t in turns), (to, turns)
            bound = math.degrees(math.atan(0.05 / W.STRIDE_M)) + 0.1
            assert max(turns) - min(turns) <= bound, (to, [round(t, 1) for t in turns])
            checked += 1
    assert checked >= 1
