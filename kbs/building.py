"""A building: its levels' plans joined into one graph by their lifts and stairs.

Each level is a plan of its own (perceived, stored and drawn alone); a route between levels
runs on :func:`join_levels`' graph, whose ids are the level's ids qualified by the level
(``L3/N12``, :func:`qualify`). Vertical links come from the places perception tagged with a
``link`` id (an Open-RMF lift's landing on each level it serves, or a lift or stairs an
annotation file names on each floor image): the same id on two levels joins them, level by
level in order of elevation. A lift is entered through its cabin node (kind ``lift``, at the
cabin door, beside its landing), so leaving it gives the walker a heading; a stairs link joins
the landings themselves. A vertical edge has no walking length: its cost is the rule base's
(``routing.toml`` ``[vertical]``), added by :func:`vertical_costs`.

Pure functions over :class:`cognitive_map.PlanModel`; no OpenCV, no experta.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from cognitive_map import Edge, PlanModel

SEP = "/"
VERTICAL_KINDS = ("lift", "stairs")


def qualify(level: str, key: str | None) -> str | None:
    """``L3`` + ``N12`` -> ``L3/N12`` (None stays None)."""
    return None if key is None else f"{level}{SEP}{key}"


def split(key: str) -> tuple[str | None, str]:
    """``L3/N12`` -> ``("L3", "N12")``; an unqualified id -> ``(None, id)``."""
    level, sep, rest = key.rpartition(SEP)
    return (level, rest) if sep else (None, key)


@dataclass
class BuildingModel(PlanModel):
    """The levels of one building as one :class:`PlanModel` for routing. ``levels`` maps a
    level name to its own plan (lowest first); node and edge ids are qualified."""

    levels: dict | None = None
    plan_of_level: dict | None = None

    def level_of(self, key: str) -> str | None:
        return split(key)[0]


def vertical_stops(model: PlanModel) -> dict[str, list[tuple[str, str, str]]]:
    """``{link id: [(kind, node where one boards, landing node)]}`` of one level: a lift is
    boarded at its cabin node (``lift`` kind, named after the link), stairs at the landing."""
    cabins = {n.name: k for k, n in model.nodes.items() if n.kind == "lift" and n.name}
    out: dict[str, list[tuple[str, str, str]]] = {}
    for e in model.entrances.values():
        if not e.link or not e.node:
            continue
        kind = "lift" if "lift" in e.tags else "stairs"
        board = cabins.get(e.link, e.node) if kind == "lift" else e.node
        out.setdefault(e.link, []).append((kind, board, e.node))
    return out


def join_levels(name: str, levels: list[PlanModel]) -> BuildingModel:
    """One graph of ``levels`` (each a PlanModel with ``level`` set, lowest first) and the
    vertical edges of their shared lifts and stairs (kind ``lift``/``stairs``, tagged so,
    0 m long; ``floors`` levels apart, recorded in the edge id ``V:<link>:<a>:<b>``)."""
    nodes, edges, doors, spaces, corridors, turnings, junctions, entrances = ({} for _ in range(8))
    for m in levels:
        lv = m.level
        q = lambda k, lv=lv: qualify(lv, k)  # noqa: E731
        for k, n in m.nodes.items():
            nodes[q(k)] = replace(n, id=q(k), space=q(n.space))
        for k, e in m.edges.items():
            edges[q(k)] = replace(e, id=q(k), u=q(e.u), v=q(e.v), corridor=q(e.corridor))
        for k, d in m.doors.items():
            doors[q(k)] = replace(d, id=q(k), spaces=(q(d.spaces[0]), q(d.spaces[1])),
                                  node=q(d.node), edge=q(d.edge))
        for k, s in m.spaces.items():
            spaces[q(k)] = replace(s, id=q(k), node=q(s.node))
        for k, c in m.corridors.items():
            corridors[q(k)] = replace(c, id=q(k), edges=tuple(q(x) for x in c.edges),
                                      space=q(c.space))
        for k, t in m.turnings.items():
            turnings[q(k)] = replace(t, node=q(t.node), between=(q(t.between[0]), q(t.between[1])))
        for k, j in m.junctions.items():
            junctions[q(k)] = replace(j, node=q(j.node))
        for k, e in m.entrances.items():
            entrances[q(k)] = replace(e, id=q(k), node=q(e.node))
    stops: dict[str, list[tuple[int, str, str]]] = {}
    for i, m in enumerate(levels):
        for link, found in vertical_stops(m).items():
            kind, board, _ = found[0]
            stops.setdefault(link, []).append((i, kind, qualify(m.level, board)))
    for link, at in stops.items():
        at.sort()
        # a lift rides from any level it serves to any other (one wait); stairs go a floor
        # at a time
        pairs = ([(x, y) for i, x in enumerate(at) for y in at[i + 1:]] if at[0][1] == "lift"
                 else list(zip(at, at[1:])))
        for (ia, kind, a), (ib, _, b) in pairs:
            eid = f"V:{link}:{levels[ia].level}:{levels[ib].level}"
            pa, pb = nodes[a].px, nodes[b].px
            clear = min(nodes[a].clearance_m, nodes[b].clearance_m) if kind == "stairs" else 1.0
            edges[eid] = Edge(eid, a, b, 0.0, clear, (pa, pb), kind=kind, tags=frozenset({kind}))
    first = levels[0]
    return BuildingModel(
        name=name, source=first.source, shape=first.shape, scale=first.scale,
        robot_radius_m=first.robot_radius_m, nodes=nodes, edges=edges, doors=doors,
        spaces=spaces, corridors=corridors, turnings=turnings, junctions=junctions,
        entrances=entrances, labels=None, levels={m.level: m for m in levels},
        plan_of_level={m.level: m.name for m in levels})


def floors_apart(model: BuildingModel, edge: Edge) -> int:
    """How many levels a vertical edge spans (1 for neighbouring levels)."""
    order = list(model.levels or {})
    a, b = model.level_of(edge.u), model.level_of(edge.v)
    return abs(order.index(a) - order.index(b)) if a in order and b in order else 1


def vertical_costs(model: PlanModel, edge_ids: list[str], fwd, bwd, vertical: dict) -> int:
    """Give every vertical edge its cost in metres-equivalent (``vertical`` is the rule
    base's ``[vertical]``: ``lift_wait_m`` + ``lift_per_floor_m`` per floor, or
    ``stairs_per_floor_m`` per floor), in place in the ``fwd``/``bwd`` cost arrays (closed
    directions stay closed). Returns how many edges were priced."""
    if not isinstance(model, BuildingModel):
        return 0
    n = 0
    for j, eid in enumerate(edge_ids):
        e = model.edges[eid]
        if e.kind not in VERTICAL_KINDS:
            continue
        floors = floors_apart(model, e)
        cost = (vertical["lift_wait_m"] + vertical["lift_per_floor_m"] * floors if e.kind == "lift"
                else vertical["stairs_per_floor_m"] * floors)
        for arr in (fwd, bwd):
            if arr[j] != float("inf"):
                arr[j] = max(cost, 1e-6)
        n += 1
    return n



def vertical_positions(model: PlanModel, edge_ids: list[str]) -> list[int]:
    """Positions ``k`` along a route (edge ``k`` joins route nodes ``k`` and ``k+1``) where
    it changes level."""
    return [k for k, eid in enumerate(edge_ids) if model.edges[eid].kind in VERTICAL_KINDS]


def turn_angles_by_level(turn_angles, px, seg_m, merge_within_m: float, anchor,
                         rides: list[int], cabins: tuple[int, ...] = ()):
    """:func:`kbs.routing.turn_angles` measured on each level's stretch of a route alone
    (pixels of different levels are different drawings); no turn at either end of a level
    change, nor at the landing before a lift cabin (``cabins``: the ride positions boarded
    at a cabin): stepping into a lift is no turning; the heading after it is the one the
    walker leaves the lift (or the stairs) with."""
    import numpy as np

    n = len(px)
    out = np.zeros(max(n - 2, 0))
    if not rides:
        return turn_angles(px, seg_m, merge_within_m, anchor)
    starts = [0] + [k + 1 for k in rides]
    stops = [k + 1 for k in rides] + [n]
    for a, b in zip(starts, stops):
        if b - a >= 3:
            piece = turn_angles(px[a:b], seg_m[a:b - 1], merge_within_m, anchor[a:b])
            out[a:b - 2] = piece          # node a+1+i has angle out[a+i]
    for k in rides:
        for node in ((k - 1, k, k + 1) if k in cabins else (k, k + 1)):
            if 1 <= node <= n - 2:
                out[node - 1] = 0.0
    return out


def ride_steps(model: PlanModel, nodes: list[str], rides: list[int], compose, rules,
               cum_m: list[float], end: int, directions, origin_name: str,
               landmarks: dict[str, str] | None = None) -> list:
    """Steps of a route that changes level: each level's stretch worded by ``compose``
    (:func:`kbs.directions.compose_steps`, with the ``landmarks`` beside its turns), joined
    by a ride step (``take Lift1 up to L3``, kind ``lift`` or ``stairs``); the first step
    after a ride says leaving the lift (``text.leave_walk``), and takes in a turn made right
    at its door (``text.leave_turn``). The lift or stairs just left is no landmark of the
    turns after it (the walker has just stepped out of it); the one to be taken names the
    turn to it."""
    from kbs.answer import Step
    from kbs.directions import metres
    from kbs.rulebase import fill

    landmarks = landmarks or {}
    if not rides:
        return compose(nodes, cum_m, end, directions, rules, origin_name, landmarks)
    order = list(getattr(model, "levels", {}) or {})
    steps: list = []
    # consecutive links (stairs a floor at a time) are one ride
    groups: list[list[int]] = []
    for k in rides:
        if groups and k == groups[-1][-1] + 1:
            groups[-1].append(k)
        else:
            groups.append([k])
    rides = [g[0] for g in groups]
    last = {g[0]: g[-1] for g in groups}
    pieces = [(a0, k) for a0, k in zip([0] + [last[k] + 1 for k in rides], rides)] + \
        [(last[rides[-1]] + 1, end)]
    for i, (a, b) in enumerate(pieces):
        sub = [replace(d, index=d.index - a) for d in directions if a < d.index < b]
        cum = [c - cum_m[a] for c in cum_m[a:b + 1]]
        marks = landmarks
        if i > 0:
            left = {model.nodes[nodes[x]].name for x in (rides[i - 1], last[rides[i - 1]] + 1)}
            marks = {n: v for n, v in landmarks.items() if v not in left}
        part = compose(nodes[a:b + 1], cum, b - a, sub, rules, origin_name, marks) \
            if b > a else []
        if i > 0:
            k = rides[i - 1]
            e = model.edges[_edge_between(model, nodes[k], nodes[k + 1])]
            how = e.kind
            name = model.nodes[nodes[k]].name or how
            la, lb = split(nodes[k])[0], split(nodes[last[k] + 1])[0]
            way = "up" if (la in order and lb in order and order.index(lb) > order.index(la)) else "down"
            floors = abs(order.index(lb) - order.index(la)) if la in order and lb in order else 1
            ride = fill(rules.text("ride"), how=how, name=name, way=way, level=lb or "",
                        floors=str(floors))
            steps.append(Step(text=_sentence(ride), direction=how, angle_deg=0.0, distance_m=0.0,
                              node=nodes[k], level=la, kind=how))
            if part:
                first = part[0]
                nxt = part[1] if len(part) > 1 else None
                if nxt is not None and first.distance_m < MERGE_AFTER_RIDE_M:
                    # turning right at the lift door: one step, "leave the lift, turn left ..."
                    text = fill(rules.text("leave_turn"), how=how, name=name,
                                turn=_lower(nxt.text))
                    part = [replace(nxt, text=_sentence(text),
                                    distance_m=round(nxt.distance_m + first.distance_m, 3))] + part[2:]
                else:
                    text = fill(rules.text("leave_walk"), how=how, name=name,
                                distance=metres(first.distance_m))
                    part = [replace(first, text=_sentence(text))] + part[1:]
        steps += part
    return steps


#: A turn this close after leaving a lift (metres) is told with the leaving: "leave the lift,
#: turn left and go 8 m", not a 1 m walk and then a turn.
MERGE_AFTER_RIDE_M = 1.5


def _edge_between(model: PlanModel, a: str, b: str) -> str:
    for eid, e in model.edges.items():
        if e.kind in VERTICAL_KINDS and {e.u, e.v} == {a, b}:
            return eid
    raise KeyError((a, b))


def _sentence(text: str) -> str:
    text = text.strip()
    return text[:1].upper() + text[1:] if text else text


def _lower(text: str) -> str:
    return text[:1].lower() + text[1:] if text else text


def step_kinds(model: PlanModel, steps) -> list:
    """Each step with its ``level`` (the level of the node it starts at) and ``kind``:
    ``walk`` (the start), ``turn``, ``continue``, ``lift``/``stairs`` (a ride), ``arrive``."""
    from kbs.answer import step_kind

    plan_level = getattr(model, "level", None)
    out = []
    for s in steps:
        kind = step_kind(s)
        level = s.level or (split(s.node)[0] if s.node and isinstance(model, BuildingModel)
                            else plan_level)
        out.append(replace(s, kind=kind, level=level))
    return out


def walked_by_level(model: BuildingModel, nodes: list[str], edge_ids: list[str], clear_m: float):
    """The walked path of a route between levels (:class:`kbs.walked.Walked`, with
    ``levels``): each level's stretch pulled taut in that level's free space
    (``kbs.walked.walked_path``, its own scale) and the stretches joined at the rides, which
    add no length. A level without free space (its model loaded without labels) walks its
    centre line. None for a route with no walking."""
    import numpy as np

    from kbs.route_walk import centreline  # (imports kbs.building)
    from kbs.walked import Walked, walkable, walked_path

    if not edge_ids:
        return None
    rides = vertical_positions(model, edge_ids)
    starts = [0] + [k + 1 for k in rides]
    stops = [k for k in rides] + [len(nodes) - 1]
    px: list = []
    levels: list = []
    node_m = np.zeros(len(nodes))
    node_px = np.zeros((len(nodes), 2))
    total = 0.0
    for a, b in zip(starts, stops):
        lv = model.level_of(nodes[a])
        plan = (model.levels or {}).get(lv)
        node_px[a] = model.nodes[nodes[a]].px
        node_m[a] = total
        if b <= a or plan is None:
            px.append(tuple(model.nodes[nodes[a]].px))
            levels.append(lv)
            continue
        pts, at = centreline(model, nodes[a:b + 1], edge_ids[a:b])
        w = walked_path(walkable(plan), plan.scale.m_per_px, pts, at, clear_m,
                        open_labels=plan.labels) if plan.labels is not None else None
        if w is None:        # no free space: the centre line is the walk
            arr = np.asarray(pts, dtype=float)
            seg = np.hypot(*np.diff(arr, axis=0).T) * plan.scale.m_per_px
            cum = np.r_[0.0, np.cumsum(seg)]
            w = Walked(px=arr, length_m=float(cum[-1]), node_m=cum[np.asarray(at)],
                       node_px=arr[np.asarray(at)])
        px += [tuple(map(float, p)) for p in w.px]
        levels += [lv] * len(w.px)
        node_m[a:b + 1] = total + w.node_m
        node_px[a:b + 1] = w.node_px
        total += w.length_m
    return Walked(px=np.asarray(px, dtype=float), length_m=float(total), node_m=node_m,
                  node_px=node_px, levels=tuple(levels))


@dataclass(frozen=True)
class LevelWalk:
    """The walked path of one level's stretch of a route between levels: ``part`` (a
    :class:`kbs.walked.Walked` of that level's own vertices, pixels of its plan ``plan``,
    ``part.node_m[i]`` the metres to route position ``kl + i`` from the run's first
    vertex), ``base`` the route's walked metres there, ``k0..k1`` the walk's stretch on the
    level (route positions: from the origin's door or the ride's end to the next ride or
    the arrival), ``lo_m..hi_m`` those in the run's metres."""

    plan: PlanModel
    part: object
    base: float
    kl: int
    k0: int
    k1: int
    lo_m: float
    hi_m: float

    def m(self, i: int) -> float:
        """Route position ``i``'s walked metres on the run."""
        return float(self.part.node_m[i - self.kl])


