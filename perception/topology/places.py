"""Start places on the graph: building entrances, lifts and named spots, on the centre
line, at a dead end, on a spur of their own, or in their room.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from perception.topology.builder import _Builder
from perception.topology.doorways import _doorway_path
from perception.topology.geometry import _cum, _cut, _project, _sample_many
from perception.topology.records import Point


#: A place farther than this from the corridor centre line keeps its own position, joined
#: by a spur: about an arm's length, less than any place worth telling apart.
PLACE_SPUR_M = 0.5


def place_entrances(b: _Builder, entrances: Sequence[tuple[str, str, Point]],
                    room_node: dict[int, str], corridor_labels: set[int], boxes) -> dict[str, str]:
    """Each start place (``(entrance id, name, px)``) on the graph: in a room, joined to its
    room node; at a corridor's dead end, that end; off the centre line by more than
    :data:`PLACE_SPUR_M`, a node of its own on a spur; else a node on the nearest centre
    line it can see. Returns entrance id -> node id."""
    ent_nodes: dict[str, str] = {}
    for ent_id, name, px in entrances:
        lab = _label_near(b.labels, px)
        if lab in room_node and lab not in corridor_labels:
            nid = _in_room(b, name, px, lab, room_node, boxes)
        else:
            best = _nearest_seen_edge(b, px, lab)
            if best is None:
                continue
            nid = _at_dead_end(b, best, name, px)
            if nid is None:
                nid = _on_centre_line(b, best, name, px, lab, boxes)
        if nid is not None:
            ent_nodes[ent_id] = nid
    return ent_nodes


def _in_room(b: _Builder, name: str, px: Point, lab: int, room_node: dict[int, str],
             boxes) -> str:
    """A place inside a room: its own node, joined to the room's node inside the room."""
    nid = b.node("entrance", px, name, b.space_ids.get(lab))
    pts = _doorway_path(px, px, b.nodes[room_node[lab]]["px"], b.free, b.labels, lab, b.clear,
                        0.0, boxes)
    if pts is not None:
        b.edge(nid, room_node[lab], pts, kind="room")
    return nid


def _nearest_seen_edge(b: _Builder, px: Point, lab: int):
    """``(distance, edge id, arc position, foot)`` of the nearest corridor centre line of the
    place's own space: never one behind a wall (a named spot in a hall must not snap to the
    corridor next door), and of those the nearest seen from the place in a straight free
    line (a spot behind a lift shaft joins the corridor it can walk to, not the one behind
    the shaft); None when the space has none."""
    cands = []
    for eid, e in b.edges.items():
        if e["kind"] != "corridor" or (lab and b.space_of_edge(e["pts"]) != lab):
            continue
        dist, at, seg, foot = _project(e["pts"], px)
        cands.append((dist, eid, at, foot))
    if not cands:
        return None
    cands.sort(key=lambda c: c[0])
    spurs = [np.array([c[3], px], float) for c in cands[:12]]
    seen = _sample_many(b.free, spurs, 0.5, [_cum(q) for q in spurs])
    return next((c for c, ok in zip(cands, seen) if bool(ok.all())), cands[0])


def _at_dead_end(b: _Builder, best, name: str, px: Point) -> str | None:
    """A place at the wall near a corridor's dead end (an opening in the end wall): the
    centre line stops at the place, the stub beyond it (into the opening) is dropped and
    the dead-end node becomes the place's; None when it is not there."""
    s = b.s
    dist, eid, at, foot = best
    e = b.edges[eid]
    total = _cum(e["pts"])[-1]
    reach = max(1.0 / s, 2.0 * b.clearance_at(foot))
    # a place at the wall is where the dead end stops; a spot out in a hall keeps its own
    # position (on a spur, :func:`_on_centre_line`)
    at_wall = dist * s <= PLACE_SPUR_M or b.clearance_at(px) * s <= PLACE_SPUR_M
    for end, to_end in (("u", at), ("v", total - at)) if at_wall else ():
        nd = e[end]
        # a dead end another place took already stays that place's: two names, two nodes
        if b.nodes[nd]["kind"] in ("dead_end", "waypoint") and to_end <= reach:
            first, second, q = _cut(e["pts"], at)
            e["pts"] = second if end == "u" else first
            b.nodes[nd].update(kind="entrance", name=name, px=(float(q[0]), float(q[1])))
            # what is left of the end-wall cap stays out of the clearance: an entrance
            # drawn at the end wall is where one comes in, not a place to pass by it
            e["cap_" + end] = max(0.0, e["cap_" + end] - to_end)
            return nd
    return None


def _on_centre_line(b: _Builder, best, name: str, px: Point, lab: int, boxes) -> str | None:
    """A place on the centre line (a node splitting the edge at its foot) or, farther off it
    than :data:`PLACE_SPUR_M` (a charger by the wall, a spot in a hall), at its own position
    joined to the line by a spur through free space (round what is in the way, inside the
    space, when no straight line is free); at its foot when no spur can be drawn."""
    dist, eid, at, foot = best
    total = _cum(b.edges[eid]["pts"])[-1]
    sid = b.space_ids.get(b.space_of_edge(b.edges[eid]["pts"]))
    spur = np.array([foot, px], float)
    if dist * b.s > PLACE_SPUR_M:
        if not bool(_sample_many(b.free, [spur], 0.5, [_cum(spur)])[0].all()):
            spur = _doorway_path(foot, foot, px, b.free, b.labels, lab, b.clear, 0.0, boxes)
    if dist * b.s > PLACE_SPUR_M and spur is not None:
        fork = b.node("junction", foot, None, sid)
        b.split(eid, [(min(max(at, 1e-3), total - 1e-3), fork)])
        nid = b.node("entrance", px, name, sid)
        b.edge(fork, nid, spur, kind="room")
        return nid
    # on the line, or no spur can be drawn to it through free space (an opening of the
    # outer wall reached only past a diagonal squeeze, a space too big to route over):
    # the place is at its foot on the centre line, not lost
    nid = b.node("entrance", foot, name, sid)
    b.split(eid, [(min(max(at, 1e-3), total - 1e-3), nid)])
    return nid


def _label_near(labels: np.ndarray, px: Point, reach: int = 10) -> int:
    h, w = labels.shape
    r, c = int(round(px[1])), int(round(px[0]))
    r0, r1, c0, c1 = max(0, r - reach), min(h, r + reach + 1), max(0, c - reach), min(w, c + reach + 1)
    if r0 >= r1 or c0 >= c1:
        return 0
    win = labels[r0:r1, c0:c1]
    rr, cc = np.nonzero(win)
    if rr.size == 0:
        return 0
    k = int(np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2))
    return int(win[rr[k], cc[k]])
