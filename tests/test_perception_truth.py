"""Perception against the generator's exact ground truth (docs/ground-truth.md).

Every layout, both drawing styles, straight and rotated-with-scan-noise variants: doors on
the corridor centre line within 0.3 m with the right side and pair of spaces, junctions and
turnings within 0.5 m and no extra turning, corridor lengths within 2 %, no edge through a
wall, and the narrow corridor kept or dropped by robot size.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest

from perception.pipeline import perceive_array
from perception.synth import LAYOUTS, generate

VARIANTS = {"plain": {}, "rotated-noisy": {"rotation_deg": 17.0, "noise": 0.5},
            # finer than the 0.05 m work grid: analysed block-reduced, mapped back
            "fine": {"m_per_px": 0.02, "rotation_deg": 8.0},
            # so fine that the stroke test itself runs on an area-averaged grid
            "very-fine": {"m_per_px": 0.008, "rotation_deg": 8.0}}
CASES = [(lay, sty, var) for lay in LAYOUTS for sty in ("blueprint", "occupancy")
         for var in ("plain", "rotated-noisy")]
CASES += [(lay, sty, "fine") for lay in ("T", "loop") for sty in ("blueprint", "occupancy")]
CASES += [("T", "blueprint", "very-fine")]


def _opts(layout: str, variant: str) -> dict:
    o = dict(VARIANTS[variant])
    if layout == "floor":
        o["n_rooms"] = 6
    return o


@lru_cache(maxsize=None)
def case(layout: str, style: str, variant: str, robot_radius_m: float = 0.25, annotate_doors: bool = True):
    p = generate(layout=layout, style=style, seed=0, **_opts(layout, variant))
    ann = dict(p.annotations)
    if not annotate_doors:
        ann.pop("doors", None)
    m = perceive_array(p.image, p.truth["m_per_px"], ann, robot_radius_m=robot_radius_m)
    return p, m


@lru_cache(maxsize=None)
def walls(layout: str, variant: str) -> np.ndarray:
    """Wall pixels drawn by the generator itself (occupancy style, no noise: 0 = wall)."""
    o = _opts(layout, variant)
    o.pop("noise", None)
    q = generate(layout=layout, style="occupancy", seed=0, **o)
    return q.image == 0


def _cum(p):
    return np.r_[0.0, np.cumsum(np.hypot(*np.diff(p, axis=0).T))]


def _dist_to_polyline(q: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance of every point of q (k, 2) to polyline pts (m, 2)."""
    a, d = pts[:-1], np.diff(pts, axis=0)
    L2 = np.maximum((d ** 2).sum(1), 1e-12)
    t = np.clip(((q[:, None, :] - a[None]) * d[None]).sum(-1) / L2[None], 0, 1)
    foot = a[None] + t[..., None] * d[None]
    return np.hypot(*(q[:, None, :] - foot).transpose(2, 0, 1)).min(axis=1)


def _samples(pts: np.ndarray, step: float = 0.5):
    cum = _cum(pts)
    s = np.r_[np.arange(0, cum[-1], step), cum[-1]]
    return np.stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])], 1)


def _heading_at(m, node_id: str) -> np.ndarray:
    """Walking direction at a door node along its corridor edge (u -> v): from the piece
    arriving at it, or the piece leaving it when the arriving one has no length (a door
    at a corner)."""
    for e in m.edges.values():
        if e.kind == "corridor" and e.v == node_id and e.length_m > 0.05:
            p = np.asarray(e.polyline_px)
            return p[-1] - p[max(0, len(p) - 4)]
    for e in m.edges.values():
        if e.kind == "corridor" and e.u == node_id and e.length_m > 0.05:
            p = np.asarray(e.polyline_px)
            return p[min(len(p) - 1, 3)] - p[0]
    raise AssertionError(f"door node {node_id} is on no corridor edge")


def _space_truth_map(p, m) -> dict[str, set[str]]:
    """My space id -> the truth spaces it covers (rooms by name, corridors by the labels
    along their centre lines; one corridor space of mine may hold several truth corridors)."""
    out: dict[str, set[str]] = {}
    by_name = {r["name"]: r["id"] for r in p.truth["rooms"]}
    for s in m.spaces.values():
        if s.kind == "room" and s.name in by_name:
            out[s.id] = {by_name[s.name]}
    lab = m.labels
    for c in p.truth["corridors"]:
        pts = _samples(np.asarray(c["centerline_px"], float), 2.0)
        v = lab[np.rint(pts[:, 1]).astype(int), np.rint(pts[:, 0]).astype(int)]
        v = v[v > 0]
        if v.size:
            out.setdefault(f"S{np.bincount(v).argmax()}", set()).add(c["id"])
    return out


@pytest.mark.parametrize("layout,style,variant", CASES)
def test_doors_on_centre_line_with_side_and_spaces(layout, style, variant):
    p, m = case(layout, style, variant)
    _check_doors(p, m)


# detection (no door annotations): both drawing styles (blueprints with door swings),
# straight and rotated with scan noise; doorways snapped to their wall gap
DETECT = [(lay, sty, var) for lay in LAYOUTS for sty in ("blueprint", "occupancy")
          for var in ("plain", "rotated-noisy")]


@pytest.mark.parametrize("layout,style,variant", DETECT)
def test_detected_doors_on_centre_line(layout, style, variant):
    # no door annotations: doorways detected (perception.rooms), then placed on the graph
    p, m = case(layout, style, variant, 0.25, False)
    _check_doors(p, m)