def level_walk(model: BuildingModel, walked, nodes: list[str], rides: list[int], a: int,
               b: int, s0: int, end: int) -> LevelWalk | None:
    """The level's run of the walked path (:class:`kbs.walked.Walked` with ``levels``,
    :func:`walked_by_level`) holding route positions ``a..b``: its own vertices, pixels and
    scale (the levels' drawings are different pictures). None when the level has no plan
    or no run that long."""
    import numpy as np

    from kbs.walked import Walked

    lv = model.level_of(nodes[a])
    plan = (model.levels or {}).get(lv)
    levels = list(walked.levels)
    if plan is None or lv not in levels:
        return None
    k0 = max([k + 1 for k in rides if k < a] + [s0])
    k1 = min([k for k in rides if k >= b] + [end])
    # the run of walked vertices of this level holding the bends (a level may be walked
    # twice: the run whose metres span them)
    px = np.asarray(walked.px, dtype=float)
    runs, i = [], 0
    while i < len(levels):
        j = i
        while j < len(levels) and levels[j] == lv:
            j += 1
        if j > i:
            runs.append((i, j))
            i = j
        else:
            i += 1
    wm = np.asarray(walked.node_m, dtype=float)
    # metres on the level's run count from its first vertex: the level's first route node
    # (the landing, or the route's first node on the origin's level), not from ``k0`` (on
    # the origin's level the walk out of the origin room: measured from its door, every
    # chord fell that far short of its bends, and the corner after a room on the upper
    # floor read as the turn out of the room: hotel #L3-14 -> #L2-06 lost its right turn)
    kl = max([k + 1 for k in rides if k < a] + [0])
    base = float(wm[kl])
    lo_m, hi_m = float(wm[k0]) - base, float(wm[k1]) - base
    seg = np.hypot(*np.diff(px, axis=0).T) * plan.scale.m_per_px if len(px) > 1 else np.zeros(0)
    run = None
    for r0, r1 in runs:
        if r1 - r0 >= 2 and float(seg[r0:r1 - 1].sum()) >= hi_m - 1e-3:
            run = (r0, r1)
            break
    if run is None:
        return None
    part = Walked(px=px[run[0]:run[1]], length_m=float(seg[run[0]:run[1] - 1].sum()),
                  node_m=wm[kl:k1 + 1] - base, node_px=np.asarray(walked.node_px)[kl:k1 + 1])
    return LevelWalk(plan, part, base, kl, k0, k1, lo_m, hi_m)


