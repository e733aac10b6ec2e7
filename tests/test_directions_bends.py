"""Sharp corners read in their band and a pillared hall walked straight is no turn (issue 11).

A corner's angle is the angle between its two legs, each measured over its straight length
past the corner's rounding (``kbs.walked.legs_turn``): the medial axis rounds a corner
sharper than a right angle over more than a corridor width, and perception used to draw it
as a large bend and a small one some 2 m on, whose few degrees were missing from the turn
("normal right" at a corner drawn at +138.5 degrees, 3.5 past the 135-degree edge). The
walked path is pulled taut past the obstacles of a hall (``kbs.walked.walked_path``,
``open_labels``): a walker passes a pillar on the side it lies, whichever strand of the
centre line the route follows. The corners are generated (a corridor of two legs drawn at a
known angle, ``perception.synth`` with rotation and noise, and a round-jointed polyline as a
robot's map draws one), the halls are ``perception.synth.halls.pillared_hall``; the truth is
the generator's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import perception.synth as synth
from kbs.engine import infer_route, infer_routes
from kbs.rulebase import load_rules
from kbs.walked import corner_rounding_m, walked_path
from perception.pipeline import perceive_array
from perception.synth import layouts
from perception.synth.halls import pillared_hall
from perception.synth.noise import occupancy_noise

from helpers_graph import segments_crossing
from helpers_truth_graph import optimal

RULES = load_rules()
#: how far past a band's edge the corners are drawn (degrees): the perceived angle must
#: be nearer the drawn one than that
PAST_EDGE = 3.5


def word(angle: float) -> str:
    band = RULES.band_for(abs(angle))
    return band.left if angle < 0 else band.right



def bend(turn_deg: float, leg_m: float = 16.0):
    """A layout: a 2 m corridor east for ``leg_m``, then on at ``turn_deg`` (positive
    right) for ``leg_m``, the entrance at its start, two rooms on the outside of each leg
    (the inside of a sharp corner is a wedge too narrow for rooms)."""
    def make(o, rng):
        k = layouts._Builder(o, rng)
        th = math.radians(turn_deg)
        c = k.corridor("corridor", [(0.0, 0.0), (leg_m, 0.0),
                                    (leg_m + leg_m * math.cos(th), leg_m * math.sin(th))])
        k.entrance(c, 0)
        outside = "left" if turn_deg > 0 else "right"
        rooms = k.rooms(c, 0, outside, 0.5, leg_m - 5.0, 2)
        rooms += k.rooms(c, 1, outside, 5.0, leg_m - 0.5, 2)
        layouts._number(rooms, 101)
        return layouts._finish(k.b)
    return make


def generated_bend(monkeypatch, turn_deg: float, **opts):
    name = f"bend {turn_deg:+.1f}"
    monkeypatch.setitem(synth._ALL_LAYOUTS, name, bend(turn_deg))
    return synth.generate(layout=name, **opts)


# both sides of 45 degrees (inside the normal band) and of its 135-degree edge to hard,
# right and left
NEAR_EDGES = [s * (e + d) for e in (45.0, 135.0) for d in (-PAST_EDGE, PAST_EDGE)
              for s in (1, -1)]
VARIANTS = [{}, {"rotation_deg": 23.0}, {"rotation_deg": -37.0, "noise": 0.3},
            {"style": "occupancy", "rotation_deg": 61.0, "noise": 0.5}]


@pytest.mark.parametrize("turn", NEAR_EDGES)
@pytest.mark.parametrize("opts", VARIANTS, ids=["plain", "rot23", "rot-37-noisy",
                                                "occupancy-rot61-noisy"])
def test_a_generated_corner_near_a_band_edge_reads_in_its_band(monkeypatch, turn, opts):
    """Every route through the corner is one turn of the word of the drawn angle's band,
    its angle within 3.5 degrees of the drawn one; routes along the first leg no turn."""
    plan = generated_bend(monkeypatch, turn, seed=0, **opts)
    tr = plan.truth
    m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="bend")
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    assert set(rooms) >= {r["to"] for r in tr["routes"]}
    answers = infer_routes(m, [(ent, rooms[r["to"]]) for r in tr["routes"]], RULES)
    through = 0
    for r, ans in zip(tr["routes"], answers):
        want = optimal(r)
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert len(turns) == want["turns"], (r["to"], ans.text())
        for s, a in zip(turns, want["turn_angles_deg"]):
            assert s.direction == word(a), (r["to"], s.angle_deg, a)
            assert abs(s.angle_deg - a) < PAST_EDGE, (r["to"], s.angle_deg, a)
            through += 1
    assert through >= 2


def drawn_corner(turn: float, heading: float, noise: float, seed: int):
    """A 2 m corridor (40 px at 0.05 m/px) drawn as a polyline of two 20 m legs with round
    joins, the first leg at ``heading`` degrees on screen, occupied cells sprinkled in
    (``noise``); returns the image and the two ends (px)."""
    import cv2

    u = lambda deg: np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])  # noqa: E731
    b = np.zeros(2)
    a = b - 400 * u(heading)
    c = b + 400 * u(heading + turn)
    pts = np.array([a, b, c])
    off = pts.min(axis=0) - 60
    pts = pts - off
    size = np.ceil(pts.max(axis=0) + 60).astype(int)
    img = np.zeros((size[1], size[0]), np.uint8)
    cv2.polylines(img, [np.rint(pts).astype(np.int32)], False, 255, 40)
    occupancy_noise(img, noise, np.random.default_rng(seed), free=255, occupied=0)
    return img, pts[0], pts[2]


@pytest.mark.parametrize("turn", [138.5, -138.5, 131.5, -131.5, 143.7, -143.7])
@pytest.mark.parametrize("heading,noise", [(0.0, 0.0), (17.0, 0.3), (-52.0, 0.5)])
def test_a_round_corner_near_the_hard_edge_reads_in_its_band(turn, heading, noise):
    """A sharp corner of a robot's map (round outer wall): one turn of the drawn angle's
    word, within 3.5 degrees of it. On the round corner the medial axis bends away from
    each leg about cot(alpha / 2) half widths before the corner (2.6 m at 138.5 degrees in a
    2 m corridor), more than the 2 m over which bends are summed."""
    img, a, c = drawn_corner(turn, heading, noise, seed=int(abs(turn) * 10))
    m = perceive_array(img, 0.05, None, style="occupancy", name="corner")
    ends = [n for n in m.nodes.values() if n.kind == "dead_end"]
    s = min(ends, key=lambda n: math.dist(n.px, a))
    t = min(ends, key=lambda n: math.dist(n.px, c))
    ans = infer_route(m, s.id, t.id, RULES)
    turns = [x for x in ans.steps if x.kind == "turn"]
    assert len(turns) == 1 == ans.turns, ans.text()
    assert turns[0].direction == word(turn), (turns[0].angle_deg, turn)
    assert abs(turns[0].angle_deg - turn) < PAST_EDGE, (turns[0].angle_deg, turn)


def test_the_rounding_of_a_corner_grows_with_its_sharpness():
    """cot(alpha / 2) half widths, alpha the angle between the legs: a right angle's
    rounding is one half width, a hairpin's has no bound."""
    assert corner_rounding_m(1.0, 90.0) == pytest.approx(1.0)
    assert corner_rounding_m(1.0, -90.0) == pytest.approx(1.0)
    assert corner_rounding_m(1.0, 135.0) == pytest.approx(1.0 / math.tan(math.radians(22.5)))
    assert corner_rounding_m(0.5, 30.0) < 0.5 * corner_rounding_m(1.0, 60.0) + 1e-9
    assert corner_rounding_m(1.0, 180.0) == math.inf


