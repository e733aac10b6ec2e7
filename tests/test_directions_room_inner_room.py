"""A room passed through that holds a small closed room, walked round (issue 11; stage889
unnamed room Z -> AA: "Go through the door and go 19 m, the target is the door ahead" for a
walk that turns west-south-west, then sharply south round the small room to AA's door).

In a big room the graph links the doors of the rooms inside it too (perception's shortcut
edges join a room's doors pairwise), and a route round a small room can pass its door's
node without going in. The crossing of the big room (kbs.route_walk._room_crossing) took
that door for the door out: a door "beside the way in" (docs/angles.md "A room passed
through", rule 3), so the turn was put on the straight line between the doors, no bend
there, and the walked path, asked at the inner door's node, turned by nothing there: the
walk round the small room was told as one straight step. The door out is the one the route
leaves the big room by (kbs.route_walk._exit_door).

Hand-made geometry (0.05 m/px, pixels ``(col, row)``, rows down; labels drawn box by box,
walls unlabelled), after stage889's room H: corridor A (2 m, north-south); room O off its
east wall; big room R (15.8 x 13 m) off its west wall by door DR; inside R, against its east
wall, the closed room K (10.2 x 5.6 m with its walls) whose door DK is in its west wall;
room T south of R, its door DT in R's south wall 1.6 m west of K's west wall. R's name is
printed in its north-west corner. The route: O, DR, R's node, DK's node (without entering
K), a waypoint, DT, T. The walker comes in heading west along K's north side, turns left
round K's north-west corner and walks south to DT, ahead.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cognitive_map import Door, Edge, Node, PlanModel, Scale, Space
from kbs.engine import infer_routes
from kbs.rulebase import load_rules

RULES = load_rules()
MPP = 0.05
SHAPE = (400, 600)
D_R = (418.0, 100.0)       # door DR's centre (and node), in R's east wall
D_K = (214.0, 215.0)       # door DK's centre (and node), in K's west wall
D_T = (180.0, 302.0)       # door DT's centre (and node), in R's south wall
K_NW = (212.0, 126.0)      # the outer north-west corner of K's walls
O_DOOR = (462.0, 100.0)


def _word(a: float) -> str:
    b = RULES.band_for(abs(a))
    return b.right if a > 0 else b.left


def _turn(h0, h1) -> float:
    """Degrees from heading ``h0`` to ``h1`` (pixel vectors), positive right (rows down)."""
    return math.degrees(math.atan2(h0[0] * h1[1] - h0[1] * h1[0], h0[0] * h1[0] + h0[1] * h1[1]))


def _plan():
    lab = np.zeros(SHAPE, np.int32)

    def box(c0, c1, r0, r1, k):
        lab[r0:r1, c0:c1] = k

    box(100, 416, 40, 300, 2)            # room R
    box(212, 416, 126, 238, 0)           # K's walls, 0.2 m
    box(216, 412, 130, 234, 3)           # room K
    box(212, 216, 205, 225, 3)           # K's doorway in its west wall (1 m)
    box(416, 420, 90, 110, 2)            # R's doorway DR (1 m)
    box(420, 460, 20, 380, 1)            # corridor A, 2 m
    box(464, 560, 60, 140, 5)            # room O
    box(460, 464, 90, 110, 5)            # O's doorway
    box(120, 260, 304, 380, 4)           # room T
    box(170, 190, 300, 304, 4)           # T's doorway DT (1 m)
    pts = {"rO": (512.0, 100.0), "dO": (440.0, 100.0), "D": D_R, "rR": (140.0, 60.0),
           "dK": D_K, "rK": (314.0, 182.0), "W": (195.0, 262.0), "dT": D_T,
           "rT": (190.0, 342.0)}
    kinds = {"rO": "room", "dO": "door", "D": "door", "rR": "room", "dK": "door",
             "rK": "room", "W": "waypoint", "dT": "door", "rT": "room"}
    space = {"rO": "S5", "dO": "S1", "D": "S1", "rR": "S2", "dK": "S2", "rK": "S3",
             "W": "S2", "dT": "S2", "rT": "S4"}
    names = {"rO": "O", "rR": "R", "rK": "K", "rT": "T"}
    scale = Scale(MPP, SHAPE[0])
    nodes = {n: Node(n, kinds[n], p, scale.to_m(p), 0.75, names.get(n), space[n])
             for n, p in pts.items()}

    def edge(u, v, kind):
        a, b = pts[u], pts[v]
        k = max(1, round(math.dist(a, b)))
        poly = tuple((a[0] + (b[0] - a[0]) * i / k, a[1] + (b[1] - a[1]) * i / k)
                     for i in range(k + 1))
        return Edge(f"{u}-{v}", u, v, math.dist(a, b) * MPP, 0.5, poly, kind,
                    "C1" if kind == "corridor" else None)

    chain = [("rO", "dO", "doorway"), ("dO", "D", "corridor"), ("D", "rR", "doorway"),
             ("rR", "dK", "doorway"), ("dK", "rK", "doorway"), ("dK", "W", "doorway"),
             ("W", "dT", "doorway"), ("dT", "rT", "doorway")]
    edges = {e.id: e for e in (edge(u, v, k) for u, v, k in chain)}
    doors = {
        "DO": Door("DO", O_DOOR, scale.to_m(O_DOOR), 1.0, ("S1", "S5"), node="dO", name="O"),
        "DR": Door("DR", D_R, scale.to_m(D_R), 1.0, ("S1", "S2"), node="D"),
        "DK": Door("DK", D_K, scale.to_m(D_K), 1.0, ("S2", "S3"), node="dK", name="K"),
        "DT": Door("DT", D_T, scale.to_m(D_T), 1.0, ("S2", "S4"), node="dT", name="T"),
    }
    spaces = {}
    for sid, kind, name, k, node in (("S1", "corridor", "corridor A", 1, None),
                                     ("S2", "room", "R", 2, "rR"), ("S3", "room", "K", 3, "rK"),
                                     ("S4", "room", "T", 4, "rT"), ("S5", "room", "O", 5, "rO")):
        rows, cols = np.nonzero(lab == k)
        at = pts[node] if node else (float(cols.mean()), float(rows.mean()))
        spaces[sid] = Space(sid, kind, name, k, at, float(len(rows)) * MPP ** 2, node=node)
    return PlanModel("room round an inner room", "<test>", SHAPE, scale, 0.25, nodes, edges,
                     doors, spaces, labels=lab)


def _walk_turns(wp):
    """The walked path's corners (``(vertex index, degrees)``) of at least the turning
    threshold, pixels ``(col, row)``."""
    out = []
    for j in range(1, len(wp) - 1):
        a = _turn(np.subtract(wp[j], wp[j - 1]), np.subtract(wp[j + 1], wp[j]))
        if abs(a) >= RULES.turning_threshold_deg:
            out.append((j, a))
    return out


def test_geometry_is_the_case():
    """As built: the walker in through DR heads west, K's walls block the way south until
    its north-west corner, DT lies west of K's west wall and south of the way in (a left
    turn of more than 45 degrees there), and DK's node is on R's side of K's doorway."""
    m = _plan()
    lab = m.labels
    # south of the way in, between DR and K's west wall, K's walls (no free pixel)
    assert not (lab[126:238, 212:416] == 2).any()
    truth = _turn((-1.0, 0.0), np.subtract(D_T, K_NW))
    assert truth < -45.0 and _word(truth) == "normal left"
    assert D_T[0] < K_NW[0] and D_K[0] <= 216.0