def level_heading_change(model: BuildingModel, walked, nodes: list[str], rides: list[int],
                         a: int, b: int, away_m: float, chord_m: float, s0: int, end: int,
                         lo_m: float | None = None):
    """:func:`kbs.walked.heading_change` of the bends at route positions ``a..b`` of a
    route between levels, measured on the walked path of the level they are on alone
    (:func:`level_walk`), kept within that level's walk (from ``lo_m``, the route's walked
    metres, when given: the origin's door where it lies before the walk's start node,
    :func:`origin_door_m`); on the target's level the target door's opening (in that
    level's plan) tells an approach from a turn. Bends at the landing just stepped onto from
    stairs are no turn (no heading yet, as at a route's start). None when the level has no
    walked path or no heading can be told."""
    from kbs import doors as doormod
    from kbs.walked import heading_change

    lw = level_walk(model, walked, nodes, rides, a, b, s0, end)
    if lw is None:
        return None
    plan, k0, k1 = lw.plan, lw.k0, lw.k1
    lo = lw.lo_m if lo_m is None or k0 != s0 else lo_m - lw.base
    normal = door_px = None
    if k1 == end:
        local = [split(n)[1] for n in nodes[k0:]]
        door = doormod.target_door(model, nodes, end)
        ldoor = plan.doors.get(split(door.id)[1]) if door is not None else None
        if ldoor is not None and plan.labels is not None and all(n in plan.nodes for n in local):
            mine = doormod.walker_labels(plan, local, 0, end - k0)
            normal = doormod.door_normal(plan, ldoor, mine) if mine else None
            door_px = ldoor.centre_px
    out = heading_change(lw.part, plan.scale.m_per_px, lw.m(a), lw.m(b), away_m, chord_m,
                         lo, lw.hi_m, normal, door_px)
    if out is None and a == k0 > s0 and model.nodes[nodes[k0]].kind != "lift":
        # bends at the landing just stepped onto from the stairs: the walker has no heading
        # yet (a lift's cabin door gives one, stairs none), as at a route's start
        return 0.0
    return out