def test_the_walked_path_passes_a_pillar_on_the_side_it_lies():
    """A 6 m hall with a 0.8 m pillar 0.65 m above its middle line; the centre line goes
    round the pillar's far side (above it) and then down to the far wall. Pulled taut in the
    walkable space alone the path stays above the pillar; the walker passes it below, where
    the straight line from end to end runs clear of it: one straight stretch, keeping the
    clearance from the pillar. With a second pillar across that line the walk goes round
    them on the centre line's side again, crossing neither."""
    mpp = 0.05
    labels = np.zeros((160, 500), np.int32)
    labels[20:140, 10:490] = 1                       # the hall, 6 m x 24 m
    obstacles = np.zeros(labels.shape, bool)
    obstacles[52:68, 242:258] = True                 # the pillar
    line = [(30.0, 60.0), (120.0, 35.0), (250.0, 35.0), (320.0, 35.0), (330.0, 110.0),
            (470.0, 110.0)]                          # round the pillar's far side
    walk = np.where(obstacles, 0, labels)
    above = walked_path(walk, mpp, line, [0, 5], 0.3)
    w = walked_path(walk, mpp, line, [0, 5], 0.3, open_labels=labels)
    straight = math.hypot(440, 50) * mpp
    # (over the pillar's top, clear of its corners by 0.3 m: 0.36 m longer than straight;
    # the greedy pull's bend stood 3 m past the pillar, 0.3 m more)
    assert above.length_m > straight + 0.3 and not segments_crossing(obstacles, above.px)
    assert len(w.px) == 2 and w.length_m == pytest.approx(straight, abs=0.01)
    assert not segments_crossing(obstacles, w.px) and list(w.node_m) == pytest.approx([0, straight])
    obstacles[76:94, 242:258] = True                 # a second pillar, on that line
    walk = np.where(obstacles, 0, labels)
    w = walked_path(walk, mpp, line, [0, 5], 0.3, open_labels=labels)
    assert not segments_crossing(obstacles, w.px) and w.length_m > straight + 0.1
    assert w.length_m <= above.length_m + 1e-6



