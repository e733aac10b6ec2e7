"""A small floor plan drawn by hand, with its cognitive map and one route answer.

Used by tests/test_render.py and tests/test_export.py to check drawing and export against
known geometry independently of perception. Layout (pixels, col right, row down, 0.05 m/px):

    rooms A (cols 30-90) and B (110-170) above a corridor at rows 90-110 (cols 10-290);
    room C (30-90) below it; a corridor down from the junction at col 210 to row 170,
    where it turns right to col 290; room D (230-290, rows 115-160) above that arm.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from kbs.answer import Candidate, RouteAnswer, Step, TargetDoor
from cognitive_map import Door, Edge, Entrance, Node, PlanModel, Scale, Space

M_PER_PX = 0.05
SHAPE = (200, 300)


def _rect(a, c0, r0, c1, r1, v):
    a[r0:r1 + 1, c0:c1 + 1] = v


def build() -> tuple[np.ndarray, PlanModel, RouteAnswer]:
    img = np.zeros(SHAPE, np.uint8)
    labels = np.zeros(SHAPE, np.int32)
    spaces = {
        "corridor-1": ("corridor", "main corridor", 1, (10, 90, 290, 110)),
        "corridor-2": ("corridor", "east corridor", 2, (200, 111, 220, 180)),
        "corridor-3": ("corridor", "south corridor", 3, (221, 165, 290, 180)),
        "room-a": ("room", "A101", 4, (30, 30, 90, 85)),
        "room-b": ("room", "B102", 5, (110, 30, 170, 85)),
        "room-c": ("room", "C103", 6, (30, 115, 90, 175)),
        "room-d": ("room", "D104", 7, (230, 115, 290, 160)),
    }
    for _, (_, _, lab, (c0, r0, c1, r1)) in spaces.items():
        _rect(img, c0, r0, c1, r1, 255)
        _rect(labels, c0, r0, c1, r1, lab)
    # doorways through the walls (part of the room's space)
    doorways = {"door-a": (55, 86, 65, 89, 4), "door-b": (135, 86, 145, 89, 5),
                "door-c": (70, 111, 80, 114, 6), "door-d": (255, 161, 265, 164, 7)}
    for _, (c0, r0, c1, r1, lab) in doorways.items():
        _rect(img, c0, r0, c1, r1, 255)
        _rect(labels, c0, r0, c1, r1, lab)
    scale = Scale(M_PER_PX, SHAPE[0], (1.0, 2.0))
    dist = cv2.distanceTransform((img > 0).astype(np.uint8), cv2.DIST_L2, 5)

    def node(nid, kind, p, name=None, space=None):
        c, r = p
        return Node(nid, kind, (float(c), float(r)), scale.to_m((c, r)),
                    float(dist[int(r), int(c)]) * M_PER_PX, name, space)

    nodes = {n.id: n for n in [
        node("E", "entrance", (15, 100), "Entrance", "corridor-1"),
        node("nA", "door", (60, 100), "A101 door", "corridor-1"),
        node("nC", "door", (75, 100), "C103 door", "corridor-1"),
        node("nB", "door", (140, 100), "B102 door", "corridor-1"),
        node("J", "junction", (210, 100), None, "corridor-1"),
        node("X", "dead_end", (285, 100), None, "corridor-1"),
        node("T", "turning", (210, 172), None, "corridor-2"),
        node("nD", "door", (260, 172), "D104 door", "corridor-3"),
        node("W", "dead_end", (285, 172), None, "corridor-3"),
        node("rA", "room", (60, 57), "A101", "room-a"),
        node("rB", "room", (140, 57), "B102", "room-b"),
        node("rC", "room", (60, 145), "C103", "room-c"),
        node("rD", "room", (260, 137), "D104", "room-d"),
    ]}

    def edge(eid, u, v, kind="corridor", corridor=None, via=()):
        pts = [nodes[u].px, *via, nodes[v].px]
        # sample the straight pieces at every pixel, as a centre line walk would
        poly = [pts[0]]
        for a, b in zip(pts, pts[1:]):
            n = max(1, int(round(math.dist(a, b))))
            poly += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                     for k in range(1, n + 1)]
        length = sum(math.dist(a, b) for a, b in zip(poly, poly[1:])) * M_PER_PX
        clear = min(float(dist[int(round(r)), int(round(c))]) for c, r in poly) * M_PER_PX
        return Edge(eid, u, v, length, clear, tuple(poly), kind, corridor)

    edges = {e.id: e for e in [
        edge("e1", "E", "nA", corridor="c1"), edge("e2", "nA", "nC", corridor="c1"),
        edge("e3", "nC", "nB", corridor="c1"), edge("e4", "nB", "J", corridor="c1"),
        edge("e5", "J", "X", corridor="c1"), edge("e6", "J", "T", corridor="c2"),
        edge("e7", "T", "nD", corridor="c3"), edge("e8", "nD", "W", corridor="c3"),
        edge("d1", "nA", "rA", "doorway"), edge("d2", "nB", "rB", "doorway"),
        edge("d3", "nC", "rC", "doorway"), edge("d4", "nD", "rD", "doorway"),
    ]}
    doors = {
        "door-a": Door("door-a", (60, 87.5), scale.to_m((60, 87.5)), 0.5,
                       ("corridor-1", "room-a"), "nA", "e1", 2.25, "left", "A101 door"),
        "door-b": Door("door-b", (140, 87.5), scale.to_m((140, 87.5)), 0.5,
                       ("corridor-1", "room-b"), "nB", "e3", 3.25, "left", "B102 door"),
        "door-c": Door("door-c", (75, 112.5), scale.to_m((75, 112.5)), 0.5,
                       ("corridor-1", "room-c"), "nC", "e2", 0.75, "right", "C103 door"),
        "door-d": Door("door-d", (260, 162.5), scale.to_m((260, 162.5)), 0.5,
                       ("corridor-3", "room-d"), "nD", "e7", 2.5, "left", "D104 door"),
    }
    space_objs = {}
    for sid, (kind, name, lab, _) in spaces.items():
        ys, xs = np.nonzero(labels == lab)
        space_objs[sid] = Space(sid, kind, name, lab, (float(xs.mean()), float(ys.mean())),
                                float(len(xs)) * M_PER_PX ** 2,
                                node={"room-a": "rA", "room-b": "rB", "room-c": "rC",
                                      "room-d": "rD"}.get(sid))
    model = PlanModel("handplan", "handplan.png", SHAPE, scale, 0.2, nodes, edges, doors,
                      space_objs, entrances={"ent-1": Entrance("ent-1", "Entrance", (15, 100),
                                                               "E")},
                      labels=labels)

    route = ("E", "nA", "nC", "nB", "J", "T", "nD", "rD")
    wp: list = []
    by = {(e.u, e.v): e for e in edges.values()}
    for a, b in zip(route, route[1:]):
        e = by.get((a, b))
        seg = list(e.polyline_px) if e else list(reversed(by[(b, a)].polyline_px))
        wp += seg if not wp else seg[1:]
    length = sum(math.dist(a, b) for a, b in zip(wp, wp[1:])) * M_PER_PX
    steps = (
        Step("Start at Entrance, go 9.8 m along the main corridor.", "start", 0.0, 9.75, "E"),
        Step("Turn normal right, go 3.6 m.", "normal right", 90.0, 3.6, "J"),
        Step("Turn normal left; the target is the 1st door on your left.", "normal left",
             -90.0, 2.5, "T"),
        Step("Arrive at D104.", "arrive", 0.0, 1.25, "rD"),
    )
    answer = RouteAnswer(
        plan="handplan", origin="Entrance", target="D104", nodes=route,
        waypoints_px=tuple(wp), waypoints_m=tuple(scale.to_m(p) for p in wp),
        length_m=length, turns=2, steps=steps,
        target_door=TargetDoor("left", 1, "door-d", 1),
        candidates=(
            Candidate(route, length, 2, True, True, "fewest turnings"),
            Candidate(("E", "nA", "nC", "nB", "J", "X"), 13.5, 0, False, False,
                      "does not reach the target (test alternative)"),
        ),
        rules_hash="test",
    )
    return img, model, answer