def _check_doors(p, m):
    s = p.truth["m_per_px"]
    smap = _space_truth_map(p, m)
    cors = {c["id"]: np.asarray(c["centerline_px"], float) for c in p.truth["corridors"]}
    for td in p.truth["doors"]:
        mine = [d for d in m.doors.values() if d.node and
                math.dist(m.nodes[d.node].px, td["projection_px"]) * s <= 0.3]
        assert mine, f"{td['id']}: no door node within 0.3 m of {td['projection_px']}"
        d = min(mine, key=lambda d: math.dist(d.centre_px, td["centre_px"]))
        got = [smap.get(x, set()) for x in d.spaces]
        a, b = td["spaces"]
        assert (a in got[0] and b in got[1]) or (a in got[1] and b in got[0]), (td["id"], d.spaces, got, td["spaces"])
        # side: mine is for walking my edge u -> v; truth's for walking its corridor forwards
        cl = cors[td["corridor"]]
        proj = np.asarray([td["projection_px"]], float)
        k = int(np.argmin([_dist_to_polyline(proj, cl[i:i + 2])[0] for i in range(len(cl) - 1)]))
        tdir = cl[k + 1] - cl[k]
        same = float(np.dot(_heading_at(m, d.node), tdir)) > 0
        want = td["side"] if same else {"left": "right", "right": "left"}[td["side"]]
        assert d.side == want, (td["id"], d.side, td["side"], same)


@pytest.mark.parametrize("layout,style,variant", CASES)
def test_junctions_and_turnings(layout, style, variant):
    p, m = case(layout, style, variant)
    s = p.truth["m_per_px"]
    for tj in p.truth["junctions"]:
        dist = [math.dist(m.nodes[j].px, tj["px"]) * s for j in m.junctions]
        assert dist and min(dist) <= 0.5, (tj, sorted(dist)[:3])
    assert len(m.junctions) == len(p.truth["junctions"]), [m.nodes[j].px for j in m.junctions]
    for tt in p.truth["turnings"]:
        near = [t for t in m.turnings.values() if math.dist(m.nodes[t.node].px, tt["px"]) * s <= 0.5]
        assert near, (tt, [(m.nodes[t.node].px, t.angle_deg) for t in m.turnings.values()])
        # the sign depends on the walking direction (checked in test_perception_topology)
        assert abs(abs(near[0].angle_deg) - abs(tt["angle_deg"])) <= 15, (tt, near[0])
    # no extra turning (a straight corridor has none, at any angle, with noise)
    assert len(m.turnings) == len(p.truth["turnings"]), \
        [(m.nodes[t.node].px, t.angle_deg) for t in m.turnings.values()]


@pytest.mark.parametrize("layout,style,variant", CASES)
def test_corridor_lengths_within_2_percent(layout, style, variant):
    p, m = case(layout, style, variant)
    s = p.truth["m_per_px"]
    cors = p.truth["corridors"]
    lines = [np.asarray(c["centerline_px"], float) for c in cors]
    got = np.zeros(len(cors))
    for e in m.edges.values():
        if e.kind != "corridor":
            continue
        q = _samples(np.asarray(e.polyline_px, float), 1.0)
        mid = 0.5 * (q[1:] + q[:-1])
        seg = np.hypot(*np.diff(q, axis=0).T)
        d = np.stack([_dist_to_polyline(mid, L) for L in lines])
        owner = d.argmin(axis=0)
        near = d.min(axis=0) * s <= np.asarray([c["width_m"] for c in cors])[owner] / 2
        np.add.at(got, owner[near], seg[near] * s)
    for c, g in zip(cors, got):
        assert abs(g - c["length_m"]) <= 0.02 * c["length_m"], (c["id"], g, c["length_m"])
    for c in m.corridors.values():
        assert abs(c.length_m - sum(m.edges[e].length_m for e in c.edges)) < 1e-6


@pytest.mark.parametrize("layout,style,variant", CASES)
def test_no_edge_crosses_a_wall(layout, style, variant):
    p, m = case(layout, style, variant)
    wall = walls(layout, variant)
    h, w = wall.shape
    for e in m.edges.values():
        q = _samples(np.asarray(e.polyline_px, float), 0.5)
        r = np.clip(np.rint(q[:, 1]).astype(int), 0, h - 1)
        c = np.clip(np.rint(q[:, 0]).astype(int), 0, w - 1)
        hits = wall[r, c]
        assert not hits.any(), (e.id, e.kind, q[hits][:3])
        if e.kind == "corridor":
            assert e.min_clearance_m >= m.robot_radius_m - 1e-9, (e.id, e.min_clearance_m)


@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_narrow_corridor_depends_on_robot_size(style):
    # widths layout: C4 is 0.8 m wide; a 0.3 m robot fits it, a 0.45 m one does not
    for r, expect in ((0.3, True), (0.45, False)):
        p, m = case("widths", style, "plain", robot_radius_m=r)
        c4 = next(c for c in p.truth["corridors"] if c["width_m"] == 0.8)
        line = np.asarray(c4["centerline_px"], float)
        s = p.truth["m_per_px"]
        along = 0.0
        for e in m.edges.values():
            if e.kind != "corridor":
                continue
            q = _samples(np.asarray(e.polyline_px, float), 1.0)
            mid = 0.5 * (q[1:] + q[:-1])
            near = _dist_to_polyline(mid, line) * s <= 0.2
            along += float(np.hypot(*np.diff(q, axis=0).T)[near].sum()) * s
        if expect:
            assert along >= 0.9 * c4["length_m"], along
        else:
            assert along < 1.0, along
            assert all(e.min_clearance_m >= r for e in m.edges.values() if e.kind == "corridor")
