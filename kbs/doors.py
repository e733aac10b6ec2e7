"""Door counting on the last corridor of a route (the paper's Algorithm 10, any orientation).

The last corridor is the stretch of the route the walker is on when they reach the target
door: after the route's last turning (``since_last_turning``) or the trailing edges of the
target door's corridor (``same_corridor``), as ``rules/doors.toml`` says. Each door whose
node lies on that stretch gets its side for someone walking the route
(``cognitive_map.side_of`` on pixel ``(col, row)`` coordinates, so it is right whichever
way the corridor is walked) and its position in walking order; the target door's ordinal is
its rank among the doors on its side. Doors further along the same corridor (beyond the
target) are counted too, for "3rd of 5".

With the walked path and the plan's free space, the doors are those beside the walked path
(:func:`doors_along_path`, ``docs/angles.md``): in a hall a door hangs on the centre-line
strand nearest it, not necessarily the one the route follows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cognitive_map import Door, PlanModel, side_of, turn_angle_deg


@dataclass(frozen=True)
class SeenDoor:
    """A door beside the walked corridor: at route position ``index`` (node ``node``),
    ``position_m`` metres from the route start, on ``side`` of the walker."""

    door: str
    node: str
    index: int
    side: str
    position_m: float
    target: bool
    name: str | None = None
    ahead: bool = False      # beyond the target door, on the corridor's continuation


_CACHES: list[tuple[PlanModel, tuple[int, int], dict]] = []


def _cache(model: PlanModel) -> dict:
    """Per-model memo (the last few models; dropped when node/edge/door counts change)."""
    key = (len(model.edges), len(model.doors))
    for m, k, d in _CACHES:
        if m is model and k == key:
            return d
    d: dict = {}
    _CACHES.insert(0, (model, key, d))
    del _CACHES[4:]
    return d


def doors_at(model: PlanModel) -> dict[str, list[Door]]:
    """Door node id -> the doors attached there."""
    c = _cache(model)
    if "doors_at" not in c:
        out: dict[str, list[Door]] = {}
        for door in model.doors.values():
            if door.node is not None:
                out.setdefault(door.node, []).append(door)
        c["doors_at"] = out
    return c["doors_at"]


def approach_end(model: PlanModel, nodes: list[str]) -> int:
    """Index of the node where walking ends and arrival begins: the door node before a room
    target reached through a doorway edge, else the target itself."""
    if len(nodes) >= 2 and model.nodes[nodes[-1]].kind == "room":
        last = _edge_between(model, nodes[-2], nodes[-1])
        if last is not None and last.kind in ("doorway", "room") and nodes[-2] in doors_at(model):
            return len(nodes) - 2
    return len(nodes) - 1


def _pairs(model: PlanModel) -> dict:
    """(a, b) node ids -> the shortest edge joining them (both orders), memoised."""
    c = _cache(model)
    if "pairs" not in c:
        out: dict = {}
        for e in model.edges.values():
            for k in ((e.u, e.v), (e.v, e.u)):
                if k not in out or e.length_m < out[k].length_m:
                    out[k] = e
        c["pairs"] = out
    return c["pairs"]


def _edge_between(model: PlanModel, a: str, b: str):
    """The shortest edge joining nodes a and b, or None (standard library only, so the
    picture of a stored answer can count doors without scipy)."""
    return _pairs(model).get((a, b))


def _corridor_neighbours(model: PlanModel, node: str) -> list:
    """(neighbour id, edge) along corridor edges from ``node``."""
    c = _cache(model)
    if "corr_adj" not in c:
        adj: dict = {}
        for e in model.edges.values():
            if e.kind == "corridor" and e.u != e.v:
                adj.setdefault(e.u, []).append((e.v, e))
                adj.setdefault(e.v, []).append((e.u, e))
        c["corr_adj"] = adj
    return c["corr_adj"].get(node, [])


def space_before(model: PlanModel, nodes: list[str], i: int):
    """The space the walker is in before route position ``i``: that of the last node before
    it that has one; None when none has."""
    return next((model.nodes[nodes[j]].space for j in range(i - 1, -1, -1)
                 if model.nodes[nodes[j]].space is not None), None)


def walk_start(model: PlanModel, nodes: list[str]) -> int:
    """Index where corridor walking begins: the door node by which the route leaves the
    origin's room, else the origin itself. The origin may be the room's centre or any place
    inside the room (an entrance in a suite), joined to its door by room and doorway edges;
    the origin room's own door is not one the walker passes. When that door is the target's
    (a hall perception took for a room, crossed from its entrance to a door in its wall),
    the walk is that space's and starts at the origin."""
    doors = doors_at(model)
    for i in range(len(nodes) - 1):
        e = _edge_between(model, nodes[i], nodes[i + 1])
        if e is None or e.kind not in ("doorway", "room"):
            break
        if e.kind == "doorway" and nodes[i + 1] in doors:
            return i + 1 if i + 1 < approach_end(model, nodes) else 0
    return 0


def doors_passed_through(model: PlanModel, nodes: list[str], end: int | None = None,
                         start: int | None = None) -> dict[int, str]:
    """Route index -> id of the door the walker passes through there (the contract of
    issue 11, notes "a door passed through"): a door at route node ``i``, strictly between
    the walk's start ``start`` (:func:`walk_start`: the origin room's own door) and the
    arrival ``end`` (:func:`approach_end`: the target's door), whose two spaces are the
    space the walker is in before it and the one they are in after it (the nearest route
    nodes either side with a space, not the same): corridor -> a suite's door -> its hall,
    corridor -> a room crossed -> corridor. A door beside the route (its other space not
    walked into) is passed, not passed through; an opening at least as wide as the ways it
    joins (twice the clearance of the route nodes at it and either side) is no doorway.
    Memoised per route."""
    if end is None:
        end = approach_end(model, nodes)
    if start is None:
        start = walk_start(model, nodes)
    key = ("through", tuple(nodes), end, start)
    c = _cache(model)
    if key in c:
        return c[key]
    at = doors_at(model)
    out: dict[int, str] = {}
    for i in range(max(start, 0) + 1, end):
        here = at.get(nodes[i])
        if not here:
            continue
        before = space_before(model, nodes, i)
        after = next((model.nodes[nodes[j]].space for j in range(i + 1, len(nodes))
                      if model.nodes[nodes[j]].space is not None), None)
        if before is None or after is None or before == after:
            continue
        # a doorway narrows the way: a "door" at least as wide as the spaces it joins are
        # there (twice the clearance of the route's nodes at it and either side) is
        # perception's cut between two spaces of one open way (a 2 m corridor split at a
        # sharp corner by a 2.7 m opening), walked through with no doorway to tell
        way_m = max(2.0 * float(model.nodes[nodes[j]].clearance_m or 0.0)
                    for j in (i - 1, i, i + 1))
        for d in sorted(here, key=lambda d: d.id):
            if before in d.spaces and after in d.spaces and d.width_m < way_m:
                out[i] = d.id
                break
    if len(c) < 4096:
        c[key] = out
    return out


def spaces_after_door(model: PlanModel, nodes: list[str], i: int, end: int) -> set[str]:
    """The spaces the walker is in after passing through the door at route index ``i``,
    up to the next door passed through or the arrival ``end``: the doors counted on the
    stretch after a door passed through open onto one of these (a door back on its far
    side is never counted)."""
    through = doors_passed_through(model, nodes, end)
    stop = min([j for j in through if j > i] + [end])
    out = {model.nodes[n].space for n in nodes[i + 1:stop + 1]} - {None}
    last = model.nodes[nodes[-1]]
    if last.kind == "room" and end < len(nodes) - 1 and len(out) > 1:
        out.discard(last.space)
    return out


def target_door(model: PlanModel, nodes: list[str], end: int) -> Door | None:
    """The target's door at ``nodes[end]``: the one opening into the target's space, else
    the only/first door there; None when the route does not end at a door node."""
    here = doors_at(model).get(nodes[end], [])
    if not here:
        return None
    tnode = model.nodes[nodes[-1]]
    space = tnode.space or next((s.id for s in model.spaces.values() if s.node == tnode.id), None)
    for d in here:
        if space is not None and space in d.spaces:
            return d
    for d in here:
        if tnode.name and d.name == tnode.name:
            return d
    return here[0]


def last_corridor_start(model: PlanModel, nodes: list[str], end: int, turnings: list[int],
                        mode: str) -> int:
    """Index where the last corridor begins (see module doc); ``turnings`` are the route
    indices counted as turnings. Counting never reaches back past the last door passed
    through (:func:`doors_passed_through`): the stretch begins there at the latest, in
    either mode (a door on its far side is back in the space left)."""
    through = [i for i in doors_passed_through(model, nodes, end) if i < end]
    if mode == "same_corridor" and end >= 1:
        last = _edge_between(model, nodes[end - 1], nodes[end])
        cid = last.corridor if last is not None else None
        s = end
        while s >= 1 and cid is not None:
            e = _edge_between(model, nodes[s - 1], nodes[s])
            if e is None or e.kind != "corridor" or e.corridor != cid:
                break
            s -= 1
        s = s if s < end else end - 1
        return max([s] + through)
    before = [i for i in turnings if i < end] + through
    return max(before) if before else walk_start(model, nodes)


# The walker's heading at a route node is taken from the last route node at least this far
# back (metres): nodes a few centimetres apart (a junction perception split in two, a door
# projected next to a corner) give no heading of their own.
HEADING_BACK_M = 0.3


