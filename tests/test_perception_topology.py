"""Medial axis and graph on small hand-drawn arrays: topology kept, one pixel thin, turn
signs and door sides as a walker sees them, doors on the corridor chain."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from perception.medial_axis import _derive_luts, _luts, skeleton_graph, thin
from cognitive_map import turn_angle_deg
from perception.pipeline import perceive_array
from perception.region import clearance
from perception.topology import simplify


def test_lookup_tables_match_their_derivation():
    simple, eff, _ = _luts()
    s2, e2 = _derive_luts()
    assert (simple == s2).all() and (eff == e2).all()


def _euler(mask: np.ndarray) -> tuple[int, int]:
    """(8-connected foreground components, 4-connected holes)."""
    n_fg = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)[0] - 1
    bg = np.pad(~mask, 1, constant_values=True)
    n_bg = cv2.connectedComponents(bg.astype(np.uint8), connectivity=4)[0] - 1
    return n_fg, n_bg - 1


@pytest.mark.parametrize("seed", range(6))
def test_thinning_keeps_topology_and_is_thin(seed):
    rng = np.random.default_rng(seed)
    m = np.zeros((120, 160), bool)
    for _ in range(8):  # overlapping rectangles and discs, some holes
        r, c = rng.integers(10, 110), rng.integers(10, 150)
        if rng.random() < 0.5:
            m[max(0, r - rng.integers(3, 20)):r + rng.integers(3, 20), max(0, c - rng.integers(3, 30)):c + rng.integers(3, 30)] = True
        else:
            cv2.circle(m.view(np.uint8), (int(c), int(r)), int(rng.integers(4, 18)), 1, -1)
    for _ in range(4):
        r, c = rng.integers(10, 110), rng.integers(10, 150)
        m[r:r + 3, c:c + 3] = False
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = False
    sk = thin(m, clearance(m))
    assert (sk <= m).all()
    assert _euler(sk) == _euler(m)
    # one pixel thin: no 2x2 block of skeleton
    blocks = sk[:-1, :-1] & sk[1:, :-1] & sk[:-1, 1:] & sk[1:, 1:]
    assert not blocks.any()


def test_skeleton_graph_of_a_plus():
    m = np.zeros((101, 101), bool)
    m[45:56, 5:96] = True
    m[5:96, 45:56] = True
    sk = thin(m, clearance(m))
    g = skeleton_graph(sk)
    assert sorted(g.node_degree.tolist()) == [1, 1, 1, 1, 4]
    j = int(np.argmax(g.node_degree))
    assert math.dist(g.node_px[j], (50, 50)) <= 1.5
    assert len(g.branches) == 4
    for b in range(4):  # ordered: consecutive pixels are neighbours
        pl = g.polyline(b)
        assert np.abs(np.diff(pl[1:-1], axis=0)).max() <= 1


def test_ring_without_nodes_gets_one():
    m = np.zeros((80, 80), bool)
    cv2.circle(m.view(np.uint8), (40, 40), 30, 1, 6)
    sk = thin(m, clearance(m))
    g = skeleton_graph(sk)
    assert len(g.branches) == 1 and g.branches[0][0] == g.branches[0][1]


def test_douglas_peucker_tolerance():
    t = np.linspace(0, 100, 201)
    zig = np.stack([t, 0.8 * (np.arange(201) % 2)], 1)
    assert len(simplify(zig, 1.0)) == 2
    corner = np.vstack([np.stack([t, 0 * t], 1), np.stack([100 + 0 * t, t], 1)[1:]])
    assert len(simplify(corner, 1.0)) == 3


def _ell(door_above_east=True):
    """An L corridor (0.05 m/px): east along rows 40-70, then south along cols 250-280;
    a room above the east leg, its door at col 120."""
    img = np.zeros((300, 320), np.uint8)
    img[40:71, 20:281] = 254          # east leg
    img[40:281, 250:281] = 254        # south leg
    img[5:35, 90:160] = 254           # room above
    img[35:40, 110:130] = 254         # its door (1.0 m wide, through a 5 px wall)
    return img


def test_turn_sign_and_door_side_as_walked():
    img = _ell()
    ann = {"rooms": [{"name": "A", "label_px": [125, 20]}],
           "doors": [{"centre_px": [120, 37], "width_m": 1.0, "name": "dA"}]}
    m = perceive_array(img, 0.05, ann, style="occupancy", robot_radius_m=0.2)
    assert len(m.turnings) == 1
    t = next(iter(m.turnings.values()))
    assert math.dist(m.nodes[t.node].px, (265, 55)) * 0.05 <= 0.5
    a, z = (m.nodes[x].px for x in t.between)
    # the recorded angle is the walk between[0] -> node -> between[1]
    assert t.angle_deg == pytest.approx(turn_angle_deg(a, m.nodes[t.node].px, z), abs=12)
    walking_east_then_south = a[0] < z[0] or a[1] < z[1]
    assert (t.angle_deg > 0) == walking_east_then_south  # east -> south is a right turn
    d = m.doors["D1"]
    assert d.name == "dA" and d.node is not None
    e = m.edges[d.edge]
    pu, pv = m.nodes[e.u].px, m.nodes[e.v].px
    east = pv[0] > pu[0] if abs(pv[0] - pu[0]) > abs(pv[1] - pu[1]) else None
    # the door is above the east leg: on the left walking east, on the right walking west
    if east is not None:
        assert d.side == ("left" if east else "right")
    # the route to the room: corridor -> door node -> room node
    room = next(s for s in m.spaces.values() if s.name == "A")
    doorway = [x for x in m.edges.values() if x.kind == "doorway"]
    assert len(doorway) == 1 and {doorway[0].u, doorway[0].v} == {d.node, room.node}
    corridor_at_door = [x for x in m.edges.values() if x.kind == "corridor" and d.node in (x.u, x.v)]
    assert len(corridor_at_door) == 2


def test_every_door_is_on_the_corridor_chain():
    from perception.synth import generate
    p = generate(layout="office", style="blueprint", seed=3)
    m = perceive_array(p.image, 0.05, p.annotations)
    for d in m.doors.values():
        if "corridor" in {m.spaces[s].kind for s in d.spaces}:
            deg = sum(1 for e in m.edges.values() if e.kind == "corridor" and d.node in (e.u, e.v))
            assert deg == 2, d
    # each corridor run is a chain of edges sharing nodes
    for c in m.corridors.values():
        ends = [n for e in c.edges for n in (m.edges[e].u, m.edges[e].v)]
        odd = [n for n in set(ends) if ends.count(n) % 2]
        assert len(odd) in (0, 2), (c.id, odd)
    # entrance on the graph
    ent = next(iter(m.entrances.values()))
    assert ent.node in m.nodes and m.nodes[ent.node].kind == "entrance"


def test_doorway_edge_goes_round_a_corner_inside_the_room():
    # corridor along the bottom; an L-shaped room above whose label point cannot be seen
    # from its door: the doorway edge must bend inside the room, never cross a wall
    img = np.zeros((220, 300), np.uint8)
    img[170:200, 10:290] = 254                 # corridor, 1.5 m
    img[100:165, 20:80] = 254                  # room's vertical arm
    img[20:80, 20:260] = 254                   # room's horizontal arm (joined above)
    img[80:100, 20:80] = 254
    img[165:170, 40:60] = 254                  # door 1.0 m
    ann = {"rooms": [{"name": "L", "label_px": [230, 50]}],
           "doors": [{"centre_px": [50, 167], "width_m": 1.0}]}
    m = perceive_array(img, 0.05, ann, style="occupancy", robot_radius_m=0.2)
    dw = [e for e in m.edges.values() if e.kind == "doorway"]
    assert len(dw) == 1
    pts = np.asarray(dw[0].polyline_px)
    cum = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    s = np.arange(0, cum[-1], 0.5)
    q = np.stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])], 1)
    assert (img[np.rint(q[:, 1]).astype(int), np.rint(q[:, 0]).astype(int)] == 254).all()
    assert len(pts) > 3  # it bends