@pytest.mark.parametrize("seed,width,pitch,pillar", [(0, 8.0, 4.0, 1.2), (0, 7.0, 3.5, 1.0),
                                                     (2, 8.0, 3.0, 0.8), (4, 7.0, 3.5, 1.0)])
def test_a_pillared_hall_walked_straight_gives_no_turn(seed, width, pitch, pillar):
    """A straight hall with a row of pillars down its middle: the truth has no turn on any
    route. The centre line has a strand each side of the pillars and a rung between each
    two; a route on the strand away from its door crosses at a rung, and its walked path
    bent round a pillar there; a walk from the entrance angling across the hall to a door
    was a turn against the way the entrance faces ("go 2 m, turn light left and go 9 m").
    Pulled taut past the pillars the walker walks straight to the door: no turn step, the
    door counted from the entrance, no pillar crossed."""
    img, plan = pillared_hall(seed, width, 1, pitch_m=pitch, pillar_m=pillar)
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="hall")
    ob = np.asarray(m.obstacles, bool)
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    routes = [r for r in tr["routes"] if r["to"] in rooms]
    assert len(routes) == len(tr["routes"])
    answers = infer_routes(m, [(ent, rooms[r["to"]]) for r in routes], RULES)
    bad = []
    for r, ans in zip(routes, answers):
        want = optimal(r)
        assert want["turns"] == 0
        td = ans.target_door
        if [s for s in ans.steps if s.kind == "turn"] or ans.turns:
            bad.append(f"{r['to']}: {ans.text()}")
        if (td.side, td.ordinal) != (want["side"], want["ordinal_from_turn"]):
            bad.append(f"{r['to']}: door {(td.side, td.ordinal)}")
        if segments_crossing(ob, ans.waypoints_px):
            bad.append(f"{r['to']}: crosses a pillar")
    assert bad == []