def walk_heading(model: PlanModel, nodes: list[str], i: int, forward: bool = False):
    """The walker's ``(from, to)`` pixels at route index ``i``: the way they arrive there
    (from the last node at least :data:`HEADING_BACK_M` before), or with ``forward`` (at
    the start of a stretch: a door at the corner is seen after turning) the way they leave.
    The side of a door is ``side_of(*walk_heading(...), door.centre_px)``: the text, the
    JSON, the picture's L/R labels and ``cogmap why --door`` all take it from here."""
    here = model.nodes[nodes[i]]
    if not forward and i > 0:
        j = i - 1
        while j > 0 and math.dist(model.nodes[nodes[j]].m, here.m) < HEADING_BACK_M:
            j -= 1
        if model.nodes[nodes[j]].px != here.px:
            return model.nodes[nodes[j]].px, here.px
    for j in range(i + 1, len(nodes)):
        p = model.nodes[nodes[j]]
        if p.px != here.px and (math.dist(p.m, here.m) >= HEADING_BACK_M or j == len(nodes) - 1):
            return here.px, p.px
    if i > 0:
        return model.nodes[nodes[i - 1]].px, here.px
    return here.px, here.px


AHEAD = "ahead"   # the side of a target door in the wall straight ahead (docs/angles.md)


def _chain(model: PlanModel, nodes: list[str], pts=None) -> list:
    """The route's node chain in pixels ``(x, y)``: ``pts`` (one point per route node, e.g.
    :func:`walk_points`) when given, else the nodes' own positions."""
    if pts is not None:
        return [(float(p[0]), float(p[1])) for p in pts]
    return [tuple(model.nodes[n].px) for n in nodes]


def walk_points(model: PlanModel, nodes: list[str], ahead_deg: float = 45.0) -> list:
    """The route's node chain as the walker walks it (pixels ``(x, y)``, one point per route
    node): the nodes' own positions, but a room passed through (a room node between two
    others) at the point where the walk turns inside it
    (:func:`kbs.route_walk.room_crossing_px`, in walking order, as
    :func:`kbs.route_walk.candidate_walk` places it for the turn angles). A room node's own
    position is its label point (a hall's is on its centre line's chain, metres from where
    the walker turns along the hall); the last leg to a door at the far end of a hall read
    as a room runs from the turn inside it (docs/angles.md, "The door ahead after a room
    passed through")."""
    import numpy as np

    from kbs.route_walk import room_crossing_px

    px = np.array([model.nodes[n].px for n in nodes], dtype=float).reshape(-1, 2)
    for i in range(1, len(nodes) - 1):
        if model.nodes[nodes[i]].kind == "room":
            px[i] = room_crossing_px(model, nodes, px, i, ahead_deg)
    return [(float(x), float(y)) for x, y in px]


def arrival_heading(model: PlanModel, nodes: list[str], end: int, back_m: float, pts=None):
    """The walker's ``(from, to)`` pixels arriving at route index ``end`` along the centre
    line: from the last route node at least ``back_m`` metres (straight line) before it, so
    a stub of a leg shorter than that past a corner (a door in the corner's outer wall
    projected onto the next leg) gives no heading of its own. None without such a node.
    ``pts``: the node chain's points (:func:`walk_points`; default the nodes' own)."""
    if end < 1:
        return None
    c = _chain(model, nodes, pts)
    a = c[arrival_from(model, nodes, end, back_m, pts)]
    return None if math.dist(a, c[end]) < 1e-9 else (a, c[end])


def _route_point_back(model: PlanModel, nodes: list[str], end: int, back_m: float, pts=None):
    """The pixel point of the route's node chain (``pts``, :func:`_chain`) ``back_m`` metres
    (along it) before route index ``end`` (its first node when the chain is shorter)."""
    c = _chain(model, nodes, pts)
    m = model.scale.m_per_px
    left = back_m
    for i in range(end, 0, -1):
        a, b = c[i - 1], c[i]
        seg = math.dist(a, b) * m
        if seg >= left and seg > 0:
            t = left / seg
            return (b[0] + (a[0] - b[0]) * t, b[1] + (a[1] - b[1]) * t)
        left -= seg
    return c[0]


def _line_start(model: PlanModel, nodes: list[str], end: int, back_m: float, c: list,
                p, deg: float):
    """Where the walker's line to the door's node at route index ``end`` starts: the route's
    point ``2 back_m`` before it (along the chain ``c``, pixels), or the last corner between
    that point and ``p`` (the point ``back_m`` before, :func:`_route_point_back`): a vertex
    where the chain turns by more than ``deg``. A line across a corner is no way the walker
    walks: 0.85 m from a suite's front door to its hall's door ahead, the line from 2 m back
    ran from the corridor round the door's corner and put the door ahead 0.51 m off it."""
    m = model.scale.m_per_px
    left, i = back_m, end
    while i > 0:               # p lies on the chain's segment (i - 1, i)
        seg = math.dist(c[i - 1], c[i]) * m
        if seg >= left and seg > 0:
            break
        left -= seg
        i -= 1
    back = [tuple(p)]
    for k in range(i - 1, -1, -1):
        if math.dist(c[k], back[-1]) > 1e-9:
            back.append(c[k])
    walked = 0.0
    for j in range(1, len(back) - 1):
        walked += math.dist(back[j - 1], back[j]) * m
        if walked >= back_m:
            break
        u = (back[j - 1][0] - back[j][0], back[j - 1][1] - back[j][1])
        v = (back[j][0] - back[j + 1][0], back[j][1] - back[j + 1][1])
        turn = math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1]))
        if turn > deg:
            return back[j]
    return _route_point_back(model, nodes, end, 2.0 * back_m, c)


def arrival_from(model: PlanModel, nodes: list[str], end: int, back_m: float,
                 pts=None) -> int:
    """Index of the last route node at least ``back_m`` metres (straight line) before route
    index ``end`` (0 when none is): the walker's heading arriving at ``end`` is from it, and
    the bends after it are not walked when the door there is the door ahead. ``pts``: the
    node chain's points (:func:`walk_points`; default the nodes' own)."""
    c = _chain(model, nodes, pts)
    m = model.scale.m_per_px
    j = end - 1
    while j > 0 and math.dist(c[j], c[end]) * m < back_m:
        j -= 1
    return max(j, 0)


def faces_walker(into, heading, ahead_deg: float) -> bool:
    """Is a door whose normal ``into`` (pixels: from the walker's side into the door's other
    space) within ``ahead_deg`` degrees of the walking direction ``heading`` (pixels)? Its
    wall then faces the walker head-on or nearly: the door is ahead, not on a side."""
    ni, nh = math.hypot(*into), math.hypot(*heading)
    if ni < 1e-9 or nh < 1e-9:
        return False
    cos = (into[0] * heading[0] + into[1] * heading[1]) / (ni * nh)
    return cos >= math.cos(math.radians(ahead_deg)) - 1e-12


# degrees: a target door walked INTO through its opening (the walker's line crossing its
# wall within the opening) at more than this off head-on is on the side the walk bears into
# it, the side its room lies on; nearer head-on the walker goes straight in (under
# rules/routing.toml's turning_threshold_deg, 15, a bend is no turn) and the opening's centre
# tells its side (docs/angles.md, "A wide opening walked into off head-on").
THROUGH_BEND_DEG = 15.0


def through_opening(a, b, centre, normal, half_width_px: float) -> bool:
    """Does the walker's line ``a`` -> ``b`` (pixels), continued, cross the target door's
    wall within its opening: ``centre`` its centre, ``normal`` its opening's normal (either
    way), ``half_width_px`` half its width? The crossing lies ``off / cos(angle)`` along the
    wall from the centre (``off`` the centre's distance from the line, ``angle`` between the
    walk and the normal); a line along the wall crosses it nowhere."""
    h = (b[0] - a[0], b[1] - a[1])
    hn, nn = math.hypot(*h), math.hypot(*normal)
    if hn < 1e-9 or nn < 1e-9 or half_width_px <= 0.0:
        return False
    cos = abs(h[0] * normal[0] + h[1] * normal[1]) / (hn * nn)
    off = abs(h[0] * (centre[1] - b[1]) - h[1] * (centre[0] - b[0])) / hn
    return cos > 1e-6 and off / cos <= half_width_px + 1e-9


def target_side(a, b, centre, normal, facing_deg: float, off_line_px: float,
                half_width_px: float = 0.0) -> str:
    """The side of the target door for the walker going ``a`` -> ``b`` (pixels) as they come
    up to it, its centre ``centre``, ``normal`` its opening's normal out towards the
    walker's side (None: unknown), ``half_width_px`` half its width. A door is on the side
    its wall lies on (the normal reversed: the same as its centre's, unless the taut path
    brushes its opening), but a door whose wall faces them (the normal within
    ``facing_deg`` of head-on, :func:`faces_walker`) with its centre more than
    ``off_line_px`` off their line continued (``ahead_offset_m``: not in front of them) is
    on the side its centre lies: the side of the normal there is the few degrees it is off
    head-on (floor848's room A from the entrance: 0.7 degrees, told "left" for a door 0.6 m
    to the right of the walked line). Not so where their line goes through the opening
    (:func:`through_opening`) more than :data:`THROUGH_BEND_DEG` off head-on: they walk into
    the room bearing to the side it lies on, the side of its wall, wherever the centre of
    a wide opening is (floor848, room E -> room A: a 2.8 m opening walked into 40 degrees
    off head-on near its east end, its centre 0.92 m left of the line, the room on the
    right)."""
    h = (b[0] - a[0], b[1] - a[1])
    hn = math.hypot(*h)
    if normal is None or hn < 1e-9:
        return side_of(a, b, centre)
    into = (-normal[0], -normal[1])
    if faces_walker(into, h, facing_deg):
        off = abs(h[0] * (centre[1] - b[1]) - h[1] * (centre[0] - b[0])) / hn
        bears = not faces_walker(into, h, THROUGH_BEND_DEG)
        if off > off_line_px + 1e-9 and not (
                bears and through_opening(a, b, centre, normal, half_width_px)):
            return side_of(a, b, centre)
    return side_of((0.0, 0.0), h, into)