def origin_door_far(model: PlanModel, nodes: list[str], s0: int, end: int, settle_m: float):
    """The door by which a route between levels leaves the origin's room at route position
    ``s0`` when it lies metres along the way from its node, not across the corridor
    (:func:`kbs.doors.origin_door_before`, on the level's own scale): the walker turns out
    of the door and again at the node. None otherwise (or not a building)."""
    from kbs import doors as doormod

    if not isinstance(model, BuildingModel) or not 0 < s0 < end:
        return None
    plan = (model.levels or {}).get(model.level_of(nodes[s0]))
    return doormod.origin_door_before(model, nodes, s0, settle_m,
                                      (plan or model).scale.m_per_px)


def _walker_side(plan: PlanModel, nodes: list[str], lw: LevelWalk, s0: int) -> tuple:
    """``(local node ids of the level's stretch, the walker's labels there)`` on the
    level's own plan, from route position ``s0``."""
    from kbs import doors as doormod

    local = [split(n)[1] for n in nodes[lw.kl:lw.k1 + 1]]
    if plan.labels is None or not all(n in plan.nodes for n in local):
        return local, set()
    return local, doormod.walker_labels(plan, local, s0 - lw.kl, lw.k1 - lw.kl)


def walked_corners(model: BuildingModel, walked, settle_m: float,
                   min_deg: float) -> list[tuple[float, float]]:
    """The corners (:func:`kbs.walked.corners`: ``(route walked metres, degrees)``) of a
    route's walked path between levels, each level's run measured alone on its own plan's
    scale (the levels share pixel coordinates; a ride adds no length)."""
    import numpy as np

    from kbs.walked import Walked, corners

    px, levels = np.asarray(walked.px, dtype=float), list(walked.levels)
    out, base, k = [], 0.0, 0
    while k < len(px):
        j = k
        while j + 1 < len(px) and levels[j + 1] == levels[k]:
            j += 1
        plan = (model.levels or {}).get(levels[k])
        run = px[k:j + 1]
        if plan is not None and len(run) > 1:
            mpp = plan.scale.m_per_px
            length = float(np.sum(np.hypot(*np.diff(run, axis=0).T))) * mpp
            part = Walked(px=run, length_m=length, node_m=np.zeros(0), node_px=np.zeros((0, 2)))
            out += [(base + s, a) for s, a in corners(part, mpp, settle_m, min_deg)]
            base += length
        k = j + 1
    return out


