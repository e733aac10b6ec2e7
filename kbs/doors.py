"""Door counting on the last corridor of a route (the paper's Algorithm 10, any orientation).

The last corridor is the stretch of the route the walker is on when they reach the target
door: after the route's last turning (``since_last_turning``) or the trailing edges of the
target door's corridor (``same_corridor``), as ``rules/doors.toml`` says. Each door whose
node lies on that stretch gets its side for someone walking the route
(``cognitive_map.side_of`` on pixel ``(col, row)`` coordinates, so it is right whichever
way the corridor is walked) and its position in walking order; the target door's ordinal is
its rank among the doors on its side. Doors further along the same corridor (beyond the
target) are counted too, for "3rd of 5".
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


def walk_start(model: PlanModel, nodes: list[str]) -> int:
    """Index where corridor walking begins: the door node by which the route leaves the
    origin's room, else the origin itself. The origin may be the room's centre or any place
    inside the room (an entrance in a suite), joined to its door by room and doorway edges;
    the origin room's own door is not one the walker passes."""
    doors = doors_at(model)
    for i in range(len(nodes) - 1):
        e = _edge_between(model, nodes[i], nodes[i + 1])
        if e is None or e.kind not in ("doorway", "room"):
            break
        if e.kind == "doorway" and nodes[i + 1] in doors:
            return i + 1
    return 0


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
    indices counted as turnings."""
    if mode == "same_corridor" and end >= 1:
        last = _edge_between(model, nodes[end - 1], nodes[end])
        cid = last.corridor if last is not None else None
        s = end
        while s >= 1 and cid is not None:
            e = _edge_between(model, nodes[s - 1], nodes[s])
            if e is None or e.kind != "corridor" or e.corridor != cid:
                break
            s -= 1
        return s if s < end else end - 1
    before = [i for i in turnings if i < end]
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


def seen_doors(model: PlanModel, nodes: list[str], cum_m: list[float], start: int, end: int,
               target: Door | None, ignore_tags=()) -> list[SeenDoor]:
    """Doors with nodes on the last corridor, in walking order, each with its side; the
    target door is marked. The stretch runs from the turning node ``start`` (a door right at
    the corner counts) to ``end``; without a turning it starts after the walk start (never
    the origin's own door). Doors tagged ``ignore_tags`` are left out (never the target), and
    so is a door the route goes through into a room it only crosses."""
    at = doors_at(model)
    ignore = set(ignore_tags)
    out = []
    s0 = walk_start(model, nodes)
    for i in range(max(start, s0 + 1), end + 1):
        here = at.get(nodes[i], ())
        if not here:
            continue
        a, b = walk_heading(model, nodes, i, forward=(i == start and i > s0))
        through = _walked_into(model, nodes, i) | _walked_out_of(model, nodes, i)
        for d in here:
            is_target = target is not None and d.id == target.id
            if not is_target and (ignore & set(d.tags) or d.id in through):
                continue
            out.append(SeenDoor(door=d.id, node=nodes[i], index=i, side=side_of(a, b, d.centre_px),
                                position_m=round(cum_m[i] + _along(a, b, d.centre_px), 3),
                                target=is_target, name=d.name))
    out.sort(key=lambda s: (s.position_m, s.index))
    return out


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


@dataclass(frozen=True)
class PassedDoor:
    """A door the walker passes (or enters the target by) at route index ``index``: its
    ``side`` and ``label`` (``L2`` = the 2nd door on the left since counting restarted)."""

    door: str
    index: int
    side: str
    label: str


def passed_doors(model: PlanModel, nodes: list[str], restarts) -> list[PassedDoor]:
    """The doors along a route in walking order with the labels of its picture: counting
    restarts at the route indices ``restarts`` (where the turn steps begin, as
    ``doors.last_corridor = "since_last_turning"`` counts), and a door at a restart index is
    seen after the turn. The door the route leaves a room by is not counted, nor one it
    goes through into a room it only crosses; the door it enters the target by is. Sides
    as :func:`walk_heading` gives them."""
    restarts = set(restarts)
    at = doors_at(model)
    counts = {"left": 0, "right": 0}
    out: list[PassedDoor] = []
    s0 = walk_start(model, nodes)
    for i, nid in enumerate(nodes):
        if i in restarts:
            counts = {"left": 0, "right": 0}
        if i <= s0 or not at.get(nid):
            continue
        a, b = walk_heading(model, nodes, i, forward=i in restarts)
        # doors walked through are not passed: out of a room, or into one only crossed
        # (the door into the target is counted, as the text counts it)
        through = _walked_into(model, nodes, i)
        if i != len(nodes) - 2:
            through |= _walked_out_of(model, nodes, i)
        for d in sorted(at[nid], key=lambda d: (_along(a, b, d.centre_px), d.id)):
            if d.id in through:
                continue
            side = side_of(a, b, d.centre_px)
            counts[side] += 1
            out.append(PassedDoor(d.id, i, side, f"{side[0].upper()}{counts[side]}"))
    return out