def door_ahead(model: PlanModel, nodes: list[str], end: int, door: Door, ahead,
               walked_heading=None, normal=None, leg_start: int = 0, pts=None) -> bool:
    """Is the target ``door`` at route index ``end`` the door ahead (``ahead`` =
    ``(ahead_deg, ahead_back_m, ahead_offset_m)``, doors.toml; None: never)? Its wall faces
    the walker along the last leg: the door's normal into its room (``normal``:
    :func:`door_normal`, out of the opening towards the walker, reversed here; without one,
    from the door's centre to the route's room node after it) within ``ahead_deg`` of

    * the walker's heading arriving along the centre line (:func:`arrival_heading`),
    * the leg's own way: the centre line from the leg's first node ``leg_start`` (the last
      turn, or the walk's start) to the node that heading is taken from (to the door's node
      when that is the leg's first): a door a walker crosses a hall towards, off the hall's
      way, is on a side, whatever the last metres of its centre line do, and
    * given the walked path's heading ``walked_heading`` (``(dx, dy)`` pixels), that too;

    and its centre lies within ``ahead_offset_m`` of the walker's line: the way the route
    runs ``ahead_back_m`` before the door's node (from its point twice that far back),
    continued (in front of them, not in the wall beside a corner they turn at).

    The route's node chain is ``pts`` (pixels, one point per route node: :func:`walk_points`,
    a room passed through at the point its walk turns in) when given, else the nodes' own
    positions.
    """
    if ahead is None or door is None:
        return False
    deg, back_m, offset_m = ahead
    c = _chain(model, nodes, pts)
    h = arrival_heading(model, nodes, end, back_m, c)
    if h is None:
        return False
    if normal is not None:
        into = (-normal[0], -normal[1])
    else:
        # no free space to read the opening from: from the door into its room, towards the
        # room's node the route ends at (else away from the door's node on the centre line,
        # which is its perpendicular foot on a side wall, not at a corridor's end)
        p = model.nodes[nodes[-1]].px if end < len(nodes) - 1 else None
        if p is not None:
            into = (p[0] - door.centre_px[0], p[1] - door.centre_px[1])
        else:
            p = c[end]
            into = (door.centre_px[0] - p[0], door.centre_px[1] - p[1])
    hc = (h[1][0] - h[0][0], h[1][1] - h[0][1])
    if not faces_walker(into, hc, deg):
        return False
    # in front of the walker: the door's centre near their line, the way they walk back_m
    # before the door's node (from the route's point twice that far back), continued
    p = _route_point_back(model, nodes, end, back_m, c)
    p0 = _line_start(model, nodes, end, back_m, c, p, deg)
    u = (p[0] - p0[0], p[1] - p0[1])
    un = math.hypot(*u)
    if un > 1e-9:
        off = abs(u[0] * (door.centre_px[1] - p[1]) - u[1] * (door.centre_px[0] - p[0])) / un
        if off * model.scale.m_per_px > offset_m + 1e-9:
            return False
    j = arrival_from(model, nodes, end, back_m, c)
    a = c[min(max(leg_start, 0), end)]
    b = c[j if j > leg_start else end]
    leg = (b[0] - a[0], b[1] - a[1])
    if math.hypot(*leg) > 1e-9 and not faces_walker(into, leg, deg):
        return False
    return walked_heading is None or faces_walker(into, walked_heading, deg)


def seen_doors(model: PlanModel, nodes: list[str], cum_m: list[float], start: int, end: int,
               target: Door | None, ignore_tags=(), path=None,
               path_levels=(), ahead=None) -> list[SeenDoor]:
    """Doors on the last corridor, in walking order, each with its side; the target door is
    marked (its side :data:`AHEAD` when :func:`door_ahead` says so, ``ahead`` =
    ``(ahead_deg, ahead_back_m, ahead_offset_m)``). The stretch runs from the turning node
    ``start`` (a door right at the corner counts) to ``end``; without a turning it starts after the walk start (never the origin's
    own door). Doors tagged ``ignore_tags`` are left out (never the target), and so is a door
    the route goes through into a room it only crosses.

    With the walked ``path`` (pixel polyline) and the plan's labels the doors are those
    beside the path (:func:`doors_along_path`), whichever centre-line strand they hang on;
    else those whose nodes are on the route.

    On a building (``model.levels``; ``path_levels`` the level of each vertex of ``path``,
    :func:`kbs.building.walked_by_level`) the stretch is on the target's level: counted along
    that level's walked path in that level's own plan and free space, as on one plan."""
    if path is not None and path_levels and getattr(model, "levels", None):
        on_level = _seen_on_level(model, nodes, cum_m, start, end, target, ignore_tags, path,
                                  path_levels, ahead)
        if on_level is not None:
            return on_level
    if path is not None and model.labels is not None and len(path) >= 2:
        along = doors_along_path(model, nodes, path, {start}, end, target, ignore_tags,
                                 ahead=ahead)
        last = 1 if walk_start(model, nodes) < start <= end else 0
        m = model.scale.m_per_px
        return [SeenDoor(door=p.door, node=model.doors[p.door].node or "", index=-1,
                         side=p.side, position_m=round(p.s_px * m, 3),
                         target=target is not None and p.door == target.id,
                         name=model.doors[p.door].name)
                for p in along if p.stretch == last]
    at = doors_at(model)
    ignore = set(ignore_tags)
    out = []
    s0 = walk_start(model, nodes)
    # after a door passed through, only the doors onto the spaces beyond it (kbs.doors
    # doors_passed_through; the stretch starts there at the latest: last_corridor_start)
    passed = doors_passed_through(model, nodes, end, s0)
    t = max((i for i in passed if i <= start), default=None)
    onto = None if t is None else spaces_after_door(model, nodes, t, end)
    for i in range(max(start, s0 + 1), end + 1):
        here = at.get(nodes[i], ())
        if not here:
            continue
        a, b = walk_heading(model, nodes, i, forward=(i == start and i > s0))
        through = _walked_into(model, nodes, i) | _walked_out_of(model, nodes, i)
        if i in passed:
            through.add(passed[i])
        for d in here:
            is_target = target is not None and d.id == target.id
            if not is_target and (ignore & set(d.tags) or d.id in through
                                  or (onto is not None and not onto & set(d.spaces))):
                continue
            side = side_of(a, b, d.centre_px)
            if is_target and i == end and door_ahead(model, nodes, end, d, ahead,
                                                     leg_start=max(start, s0)):
                side = AHEAD
            out.append(SeenDoor(door=d.id, node=nodes[i], index=i, side=side,
                                position_m=round(cum_m[i] + _along(a, b, d.centre_px), 3),
                                target=is_target, name=d.name))
    out.sort(key=lambda s: (s.position_m, s.index))
    return out


def _seen_on_level(model, nodes, cum_m, start, end, target, ignore_tags, path, path_levels,
                   ahead=None):
    """:func:`seen_doors` of a building's route on the target's level alone: that level's
    stretch of route nodes (ids unqualified) and of the walked path (its last run of
    vertices on that level), counted in the level's plan; ids qualified back. None when the
    level has no plan with free space."""
    from kbs.building import qualify, split

    lv = split(nodes[end])[0]
    plan = (model.levels or {}).get(lv)
    if plan is None or plan.labels is None:
        return None
    i0 = end
    while i0 > 0 and split(nodes[i0 - 1])[0] == lv:
        i0 -= 1
    j1 = len(path_levels)
    while j1 > 0 and path_levels[j1 - 1] != lv:
        j1 -= 1
    j0 = j1
    while j0 > 0 and path_levels[j0 - 1] == lv:
        j0 -= 1
    local = [split(n)[1] for n in nodes[i0:]]
    block = path[j0:j1]
    if len(block) < 2 or any(n not in plan.nodes for n in local):
        return None
    door = plan.doors.get(split(target.id)[1]) if target is not None else None
    cum = [c - cum_m[i0] for c in cum_m[i0:]]
    seen = seen_doors(plan, local, cum, max(start - i0, 0), end - i0, door, ignore_tags,
                      path=block, ahead=ahead)
    return [SeenDoor(door=qualify(lv, x.door), node=qualify(lv, x.node) if x.node else "",
                     index=x.index + i0 if x.index >= 0 else -1, side=x.side,
                     position_m=round(x.position_m + cum_m[i0], 3), target=x.target,
                     name=x.name, ahead=x.ahead)
            for x in seen]


def _walked_out_of(model: PlanModel, nodes: list[str], i: int) -> set[str]:
    """Ids of the doors at route node ``i`` the route has just come out of a room by."""
    if i < 1:
        return set()
    e = _edge_between(model, nodes[i - 1], nodes[i])
    if e is None or e.kind != "doorway":
        return set()
    inside = model.nodes[nodes[i - 1]].space
    return {d.id for d in doors_at(model).get(nodes[i], ())
            if inside is None or inside in d.spaces}


def _walked_into(model: PlanModel, nodes: list[str], i: int) -> set[str]:
    """Ids of the doors at route node ``i`` the route goes through into a room it only
    crosses (not the target's): a door walked through is not a door passed."""
    if i + 1 >= len(nodes) - 1:
        return set()
    e = _edge_between(model, nodes[i], nodes[i + 1])
    if e is None or e.kind != "doorway":
        return set()
    inside = model.nodes[nodes[i + 1]].space
    return {d.id for d in doors_at(model).get(nodes[i], ())
            if inside is None or inside in d.spaces}