def door_station(model: BuildingModel, walked, nodes: list[str], rides: list[int], s0: int,
                 end: int, door) -> float | None:
    """The route's walked metres at which the walker passes the origin's ``door`` (the
    walked path's nearest point to its centre before the walk's start node ``s0``), on the
    level's own run; None when the level has no walked path."""
    from kbs.walked import arrival_m

    lw = level_walk(model, walked, nodes, rides, s0, s0, s0, end)
    if lw is None:
        return None
    ldoor = lw.plan.doors.get(split(door.id)[1])
    if ldoor is None:
        return None
    at = arrival_m(lw.part, lw.plan.scale.m_per_px, ldoor.centre_px, 0.0, lw.m(s0))
    return None if at is None else at + lw.base


def level_leave(model: BuildingModel, walked, nodes: list[str], rides: list[int], s0: int,
                end: int, from_m: float, stop_m: float, away_m: float, settle_m: float,
                door=None):
    """The walker's turn out of the origin's door on a route between levels (degrees,
    positive right; None when unknown), on the origin level's own walked run: from the way
    they face stepping out of it (the door's normal onto their side, in the level's plan:
    ``kbs.doors.door_normal``) to the walked path's heading over a chord from ``away_m`` (at
    most half ``settle_m``) past ``from_m`` (route walked metres: the bends folded into the
    leave turn, or the door itself when it lies before the start node, ``door``), up to
    ``settle_m`` long, ending a stride short of ``stop_m`` (the next turn, or the start
    node where the walk turns next): ``kbs.route_walk``'s walked leave on one plan, on the
    level's pixels and scale."""
    from kbs import doors as doormod
    from kbs.walked import STRIDE_M, heading_change

    lw = level_walk(model, walked, nodes, rides, s0, s0, s0, end)
    if lw is None:
        return None
    plan = lw.plan
    local, mine = _walker_side(plan, nodes, lw, s0)
    if not mine:
        return None
    if door is not None:
        ldoor = plan.doors.get(split(door.id)[1])
        facing = doormod.door_normal(plan, ldoor, mine) if ldoor is not None else None
    else:
        facing = doormod.start_heading(plan, local, s0 - lw.kl, mine)
    if facing is None:
        return None
    a_m = lw.m(s0) if door is None else from_m - lw.base
    b_m = from_m - lw.base
    stop = min(stop_m - lw.base, lw.hi_m) - STRIDE_M
    start = min(b_m + min(away_m, settle_m / 2.0), stop - STRIDE_M)
    if start < b_m:
        return None
    stop = min(stop, start + settle_m)
    return heading_change(lw.part, plan.scale.m_per_px, a_m, b_m, start - b_m, stop - start,
                          a_m, stop + 1e-6, start_heading=facing)


