"""The walked path is taut (issue 11, audit 4 item 9: office_a room S -> U bent in open floor,
4.6 m from the wall end it cut, "go 14 m" where the taut walk is 11; docs/angles.md, "The
walked path bends at the corners it cuts").

The greedy pull (kbs/walked.py) keeps centre-line samples only, so a bend stood where a
sample was, not at the corner that binds the walk: in a concourse the centre line runs
midway between a seating block and the wall, and a walk from a room across to one a few
doors on bent in open floor, metres off the seating's corner or the far door's jamb it
turned round (9 % and 24 % longer than the shortest walk). The truth: the shortest walk in
the same free space that keeps the same clearance, measured on the pixel grid with 48
directions of step (moves to every pixel up to 4 away in a primitive direction: at most
0.75 % longer than the straight-line optimum, the largest gap between two directions being
14 degrees).

A generated concourse (perception.synth.halls.seated_concourse, seed 3, 10 m wide, blocks
of seating from 4 m in), perceived as the pipeline does, answered by the rule engine.
"""

from __future__ import annotations

from math import gcd

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt
from scipy.sparse import coo_array
from scipy.sparse.csgraph import dijkstra

from kbs.engine import infer_routes
from kbs.route_walk import walk_clearance
from kbs.rulebase import load_rules
from kbs.walked import walkable
from perception.pipeline import perceive_array
from perception.synth.halls import seated_concourse

RULES = load_rules()
# moves to the pixels up to this far on each axis in a primitive direction (48 of them)
REACH_PX = 4


def _grid(ok: np.ndarray):
    """The graph of the pixels where ``ok`` (rows x cols), a move to every pixel up to
    :data:`REACH_PX` away in a primitive direction whose line (looked at every quarter of
    the longer axis' pixel) stays on ``ok`` pixels; weights in pixels."""
    h, w = ok.shape
    idx = -np.ones(ok.shape, np.int64)
    idx[ok] = np.arange(int(ok.sum()))
    rr, cc = np.nonzero(ok)
    src, dst, wt = [], [], []
    for dx in range(-REACH_PX, REACH_PX + 1):
        for dy in range(0, REACH_PX + 1):
            if (dy == 0 and dx <= 0) or gcd(abs(dx), dy) != 1:
                continue
            r2, c2 = rr + dy, cc + dx
            m = (r2 < h) & (c2 >= 0) & (c2 < w)
            n = max(abs(dx), dy)
            for t in np.linspace(0.0, 1.0, 4 * n + 1)[1:]:
                ri = np.rint(rr[m] + dy * t).astype(int)
                ci = np.rint(cc[m] + dx * t).astype(int)
                m[m] = ok[ri, ci]
            src.append(idx[rr[m], cc[m]])
            dst.append(idx[r2[m], c2[m]])
            wt.append(np.full(int(m.sum()), float(np.hypot(dx, dy))))
    s, d, c = (np.concatenate(x) for x in (src, dst, wt))
    n = int(ok.sum())
    return coo_array((np.r_[c, c], (np.r_[s, d], np.r_[d, s])), shape=(n, n)).tocsr(), idx


@pytest.fixture(scope="module")
def concourse():
    img, plan = seated_concourse(3, 5, open_m=4.0)
    m = perceive_array(img, plan.truth["m_per_px"], plan.annotations, name="concourse")
    rooms = sorted((s for s in m.spaces.values() if s.kind == "room"),
                   key=lambda s: m.nodes[s.node].px[0])
    # every room to the rooms two to four doors on, either wall: round jambs and seating
    pairs = [(a.node, b.node) for i, a in enumerate(rooms) for b in rooms[i + 4:i + 9:2]]
    answers = infer_routes(m, pairs, RULES)
    r_px = walk_clearance(m, RULES, RULES.default_profile) / m.scale.m_per_px
    free = np.asarray(walkable(m)) > 0
    dist = distance_transform_edt(np.pad(free, 1))[1:-1, 1:-1]
    return m, answers, dist, r_px


def test_the_walked_length_is_the_shortest_walk_keeping_the_clearance(concourse):
    m, answers, dist, r_px = concourse
    # the walked path's chords keep r - 0.5 px (kbs.walked._Puller.needs): so does the truth
    graph, idx = _grid(dist >= r_px - 0.5)
    assert len(answers) >= 8
    over = []
    for a in answers:
        p, q = (np.rint(np.asarray(a.waypoints_px[k])).astype(int) for k in (0, -1))
        best = dijkstra(graph, indices=int(idx[p[1], p[0]]), min_only=True)[int(idx[q[1], q[0]])]
        assert np.isfinite(best)
        best_m = best * m.scale.m_per_px
        # within 3 %: the grid's 0.75 %, the pixel or two a bend stands off its corner, and
        # the bends at the two doorways the greedy pull put within a stride of the taut line
        # (kbs.walked.MAX_MOVE_M: they stay, the door's turns are read off them), up to
        # 2.6 % of a 10-16 m walk; the bend off the seating or a jamb in open floor cost 9-24 %
        if a.length_m > best_m * 1.03:
            over.append((a.nodes[0], a.nodes[-1], round(a.length_m, 2), round(best_m, 2)))
    assert over == []


def _nearest_wall_px(dist: np.ndarray, px) -> float:
    """The least distance (pixels) from a wall along the polyline ``px`` (its pixels every
    half pixel)."""
    px = np.asarray(px, dtype=float)
    lo = np.inf
    for p, q in zip(px[:-1], px[1:]):
        t = np.linspace(0.0, 1.0, max(2, int(np.hypot(*(q - p)) * 2) + 1))[:, None]
        s = np.rint(p + (q - p) * t).astype(int)
        lo = min(lo, float(dist[s[:, 1], s[:, 0]].min()))
    return lo


def test_the_walked_path_keeps_its_clearance(concourse):
    """Never nearer a wall, a jamb or the seating than the clearance, or than the route's
    centre line comes (kbs/walked.py: a doorway narrower than twice the clearance stays
    passable; a chord from a sample keeps only that sample's clearance)."""
    m, answers, dist, r_px = concourse
    for a in answers:
        line = []
        for u, v in zip(a.nodes[:-1], a.nodes[1:]):
            e = next(e for e in m.edges.values() if {e.u, e.v} == {u, v})
            line += list(e.polyline_px) or [m.nodes[u].px, m.nodes[v].px]
        own = _nearest_wall_px(dist, line)
        # (the pixel nearest a point: up to half a pixel's diagonal nearer the wall)
        assert _nearest_wall_px(dist, a.waypoints_px) >= min(r_px, own) - 0.5 - 0.71, \
            (a.nodes[0], a.nodes[-1])