def _along(a, b, p) -> float:
    """Signed offset (pixels, tiny) of p along a->b beyond b: orders doors at one node."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = (dx * dx + dy * dy) ** 0.5 or 1.0
    return ((p[0] - b[0]) * dx + (p[1] - b[1]) * dy) / n * 1e-6


def doors_ahead(model: PlanModel, nodes: list[str], end: int, threshold_deg: float,
                ignore_tags=(), limit: int = 100000) -> list[SeenDoor]:
    """Doors beyond ``nodes[end]`` along the corridor's straight continuation (no turning of
    ``threshold_deg`` or more), for "the 3rd of 5 doors"."""
    if end < 1:
        return []
    at = doors_at(model)
    ignore = set(ignore_tags)
    prev, cur = nodes[end - 1], nodes[end]
    # the walker's heading at the target door: along the last corridor edge
    seen = {prev, cur}
    out = []
    pos = 0.0
    for _ in range(limit):
        pa, pb = model.nodes[prev].px, model.nodes[cur].px
        best, best_ang, best_e = None, threshold_deg, None
        for nxt, e in _corridor_neighbours(model, cur):
            if nxt in seen:
                continue
            ang = abs(turn_angle_deg(pa, pb, model.nodes[nxt].px))
            if ang < best_ang:
                best, best_ang, best_e = nxt, ang, e
        if best is None:
            break
        pos += best_e.length_m
        prev, cur = cur, best
        seen.add(cur)
        for d in at.get(cur, ()):
            if ignore & set(d.tags):
                continue
            out.append(SeenDoor(door=d.id, node=cur, index=-1,
                                side=side_of(model.nodes[prev].px, model.nodes[cur].px, d.centre_px),
                                position_m=round(pos, 3), target=False, name=d.name, ahead=True))
    return out


# --------------------------------------------------------------------------- along the walked path
#
# In a hall the centre line has several strands (round pillars, seating, bays) and a door
# attaches to the strand nearest it, which need not be the one the route follows. Doors are
# therefore counted against the walked path itself: a door is passed where the foot of its
# perpendicular on the path lies, on the side of the path it lies, if it opens onto the
# walker's space, faces across the path and nothing but walls and obstacles (no other space)
# lies between it and the path; one that faces more along the path is still passed where the
# walker draws level with it along its own wall (the path crosses the line of its normal).

# A door passed at the foot of its perpendicular faces across the walked path: its opening's
# normal (and the direction to it) within this many degrees of the path's perpendicular. One
# that faces more along the path is passed only where the walker draws level with it along its
# wall (:func:`_abreast_many`: a walk crossing a hall steeply towards a far door); the end
# wall ahead or a side corridor's wall at a junction never is (docs/angles.md).
FACING_DEG = 45.0
# The walker's heading at a door is their direction over this much walked path (metres)
# either side of the foot of the door (within its counting stretch): about a stride, so a
# vertex of the taut path at a jamb or a pillar gives no heading of its own.
SIDE_BACK_M = 1.0


@dataclass(frozen=True)
class PathDoor:
    """A door beside the walked path: ``s_px`` the walked distance (pixels) to where the
    walker draws level with it (or the foot of its perpendicular), ``side`` for the walker there, ``stretch`` the index of the counting
    stretch it falls in (see :func:`doors_along_path`)."""

    door: str
    s_px: float
    side: str
    stretch: int


def _path_cum(path) -> list[float]:
    cum = [0.0]
    for a, b in zip(path, path[1:]):
        cum.append(cum[-1] + math.dist(a, b))
    return cum


def node_stations(path, pts) -> list[float]:
    """Walked distance (pixels) at which the walker passes each of ``pts`` (route nodes, in
    walking order): each point's nearest point on the path at or after the previous one's."""
    cum = _path_cum(path)
    out, j0 = [], 0
    for p in pts:
        best = (math.inf, cum[j0], j0)
        for j in range(j0, max(len(path) - 1, 1)):
            a, b = path[j], path[min(j + 1, len(path) - 1)]
            f, t = _foot(a, b, p)
            d = math.dist(f, p)
            if d < best[0] - 1e-9:
                best = (d, cum[j] + t * math.dist(a, b), j)
        out.append(max(best[1], out[-1] if out else 0.0))
        j0 = best[2]
    return out


def _foot(a, b, p):
    """The nearest point to ``p`` on segment a-b and its parameter 0..1."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L2))
    return (a[0] + t * dx, a[1] + t * dy), t


def _point_at(path, cum, s: float):
    """The path's point at walked distance ``s`` (pixels)."""
    import bisect

    j = min(max(bisect.bisect_right(cum, s) - 1, 0), len(path) - 2)
    L = cum[j + 1] - cum[j]
    t = 0.0 if L <= 0 else min(max((s - cum[j]) / L, 0.0), 1.0)
    a, b = path[j], path[j + 1]
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))


# A walked path's heading change of less than this (degrees) over a turn's reach is no
# corner to restart the door count at (the node's own station is kept): well below the
# smallest turn a step tells (routing.toml turning_threshold_deg), above the few degrees a
# taut path's vertices wobble by along a straight corridor.
CORNER_MIN_DEG = 20.0


def _turn_sign(model: PlanModel, nodes: list[str], lo: int, i: int, hi: int,
               pts=None) -> float:
    """The sign (+1 right, -1 left, 0 none; pixels, rows down) of the route's turn at route
    node ``i``: from the straight line from node ``lo`` (the stretch's start) to it onto the
    one from it to node ``hi`` (the next stretch's start, or the arrival). The stretches'
    own headings, not the hops at the node: a hall's centre line may dip and rise about it.
    ``pts``: the node chain's points (:func:`walk_points`, a room passed through where its
    walk turns; default the nodes' own). At a room passed through the walker comes in
    through its door along the door's normal (:func:`kbs.route_walk.room_crossing_px`):
    the way before is from the last node at least :data:`HEADING_BACK_M` before the
    room's point (its door), not the stretch's start (a turn through the front door just
    before it, then the turn inside the hall, are two turns, not one summed)."""
    c = _chain(model, nodes, pts)
    if pts is not None and 0 < i < len(nodes) - 1 and model.nodes[nodes[i]].kind == "room":
        j = i - 1
        while j > lo and math.dist(c[j], c[i]) * model.scale.m_per_px < HEADING_BACK_M:
            j -= 1
        lo = max(lo, j)
    a, p, b = (c[q] for q in (lo, i, hi))
    cross = (p[0] - a[0]) * (b[1] - p[1]) - (p[1] - a[1]) * (b[0] - p[0])
    return 1.0 if cross > 0 else -1.0 if cross < 0 else 0.0


def walked_corner(path, cum, s_node: float, lo: float, hi: float, sign: float) -> float:
    """Walked distance (pixels) of the corner the walker turns at near the station
    ``s_node`` (a turn's route node passed there, turning the way ``sign`` says: +1 right,
    -1 left, rows down): on the walked ``path`` (pixel polyline, stations ``cum``) between
    ``lo`` and ``hi``, the vertex where the path's turning that way is half done (a taut
    path rounds a corner over a few vertices; its bends the other way are not the turn's).
    ``s_node`` when the path turns that way by less than :data:`CORNER_MIN_DEG` there (it
    cuts the corner straight to a door just round it: the node's own station), or the
    corner lies within a pixel of it.

    In a corridor the centre line's corner and the walker's are one place; in a hall the
    centre line's junction may lie metres before the corner the walker turns at along the
    hall's wall (willow room AZ -> BA: 2.4 m), and the doors between are passed before the
    turn (issue 11: "ordinals count the doors the walker passes on that side, in order, on
    the stretch the rules name")."""
    if hi - lo < 1e-6 or len(path) < 3:
        return s_node
    idx = [j for j in range(1, len(path) - 1) if lo - 1e-9 <= cum[j] <= hi + 1e-9]
    turns = []
    for j in idx:
        a, b, c = path[j - 1], path[j], path[j + 1]
        u = (b[0] - a[0], b[1] - a[1])
        v = (c[0] - b[0], c[1] - b[1])
        if math.hypot(*u) < 1e-9 or math.hypot(*v) < 1e-9:
            continue
        t = math.degrees(math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1]))
        if t * sign > 0:
            turns.append((cum[j], t))
    total = sum(t for _, t in turns)
    if abs(total) < CORNER_MIN_DEG:
        return s_node
    acc = 0.0
    for sj, t in turns:
        acc += t
        if acc * total >= 0.5 * total * total - 1e-9:
            return s_node if abs(sj - s_node) < 1.0 else sj
    return s_node


def _heading(path, cum, s: float, reach_px: float, lo: float, hi: float):
    """The walker's ``(from, to)`` at walked distance ``s``: the path from ``reach_px``
    before to ``reach_px`` after it, kept within the stretch ``lo..hi`` (so a door at a
    turn is seen walking the new way)."""
    fr = _point_at(path, cum, max(s - reach_px, lo))
    to = _point_at(path, cum, min(s + reach_px, hi))
    if math.dist(fr, to) < 1e-6:
        fr = _point_at(path, cum, max(s - reach_px, 0.0))
        to = _point_at(path, cum, min(s + reach_px, cum[-1]))
    return fr, to


def leaving_heading(model: PlanModel, nodes: list[str], start: int, end: int):
    """Unit vector (pixels) in which the walker steps out of the origin's room by its door at
    route index ``start`` (:func:`walk_start`): out of the opening onto the walk's side
    (:func:`door_normal`), else from the door's centre in the wall to its node on the centre
    line; None when the walk does not leave a room by a door or neither tells a direction.
    The turn from it onto the walk is the "leave 112, turn left" of the first step."""
    if not 0 < start < end:
        return None
    door = origin_door(model, nodes, start)
    if door is None:
        return None
    if model.labels is not None:
        n = door_normal(model, door, walker_labels(model, nodes, start, end))
        if n is not None:
            return n
    node = model.nodes[nodes[start]].px
    v = (node[0] - door.centre_px[0], node[1] - door.centre_px[1])
    n = math.hypot(*v)
    # a node this close to the opening tells no direction out of it
    if n * model.scale.m_per_px < HEADING_BACK_M:
        return None
    return (v[0] / n, v[1] / n)