def level_walked_angle(model: BuildingModel, walked, nodes: list[str], rides: list[int],
                       a: int, b: int, away_m: float, chord_m: float, s0: int, end: int,
                       lo_m: float | None = None):
    """The walked path's heading change across the bends at route positions ``a..b`` (``b``
    the last with a bend) on a route between levels, on the level's own run
    (:func:`level_walk`), to be said where it disagrees with the centre line's
    (``kbs.directions.walked_said``): ``kbs.walked.heading_change`` with no arrival's door.
    Before a ride the chord after slides back to a stride before the lift or stairs (the
    walker's heading into it: the hotel's Lift2, its cabin 1.2 m past the second of two
    right-angle bends of the centre line, summed to +180 "hard right" where the walker
    turns about +120 to its door); by the arrival None (the existing veto judges the
    approach to the target's door). ``lo_m``: the route's walked metres the origin level's
    walk starts at (the origin's door where it lies before the start node)."""
    from kbs.walked import heading_change

    lw = level_walk(model, walked, nodes, rides, a, b, s0, end)
    if lw is None:
        return None
    if lw.k1 == end and lw.m(b) + away_m + chord_m > lw.hi_m + 1e-9:
        return None
    if lw.k0 > s0 and lw.m(a) - away_m - chord_m < lw.lo_m - 1e-9:
        # a chord before reaching back to the lift or stairs just left: the taut path cuts
        # from the cabin's door across the lobby, no heading the walker walks (the hotel's
        # L3 after Lift2: out of the lift north, left along its 2.8 m lobby, right up the
        # corridor, the turn read +28 "light right" after a left told as drawn)
        return None
    lo = lw.lo_m if lo_m is None or lw.k0 != s0 else lo_m - lw.base
    return heading_change(lw.part, lw.plan.scale.m_per_px, lw.m(a), lw.m(b), away_m, chord_m,
                          lo, lw.hi_m)