@pytest.fixture(scope="module")
def answer():
    m = _plan()
    (ans,) = infer_routes(m, [("rO", "rT")], RULES)
    return m, ans


def _corner(wp):
    """The walked path's vertex turning most (index) and the turn (degrees) of the corner
    it is on: its own and that of the vertices within half a metre of it (the taut path
    rounds a corner it hugs over vertices a few pixels apart, kbs.walked._Puller.tighten)."""
    turns = [(j, _turn(np.subtract(wp[j], wp[j - 1]), np.subtract(wp[j + 1], wp[j])))
             for j in range(1, len(wp) - 1)]
    j, _ = max(turns, key=lambda c: abs(c[1]))
    near = [a for k, a in turns if np.hypot(*np.subtract(wp[k], wp[j])) * MPP <= 0.5]
    return j, float(sum(near))


def test_the_route_passes_the_inner_rooms_door(answer):
    m, ans = answer
    assert list(ans.nodes) == ["rO", "dO", "D", "rR", "dK", "W", "dT", "rT"]
    # the walk turns left round K's north-west corner by more than 45 degrees: its corner
    # in R, west of K and north of K's doorway (the taut path cuts across the centre line's
    # leg to DK's node; 0.05 m/px)
    wp = np.asarray(ans.waypoints_px, float)
    j, a = _corner(wp)
    assert a < -45.0 and 100 < wp[j][0] < K_NW[0] and 40 < wp[j][1] < D_K[1], (wp, a)


def test_the_walk_round_the_inner_room_is_told_as_a_left_turn(answer):
    """Truth: through DR heading west, a left turn at K's north-west corner ("normal
    left"), then DT ahead. Before: "Turn light left through the door and go 21 m, the
    target is the 1st door on your right": the turn round K dropped (the walked path, asked
    at DK's node 4 m past the corner, runs straight south there), a turn at DR that the
    walker does not make (the centre line's, toward DK's node)."""
    m, ans = answer
    what = " | ".join(f"{s.text} [{s.distance_m}]" for s in ans.steps)
    turns = [s for s in ans.steps if s.kind == "turn"]
    # leaving O is the leave turn; inside R one left turn, told at R (not through a door)
    inside = [s for s in turns if s.door is None]
    assert len(inside) == 1, what
    assert inside[0].direction == _word(_turn((-1.0, 0.0), np.subtract(D_T, K_NW))) \
        == "normal left", what
    assert ans.turns == len(turns), what
    # through DR straight on (O's door, DR and the way west along K all on one row)
    at_dr = [s for s in ans.steps if s.door == "DR"]
    assert len(at_dr) == 1 and at_dr[0].kind == "continue", what
    assert at_dr[0].text.startswith("Go through the door"), what
    # the turn is told where the walk turns: the steps before it reach the walked corner
    # (within a metre: the text's rounding)
    wp = np.asarray(ans.waypoints_px, float)
    cum = np.r_[0.0, np.cumsum(np.hypot(*np.diff(wp, axis=0).T))] * MPP
    j, _ = _corner(wp)
    k = ans.steps.index(inside[0])
    start = sum(s.distance_m for s in ans.steps[:k])
    assert abs(start - cum[j]) <= 1.0, f"{what}: told at {start:.2f}, corner at {cum[j]:.2f}"
    assert ans.target_door is not None and ans.target_door.side == "ahead", what