def origin_door(model: PlanModel, nodes: list[str], start: int):
    """The door (:class:`cognitive_map.Door`) by which the route leaves the origin's room
    at route position ``start`` (:func:`walk_start`: the doorway edge into it), None when
    it leaves by none."""
    out = _walked_out_of(model, nodes, start)
    return next((d for d in doors_at(model).get(nodes[start], ()) if d.id in out), None)


def origin_door_before(model: PlanModel, nodes: list[str], start: int, settle_m: float,
                       m_per_px: float):
    """The origin's door (:func:`origin_door`) when it lies metres along the way before the
    walk's start node at route position ``start``, not across the corridor from it: its
    centre more than ``settle_m`` (metres) beyond the node's clearance (half the corridor's
    width there: a door in the corridor's wall is that far from its foot on the centre
    line); ``m_per_px`` the scale of the node's plan. A graph whose room node joins a
    junction by one doorway edge through the door has it (Open-RMF lanes: the hotel's
    suite #L2-10, its door 7.4 m west of junction N6). None otherwise."""
    door = origin_door(model, nodes, start) if 0 < start < len(nodes) else None
    if door is None:
        return None
    node = model.nodes[nodes[start]]
    off = math.dist(door.centre_px, node.px) * m_per_px - float(node.clearance_m or 0.0)
    return door if off > settle_m else None


def door_normal(model: PlanModel, door: Door, walked_labels: set[int]):
    """Unit vector (pixels) out of the door's opening onto the walker's side: from the mean
    of the pixels of its other space to the mean of those of the walker's space within a door
    width of its centre (``model.labels``); None when the labels do not show both."""
    import numpy as np

    c = _cache(model).setdefault("normals", {})
    key = (door.id, frozenset(walked_labels))
    if key in c:
        return c[key]
    labels = np.asarray(model.labels)
    r = max(door.width_m, 0.5) / model.scale.m_per_px
    x, y = door.centre_px
    c0, c1 = max(int(x - r), 0), min(int(x + r) + 1, labels.shape[1])
    r0, r1 = max(int(y - r), 0), min(int(y + r) + 1, labels.shape[0])
    win = labels[r0:r1, c0:c1]
    rows, cols = np.mgrid[r0:r1, c0:c1]
    inside = (cols - x) ** 2 + (rows - y) ** 2 <= r * r
    own = {model.spaces[s].label for s in door.spaces if s in model.spaces}
    mine = inside & np.isin(win, list(walked_labels & own) or list(walked_labels))
    other = inside & np.isin(win, list(own - walked_labels))
    out = None
    if mine.any() and other.any():
        v = (cols[mine].mean() - cols[other].mean(), rows[mine].mean() - rows[other].mean())
        n = math.hypot(*v)
        out = None if n < 1e-9 else (float(v[0] / n), float(v[1] / n))
    c[key] = out
    return out


def _clear_between(labels, a, b, allowed: set[int]) -> bool:
    """No pixel of a space other than ``allowed`` on the segment a-b (pixels; walls and
    obstacles, label 0, do not block: a door across a hall of seating is still passed)."""
    import numpy as np

    n = max(2, int(math.ceil(math.dist(a, b))) + 1)
    t = np.arange(n) * (1.0 / (n - 1))
    # ufuncs and a set, not np.clip and np.unique: this runs thousands of times a plan
    cols = np.minimum(np.maximum(np.rint(a[0] + (b[0] - a[0]) * t).astype(int), 0),
                      labels.shape[1] - 1)
    rows = np.minimum(np.maximum(np.rint(a[1] + (b[1] - a[1]) * t).astype(int), 0),
                      labels.shape[0] - 1)
    seen = set(labels[rows, cols].tolist())
    return seen <= allowed | {0}


def walker_spaces(model: PlanModel, nodes: list[str], first: int, end: int) -> set[str]:
    """The spaces the walker walks in from route index ``first`` to ``end``: those of its
    nodes (a room only by its centre node or its doorway and room edges), but not the
    target room's (a door node may be recorded in the room it opens
    into) unless that is all there is."""
    out = {model.nodes[n].space for n in nodes[first:end + 1]} - {None}
    # a room is walked in only by its centre node or along its doorway and room edges: a
    # corridor node recorded in a room (the centre line bulging into a door's recess where
    # seating squeezes a hall against its wall, a door node) does not put the walker there
    inside = set()
    for i in range(first, end + 1):
        n = model.nodes[nodes[i]]
        if n.kind == "room" or any(
                (e := _edge_between(model, nodes[j], nodes[j + 1])) is not None
                and e.kind in ("doorway", "room")
                for j in (i - 1, i) if 0 <= j < len(nodes) - 1):
            inside.add(n.space)
    rooms = {sp for sp in out - inside
             if sp in model.spaces and model.spaces[sp].kind == "room"}
    if out - rooms:
        out -= rooms
    last = model.nodes[nodes[-1]]
    if last.kind == "room" and end < len(nodes) - 1 and len(out) > 1:
        out.discard(last.space)
    return out


# The walker's facing at an entrance is the way into the free space within this distance of
# it (metres): about the depth of a doorway and a step, so the far walls of a hall do not
# count and a corridor's width does.
START_REACH_M = 1.0


def start_heading(model: PlanModel, nodes: list[str], s0: int, mine: set[int]):
    """The way (unit pixel vector) the walker faces where the walk starts: out of the
    origin room's door onto the walker's side (:func:`door_normal`), or at an entrance on
    the plan's edge from it into the walker's space (the mean of that space's pixels within
    :data:`START_REACH_M`). None when the labels do not tell (an origin inside a room, a
    start with free space all round)."""
    import numpy as np

    if model.labels is None or not mine or not nodes:
        return None
    here = doors_at(model).get(nodes[s0], ())
    if s0 > 0 and here:
        return door_normal(model, here[0], mine)
    node = model.nodes[nodes[s0]]
    if node.kind != "entrance":
        return None
    labels = np.asarray(model.labels)
    r = START_REACH_M / model.scale.m_per_px
    x, y = node.px
    c0, c1 = max(int(x - r), 0), min(int(x + r) + 1, labels.shape[1])
    r0, r1 = max(int(y - r), 0), min(int(y + r) + 1, labels.shape[0])
    win = labels[r0:r1, c0:c1]
    rows, cols = np.mgrid[r0:r1, c0:c1]
    ok = ((cols - x) ** 2 + (rows - y) ** 2 <= r * r) & np.isin(win, list(mine))
    if not ok.any():
        return None
    v = (cols[ok].mean() - x, rows[ok].mean() - y)
    n = math.hypot(*v)
    # free space nearly all round (an entrance drawn inside a hall) gives no facing
    return None if n < 0.25 * r else (float(v[0] / n), float(v[1] / n))


def walker_labels(model: PlanModel, nodes: list[str], first: int, end: int) -> set[int]:
    """:func:`walker_spaces` as label values of ``model.labels``."""
    return {model.spaces[s].label for s in walker_spaces(model, nodes, first, end)
            if s in model.spaces}


def nearest_on_path(path, cum, c, lo: float, hi: float):
    """``(distance, walked distance, foot)`` (pixels) of the point of polyline ``path``
    (stations ``cum``, pixels) between walked distances ``lo`` and ``hi`` nearest to point
    ``c``; None when the range is empty."""
    return _nearest_on(path, cum, c, lo, hi)


def _nearest_on(path, cum, c, lo: float, hi: float):
    """``(distance, walked distance, foot)`` of the point of the path between walked
    distances ``lo`` and ``hi`` (pixels) nearest to ``c``, None when the range is empty."""
    best = None
    for j in range(len(path) - 1):
        if cum[j + 1] < lo - 1e-9 or cum[j] > hi + 1e-9:
            continue
        f, t = _foot(path[j], path[j + 1], c)
        s = cum[j] + t * (cum[j + 1] - cum[j])
        if s < lo - 1e-9 or s > hi + 1e-9:
            s = min(max(s, lo), hi)
            f = _point_at(path, cum, s)
        dd = math.dist(f, c)
        if best is None or dd < best[0] - 1e-9:
            best = (dd, s, f)
    return best


def _segments_between(path, cum, lo: float, hi: float):
    """The path's segments that overlap walked distances ``lo..hi`` (pixels): their starts,
    ends and the walked distances at both (numpy arrays), None when there are none."""
    import numpy as np

    P = np.asarray(path, dtype=float)
    C = np.asarray(cum, dtype=float)
    keep = (C[1:] >= lo - 1e-9) & (C[:-1] <= hi + 1e-9)
    if not keep.any():
        return None
    return P[:-1][keep], P[1:][keep], C[:-1][keep], C[1:][keep]


# metres: a foot on a segment of the path is the door's foot when no point of the path is
# nearer by more than this. The taut path bends by a few degrees round seating, and a vertex
# just past a door can lie a few centimetres nearer it than the segment the walker passes it
# on (a 200 m concourse: 0.05 m), though the door lies outside the wedge of no bend there.
FOOT_TIE_M = 0.25


