"""A candidate route as a walker walks it: turn angles, instructions, walked path and the
route's pixel polyline. Pure functions over a plan model and its graph arrays
(``kbs.routing.Graph``); the engine's rules call them (``count_turnings``, ``route_turns``,
``k_shortest``) and the inference benchmark's baseline calls the same functions bare. The
questions a candidate's instructions ask of its walked path are
:class:`kbs.walked_questions.WalkedQuestions`.

Units: metres along the route, degrees (positive right), pixels ``(col, row)``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from kbs import building as bld
from kbs import directions as dirs
from kbs import doors as doormod
from kbs import routing
from kbs.rulebase import RuleBase
from cognitive_map import PlanModel


@dataclass(frozen=True)
class CandidateWalk:
    """What one candidate route is for a walker: the centre line's turn ``angles`` at its
    inner nodes, the distance ``cum_m`` along the centre line to each node, its
    ``instructions`` and ``dropped`` bends."""

    angles: np.ndarray
    cum_m: list[float]
    instructions: list
    dropped: list
    rides: list = ()      # positions where the route changes level (kbs.building)
    walked: object = False  # its walked path (kbs.walked.Walked) when pulled to check a
    # turn, None without free space, False when not pulled


def candidate_walk(model: PlanModel, rules: RuleBase, graph, path: list[int], edges: list[int],
                   clear_m: float) -> CandidateWalk:
    """The walk of one candidate (node indices ``path``, edge indices ``edges`` of
    ``graph``): the functions the rules ``count_turnings`` and ``route_turns`` rest on, as
    one pure function (the inference benchmark's baseline calls it too).

    It measures the candidate's centre line (turn angles, distances, doors and rooms passed
    through, the leave window), hands that geometry to
    :class:`kbs.walked_questions.WalkedQuestions`, whose bound methods answer what
    :func:`kbs.directions.plan_instructions` asks of the walked path, and then
    post-processes the steps (the leave turn, the door ahead, the last turn onto the door,
    close turns, jogs through a door) on the same walk."""
    nodes = [graph.ids[i] for i in path]
    # nodes merged into one place give its turn to the walk's start or end (so a room's
    # door next to another door does not turn the corridor), else to a junction/turning
    s0 = doormod.walk_start(model, nodes)
    end = doormod.approach_end(model, nodes)
    anchor = [2.0 if i in (s0, end) else
              1.0 if model.nodes[n].kind in ("junction", "turning") else 0.0
              for i, n in enumerate(nodes)]
    # heading changes of the centre line (the corridors' own corners: the walked path cuts
    # a corner the walker still turns at), to 0.01 degree so a node on a band's edge is on
    # it; their distances are walked ones
    # a room the route passes through is walked as a person walks it, not via its centre
    # node (an artefact of the room's star of edges): in through its door along the door's
    # normal, then on to the next door; its centre is put where that walk turns
    # (room_crossing_px, docs/angles.md "A room passed through")
    px = graph.px[path].copy()
    crossed: dict[int, tuple] = {}     # a room passed through: its doors in and out
    for i in range(1, len(nodes) - 1):
        if model.nodes[nodes[i]].kind == "room":
            px[i], *crossed[i] = _room_crossing(model, nodes, px, i, rules.door_ahead[0])
    # leaving the origin's room: the turn at its door is from the way out of the opening
    # (the room's centre may lie to one side of the door), so "leave 112, turn left" is
    # the walker's turn into the corridor
    out = doormod.leaving_heading(model, nodes, s0, end)
    if out is not None:
        px[s0 - 1] = px[s0] - np.asarray(out) / model.scale.m_per_px
    # ... onto the walk's heading once it has settled: the centre line's bends within
    # settle_m beyond the door are the leave turn's, not turns of their own (docs/angles.md,
    # "Where the door count restarts and how the leave turn is measured")
    # a building's origin door metres before the start node (an Open-RMF-like graph: the
    # room's node joined to a junction by one doorway edge through the door): the walker
    # turns out of the door and again at the node (kbs.building.origin_door_far); the bends
    # beyond the node are no part of the door's turn
    far = bld.origin_door_far(model, nodes, s0, end, rules.decision("settle_m"))
    fold = s0 if far is not None else \
        _leave_window(model, nodes, graph.length[edges] if edges else [], s0, end,
                      rules.decision("settle_m"))
    # a route between levels: each level's stretch measured alone, no turn at a ride
    rides = bld.vertical_positions(model, [graph.edge_ids[j] for j in edges]) \
        if isinstance(model, bld.BuildingModel) else []
    cabins = tuple(k for k in rides if model.nodes[nodes[k]].kind == "lift")
    angles = np.round(bld.turn_angles_by_level(routing.turn_angles, px, graph.length[edges],
                                               rules.merge_within_m, anchor, rides, cabins), 2)
    unfolded = angles
    angles = _fold_leave(angles, s0, fold)
    # the last position whose bend went into the leave turn (s0: none was folded)
    folded = fold if angles is not unfolded else s0
    # the centre line's step onto the target door's node, turning away from the door the
    # walker has ahead, is no turn of theirs (_stub_away_from_door)
    stub = _stub_away_from_door(model, nodes, px, angles, s0, end, rules.door_ahead[0])
    # bends are grouped by their distance along the centre line (where they are drawn); a
    # room passed through by the walk in and out of it (room_crossing_px): its bend is where
    # that walk turns, not at its label point (a name printed on the far leg, 0.85 m from
    # the exit door, grouped the turn inside with that door's: "turn right through the
    # door", 7 m after the corner; docs/angles.md "Where a turn inside a room is told")
    cum = [0.0] + np.cumsum(_crossed_lengths(model, graph.length[edges], px, crossed)
                            ).tolist() if edges else [0.0]
    braids: set[int] = set()
    decisions = routing.decision_points(graph, model, path,
                                        stub_max_m=rules.decision("stub_max_m"),
                                        bypass_max_m=rules.decision("bypass_max_m"),
                                        braids=braids)
    # doors passed through (kbs.doors.doors_passed_through): decision points no group of
    # bends spans; their turn is the centre line's, from the leg arriving at the door to
    # the leg leaving it into the next space
    through = sorted(i for i, k in decisions.items() if k == "door")
    settle, widths = rules.decision("settle_m"), rules.decision("merge_widths")
    # (a corner is a few strides long: groups re-joined onto a door span no more)
    corner_max = max(settle, rules.decision("merge_max_m"))
    # a corridor's (or hall's) width is twice the clearance of its centre line; a room
    # centre's clearance is no corridor width (two turns through a room are two turns)
    gap = [settle if model.nodes[n].kind == "room" else
           max(settle, widths * 2.0 * float(model.nodes[n].clearance_m)) for n in nodes]
    # a turn is one the walked path makes too (kbs.walked.heading_change); the path is
    # pulled only for a candidate with a turn to check: the questions the instructions ask
    # of it (kbs.walked_questions; imported here, as it imports this module's helpers)
    from kbs.walked_questions import WalkedQuestions

    q = WalkedQuestions(model, rules, graph, path, edges, clear_m, nodes=nodes, px=px,
                        angles=angles, cum=cum, s0=s0, end=end, decisions=decisions,
                        through=through, crossed=crossed, rides=rides, far=far, fold=fold,
                        folded=folded, settle=settle, gap=gap)
    # only a plan with free space (or a building of such levels) has a walked path to ask
    walks = model.labels is not None or isinstance(model, bld.BuildingModel)
    instr, dropped = dirs.plan_instructions(nodes, cum, angles, s0, end, decisions, gap,
                                            rules.turning_threshold_deg,
                                            lambda a: rules.band_for(a).merge,
                                            q.veto if walks else None,
                                            q.walked_m if walks else None,
                                            breaks=rides,
                                            leg_turn=None if rides or isinstance(
                                                model, bld.BuildingModel) else q.legs,
                                            doors=through, settle_m=settle,
                                            rooms=tuple(crossed), stub=stub,
                                            jog_m=rules.decision("jog_min_m"),
                                            jog_width_m=rules.decision("jog_max_width_m"),
                                            braids=braids,
                                            walked_angle=q.walked_angle if walks else None,
                                            walked_leave=q.walked_leave if walks else None,
                                            margin_deg=rules.decision("walked_margin_deg"),
                                            band_of=lambda a: rules.band_for(a).name,
                                            corner_max_m=corner_max,
                                            door_leave=q.door_leave if far is not None
                                            else None)
    instr = _said_by_leave(instr, unfolded, s0, folded, rules.turning_threshold_deg)
    instr, dropped = _straight_on_to_door_ahead(model, rules, nodes, end, instr, dropped,
                                                q.door_normal, through, px)
    # two turns the walk puts centimetres apart (across a door, never grouped above) are one
    # (docs/angles.md "No 0 m steps"): measured as the steps are, on the walked path
    # a turn closer than that to the arrival is none: the walker has arrived; the arrival
    # is where the walker reaches the target door, as kbs.engine.route_turns measures it
    w = q.measured()
    at_m = (lambda i: cum[i]) if w is None else (lambda i: float(w.node_m[i]))
    door = doormod.target_door(model, nodes, end)
    reach = None
    if w is not None and door is not None and 0 < end < len(nodes) - 1 and \
            not isinstance(model, bld.BuildingModel):
        from kbs.walked import arrival_m

        reach = arrival_m(w, model.scale.m_per_px, door.centre_px, float(w.node_m[end - 1]),
                          float(w.node_m[end + 1]))
        if reach is not None:
            at_m = (lambda i: reach if i == end else float(w.node_m[i]))
    # the last turn, too near the arrival for the walked check above, turns the walker
    # onto the target door: measured from the walked heading before it to the way they
    # face the door (docs/angles.md "The last turn onto the door")
    if reach is not None:
        instr = _last_turn_onto_door(model, rules, nodes, end, instr, w, reach, door,
                                     q.door_normal, gap, settle, through, s0, px)
    instr, dropped = dirs.fold_close_turns(instr, dropped, at_m, rules.turning_threshold_deg,
                                           lambda a: rules.band_for(a).merge, breaks=rides,
                                           end=end)
    # two turns the opposite ways across a door, closer than settle_m: the walker's one
    # turn there, or none (WalkedQuestions.walked_across, .oblique)
    instr = dirs.fold_jog_through_door(instr, at_m, q.walked_across,
                                       rules.turning_threshold_deg,
                                       lambda a: rules.band_for(a).merge, settle,
                                       breaks=rides, oblique=q.oblique, end=end,
                                       walk_turns=lambda i: q.turns_between(at_m(i), at_m(end)))
    # the shallow turns the walker does not make go, and a corner only the walked path
    # makes (no bend of the centre line tells it) is a turn of its own, told where the
    # walker turns (kbs.directions.drop_walked_straight, tell_walked_corners)
    if walks and end > s0:
        instr, dropped, w = _as_walked(model, rules, q, nodes, instr, dropped, s0, end, reach,
                                       corner_max, rides)
    # the walk the steps are measured on: each room passed through at its turn's station
    return CandidateWalk(angles, cum, instr, dropped, rides, q.walked if w is None else w)


def _as_walked(model: PlanModel, rules: RuleBase, q, nodes: list[str], instr: list,
               dropped: list, s0: int, end: int, reach: float | None, near_m: float,
               rides: list[int]):
    """``(instructions, dropped, walk)``: a candidate's instructions checked against its
    walked path once every other rule has run (``q``: its
    :class:`kbs.walked_questions.WalkedQuestions`, whose walk this pulls): on one plan the
    turns the walker does not make dropped (:func:`kbs.directions.drop_walked_straight`),
    then every corner of the walk no step tells told (:func:`kbs.directions.tell_walked_corners`;
    a building's levels each on their own scale), then on one plan each turn that tells
    one corner alone placed at it (:func:`kbs.directions.place_at_corners`: the distances
    run corner to corner). ``reach``: the walked metres where the walker reaches the
    target door (None: at the end node); ``near_m`` the longest a corner is
    (max(settle_m, merge_max_m)). The walk is None without free space."""
    from kbs.walked import corners, heading_change

    q.pulled()
    w = q.measured()
    if w is None:
        return instr, dropped, None
    settle, sharp = rules.decision("settle_m"), rules.decision("walked_corner_deg")

    def at_m(i: int) -> float:
        return reach if reach is not None and i == end else float(w.node_m[i])

    building = isinstance(model, bld.BuildingModel)
    found = bld.walked_corners(model, w, settle, sharp) if building else \
        corners(w, model.scale.m_per_px, settle, sharp)
    if not building:
        def walked_turn(s, lo, hi):
            return heading_change(w, model.scale.m_per_px, s, s, settle / 2.0, settle, lo, hi)

        # a chord settle_m long starting settle_m / 2 from the turn, each side
        instr, dropped = dirs.drop_walked_straight(instr, dropped, at_m, end, walked_turn,
                                                   rules.turning_threshold_deg, sharp,
                                                   measured_m=1.5 * settle,
                                                   corners=[c for c, _ in found])
    door_m = q.door_station() if building else _door_before_start(model, nodes, s0, w, settle)
    # the walker's own turn out of the door at the start node, from the way it faces (None:
    # not measured; a door metres before the start node has its corner told instead)
    nxt = min((x.index for x in instr if x.kind == "turn"), default=end)
    leave = None if building or door_m is not None else q.walked_leave(nxt)
    instr = dirs.tell_walked_corners(instr, found, at_m, nodes, s0, end, near_m, settle,
                                     rules.decision("walked_margin_deg"), breaks=rides,
                                     door_m=door_m, approach=None if building else q.approach,
                                     leave_straight=leave is not None and
                                     abs(leave) < rules.turning_threshold_deg)
    if not building:
        instr = dirs.place_at_corners(instr, found, at_m, end, near_m, dirs.SHORT_WALK_M)
    return instr, dropped, w


def _door_before_start(model: PlanModel, nodes: list[str], s0: int, w,
                       settle_m: float) -> float | None:
    """The walked metres (on walk ``w``) at which the walker passes the origin's door when
    it lies metres before the walk's start node ``s0`` (:func:`kbs.doors.origin_door_before`
    on one plan, as Open-RMF lanes run through a room's door); else None."""
    from kbs.walked import arrival_m

    m = model.scale.m_per_px
    door = doormod.origin_door_before(model, nodes, s0, settle_m, m)
    return None if door is None else arrival_m(w, m, door.centre_px, 0.0,
                                               float(w.node_m[s0]))


def _crossed_lengths(model: PlanModel, seg_m, px: np.ndarray, crossed: dict) -> np.ndarray:
    """The route's edge lengths ``seg_m`` (metres, edge ``k`` from route position ``k`` to
    ``k + 1``) with the two edges at each room passed through whose turn point was found
    from its door in (``crossed[i]``, :func:`_room_crossing`) replaced by the straight
    walk from the node before to the turn point ``px[i]`` and on to the node after (the
    lengths :func:`_legs_line` measures the legs on). The room's star edges run to its
    label point, wherever the name is printed; the walker's turn is at ``px[i]``."""
    out = np.asarray(seg_m, dtype=float).copy()
    m = model.scale.m_per_px
    for i, (d_in, _) in crossed.items():
        if d_in is None or not 0 < i < len(out):
            continue
        out[i - 1] = float(np.hypot(*(np.asarray(px[i], float) - px[i - 1]))) * m
        out[i] = float(np.hypot(*(np.asarray(px[i + 1], float) - px[i]))) * m
    return out


def _crossings_on_walk(w, node_px: np.ndarray, px: np.ndarray, nodes: list[str], model,
                       crossed: dict | None = None):
    """Walked path ``w`` (:class:`kbs.walked.Walked`) with each room passed through placed
    where the walk turns in it: the walked station (``node_m``, ``node_px``) of a room node
    whose point :func:`room_crossing_px` moved (``px[i]`` against the node's own
    ``node_px[i]``, pixels ``(x, y)``), between its neighbours' stations.

    The walked path is pulled through the room's own node, and that node (the room's label
    point, wherever the drawing printed its name) is passed at its foot on the path: in a
    big room on the straight leg beyond the corner (stage889 AB -> F: 14.1 m walked, where
    the walk turns 8.3 m in), so the turn was told late and, checked there, read 0. The
    walker turns where the walked path does, once through the door (``crossed[i]``: the
    doors in and out, :func:`_room_crossing`):

    * at its corner: the vertex where the walked path's turning the centre line's way at
      the room (its sign at ``px[i]``) is half done (:func:`kbs.doors.walked_corner`),
      from a door's width past the door in (the taut path rounds that door's jamb within
      about a door's width of its centre, half a width off its middle, passed at the
      walker's clearance: a corner there is the door's turn) to the door out;
    * where the path turns less than :data:`kbs.doors.CORNER_MIN_DEG` that way beyond the
      doorway, as far into the room as ``px[i]`` lies from the door in (its foot on the
      path plus that depth): in a hall 1.5 m wide entered through its long side the taut
      path turns round the door's jamb, the door's turn and the hall's one corner
      centimetres apart, and walks on along the hall; the walker steps in to the hall's
      middle line and turns along it (two steps, the first "go 1 m").

    Without a door in (a room crossed door to door, :func:`room_crossing_px`'s fallback):
    the path's point nearest ``px[i]``. A building's walk is returned as it is (its levels
    share pixel coordinates). docs/angles.md, "Where a turn inside a room is told"."""
    from kbs.walked import stations

    if isinstance(model, bld.BuildingModel):
        return w
    m = model.scale.m_per_px
    cum = stations(w)
    node_m, node_at = w.node_m.astype(float).copy(), np.asarray(w.node_px, float).copy()
    crossed = crossed or {}
    moved = False
    for i in range(1, len(nodes) - 1):
        if model.nodes[nodes[i]].kind != "room" or np.allclose(px[i], node_px[i]):
            continue
        lo, hi = node_m[i - 1] / m, node_m[i + 1] / m
        hit = doormod.nearest_on_path(w.px, cum, px[i], lo, hi)
        if hit is None:
            continue
        s = hit[1]
        into, out = crossed.get(i, (None, None))
        if into is not None:
            c_in = np.asarray(into.centre_px, dtype=float)
            s_in = doormod.nearest_on_path(w.px, cum, c_in, lo, hi)[1]
            s_out = hi if out is None else \
                doormod.nearest_on_path(w.px, cum, out.centre_px, s_in, hi)[1]
            depth = float(np.hypot(*(np.asarray(px[i], dtype=float) - c_in)))
            inside = min(s_in + depth, hi)
            past = s_in + max(float(into.width_m), 0.5) / m
            u = np.asarray(px[i], dtype=float) - np.asarray(px[i - 1], dtype=float)
            v = np.asarray(px[i + 1], dtype=float) - np.asarray(px[i], dtype=float)
            sign = float(np.sign(u[0] * v[1] - u[1] * v[0]))
            s = doormod.walked_corner(w.px, cum, inside, past, s_out, sign) \
                if sign and past < s_out else inside
        node_m[i] = s * m
        node_at[i] = (np.interp(s, cum, w.px[:, 0]), np.interp(s, cum, w.px[:, 1]))
        moved = True
    return replace(w, node_m=node_m, node_px=node_at) if moved else w


def _leave_window(model: PlanModel, nodes: list[str], seg_m, s0: int, end: int,
                  settle_m: float) -> int:
    """The last route position whose bend belongs to the leave turn at the origin room's
    door (route position ``s0``, :func:`kbs.doors.walk_start`): the positions after it
    nearer along the centre line (``seg_m``, the route's edge lengths in metres) than
    ``settle_m``, up to (not including) the arrival ``end``, a door passed through
    (:func:`kbs.doors.doors_passed_through`) or a change of level. ``s0`` itself when there
    is none, or the walk does not leave a room. A room's node within ``settle_m`` of the
    door is in it: a foyer the door opens into, crossed on the way out, is where the walker
    turns out of the door, not a turn of its own (floor302 room AK -> C: the foyer's node
    1.3 m past AK's door; stopped there, the leave was the door node's +22, "light right",
    and the foyer's +85 a second right turn for the walker's one; docs/angles.md "Leaving a
    room").

    A turn is where the heading changes and stays changed over ``settle_m`` (issue 11):
    a door's node whose foot fell a few pixels beside a junction of the centre line (willow
    room AH: 0.22 m east of it) has a first hop that heads sideways for a few centimetres
    and then turns back along the way out; measured onto that hop the leave was "turn
    normal right" at the door, and the hop's turn back cancelled the real turn 5 m on."""
    if not 0 < s0 < end:
        return s0
    through = doormod.doors_passed_through(model, nodes, end, s0)
    level = getattr(model, "level_of", None)
    last, acc = s0, 0.0
    for i in range(s0 + 1, end):
        acc += float(seg_m[i - 1])
        if acc >= settle_m or i in through \
                or level is not None and level(nodes[i]) != level(nodes[s0]):
            break
        last = i
    return last


def _stub_away_from_door(model: PlanModel, nodes: list[str], px: np.ndarray,
                        angles: np.ndarray, s0: int, end: int, ahead_deg: float) -> int | None:
    """``end - 1`` (a route position) when the bend there (``angles[end - 2]``, degrees,
    positive right), at the node before the target door's node ``end``, is the centre line's
    step onto the door's node and turns away from the door, else None: the centre line runs
    on from there less than a stride (kbs.walked.STRIDE_M, 1 m: no heading a walker takes)
    to the door's node, and the door's centre, seen from
    ``end - 1``, lies within ``ahead_deg`` (doors.toml, 45 degrees) of the way the route
    arrives there (over at least a stride) on the other side from the bend. The walker
    walks on towards the door; the bend is where the corridor turns on past it, and the
    door's node is the door's foot on that next leg. Summed into the turn before it, it
    turned the walker's turn into the leg: willow room AR -> AE, east, left (-89) up a
    3.7 m leg, the corridor turning right (+69) at its end with the door's node 0.2 m on,
    the door in the wall ahead 1 m left of the leg's line: "turn light left" (-26) for the
    walker's left turn (docs/angles.md "The step onto the door's node"). A bend towards the
    door (a door just round a corner, in the next leg's wall) is the walker's turn and
    stays. ``px``: the node positions the angles are measured on (pixels ``(x, y)``)."""
    k = end - 1
    if k <= s0 or isinstance(model, bld.BuildingModel) or abs(float(angles[k - 1])) < 1e-6 \
            or model.nodes[nodes[k]].kind in ("room", "door"):
        return None
    from kbs.walked import STRIDE_M

    m = model.scale.m_per_px
    corner = np.asarray(px[k], dtype=float)
    if float(np.hypot(*(np.asarray(px[end], dtype=float) - corner))) * m >= STRIDE_M:
        return None
    door = doormod.target_door(model, nodes, end)
    if door is None:
        return None
    # the way the route arrives at the corner: from its last node a stride or more back
    j = k - 1
    while j > 0 and float(np.hypot(*(corner - np.asarray(px[j], dtype=float)))) * m < STRIDE_M:
        j -= 1
    way = corner - np.asarray(px[j], dtype=float)
    to = np.asarray(door.centre_px, dtype=float) - corner
    if float(np.hypot(*way)) < 1e-9 or float(np.hypot(*to)) < 1e-9:
        return None
    bearing = float(np.degrees(np.arctan2(way[0] * to[1] - way[1] * to[0], float(way @ to))))
    if abs(bearing) > ahead_deg or bearing * float(angles[k - 1]) >= 0.0:
        return None
    return k


def _fold_leave(angles: np.ndarray, s0: int, last: int) -> np.ndarray:
    """``angles`` (the turn at route position i is ``angles[i - 1]``, degrees, positive
    right) with the bends at positions ``s0 + 1 .. last`` (:func:`_leave_window`) summed
    into the leave turn at ``s0`` and set to 0: the leave is the turn from the way out of
    the door onto the heading the walk keeps (a group of bends, as the turn groups of
    :func:`kbs.directions.plan_instructions` sum theirs). Kept apart when the sum would pass
    a half turn (a hairpin is no one turn)."""
    if last <= s0 or s0 < 1:
        return angles
    total = float(np.sum(angles[s0 - 1:last]))
    if abs(total) > 180.0 + 1e-6:
        return angles
    out = angles.copy()
    out[s0 - 1] = round(total, 2)
    out[s0:last] = 0.0
    return out


def _said_by_leave(instr: list, angles: np.ndarray, s0: int, folded: int,
                   threshold_deg: float) -> list:
    """The instructions ``instr`` without a "continue" at a junction whose corner the leave
    turn took in: one at a route position in ``s0 + 1 .. folded`` (the bends
    :func:`_fold_leave` summed into the leave turn at ``s0``; ``angles`` the bends before
    that, the turn at position i ``angles[i - 1]``, degrees) from which those bends turn by
    ``threshold_deg`` or more, while the leave turn is told. The leave step says the way
    taken there: lab_a_scan room K -> J, out of K's door 1.65 m from the corridor's end,
    right, and right again at the end's junction, is "leave unnamed room K, turn hard
    right"; the junction, its bend folded in, was passed "straight" and told "continue
    straight past the junction and go 13 m" where the walker makes that hard right
    (docs/angles.md "A junction at the leave turn's corner")."""
    if folded <= s0 or not any(x.kind == "leave" for x in instr):
        return instr
    return [x for x in instr
            if not (x.kind == "continue" and x.decision in dirs.JUNCTION
                    and s0 < x.index <= folded
                    and abs(float(np.sum(angles[x.index - 1:folded]))) >= threshold_deg)]


def room_crossing_px(model: PlanModel, nodes: list[str], px: np.ndarray, i: int,
                     ahead_deg: float = 45.0) -> np.ndarray:
    """Where the walker crossing the room at route position ``i`` turns inside it: pixels
    ``(x, y)`` (:func:`_room_crossing`'s point)."""
    return _room_crossing(model, nodes, px, i, ahead_deg)[0]


def _room_crossing(model: PlanModel, nodes: list[str], px: np.ndarray, i: int,
                   ahead_deg: float = 45.0):
    """``(point, door in, door out)``: where the walker crossing the room at route position
    ``i`` (a room node between two others, neither the route's end) turns inside it,
    pixels ``(x, y)``, and the doors that point is measured from (below).

    A walker passes a doorway facing along its normal (the wall's depth and the door leaf
    set the way through) and walks into the room until they are in it, to the middle of
    the room along that normal (half the chord from the door's centre to the wall
    opposite, in the room's own pixels of ``model.labels``), unless the line they leave by
    meets the line they came in on before: the exit door's normal back from its centre
    (a door in the room's far wall, or one in a side wall of a hall entered at its end).
    From there they walk to the next node. A next door in a wall along the way in
    (its normal more than ``ahead_deg``, doors.toml, off the door's) and beside it (its
    foot on the way in within the chord, its offset at most half the chord) is headed for
    from the doorway: the point is on the line between the neighbours, as it is for a next
    door on the side the room was entered by (its normal out of the room within
    ``ahead_deg`` of the way back: the walker steps in and turns back). In a narrow hall
    entered through its long side the turn inside is then half the hall's width in from
    the front door, on the hall's middle line, and a door in the hall's side wall is passed beside the walker; in a room
    whose doors lie on one line (in line, or facing across it) the point is on that line,
    so the turns are at the doors; in a big room the corner of the walk in and out is
    where the walker turns. Whether the turn inside is a step of its own is then the bend
    rules' (docs/angles.md rules 2-3 and "A door passed through": bends within the
    decision distance of a door passed through are its turn).

    Falls back to the point on the line between the neighbours ``px[i - 1]`` and
    ``px[i + 1]`` (the room crossed door to door) when no door before the node joins the
    room to the space walked before it, the labels do not show the door's normal or the
    room along it, or the point found is not in the room. Pixels ``(x, y)`` throughout
    (``model.labels`` indexed ``[row, col]``).

    ``door in``: the door (:class:`cognitive_map.Door`) the walker came in by when the
    point is on its normal (None for the fallback); ``door out``: the door they leave by
    when its normal was found (else None). :func:`_crossings_on_walk` measures the turn's
    walked station from them."""
    mid = (np.asarray(px[i - 1], dtype=float) + np.asarray(px[i + 1], dtype=float)) / 2.0
    room = model.nodes[nodes[i]]
    sp = model.spaces.get(room.space) if room.space is not None else None
    if model.labels is None or sp is None:
        return mid, None, None
    labels = np.asarray(model.labels)
    lab = sp.label

    def door_of(k: int):
        return next((d for d in sorted(doormod.doors_at(model).get(nodes[k], ()),
                                       key=lambda d: d.id) if room.space in d.spaces), None)

    # the door the walker came in by: the last one before the node that joins the room to
    # the space walked before it (a door of the room passed beside on the way to its
    # centre, its space before being the room's own, is not)
    into = None
    for k in range(i - 1, -1, -1):
        d = door_of(k)
        if d is None:
            break
        before = doormod.space_before(model, nodes, k)
        if before is not None and before != room.space:
            into = d
            break
    n_in = doormod.door_normal(model, into, {lab}) if into is not None else None
    if n_in is None:
        return mid, None, None
    c = np.asarray(into.centre_px, dtype=float)
    n = np.asarray(n_in, dtype=float)
    # the chord along the normal inside the room: from the first room pixel within a
    # door's width of the centre (the doorway's own pixels may be either space's) to the
    # first pixel past it that is not the room's (its wall opposite, or furniture)
    chord = _room_chord(model, labels, into, n, lab)
    if chord is None:
        return mid, None, None
    t0, t1 = chord
    depth = t1 / 2.0 if t1 / 2.0 > t0 else (t0 + t1) / 2.0
    # the exit door's line: its normal out of the room, back from its centre
    nxt = next((model.nodes[nodes[k]].space for k in range(i + 1, len(nodes))
                if model.nodes[nodes[k]].space not in (None, room.space)), None)
    out = _exit_door(model, nodes, i, room.space, nxt, door_of)
    n_out = None
    if out is not None and out is not into:
        other = [s for s in out.spaces if s != room.space]
        sid = nxt if nxt in out.spaces else (other[0] if other else None)
        if sid in model.spaces:
            n_out = doormod.door_normal(model, out, {model.spaces[sid].label})
    if n_out is not None:
        e = np.asarray(out.centre_px, dtype=float)
        m_ = np.asarray(n_out, dtype=float)
        # a door in a wall along the walker's line in, nearer that line than they walk
        # into the room (its foot within the chord, its offset at most half the chord):
        # beside them, walked to from the doorway (as the room crossed door to door)
        # a door on the side the room was entered by (its normal out within ahead_deg of
        # the way back): the walker steps in and turns back to it, no middle to reach
        if float(n @ m_) < -np.cos(np.radians(ahead_deg)):
            return mid, None, None
        s_f = float((e - c) @ n)
        off = abs(float(n[0] * (e - c)[1] - n[1] * (e - c)[0]))
        if abs(float(n @ m_)) < np.cos(np.radians(ahead_deg)) and t0 <= s_f <= t1 \
                and off <= t1 / 2.0:
            return mid, None, None
        # c + s n = e - u m: solve [n, m] (s, u) = e - c; lines within 10 degrees of
        # parallel (doors facing across the room, or in line) meet far off or nowhere:
        # the walker then goes on from the middle of the way in
        a = np.array([[n[0], m_[0]], [n[1], m_[1]]])
        if abs(float(np.linalg.det(a))) > np.sin(np.radians(10.0)):
            s_, u_ = np.linalg.solve(a, e - c)
            if t0 <= s_ <= t1 and u_ > 0:
                depth = float(s_)
    p = c + depth * n
    h, w = labels.shape[:2]
    x, y = int(round(p[0])), int(round(p[1]))
    if not (0 <= x < w and 0 <= y < h) or int(labels[y, x]) != lab:
        return mid, None, None
    return p, into, (out if n_out is not None else None)


def _exit_door(model: PlanModel, nodes: list[str], i: int, space: str, nxt, door_of):
    """The door the route leaves the room (``space``) crossed at route position ``i`` by:
    the next node's door (``door_of(i + 1)``), unless the route does not go through it
    (the door joins the room to a space that is not ``nxt``, the next space the route
    enters, and the route goes on in the room after it). Then it is the door of the first
    node after that joins the room to ``nxt``, the route's nodes up to it all in the
    room. A small closed room standing in a big one has its door's node on the big
    room's lines, and a route round it passes that node without entering (stage889 Z ->
    AA, room S15's inner room S34: its door D17 read as the door out, "beside the way in",
    put the turn on the straight line between the doors, and the walk round the inner room
    was told as one straight step)."""
    out = door_of(i + 1)
    if out is None or nxt is None or nxt in out.spaces:
        return out
    for k in range(i + 1, len(nodes) - 1):
        if model.nodes[nodes[k]].space not in (None, space):
            break
        d = door_of(k)
        if d is not None and nxt in d.spaces:
            return d
    return out


def _room_chord(model: PlanModel, labels: np.ndarray, door, n: np.ndarray, lab: int):
    """``(t0, t1)``: the stretch (pixels from the door's centre along the unit normal
    ``n``, pixels ``(x, y)``) of the room labelled ``lab`` on the ray into it: from its
    first pixel, found within a door's width of the centre, to the first pixel past it
    that is not the room's; None when the ray meets no room pixel that near. Sampled every
    half pixel; memoised per model, door and room."""
    memo = doormod._cache(model).setdefault("room_chord", {})
    key = (door.id, lab, float(n[0]), float(n[1]))
    if key in memo:
        return memo[key]
    h, w = labels.shape[:2]
    c = np.asarray(door.centre_px, dtype=float)
    t = np.arange(0.0, float(np.hypot(h, w)), 0.5)
    x = np.rint(c[0] + t * n[0]).astype(np.intp)
    y = np.rint(c[1] + t * n[1]).astype(np.intp)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    stop = int(np.argmin(inside)) if not inside.all() else len(t)
    here = labels[y[:stop], x[:stop]] == lab
    near = max(door.width_m, 0.5) / model.scale.m_per_px
    first = np.flatnonzero(here[: int(near / 0.5) + 1])
    out = None
    if first.size:
        i0 = int(first[0])
        past = np.flatnonzero(~here[i0:])
        i1 = i0 + int(past[0]) if past.size else stop
        out = (float(t[i0]), float(t[min(i1, len(t) - 1)]))
    memo[key] = out
    return out


def _at_door(through: list[int], a: int, b: int, node_m, away_m: float,
             settle_m: float) -> str | None:
    """``"door"`` when the group of bends at route positions ``a..b`` is the turn through a
    door passed through (one of positions ``through`` in it), ``"after"`` when it is the
    first choice in the space beyond one (its walked heading before, ``away_m`` +
    ``settle_m`` back from ``a``, would reach back past the door: walked metres
    ``node_m``), else None. At both the walked path tells no turn of its own: it cuts from
    the corridor through the doorway straight on towards the next door, while the walker
    passes the doorway facing into the space entered and then chooses their way in it (two
    choices: which door, then which way). Such a turn is the centre line's, measured
    between its legs (issue 11's contract, docs/angles.md, "A door passed through")."""
    if any(a <= i <= b for i in through):
        return "door"
    before = [i for i in through if i < a]
    if before and float(node_m[a]) - float(node_m[max(before)]) < away_m + settle_m:
        return "after"
    return None


def _door_through(model: PlanModel, nodes: list[str], end: int, s0: int, t: int):
    """The door (:class:`cognitive_map.Door`) passed through at route position ``t``
    (:func:`kbs.doors.doors_passed_through`), None when none is."""
    door_id = doormod.doors_passed_through(model, nodes, end, s0).get(t)
    return model.doors.get(door_id) if door_id else None


def _entered_normal(model: PlanModel, nodes: list[str], s0: int, end: int, t: int):
    """The unit normal (pixels) of the door passed through at route position ``t`` into
    the space entered there (the way the walker faces passing its opening), None when the
    door, the space before it or the one entered is not known."""
    door = _door_through(model, nodes, end, s0, t)
    before = doormod.space_before(model, nodes, t)
    if door is None or before is None or model.labels is None:
        return None
    entered = [s for s in door.spaces if s != before and s in model.spaces]
    if len(entered) != 1:
        return None
    return doormod.door_normal(model, door, {model.spaces[entered[0]].label})


def _straight_through_door(model: PlanModel, nodes: list[str], angles, s0: int, end: int,
                           through: list[int], a: int, b: int, w, node_m, away_m: float,
                           chord_m: float, lo_m: float, start_heading,
                           threshold_deg: float) -> float | None:
    """The walked veto of the turn through a door passed through (the group of bends at
    route positions ``a..b`` holds one of ``through``): the walked path's heading change
    across the doorway (degrees, below ``threshold_deg``: no turn) when the door's node
    turns by less than the threshold itself and the group's other bends lie in the space
    the walker is in before the door, and the walker's heading before them (walked path
    ``w``, stations ``node_m``, chords ``away_m``/``chord_m``, not before ``lo_m``,
    ``start_heading`` nearer than that: kbs.walked.through_doorway) stays within the
    threshold of the door's normal into the space entered and of the walked path's heading
    across the doorway. A door node turning by the threshold itself is walked straight
    through only when the walked heading after the door stays within the threshold of
    the heading before (the value returned then): a centre line jogging through a door in
    a wall across the way, its bend the other way before the door dropped (docs/angles.md
    "A jog through a door"). Else None: the centre line's turn stands (rule 2 of
    docs/angles.md "A door passed through": a walker turning into a side door, or turning
    beyond the doorway onto the centre line of the space entered, as the door node's own
    bend says).

    A centre line weaving before a door (a junction's bend towards a side opening, then
    back) sums to a turn the walker walking straight through the doorway never makes:
    willow AE -> J, +70 and -38 1.5-2.2 m before door D53 told "turn normal right through
    the door" on a walk straight through it (docs/angles.md "A weave before a door")."""
    from kbs.walked import heading_change, through_doorway

    t = next((i for i in through if a <= i <= b), None)
    if t is None or t != b:
        return None
    # the door's node turning by the threshold itself: the jog of a centre line through a
    # door in a wall across the way (its bend the other way dropped before it, the
    # walked path not turning there) or the walker's turn into a side door; the walked
    # heading after the door tells them apart (below)
    own = abs(float(angles[t - 1])) >= threshold_deg
    # the group's other bends lie in the space before the door
    before = doormod.space_before(model, nodes, t)
    if any(abs(float(angles[i - 1])) > 1e-6 and model.nodes[nodes[i]].space != before
           for i in range(a, t)):
        return None
    normal = _entered_normal(model, nodes, s0, end, t)
    if normal is None:
        return None
    turn = through_doorway(w, model.scale.m_per_px, float(node_m[a]), float(node_m[t]),
                           away_m, chord_m, lo_m, normal, start_heading)
    if turn is None or max(abs(turn[0]), abs(turn[1])) >= threshold_deg:
        return None
    if own:
        # ... straight through only when the walked heading after the door stays the way
        # through it too (two corridors end to end, the second's line 1.3 m aside: +35
        # 2.3 m before the door, dropped, and the door's -36 told "turn normal left through
        # the door" for a walk straight on; docs/angles.md "A jog through a door")
        after = heading_change(w, model.scale.m_per_px, float(node_m[a]), float(node_m[t]),
                               away_m, chord_m, lo_m, float(node_m[end]),
                               start_heading=start_heading)
        if after is None or abs(after) >= threshold_deg:
            return None
        return after
    return turn[1]


def _round_corner_to_door(model: PlanModel, rules: RuleBase, px: np.ndarray, cum: list[float],
                          nodes: list[str], s0: int, end: int, a: int, b: int, away_m: float,
                          settle_m: float, b_walked_m: float, end_walked_m: float,
                          normal, door_px) -> bool:
    """Does the group of bends at route positions ``a..b`` turn onto the target door's own
    leg, round a corner the walker must turn at (so the walked path cannot veto it)?

    The group is the last before the arrival (its heading after, ``away_m`` + ``settle_m``
    walked metres beyond ``b_walked_m``, would reach the door's node at ``end_walked_m``),
    the door's wall runs across the corridor before the group (the door's normal, ``normal``
    in pixels, within ``ahead_deg`` (doors.toml, 45 degrees) of the centre line's heading
    over ``settle_m`` before ``a``: a wall the walker faces, not one beside them) and the
    door's centre (``door_px``, pixels ``(x, y)``) lies more than ``ahead_offset_m``
    (doors.toml, 0.5 m) off that heading's line continued: it is not in front of the walker
    (the door ahead, kbs.doors.door_ahead) but in the wall round the corner. The door's side
    is judged on the leg after the corner (kbs.doors), where the walker faces along the new
    way; the taut path cuts the corner straight into the doorway, so its heading barely
    changes, but a walker told no turn would have the door ahead of them, not on that side
    (docs/angles.md, "A turn onto the door's own leg"). Centre-line ``px`` (n x 2, x/y
    pixels), ``cum`` metres along it.

    A group whose bends span more than ``away_m`` (its decision distance) of centre line is
    no such corner: it is bends chained on to the arrival (kbs.directions.plan_instructions),
    a centre line weaving between a wide space's strands, and the heading before its first
    bend is no way the walker comes up to the door on: the walked path judges it (floor848,
    room E -> room A: five bends over 10.4 m of a bay, its decision distance 7.4 m (twice
    its clearance), the first 12 m before the door, told "turn normal left" (-104) where
    the walker follows the hall and bears right into room A)."""
    if normal is None or door_px is None or b_walked_m + away_m + settle_m <= end_walked_m:
        return False
    if cum[b] - cum[a] > away_m + 1e-9:
        return False
    j = a - 1
    while j > s0 and cum[a] - cum[j] < settle_m:
        j -= 1
    u = np.asarray(px[a], dtype=float) - np.asarray(px[max(j, 0)], dtype=float)
    un = float(np.hypot(*u))
    n = np.asarray(normal, dtype=float)
    nn = float(np.hypot(*n))
    if un < 1e-9 or nn < 1e-9:
        return False
    # the wall across the way walked: its normal within ahead_deg of the heading (the
    # door-ahead rule's own angle: a wall the walker faces)
    deg, _, offset_m = rules.door_ahead
    if abs(float(u @ n)) / (un * nn) < np.cos(np.radians(deg)):
        return False
    d = np.asarray(door_px, dtype=float) - np.asarray(px[a], dtype=float)
    off = abs(float(u[0] * d[1] - u[1] * d[0])) / un * model.scale.m_per_px
    return off > offset_m + 1e-9


def _straight_on_to_door_ahead(model: PlanModel, rules: RuleBase, nodes: list[str], end: int,
                               instr: list, dropped: list, door_facing,
                               through=(), px=None) -> tuple[list, list]:
    """A target door in the wall straight ahead (kbs.doors.door_ahead, doors.toml
    ahead_deg / ahead_back_m) is walked to straight on: a turn at a corner within
    ahead_back_m before its node (the door in the corner's outer wall, projected onto the
    next leg's first centimetres) is no turn the walker makes; it is dropped. The turn
    through a door passed through (route positions ``through``) is never dropped, and the
    leg to the target door starts there at the latest.
    ``door_facing()``: the target door's normal onto the walker's side (pixels), or None.
    ``px``: the walk's node positions (pixels, candidate_walk's): a turn at a room passed
    through is where the walk turns inside it (room_crossing_px), and it is within
    ahead_back_m of the door's node only when that point is."""
    if isinstance(model, bld.BuildingModel) or end < 2:
        return instr, dropped
    door = doormod.target_door(model, nodes, end)
    if door is None:
        return instr, dropped
    deg, back_m, offset_m = rules.door_ahead
    j = doormod.arrival_from(model, nodes, end, back_m)
    def near(i: int) -> bool:
        # a room passed through turns where its walk does, not at its label point
        if px is None or model.nodes[nodes[i]].kind != "room":
            return True
        return float(np.hypot(*(np.asarray(px[end]) - np.asarray(px[i])))) \
            * model.scale.m_per_px < back_m

    late = [x for x in instr if x.kind == "turn" and j < x.index < end
            and x.index not in through and near(x.index)]
    if not late:
        return instr, dropped
    normal = door_facing() if model.labels is not None else None
    # the leg runs from the last turn kept or door passed through (or the walk's start) to
    # the door
    kept = [x.index for x in instr if x.kind == "turn" and x not in late]
    kept += [i for i in through if i < end]
    leg0 = max(kept, default=doormod.walk_start(model, nodes))
    if not doormod.door_ahead(model, nodes, end, door, (deg, back_m, offset_m), normal=normal,
                              leg_start=leg0):
        return instr, dropped
    return ([x for x in instr if x not in late],
            dropped + [dirs.DroppedBend(bends=x.bends, angle_deg=x.angle_deg, rule="door-ahead",
                                        why=f"the target door is ahead of the turn at {x.node}")
                       for x in late])


def _last_turn_onto_door(model: PlanModel, rules: RuleBase, nodes: list[str], end: int,
                         instr: list, w, reach_m: float, door, door_facing, gap: list[float],
                         settle_m: float, through: list[int], s0: int, px) -> list:
    """The last turn before the target ``door`` (route position ``end``), when it is too
    near the arrival for the walked check of kbs.directions.plan_instructions (its chord
    after, ``gap`` clear of the bends and ``settle_m`` long, would reach walked metre
    ``reach_m``, where walked path ``w`` reaches the door): the walker's turn there is from
    their walked heading before the bends (``settle_m`` long, ending the bends' decision
    distance before them, not back past the step before) to the way they walk on to the
    door (:func:`kbs.walked.heading_onto_door`); said in place of the centre line's when
    kbs.directions.walked_said says so. The centre line's bends there may loop over
    junctions or bend across a hall, and their sum is no turn the walker makes (willow
    AU -> Y: -111 and -68 summed to "turn hard left (-180)", the walker turns about -100;
    stage889 K -> N: "light left (-20)" where the walker turns about -68, 1.7 m before a
    door on their right). A turn through a door passed through keeps its angle (the door's
    own rule, kbs.walked.through_doorway)."""
    from kbs.walked import heading_onto_door

    if isinstance(model, bld.BuildingModel) or not instr:
        return instr
    last = max(instr, key=lambda x: x.index)
    if last.kind != "turn" or last.decision == "door" or not last.bends or \
            not s0 < last.index < end:
        return instr
    # the group's bends' route positions (a group is told at one of its nodes and may
    # hold bends after it: a U-turn up a link, told at its first corner)
    pos = sorted(i for i in _bend_positions(nodes, last) if s0 < i < end)
    if not pos or any(pos[0] <= i <= last.index for i in through):
        return instr
    a, b = pos[0], max(pos[-1], last.index)
    g = max(gap[a:b + 1])
    wm = [float(x) for x in w.node_m]
    if wm[b] + g + settle_m <= reach_m + 1e-9:
        # its chord after fits before the arrival: the walked check measured it
        return instr
    prev = max([s0] + [x.index for x in instr if x.index < last.index] +
               [i for i in through if i < a])
    normal = door_facing()
    ahead = normal is not None and doormod.door_ahead(model, nodes, end, door,
                                                      rules.door_ahead, normal=normal,
                                                      leg_start=last.index)
    leg = np.asarray(px[end], dtype=float) - np.asarray(px[b], dtype=float)
    got = heading_onto_door(w, model.scale.m_per_px, wm[a], wm[b], g, settle_m, wm[prev],
                            reach_m, normal, ahead, leg)
    if got is None:
        return instr
    turning = (lambda v: abs(v) >= rules.turning_threshold_deg
               and not rules.band_for(v).merge)
    said = dirs.walked_said(last.angle_deg, got, turning, lambda v: rules.band_for(v).name,
                            rules.decision("walked_margin_deg"))
    if said == last.angle_deg:
        return instr
    return [replace(x, angle_deg=round(said, 2)) if x is last else x for x in instr]


def _legs_line(model: PlanModel, graph, path: list[int], edges: list[int], px: np.ndarray):
    """The route's centre-line polyline (pixels) for measuring its legs, and the distance
    (metres) along it to each route node: each edge's polyline, but a straight line at a
    room node the route crosses (``px``: the node positions the turn angles are measured
    on, a crossed room's centre where its walk turns, :func:`room_crossing_px`)."""
    nodes = [graph.ids[i] for i in path]
    room = [0 < i < len(nodes) - 1 and model.nodes[n].kind == "room"
            for i, n in enumerate(nodes)]
    pts = [np.asarray(px[0], dtype=float)]
    at = [0]
    for k, j in enumerate(edges):
        e = model.edges[graph.edge_ids[j]]
        pl = list(e.polyline_px) if not (room[k] or room[k + 1]) else []
        if pl and e.u != nodes[k]:
            pl = pl[::-1]
        for p in [*pl[1:-1], px[k + 1]]:
            p = np.asarray(p, dtype=float)
            if np.hypot(*(p - pts[-1])) > 1e-9:
                pts.append(p)
        at.append(len(pts) - 1)
    pts_a = np.asarray(pts)
    seg = np.hypot(*np.diff(pts_a, axis=0).T) if len(pts_a) > 1 else np.zeros(0)
    cum = np.r_[0.0, np.cumsum(seg)] * model.scale.m_per_px
    return pts_a, cum[at]


def walked_of(model: PlanModel, graph, path: list[int], edges: list[int], clear_m: float):
    """The walked path of a route (kbs.walked.walked_path; a building's level by level,
    kbs.building.walked_by_level), None without free space."""
    if isinstance(model, bld.BuildingModel) and edges:
        return bld.walked_by_level(model, [graph.ids[i] for i in path],
                                   [graph.edge_ids[j] for j in edges], clear_m)
    if model.labels is None or not edges:
        return None
    from kbs.walked import walkable, walked_path

    nodes = [graph.ids[i] for i in path]
    pts, node_at = centreline(model, nodes, [graph.edge_ids[j] for j in edges])
    return walked_path(walkable(model), model.scale.m_per_px, pts, node_at, clear_m,
                       open_labels=model.labels)


def walk_clearance(model: PlanModel, rules: RuleBase, profile: str) -> float:
    """The walked path's clearance from walls (metres): half the profile's clear width, at
    least the robot radius the plan was perceived with (a person keeps about that much)."""
    return max(rules.profiles[profile].min_clear_width_m / 2.0,
               float(model.robot_radius_m or 0.0))


def centreline(model: PlanModel, nodes: list[str],
                edge_ids: list[str]) -> tuple[list[tuple[float, float]], list[int]]:
    """The route's centre-line pixel polyline (each walked edge's polyline, oriented, from
    node to node) and the polyline index of every route node."""
    pts: list[tuple[float, float]] = [tuple(map(float, model.nodes[nodes[0]].px))]
    at = [0]
    for a, b, eid in zip(nodes[:-1], nodes[1:], edge_ids):
        e = model.edges[eid]
        pl = list(e.polyline_px) or [model.nodes[e.u].px, model.nodes[e.v].px]
        if e.u != a:
            pl = pl[::-1]
        for p in list(pl[1:-1]) + [model.nodes[b].px]:
            p = (float(p[0]), float(p[1]))
            if p != pts[-1]:
                pts.append(p)
        at.append(len(pts) - 1)
    return pts, at


def waypoints(model: PlanModel, nodes: list[str], edge_ids: list[str]
               ) -> tuple[list[tuple[float, float]], list[str | None]]:
    """The route's pixel polyline (each walked edge's polyline, oriented, joined) and the
    level of each point (a building route changes drawing at a lift or stairs)."""
    level = model.level_of if isinstance(model, bld.BuildingModel) else (lambda _k: model.level)
    if not edge_ids:
        return [tuple(model.nodes[nodes[0]].px)], [level(nodes[0])]
    out: list[tuple[float, float]] = []
    levels: list[str | None] = []
    for a, eid in zip(nodes[:-1], edge_ids):
        e = model.edges[eid]
        if e.kind in bld.VERTICAL_KINDS:
            continue     # the ride: the next edge starts where the walker leaves it
        lv = level(e.u)
        pl = list(e.polyline_px) or [model.nodes[e.u].px, model.nodes[e.v].px]
        if e.u != a:
            pl = pl[::-1]
        for p in pl:
            p = (float(p[0]), float(p[1]))
            if not out or out[-1] != p or levels[-1] != lv:
                out.append(p)
                levels.append(lv)
    return out, levels


def _bend_positions(nodes: list[str], x) -> list[int]:
    """The route positions of instruction ``x``'s bends (its group: the nodes of
    ``x.bends`` nearest its place ``x.index``), its place alone without bends."""
    def near(name: str) -> int:
        return min((i for i, n in enumerate(nodes) if n == name),
                   key=lambda i: abs(i - x.index), default=x.index)
    return [near(n) for n, _ in x.bends] or [x.index]