def _nearest_many(path, cum, pts, lo: float, hi: float, tie_px: float = 0.0) -> list:
    """:func:`_nearest_on` for many points at once (numpy), each with how far (pixels) its
    foot would fall beyond its segment's ends; a real foot (none) within ``tie_px`` of the
    nearest point is taken instead of a nearer vertex's."""
    import numpy as np

    if not pts:
        return []
    seg = _segments_between(path, cum, lo, hi)
    if seg is None:
        return [None] * len(pts)
    A, B, c0, c1 = seg                                             # S x 2, S x 2, S, S
    Q = np.asarray(pts, dtype=float)[:, None, :]                  # D x 1 x 2
    d = B - A                                                     # S x 2
    L2 = (d * d).sum(axis=1)
    t = np.where(L2 > 0, ((Q - A) * d).sum(axis=2) / np.where(L2 > 0, L2, 1.0), 0.0)
    # how far (pixels) beyond its segment's ends each foot would fall unclamped
    over = np.maximum(np.maximum(-t, t - 1.0), 0.0) * np.sqrt(L2)
    t = np.clip(t, 0.0, 1.0)
    s = c0 + t * (c1 - c0)                                        # D x S
    s = np.clip(s, lo, hi)
    t = np.where(c1 > c0, (s - c0) / np.where(c1 > c0, c1 - c0, 1.0), 0.0)
    F = A + t[..., None] * d                                      # D x S x 2
    dist = np.hypot(*(F - Q).transpose(2, 0, 1))
    j = dist.argmin(axis=1)
    r = np.arange(len(pts))
    # at a vertex both segments give the foot: the smaller overshoot is the foot's
    best = dist[r, j][:, None]
    ov = np.where(dist <= best + 1e-6, over, np.inf).min(axis=1)
    if tie_px > 0:
        # a real foot nearly as near as a vertex whose feet both overshoot: the door is
        # passed on that segment
        real = np.where((over <= 1e-6) & (dist <= best + tie_px), dist, np.inf)
        k = real.argmin(axis=1)
        swap = (ov > 1e-6) & np.isfinite(real[r, k])
        j = np.where(swap, k, j)
        ov = np.where(swap, 0.0, ov)
    return [(float(dist[i, k]), float(s[i, k]), (float(F[i, k, 0]), float(F[i, k, 1])),
             float(ov[i]))
            for i, k in zip(r, j)]


# A door is beside the walk, not down a side way, when the open space between it and the
# walker runs along the walk at least this fraction of the way to it (docs/angles.md).
BESIDE_RUN = 0.5
# ... which a door this near (metres) is without looking: a side way it could be down would
# be under 1 m wide (BESIDE_RUN of 2 m), narrower than a corridor one is sent along.
BESIDE_NEAR_M = 2.0


def _beside(labels, c, f, h, near_px: float) -> bool:
    """Is the door at ``c`` (pixels) beside the walker at ``f`` heading ``h``, not at the
    end of a side corridor seen across a junction? Somewhere on the line between them the
    free space (labels > 0) runs along the heading, unbroken through that point, for at
    least :data:`BESIDE_RUN` of the distance between them: in a corridor or a hall it runs
    on along the walk; down a side corridor deeper than twice its width it does not. A door
    within ``near_px`` (:data:`BESIDE_NEAR_M`) is beside the walker without looking."""
    import numpy as np

    d = math.dist(c, f)
    hn = math.hypot(*h)
    if d <= near_px or hn < 1e-9:
        return True
    ux, uy = h[0] / hn, h[1] / hn
    need = BESIDE_RUN * d
    half = int(math.ceil(need)) + 1
    t = np.arange(-half, half + 1, dtype=float)
    H, W = labels.shape
    for q in (0.5, 0.35, 0.65, 0.2):
        # the line along the heading through the point ``q`` of the way to the door
        x0, y0 = f[0] + (c[0] - f[0]) * q, f[1] + (c[1] - f[1]) * q
        cols = np.minimum(np.maximum((x0 + t * ux + 0.5).astype(np.intp), 0), W - 1)
        rows = np.minimum(np.maximum((y0 + t * uy + 0.5).astype(np.intp), 0), H - 1)
        line = labels[rows, cols] > 0
        if not line[half]:
            continue
        back, ahead = line[half::-1], line[half:]
        # unbroken run through the point: to the first wall pixel either way
        lo = half if back.all() else int(np.argmin(back)) - 1
        hi = half if ahead.all() else int(np.argmin(ahead)) - 1
        if lo + hi >= need:
            return True
    return False


# A door passed lies in a wall of the corridor being walked: its centre no farther from the
# walker than that corridor's full width there plus this (metres). The door's centre sits in
# the middle of its opening, half a wall (up to 0.15 m for a 0.3 m wall) behind the wall's
# face; the rest is the face's pixel noise on a scan. A door of a parallel corridor lies at
# least a band of rooms (2 m and more) beyond the walked corridor's wall, one at the end of
# a side link a link's length (docs/angles.md, "In the walked corridor's wall").
WALL_ALLOW_M = 0.5


def _walked_edt(model: PlanModel, walked_labels: set[int]):
    """The distance (pixels) of each pixel of the walker's spaces (``walked_labels``) to the
    nearest pixel outside them (a wall, another space); 0 outside. An obstacle inside them
    (seating, a pillar, a kiosk: a patch of no space, enclosed by theirs, with no other space
    in it) is of their space here: the space is as wide as its walls. A block of rooms that a
    ring of corridor encloses is not (its rooms are other spaces). Cached."""
    import numpy as np
    from scipy import ndimage

    c = _cache(model).setdefault("walked_edt", {})
    key = frozenset(walked_labels)
    if key not in c:
        labels = np.asarray(model.labels)
        mask = np.isin(labels, list(key))
        holes, n = ndimage.label(~mask)
        if n:
            # a patch touching the image's edge is outside; one holding another space's
            # pixels is a block of rooms
            bad = np.zeros(n + 1, dtype=bool)
            bad[0] = True
            for edge in (holes[0, :], holes[-1, :], holes[:, 0], holes[:, -1]):
                bad[np.unique(edge)] = True
            bad[np.unique(holes[labels > 0])] = True
            mask |= ~bad[holes]
        c[key] = ndimage.distance_transform_edt(mask)
    return c[key]


def in_walked_wall(edt, f, c, allow_px: float) -> bool:
    """Is the door centred at ``c`` (pixels) in a wall of the space the walker at ``f``
    walks, not beyond it? Its distance from ``f`` is at most that space's full width there
    plus ``allow_px``: twice the widest free half-width ``edt`` shows near the walker (on the
    line from ``f`` towards the door up to the first pixel outside the walker's space: a
    corridor's half-width at its centre line; else within half the distance to the door of
    ``f``: a hall's half-width, when the walker enters it by a corner). A door of a parallel
    corridor behind a band of rooms, or at the end of a side link across a junction, is
    farther (audit 4, lab_a_scan Z -> AE: doors 4.1 m from a walk in a 2.2 m corridor)."""
    import numpy as np

    d = math.dist(f, c)
    n = max(2, int(math.ceil(d)) + 1)
    t = np.arange(n) * (1.0 / (n - 1))
    H, W = edt.shape
    cols = np.minimum(np.maximum(np.rint(f[0] + (c[0] - f[0]) * t).astype(int), 0), W - 1)
    rows = np.minimum(np.maximum(np.rint(f[1] + (c[1] - f[1]) * t).astype(int), 0), H - 1)
    v = edt[rows, cols]
    inside = v > 0
    if not inside.any():
        return True       # the labels do not show the walker's space here: no judgement
    i0 = int(np.argmax(inside))
    run = inside[i0:]
    i1 = i0 + (int(np.argmin(run)) if not run.all() else len(run))
    if d <= 2.0 * float(v[i0:i1].max()) + allow_px:
        return True
    r = 0.5 * d
    x0, x1 = max(int(f[0] - r), 0), min(int(f[0] + r) + 1, W)
    y0, y1 = max(int(f[1] - r), 0), min(int(f[1] + r) + 1, H)
    if x0 >= x1 or y0 >= y1:
        return False
    win = edt[y0:y1, x0:x1]
    yy, xx = np.ogrid[y0:y1, x0:x1]
    disc = (xx - f[0]) ** 2 + (yy - f[1]) ** 2 <= r * r
    return d <= 2.0 * float(win[disc].max(initial=0.0)) + allow_px


def _abreast_many(path, cum, pts, normals, lo: float, hi: float) -> list:
    """Where the walker comes abreast of each door: for door centre ``pts[i]`` (pixels)
    with unit normal ``normals[i]`` (out of its opening), the point of the path between
    walked distances ``lo`` and ``hi`` that crosses the line through the door along its
    normal, on the side the door opens to, nearest the door: ``(distance, walked distance,
    point)``, None when the walker never draws level with it (a door on the wall ahead, on a
    side corridor's wall, or beyond the stretch). In the door's own wall's frame, so a walker
    crossing a hall steeply towards a far door still passes the doors of that wall in order."""
    import numpy as np

    if not pts:
        return []
    seg = _segments_between(path, cum, lo, hi)
    if seg is None:
        return [None] * len(pts)
    A, B, c0, c1 = seg                                             # S x 2, S x 2, S, S
    Q = np.asarray(pts, dtype=float)[:, None, :]                    # D x 1 x 2
    N = np.asarray(normals, dtype=float)[:, None, :]                # D x 1 x 2
    W = np.concatenate([-N[..., 1:], N[..., :1]], axis=2)           # along the door's wall
    ga = ((A - Q) * W).sum(axis=2)                                  # D x S
    gb = ((B - Q) * W).sum(axis=2)
    den = ga - gb
    cross = (ga * gb <= 0) & (np.abs(den) > 1e-12)
    t = np.where(cross, ga / np.where(cross, den, 1.0), 0.0)
    F = A + t[..., None] * (B - A)                                  # D x S x 2
    s = c0 + t * (c1 - c0)
    front = ((F - Q) * N).sum(axis=2)                               # >0: on its open side
    ok = cross & (s >= lo - 1e-9) & (s <= hi + 1e-9) & (front > 0)
    dist = np.where(ok, np.hypot(*(F - Q).transpose(2, 0, 1)), np.inf)
    j = dist.argmin(axis=1)
    out = []
    for i, k in enumerate(j):
        if not np.isfinite(dist[i, k]):
            out.append(None)
        else:
            out.append((float(dist[i, k]), float(s[i, k]), (float(F[i, k, 0]), float(F[i, k, 1]))))
    return out


def _way_from(chain: list, i: int, min_px: float):
    """The direction (pixel vector) from ``chain[i]`` to the first later point of ``chain``
    at least ``min_px`` from it (the way the walk leaves there); None when there is none."""
    p = chain[i]
    for r in chain[i + 1:]:
        if math.dist(p, r) >= min_px:
            return (r[0] - p[0], r[1] - p[1])
    return None


#: Metres: a door whose centre lies within this of straight across from the door walked
#: through just before a turn (along the new way) is across it, not behind it: perception
#: places a door's centre to a pixel or two (5-10 cm at 0.05 m/px), and two doors drawn
#: face to face are told as the generator's truth counts them, the one across passed
#: first after the turn (kbs.doors.doors_along_path).
ACROSS_M = 0.1


def behind_start(q, way, c, across_px: float) -> bool:
    """Is the door centred at ``c`` behind a walker who starts at ``q`` heading ``way``
    (pixels), or straight across from their own door? Its centre less than ``across_px``
    ahead of the start along the way walked: the walker turns away from a door behind them
    on stepping out of their room, and one straight across (most of its opening in front of
    their own door) is where they stand, not a door they pass. The generator's truth counts
    the doors projected onto the path after its start node, not one projected onto it
    (audit 4, lab_a_scan Z -> AE: the next room's door 2.9 m behind Z's was "passed")."""
    n = math.hypot(*way)
    if n < 1e-9:
        return False
    return ((c[0] - q[0]) * way[0] + (c[1] - q[1]) * way[1]) / n < across_px


def doors_along_path(model: PlanModel, nodes: list[str], path, restarts, end: int,
                     target: Door | None = None, ignore_tags=(),
                     stations: list[float] | None = None, ahead=None) -> list[PathDoor]:
    """The doors the walker passes along the walked ``path`` (pixel polyline of the route
    ``nodes``, ``model.labels`` needed), in walking order, up to the route's node ``end``
    (where the arrival begins). Counting stretches begin at the route indices ``restarts``
    (the first at the walk start); a door belongs to the stretch its foot falls in (one at
    a stretch's first node is seen after the turn). The door the route leaves a room by is
    not counted, nor one it goes through into a room it only crosses, nor doors tagged
    ``ignore_tags`` (never ``target``). The target door is the one walked into: its side is
    where its wall lies for the walker arriving there, or :data:`AHEAD` when that wall faces
    them (:func:`door_ahead`, ``ahead`` = ``(ahead_deg, ahead_back_m, ahead_offset_m)``;
    None: never)."""
    path = [tuple(map(float, p)) for p in path]
    labels = model.labels
    if labels is None or len(path) < 2 or end < 1:
        return []
    import numpy as np

    labels = np.asarray(labels)
    m = model.scale.m_per_px
    cum = _path_cum(path)
    # the route's node chain as walked: a room passed through at the point its walk turns
    # in (walk_points), not at its label point (which may lie beyond the corner, on the
    # hall's centre line: the count's restart there came after the doors passed along the
    # hall, a right turn inside the hall read as a left one, and the door ahead at the
    # hall's far end was judged from a diagonal leg)
    chain = walk_points(model, nodes, ahead[0] if ahead is not None else FACING_DEG)
    st = stations if stations is not None else node_stations(path, chain)
    first = walk_start(model, nodes)
    if end <= first:
        return []
    bounds = sorted({first} | {i for i in restarts if first < i <= end})
    lo_s, hi_s = st[first], st[end]
    back = SIDE_BACK_M / m
    near = BESIDE_NEAR_M / m
    passed = doors_passed_through(model, nodes, end, first)
    # where each counting stretch begins on the walked path: the walk's start, a door passed
    # through at its node, a turn at the walked path's corner when that lies beyond the
    # node (a hall's centre-line junction can lie metres before the corner the walker turns
    # at: a door between them is passed before the turn, not after it)
    bst = [st[first]]
    for k in range(1, len(bounds)):
        b = bounds[k]
        if b in passed:
            bst.append(st[b])
            continue
        reach = max(2.0 * float(model.nodes[nodes[b]].clearance_m or 0.0), BESIDE_NEAR_M) / m
        nxt = st[bounds[k + 1]] if k + 1 < len(bounds) else hi_s
        # at or after the node's station: before it, the corner rule below (a door just past
        # a turn in the wall along the way before) judges a door at a corner the taut path
        # cuts (willow room L -> BD: a door in the end wall of the way before, at the corner,
        # was counted after the turn when the restart moved back to the cut)
        bst.append(walked_corner(path, cum, st[b], st[b], min(st[b] + reach, nxt),
                                 _turn_sign(model, nodes, bounds[k - 1], b,
                                            bounds[k + 1] if k + 1 < len(bounds) else end,
                                            chain)))
    walked_spaces = walker_spaces(model, nodes, first, end)
    through: set[str] = set()
    for i in range(len(nodes)):
        through |= _walked_into(model, nodes, i)
        if i != len(nodes) - 2:
            through |= _walked_out_of(model, nodes, i)
    if first > 0:
        through |= {d.id for d in doors_at(model).get(nodes[first], ())}
    # the doors passed through are walked through, not passed; after one, only doors onto
    # the spaces beyond it are counted (one back on its far side never is)
    through |= set(passed.values())
    beyond = {i: spaces_after_door(model, nodes, i, end) for i in passed}

    def onto_stretch(d, k: int) -> bool:
        t = max((i for i in passed if i <= bounds[k]), default=None)
        return t is None or bool(beyond[t] & set(d.spaces))

    ignore = set(ignore_tags)
    # the stretch's segments (with a little slack before its start: a door at the corner)
    lab_of = {sid: sp.label for sid, sp in model.spaces.items()}
    walked_labels = {lab_of[s] for s in walked_spaces if s in lab_of}
    cos_facing = math.cos(math.radians(90.0 - FACING_DEG))
    xs = [p[0] for p in path]
    ys = [p[1] for p in path]
    span = max(max(xs) - min(xs), max(ys) - min(ys))
    box = (min(xs) - span, min(ys) - span, max(xs) + span, max(ys) + span)
    # the stretch ends where the walker reaches the target door (its foot on the path, which
    # in a hall may lie beyond its node on another strand), else at the node ``end``
    top = hi_s
    if target is not None:
        tb = _nearest_on(path, cum, target.centre_px, lo_s, cum[-1])
        if tb is not None:
            top = max(hi_s, tb[1])
    out: list[PathDoor] = []
    cands = []
    for d in model.doors.values():
        is_target = target is not None and d.id == target.id
        if not is_target:
            if d.node is None or d.id in through or ignore & set(d.tags):
                continue
            if not walked_spaces & set(d.spaces):
                continue
        c = d.centre_px
        if box[0] <= c[0] <= box[2] and box[1] <= c[1] <= box[3]:
            cands.append(d)
    normals = [door_normal(model, d, walked_labels) for d in cands]
    # passed only in a wall of the corridor walked (not a parallel corridor's, not at the end
    # of a side link) and, leaving a room, not behind its door (docs/angles.md)
    allow = WALL_ALLOW_M / m
    way0 = _way_from(chain, first, back) if first > 0 else None
    # the space walked as wide as its walls: the walker's spaces with every corridor's (one
    # distance transform for all the routes that walk no room: it costs a quarter of a
    # second on a 1000 x 1000 px plan; another corridor is beyond a wall anyway)
    wall_labels = walked_labels | {sp.label for sp in model.spaces.values()
                                   if sp.kind == "corridor"}

    def beside_walk(d, f, s: float) -> bool:
        # straight across: its centre within a quarter of its width of the start's line;
        # looked at where the foot is at the start (within a stride of it, where the foot
        # of a door behind is clamped), not after the walk has turned
        if way0 is not None and s < lo_s + back and behind_start(
                chain[first], way0, d.centre_px, 0.25 * d.width_m / m):
            return False
        # a door within BESIDE_NEAR_M is in the walked wall without looking (as for
        # _beside: another corridor's wall that near would be behind under 1 m of room)
        if math.dist(f, d.centre_px) <= near:
            return True
        return in_walked_wall(_walked_edt(model, wall_labels), f, d.centre_px, allow)
    feet = _nearest_many(path, cum, [d.centre_px for d in cands], lo_s, top, FOOT_TIE_M / m)

    def stretch_heading(s: float):
        k = 0
        for q, b0 in enumerate(bst):
            if s >= b0 - 1e-9:
                k = q
        a, b = _heading(path, cum, s, back, bst[k], bst[k + 1] if k + 1 < len(bst) else top)
        return k, a, b

    def leg(i: int, step: int):
        # the centre line's heading from route node i to the next distinct one that way
        # (on the chain as walked: a room passed through where its walk turns)
        p = chain[i]
        for q in range(i + step, len(nodes) if step > 0 else -1, step):
            r = chain[q]
            if math.dist(p, r) > 1e-6:
                return (r[0] - p[0], r[1] - p[1]) if step > 0 else (p[0] - r[0], p[1] - r[1])
        return None

    def counted_in(k: int, s: float, n, d) -> int:
        # a door at a corner, passed just after the turn, in a wall along the corridor
        # before it rather than the one after (the end wall of the way before) is one of
        # the stretch before: "the 1st door on your left" after a turn is in a wall along
        # the new way. The corridors' own headings (the centre line), since the taut path
        # may cut across the corner into the target's door
        if k == 0 or n is None or s - bst[k] > near:
            return k
        h0, h1 = leg(bounds[k], -1), leg(bounds[k], 1)
        if h0 is None or h1 is None:
            return k
        # no corner there (the restart is a door passed through straight on, both legs one
        # line; under rules/routing.toml's turning_threshold_deg, 15, a bend is no turn):
        # the comparison below would be a tie broken by pixel noise; the door is after it
        if abs(h0[0] * h1[1] - h0[1] * h1[0]) < math.sin(math.radians(15.0)) * \
                math.hypot(*h0) * math.hypot(*h1) and h0[0] * h1[0] + h0[1] * h1[1] > 0:
            return k
        along0 = abs(n[0] * h0[0] + n[1] * h0[1]) / math.hypot(*h0)
        along1 = abs(n[0] * h1[0] + n[1] * h1[1]) / math.hypot(*h1)
        if along1 > along0:
            return k - 1
        # in the end wall of the way before but behind the turn, its opening wholly on the
        # far side of the corner from the new way (hotel_L2 #L2-06 -> #L2-11: L2-12's door
        # 0.8 m east of the junction the walker turns west at): seen ahead before the turn,
        # never passed after it
        q, e = chain[bounds[k]], d.centre_px
        back_px = ((e[0] - q[0]) * h1[0] + (e[1] - q[1]) * h1[1]) / math.hypot(*h1)
        if back_px < -0.5 * d.width_m / m:
            return k - 1
        # stepping through a door into the corridor and turning at once, a door across the
        # corridor whose centre lies behind the door walked through, along the new way, is
        # straight ahead of the walker before the turn and never passed after it (the
        # corridors' junction, where the restart is, may lie past the door walked through:
        # a T whose stem's door is 0.3-0.6 m off its axis counted the door across as the
        # 1st on the left for a right turn, tests/test_doors_across_a_door_walked_through.py)
        # (the door walked through within the corridor's width before the turn's node)
        t = max((i for i in passed if bounds[k - 1] <= i < bounds[k]), default=None)
        if t is None or st[bounds[k]] - st[t] > max(2.0 * float(
                model.nodes[nodes[bounds[k]]].clearance_m or 0.0), BESIDE_NEAR_M) / m:
            return k
        # (by more than ACROSS_M: one straight across, as perception places two door
        # centres, is after the turn, as the generator's truth counts it: a suite's hall
        # whose first door faces the front door 2.5 cm off)
        g = model.doors[passed[t]].centre_px
        back_px = ((e[0] - g[0]) * h1[0] + (e[1] - g[1]) * h1[1]) / math.hypot(*h1)
        return k - 1 if back_px < -ACROSS_M / m else k

    later: list[int] = []
    for i, d in enumerate(cands):
        is_target = target is not None and d.id == target.id
        c = d.centre_px
        n = normals[i]
        if is_target:
            best = _nearest_on(path, cum, c, lo_s, cum[-1])
            if best is None:
                continue
            s = min(best[1], top)
            k, a, b = stretch_heading(s)
            # the heading is the walker's as they come up to it: the path before the door
            # node (where the walk along the corridor ends), not the step into the doorway
            arr = min(s, hi_s)
            fa = _point_at(path, cum, max(arr - back, bst[k]))
            fb = _point_at(path, cum, arr)
            if math.dist(fa, fb) > 0.25 * back:
                a, b = fa, fb
            h = (b[0] - a[0], b[1] - a[1])
            # the door walked into: the side its wall lies on, seen arriving there
            # (without ``ahead``, the picture's count: the doors.toml defaults; the picture
            # labels the target with the answer's own side anyway)
            side = target_side(a, b, c, n, ahead[0] if ahead is not None else FACING_DEG,
                               (ahead[2] if ahead is not None else 0.5) / m,
                               0.5 * d.width_m / m)
            # the last leg judged on the chain as walked: a room passed through at the
            # point its walk turns in (walk_points), not at its label point
            if door_ahead(model, nodes, end, d, ahead, walked_heading=h, normal=n,
                          leg_start=bounds[k], pts=chain):
                side = AHEAD
            out.append(PathDoor(d.id, round(s, 6), side, k))
            continue
        allowed = walked_labels | {lab_of[x] for x in d.spaces if x in lab_of}
        placed = None
        # passed at the foot of its perpendicular on the path: a real foot (not a stretch's
        # clamped end), the door facing across the path, towards it ...
        facing = True
        if feet[i] is not None and feet[i][3] <= back:
            dd, s, f, _ = feet[i]
            k, a, b = stretch_heading(s)
            h = (b[0] - a[0], b[1] - a[1])
            hn = math.hypot(*h) or 1.0
            ok = True
            if dd > 1e-6:
                v = ((c[0] - f[0]) / dd, (c[1] - f[1]) / dd)
                ok = abs(v[0] * h[0] + v[1] * h[1]) / hn <= cos_facing
            if ok and n is not None:
                facing = abs(n[0] * h[0] + n[1] * h[1]) / hn <= cos_facing
                # towards it: the walker on its open side, or brushing its opening (the taut
                # path may cut into a door's recess by up to half its width, where seating
                # squeezes a hall's centre line against the wall)
                ok = facing and ((f[0] - c[0]) * n[0] + (f[1] - c[1]) * n[1]
                                 >= -0.5 * d.width_m / m)
                if not facing:
                    later.append(i)      # a real foot; only its facing fails
            if ok and _clear_between(labels, c, f, allowed) and _beside(labels, c, f, h, near) \
                    and beside_walk(d, f, s):
                placed = (s, k, a, b)
        if placed is not None:
            s, k, a, b = placed
            # on the side its wall lies on for the walker there (the same as where the door
            # lies, unless the path brushes its opening)
            h = (b[0] - a[0], b[1] - a[1])
            side = side_of((0.0, 0.0), h, (-n[0], -n[1])) if n is not None else side_of(a, b, c)
            k = counted_in(k, s, n, d)
            if onto_stretch(d, k):
                out.append(PathDoor(d.id, round(s, 6), side, k))
    # ... else where the walker draws level with it along its wall (a path crossing a hall
    # steeply towards a far door passes the doors of that wall on the way)
    level = _abreast_many(path, cum, [cands[i].centre_px for i in later],
                          [normals[i] for i in later], lo_s, top)
    for i, hit in zip(later, level):
        d = cands[i]
        if hit is None:
            continue
        dd, s, f = hit
        if _clear_between(labels, d.centre_px, f,
                          walked_labels | {lab_of[x] for x in d.spaces if x in lab_of}):
            k, a, b = stretch_heading(s)
            k = counted_in(k, s, normals[i], d)
            if _beside(labels, d.centre_px, f, (b[0] - a[0], b[1] - a[1]), near) \
                    and beside_walk(d, f, s) and onto_stretch(d, k):
                out.append(PathDoor(d.id, round(s, 6), side_of(a, b, d.centre_px), k))
    out.sort(key=lambda p: (p.s_px, p.door != (target.id if target else None), p.door))
    if target is not None:
        # nothing is passed after the door walked into
        ts = next((p.s_px for p in out if p.door == target.id), None)
        if ts is not None:
            out = [p for p in out if p.s_px <= ts]
    return out


@dataclass(frozen=True)
class PassedDoor:
    """A door the walker passes (or enters the target by) at route index ``index``: its
    ``side`` and ``label`` (``L2`` = the 2nd door on the left since counting restarted)."""

    door: str
    index: int
    side: str
    label: str


def passed_doors(model: PlanModel, nodes: list[str], restarts, path=None) -> list[PassedDoor]:
    """The doors along a route in walking order with the labels of its picture: counting
    restarts at the route indices ``restarts`` (where the turn steps begin, as
    ``doors.last_corridor = "since_last_turning"`` counts), and a door at a restart index is
    seen after the turn. The door the route leaves a room by is not counted, nor one it
    goes through into a room it only crosses; the door it enters the target by is. Sides
    as :func:`walk_heading` gives them."""
    restarts = set(restarts)
    if path is not None and model.labels is not None and len(path) >= 2:
        # beside the walked path (doors_along_path), as the engine counts them
        out: list[PassedDoor] = []
        counts: dict = {}
        index = {n: i for i, n in reversed(list(enumerate(nodes)))}
        for p in doors_along_path(model, nodes, path, restarts, approach_end(model, nodes),
                                  target_door(model, nodes, approach_end(model, nodes))):
            c = counts.setdefault(p.stretch, {"left": 0, "right": 0})
            c[p.side] += 1
            out.append(PassedDoor(p.door, index.get(model.doors[p.door].node, -1), p.side,
                                  f"{p.side[0].upper()}{c[p.side]}"))
        return out
    at = doors_at(model)
    counts = {"left": 0, "right": 0}
    out: list[PassedDoor] = []
    s0 = walk_start(model, nodes)
    end = approach_end(model, nodes)
    passed = doors_passed_through(model, nodes, end, s0)
    onto = None
    for i, nid in enumerate(nodes):
        if i in restarts:
            counts = {"left": 0, "right": 0}
        if i in passed:
            onto = spaces_after_door(model, nodes, i, end)
        if i <= s0 or not at.get(nid):
            continue
        a, b = walk_heading(model, nodes, i, forward=i in restarts)
        # doors walked through are not passed: out of a room, or into one only crossed
        # (the door into the target is counted, as the text counts it), or one passed
        # through; after that, only doors onto the spaces beyond it
        through = _walked_into(model, nodes, i)
        if i != len(nodes) - 2:
            through |= _walked_out_of(model, nodes, i)
        if i in passed:
            through.add(passed[i])
        for d in sorted(at[nid], key=lambda d: (_along(a, b, d.centre_px), d.id)):
            if d.id in through or (onto is not None and i < end and not onto & set(d.spaces)):
                continue
            side = side_of(a, b, d.centre_px)
            counts[side] += 1
            out.append(PassedDoor(d.id, i, side, f"{side[0].upper()}{counts[side]}"))
    return out
