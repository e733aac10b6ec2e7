"""The questions a candidate route's instructions ask of its walked path.

:func:`kbs.route_walk.candidate_walk` measures a candidate's centre line (its turn angles,
the distances to its nodes, the doors and rooms it passes through) and hands that geometry
to :class:`WalkedQuestions`. :func:`kbs.directions.plan_instructions` and the steps'
post-processing (:func:`kbs.directions.fold_close_turns`,
:func:`kbs.directions.fold_jog_through_door`) then ask it, through its bound methods, what
the walker does: whether a group of bends is a turn the walked path makes too
(:meth:`~WalkedQuestions.veto`), the heading change the walker makes across it
(:meth:`~WalkedQuestions.walked_angle`), the turn out of the origin's door
(:meth:`~WalkedQuestions.walked_leave`, :meth:`~WalkedQuestions.door_leave`), the angle
between a corner's legs (:meth:`~WalkedQuestions.legs`), the walked distance to a route
position (:meth:`~WalkedQuestions.walked_m`), and about two turns either side of a door
(:meth:`~WalkedQuestions.walked_across`, :meth:`~WalkedQuestions.oblique`).

The walked path (:mod:`kbs.walked`, pulled taut in the free space) costs a distance
transform and a pull per candidate: it is pulled on the first question that needs it, and
a candidate with no turn to check never pulls it. What is derived from it (the stations of
the rooms passed through, the target door's normal, the walker's start heading) is
computed once, on first asking, and kept.

Units and conventions: pixels ``(x, y)`` = ``(col, row)``, origin top-left; metres along the
route (the centre line's ``cum``, the walked path's ``node_m``); degrees, positive right.
Route positions index ``nodes`` (``angles[i - 1]`` is the centre line's bend at position
``i``).

The module-level helpers the questions rest on stay in :mod:`kbs.route_walk`, next to the
rest of the candidate's geometry (its post-processing shares several); this module
imports them, and :func:`kbs.route_walk.candidate_walk` imports this one when it runs.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import NamedTuple

import numpy as np

from kbs import building as bld
from kbs import doors as doormod
from kbs.route_walk import (_at_door, _bend_positions, _crossings_on_walk, _door_through,
                            _entered_normal, _legs_line, _round_corner_to_door,
                            _straight_through_door, walked_of)
from kbs.rulebase import RuleBase
from cognitive_map import PlanModel

_UNPULLED = object()   # the walked path before it is first asked for


class Facing(NamedTuple):
    """How the walker faces the route's ends (:attr:`WalkedQuestions.facing`)."""

    normal: object   # the target door's normal onto the walker's side (unit (x, y)), or None
    door: object     # the target door's centre (pixels (x, y)), or None without a door
    mine: object     # the walker's labels (kbs.doors.walker_labels)
    start: object    # the way the walker faces at the walk's start (kbs.doors.start_heading)


class WalkedQuestions:
    """The questions one candidate's instructions ask of its walked path.

    Built from the candidate's geometry as :func:`kbs.route_walk.candidate_walk` measured
    it: ``model``, ``rules``, the routing ``graph`` and the candidate's node indices
    ``path`` and edge indices ``edges`` in it, ``clear_m`` the walker's clearance (metres);
    ``nodes`` the route's node ids; ``px`` the route's points (pixels (x, y), a room passed
    through moved to where its walk turns, the origin's door stepped out of); ``angles``
    the centre line's bends (degrees, positive right, the leave turn's folded); ``cum``
    the distance along the centre line to each position (metres); ``s0`` and ``end`` the
    walk's start and arrival positions; ``decisions`` the decision points (position ->
    kind); ``through`` the positions of doors passed through; ``crossed`` the rooms passed
    through (position -> doors in and out); ``rides`` the positions where the route
    changes level; ``far`` the origin's door metres before the start node (a building's,
    else None); ``fold`` the leave window's last position and ``folded`` the last one whose
    bend went into the leave turn; ``settle`` the decision distance settle_m and ``gap``
    each position's grouping distance (metres).

    Its bound methods are the callbacks :func:`kbs.directions.plan_instructions`,
    :func:`kbs.directions.fold_close_turns` and :func:`kbs.directions.fold_jog_through_door`
    take. The walked path is pulled on the first question that needs it (:meth:`pulled`);
    :attr:`walked` is what was pulled (``CandidateWalk.walked``).
    """

    def __init__(self, model: PlanModel, rules: RuleBase, graph, path: list[int],
                 edges: list[int], clear_m: float, *, nodes: list[str], px: np.ndarray,
                 angles: np.ndarray, cum: list[float], s0: int, end: int,
                 decisions: dict[int, str], through: list[int], crossed: dict[int, tuple],
                 rides: list[int], far, fold: int, folded: int, settle: float,
                 gap: list[float]):
        self.model, self.rules, self.graph = model, rules, graph
        self.path, self.edges, self.clear_m = path, edges, clear_m
        self.nodes, self.px, self.angles, self.cum = nodes, px, angles, cum
        self.s0, self.end, self.decisions, self.through = s0, end, decisions, through
        self.crossed, self.rides, self.far = crossed, rides, far
        self.fold, self.folded, self.settle, self.gap = fold, folded, settle, gap
        self._walked = _UNPULLED
        self._door_m = _UNPULLED
        self._on_walk = _UNPULLED

    # -- the walked path and what is derived from it, each once, on first asking ----------

    def pulled(self):
        """The route's walked path (:class:`kbs.walked.Walked`), pulled once, on first
        asking; None without free space."""
        if self._walked is _UNPULLED:
            self._walked = walked_of(self.model, self.graph, self.path, self.edges,
                                     self.clear_m)
        return self._walked

    @property
    def walked(self):
        """The walked path as pulled so far: a :class:`kbs.walked.Walked`, None without free
        space, False when no question pulled it (``CandidateWalk.walked``)."""
        return False if self._walked is _UNPULLED else self._walked

    def _pulled_so_far(self):
        # the walked path if a question pulled one, else None (never pulls it)
        return None if self._walked is _UNPULLED else self._walked

    @cached_property
    def facing(self) -> Facing:
        """The target door's normal onto the walker's side and the way the walker faces at
        the walk's start, once per candidate."""
        # (into the building from an entrance, out of the origin room's door:
        # kbs.doors.start_heading)
        model, nodes, s0, end = self.model, self.nodes, self.s0, self.end
        door = doormod.target_door(model, nodes, end)
        mine = doormod.walker_labels(model, nodes, s0, end)
        normal = doormod.door_normal(model, door, mine) if door and mine else None
        return Facing(normal, door.centre_px if door else None, mine,
                      doormod.start_heading(model, nodes, s0, mine))

    def door_normal(self):
        """The target door's normal onto the walker's side (unit (x, y)), or None."""
        return self.facing.normal

    @cached_property
    def turns_at(self):
        """The walked stations (metres, per route position) the veto asks a room passed
        through at: the walk's point nearest where it turns in the room
        (:func:`kbs.route_walk._crossings_on_walk` without its doors). Pulls the walk."""
        return _crossings_on_walk(self.pulled(), self.graph.px[self.path], self.px,
                                  self.nodes, self.model).node_m

    def on_walk(self):
        """The walked path with each room passed through at the station where the walk
        turns in it (:func:`kbs.route_walk._crossings_on_walk`): the stations the steps are
        measured by. None before the walk is pulled (never pulls it)."""
        if self._on_walk is _UNPULLED:
            w = self._pulled_so_far()
            self._on_walk = w if w is None else _crossings_on_walk(
                w, self.graph.px[self.path], self.px, self.nodes, self.model, self.crossed)
        return self._on_walk

    def measured(self):
        """:meth:`on_walk` when a question pulled a walked path, else None: the walk the
        steps' post-processing measures on (never pulls it)."""
        return self.on_walk() if self._pulled_so_far() is not None else None

    def turns_between(self, a_m: float, b_m: float) -> bool:
        """Does the walked path (the steps' measured walk) turn by the turning threshold at
        a corner between walked metres ``a_m`` and a stride before ``b_m`` (the taut path's
        veer into a doorway is no turn of the walk)? False without a measured walk."""
        from kbs.walked import turns_between

        w = self.measured()
        return w is not None and turns_between(w, self.model.scale.m_per_px, a_m, b_m,
                                               self.rules.turning_threshold_deg)

    def approach(self, at_m: float) -> int:
        """The side (+1 right, -1 left, 0 none) on which the target door lies in the wall
        alongside the walker coming to walked metres ``at_m`` of the measured walk
        (:func:`kbs.walked.door_alongside`; ``approach`` of
        :func:`kbs.directions.tell_walked_corners`). Never pulls the walk."""
        from kbs.walked import door_alongside

        w, f = self.measured(), self.facing
        if w is None:
            return 0
        return door_alongside(w, self.model.scale.m_per_px, at_m, self.settle,
                              self.model.labels, f.mine, f.door, f.normal)

    def door_station(self):
        """The walked metres at a building's origin door metres before the start node
        (:func:`kbs.building.origin_door_far`), else None. Never pulls the walk."""
        return self._door_station(self._pulled_so_far())

    def _door_station(self, w):
        # the route's walked metres at the origin's door metres before the start node (the
        # walk on the origin's level starts there), None when there is none
        if self.far is None or w is None:
            return None
        if self._door_m is _UNPULLED:
            self._door_m = bld.door_station(self.model, w, self.nodes, self.rides, self.s0,
                                            self.end, self.far)
        return self._door_m

    @cached_property
    def _centre_line(self):
        # the route's centre line the legs are measured on (kbs.route_walk._legs_line):
        # its points (pixels (x, y)) and the metres along it to each route position
        return _legs_line(self.model, self.graph, self.path, self.edges, self.px)

    # -- geometry on the centre line ------------------------------------------------------

    def way_in(self, a: int):
        """The way through the last door passed through before route position ``a``: the
        centre line from that door to the next distinct node (pixels (x, y)), None if
        none."""
        px, through = self.px, self.through
        t = max(i for i in through if i < a)
        return next((px[k] - px[t] for k in range(t + 1, len(self.nodes))
                     if float(np.hypot(*(px[k] - px[t]))) > 1e-9), None)

    def _turns_to_door(self, a: int, b: int, w, g: float) -> bool:
        # a choice whose heading after runs into the arrival (its chord after reaches the
        # target's door) has no walked heading of its own: the centre line's turn stands
        # when the target door lies that way from the way through the door, by at least
        # threshold_deg (a 4 x 1.4 m hall entered through its long side, its west room's
        # door 2 m along: "turn normal left", then the door ahead); a door the other way
        # is for the walked check (office_a G -> S: the axis bends right, the walker bears
        # left across the hall to S's door)
        from kbs.walked import stations

        q = self.facing.door
        if q is None or float(w.node_m[b]) + g + self.settle <= float(w.node_m[self.end]):
            return False
        way = self.way_in(a)
        if way is None:
            return False
        bend = float(sum(self.angles[i - 1] for i in range(a, b + 1)))
        s_a, cum = float(w.node_m[a]) / self.model.scale.m_per_px, stations(w)
        to = np.asarray(q, dtype=float) - [np.interp(s_a, cum, w.px[:, k]) for k in (0, 1)]
        bearing = float(np.degrees(np.arctan2(way[0] * to[1] - way[1] * to[0], way @ to)))
        return bearing * bend > 0 and abs(bearing) >= self.rules.turning_threshold_deg

    # -- the callbacks of kbs.directions ---------------------------------------------------

    def veto(self, a: int, b: int, g: float, chord_m: float | None = None):
        """The walked path's heading change (degrees, positive right) across the group of
        bends at route positions ``a..b``, chords ``g`` metres clear of them; None when it
        cannot tell or the centre line's turn stands (``walked_turn`` of
        :func:`kbs.directions.plan_instructions`). Pulls the walk."""
        from kbs.walked import across_to_door, heading_change

        model, rules, nodes, px = self.model, self.rules, self.nodes, self.px
        s0, end, through, settle = self.s0, self.end, self.through, self.settle
        # the chords' length: settle_m, or shorter to keep clear of a neighbouring turn
        # (kbs.directions._chord_within); the headings are measured over it, the kind of
        # place the group is (beyond a door, the last before the arrival) is not
        chord = settle if chord_m is None else chord_m

        w = self.pulled()
        if w is None:
            return None
        if through:
            # (a room passed through is where the walk turns in it: _crossings_on_walk)
            # (which kind of choice it is stays by the full chord: a chord cut short of the
            # door's own turn makes the first choice beyond it no less the first)
            at = _at_door(through, a, b, self.turns_at, g, settle)
            # the leg after the choice, to the target's door node (metres, straight line)
            leg_m = float(np.hypot(*(px[end] - px[b]))) * model.scale.m_per_px
            # a room passed through turns where its walk turns (room_crossing_px: in along
            # the door's normal to the room's middle, then on to the next door), a model of
            # the walker of its own: its turn stands, as the taut path cuts across a small
            # hall (the suite's 1.2-1.8 m hall read as a room, walked along after the door)
            crossed = any(model.nodes[nodes[i]].kind == "room" for i in range(a, b + 1))
            if at == "door" and not isinstance(model, bld.BuildingModel):
                # the door's turn drawn in bends before it, in the space before: the
                # walker makes it only if their heading changes before the doorway
                # (_straight_through_door; docs/angles.md "A weave before a door")
                lo = max([float(w.node_m[s0])] + [float(w.node_m[i]) for i in through
                                                  if i < a])
                way = self.way_in(a) if any(i < a for i in through) else \
                    self.facing.start
                return _straight_through_door(model, nodes, self.angles, s0, end, through, a,
                                              b, w, self.turns_at, g, chord, lo, way,
                                              rules.turning_threshold_deg)
            if at == "door" or (at == "after" and leg_m >= rules.door_ahead[1]
                                and (crossed or isinstance(model, bld.BuildingModel)
                                     or self._turns_to_door(a, b, w, g))):
                return None
            if at == "after" and not isinstance(model, bld.BuildingModel):
                # the first choice in the space beyond a door passed through: the walked
                # path's heading change from the way through the door (the centre line
                # from the door into the space, the leg the door's own turn is measured
                # onto: the walker passes the doorway facing into it) to the way the walk
                # goes on. Within ahead_back_m of the target's door (doors.toml) the leg
                # gives the walker no heading of its own and the door's side decides
                # (heading_change's arrival case); farther, in an open area (a corridor
                # space) entered by a door, the centre line's node bend is the medial
                # axis' (office_a G -> S: +32 "turn normal right" where the walker bears
                # left to S's door), so the walked path says whether and which way the
                # walker turns (docs/angles.md, "The first choice beyond a door")
                way = self.way_in(a)
                facing = self.facing
                wm = w.node_m
                return heading_change(w, model.scale.m_per_px, float(wm[a]), float(wm[b]), g,
                                      chord, float(wm[a]), float(wm[end]), facing.normal,
                                      facing.door, start_heading=way, start_facing=True)
        if isinstance(model, bld.BuildingModel):   # on the level the bends are on
            return bld.level_heading_change(model, w, nodes, self.rides, a, b, g, chord, s0,
                                            end, lo_m=self._door_station(w))
        facing = self.facing
        wm = w.node_m
        if _round_corner_to_door(model, rules, px, self.cum, nodes, s0, end, a, b, g, settle,
                                 float(wm[b]), float(wm[end]), facing.normal, facing.door):
            return None
        # bearing across a hall to the target door beside the way walked is no turn
        # (kbs.walked.across_to_door); at a junction among the bends, or crossing
        # steeply, only to a door in the walker's own wall (kbs.walked.own_wall: a
        # concourse's braid round its seating is no choice, a side corridor is)
        held = [self.decisions[i] for i in range(a, b + 1) if i in self.decisions]
        if all(k == "junction" for k in held) and across_to_door(
                w, model.scale.m_per_px, float(wm[a]), float(wm[b]), g, chord,
                float(wm[s0]), facing.normal, facing.door, labels=model.labels,
                mine=facing.mine, at_choice=bool(held)):
            return 0.0
        # a room passed through is asked where the walk turns in it (_crossings_on_walk)
        tm = self.turns_at
        return heading_change(w, model.scale.m_per_px, float(tm[a]), float(tm[b]), g, chord,
                              float(wm[s0]), float(wm[end]), facing.normal, facing.door,
                              start_heading=facing.start,
                              start_facing=model.nodes[nodes[s0]].kind == "entrance",
                              labels=model.labels, mine=facing.mine)

    def _onto_corridor_at(self, t: int) -> bool:
        """Does the door passed through at route position ``t`` open onto a corridor that
        the route turns along at the door's node (its own bend at least the turning
        threshold)?"""
        model, nodes = self.model, self.nodes
        if abs(float(self.angles[t - 1])) < self.rules.turning_threshold_deg:
            return False
        entered = next((model.nodes[nodes[k]].space for k in range(t + 1, len(nodes))
                        if model.nodes[nodes[k]].space is not None), None)
        sp = model.spaces.get(entered) if entered is not None else None
        return sp is not None and sp.kind == "corridor"

    def walked_angle(self, a: int, b: int, g: float, chord_m: float | None = None):
        """The heading change the walker makes across the group of bends at route
        positions ``a..b`` (degrees, positive right; None when it cannot tell), to be said
        when it disagrees with the centre line's (``walked_angle`` of
        :func:`kbs.directions.plan_instructions`). Pulls the walk."""
        # the walked path's heading over chords g clear of the bends, or, at a door passed
        # through, from that heading before to the door's normal into the space entered
        # (the walker passes a doorway facing along it, however the taut path cuts
        # through it)
        from kbs.walked import heading_change, through_doorway

        model, nodes, s0, end = self.model, self.nodes, self.s0, self.end
        through, settle = self.through, self.settle
        if not isinstance(model, bld.BuildingModel) and model.labels is None:
            return None
        w = self.pulled()
        if w is None:
            return None
        chord = settle if chord_m is None else chord_m
        if isinstance(model, bld.BuildingModel):
            # on the level the bends are on (kbs.building.level_walked_angle), to the group's
            # last bend (a lift's cabin or landing after it bends nothing: the heading after
            # is the way into it); a door passed through or the first choice beyond it, a
            # room crossed: the veto's own (walked_angle's cases below need the plan's labels)
            if any(a <= i <= b for i in through) or \
                    (through and _at_door(through, a, b, self.turns_at, g, settle) == "after") \
                    or any(model.nodes[nodes[i]].kind == "room" for i in range(a, b + 1)):
                return None
            last = max((i for i in range(a, b + 1) if abs(float(self.angles[i - 1])) > 1e-6),
                       default=b)
            return bld.level_walked_angle(model, w, nodes, self.rides, a, last, g, chord, s0,
                                          end, lo_m=self._door_station(w))
        facing = self.facing
        wm, tm = w.node_m, self.turns_at
        lo = max([float(wm[s0])] + [float(wm[i]) for i in through if i < a])
        way = self.way_in(a) if any(i < a for i in through) else facing.start
        t = next((i for i in through if a <= i <= b), None)
        if t is not None and self._onto_corridor_at(t):
            # through a door onto a corridor, turning along it at the door's own node: the
            # walker keeps no heading along the door's normal (floor302 room AV -> S: out of
            # a flat's room north into the corridor and west along it, the centre line -107
            # at the door's node, "turn light left through the door" from the -17 to the
            # normal); the heading after is the corridor's, as for any turn (below)
            t = None
        if t is not None:
            normal = _entered_normal(model, nodes, s0, end, t)
            got = through_doorway(w, model.scale.m_per_px, float(tm[a]), float(tm[t]), g,
                                  chord, lo, normal, way)
            if got is None or got[0] * got[1] <= 0.0 or \
                    abs(got[1]) < self.rules.turning_threshold_deg:
                # (only where the walked path's own heading across the doorway turns the
                # same way, by the threshold: else the door's normal is no way walked, a
                # wide opening drawn as a door, its normal across the walk, on willow's
                # AU -> Y read +57 for a -67 left the walker makes)
                return None
            return got[0]
        if (through and _at_door(through, a, b, tm, g, settle) == "after") or \
                any(model.nodes[nodes[i]].kind == "room" for i in range(a, b + 1)) or \
                float(tm[b]) + g + chord > float(wm[end]) + 1e-9:
            # (the first choice beyond a door, a room passed through (its walk turns where
            # room_crossing_px puts it, a model of the walker of its own: the taut path cuts
            # across a small hall read as a room, the suite's s10 hall A3 +90 walked +25),
            # or a heading after that runs into the arrival: the existing veto judges those.
            # By the arrival the walked heading
            # is no leg's: a chord slid short of the target's door, or the bearing to it,
            # measures the cut into the doorway, -125 for the generated turn back up a
            # 2.6 m link to a door 2.5 m on, a U-turn, tests/test_directions_link_uturn.py)
            return None
        return heading_change(w, model.scale.m_per_px, float(tm[a]), float(tm[b]), g, chord,
                              lo, float(wm[end]), start_heading=way)

    def walked_leave(self, nxt: int):
        """The walker's turn out of the origin's door (degrees, positive right), or None
        (``walked_leave`` of :func:`kbs.directions.plan_instructions`). Pulls the walk."""
        # from the way they face stepping out of it (kbs.doors.start_heading) to the walked
        # path's heading over a chord past the bends folded into the leave turn, up to
        # settle_m long, starting up to half settle_m past them (the taut path's veer round
        # the door's jamb is no heading), and ending a stride short of route position
        # ``nxt`` (the centre line's next turn, or the arrival: the walked path cuts that
        # corner before its node). None when the heading is unknown or that leaves less
        # than MIN_CHORD_M of path
        from kbs.walked import MIN_CHORD_M, STRIDE_M, heading_change

        model, s0, end, gap, settle = self.model, self.s0, self.end, self.gap, self.settle
        if not isinstance(model, bld.BuildingModel) and model.labels is None:
            return None
        w = self.pulled()
        if w is None:
            return None
        wm = w.node_m
        if isinstance(model, bld.BuildingModel):
            # on the origin level's own run and plan (kbs.building.level_leave)
            return bld.level_leave(model, w, self.nodes, self.rides, s0, end,
                                   float(wm[self.folded]),
                                   min(float(wm[nxt]), float(wm[end])), gap[s0], settle)
        if self.facing.start is None:
            return None
        a_m, b_m = float(wm[s0]), float(wm[self.folded])
        stop = min(float(wm[nxt]), float(wm[end])) - STRIDE_M
        # (with less than a stride of path left past the folded bends the chord is what
        # is left, never before them, as kbs.walked.heading_change slides a chord the end
        # cuts short: floor302 room AK -> C, a foyer crossed 1.3 m past the door and the
        # next turn 2 m past it, left 0.98 m, and no walked leave at all)
        start = max(b_m, min(b_m + min(gap[s0], settle / 2.0), stop - STRIDE_M))
        if stop - start < MIN_CHORD_M:
            return None
        stop = min(stop, start + settle)
        return heading_change(w, model.scale.m_per_px, a_m, b_m, start - b_m, stop - start,
                              a_m, stop + 1e-6, start_heading=self.facing.start)

    def door_leave(self):
        """The walker's turn out of the origin's door metres before the start node
        (degrees, positive right), or None (``door_leave`` of
        :func:`kbs.directions.plan_instructions`). Pulls the walk."""
        # from its normal to the walked heading on the way to the node
        # (kbs.building.level_leave)
        w = self.pulled()
        at = self._door_station(w)
        if at is None:
            return None
        return bld.level_leave(self.model, w, self.nodes, self.rides, self.s0, self.end, at,
                               float(w.node_m[self.s0]), self.settle / 2.0, self.settle,
                               door=self.far)

    def walked_m(self, i: int):
        """The walked distance (metres) to route position ``i`` (:meth:`on_walk`), None
        before the walk is pulled (``walked_m`` of :func:`kbs.directions.plan_instructions`;
        never pulls it)."""
        if self._pulled_so_far() is None:   # pulled by the veto of the turns it is asked about
            return None
        return float(self.on_walk().node_m[i])

    # a turn's angle is the angle between its legs, each measured over its straight length
    # (kbs.walked.legs_turn) beyond the corner's rounding (kbs.walked.corner_rounding_m, at
    # least the decision distance): the medial axis rounds a sharp corner over more than a
    # corridor width, perception then draws it as a large bend and a small one some 2 m
    # on, and the small one, outside the group, would be missing from the corner's angle.
    # Measured along the route's centre line (its edges' polylines; a room crossed, by
    # where its walk turns as above), in metres; a route between levels keeps the summed
    # bends.
    def legs(self, a: int, b: int, net: float, lo: int, hi: int):
        """The angle between the legs (degrees, positive right) of the group of bends at
        route positions ``a..b`` summing to ``net``, not beyond route positions ``lo`` and
        ``hi``; None when it cannot tell (``leg_turn`` of
        :func:`kbs.directions.plan_instructions`). Never pulls the walk."""
        from kbs.walked import corner_rounding_m, legs_turn

        model, nodes, through, fold = self.model, self.nodes, self.through, self.fold
        line_px, at_m = self._centre_line
        half = max((float(model.nodes[nodes[i]].clearance_m or 0.0) for i in range(a, b + 1)
                    if model.nodes[nodes[i]].kind != "room"), default=0.0)
        away = max(max(self.gap[a:b + 1]), corner_rounding_m(half, net))
        # a door passed through bounds the legs (the walker faces into the space entered
        # there), whether or not its own step was a turn
        lo = max([lo] + [i for i in through if i < a])
        hi = min([hi] + [i for i in through if i > b])
        # nor back past the bends folded into the leave turn (_leave_window): they are
        # that turn's corner, and a leg reaching round it measures it again (floor302 room
        # Y -> AB: out of the door north into a 1.3 m foyer, right, right, 2.4 m south and
        # left through the corridor's door; the leg before reached back into room Y and
        # the -81 at that door read -12, "go through the door")
        if fold < a:
            lo = max(lo, fold)
        return legs_turn(line_px, model.scale.m_per_px, float(at_m[a]), float(at_m[b]),
                         away, self.settle, float(at_m[lo]), float(at_m[hi]))

    # -- the callbacks of kbs.directions.fold_jog_through_door ----------------------------

    def walked_across(self, x, y, t: int, lo, hi):
        """The walker's heading change from before turn ``x``'s bends to after turn ``y``'s
        on the walked path, with the one from before to the normal of the door passed
        through at route position ``t`` (degrees, positive right): ``(to_door, total)``, or
        None (``across`` of :func:`kbs.directions.fold_jog_through_door`). Never pulls the
        walk: measured on :meth:`measured`."""
        # (kbs.walked.heading_change; kbs.walked.through_doorway: the walker passes a
        # doorway facing along it); chords settle_m long, half of it clear of the bends
        # (the taut path's veer round a door's jamb is no heading), not past the turn steps
        # before (lo) and after (hi), nor doors passed through before x and after y. None
        # when the door's normal or a heading is unknown
        from kbs.walked import heading_change, through_doorway

        model, nodes, s0, end = self.model, self.nodes, self.s0, self.end
        through, settle = self.through, self.settle
        # (the walk is pulled by the veto of the turns asked about: two turns, checked)
        w = self.measured()
        if w is None or isinstance(model, bld.BuildingModel):
            return None
        normal = _entered_normal(model, nodes, s0, end, t)
        if normal is None:
            return None
        a = min(_bend_positions(nodes, x))
        b = max(_bend_positions(nodes, y))
        wm, m = w.node_m, model.scale.m_per_px
        lo_m = max(float(wm[s0]), *(float(wm[k]) for k in through if k < x.index),
                   float(wm[lo]) if lo is not None else 0.0)
        hi_m = min(float(wm[end]), *(float(wm[k]) for k in through if k > y.index),
                   float(wm[hi]) if hi is not None else math.inf)
        way = self.way_in(a) if any(k < a for k in through) else self.facing.start
        total = heading_change(w, m, float(wm[a]), float(wm[b]), settle / 2.0, settle,
                               lo_m, hi_m, start_heading=way)
        door = through_doorway(w, m, float(wm[a]), float(wm[t]), settle / 2.0, settle, lo_m,
                               normal, way)
        if total is None or door is None:
            return None
        return door[0], total

    # two turns the opposite ways across a door, closer than settle_m: the walker's one
    # turn there, or none (a door in a wall across the way, the centre line jogging to it)
    def oblique(self, t: int, to_door: float) -> bool:
        """Whether the walker passes the door at route position ``t`` on a heading
        ``to_door`` degrees off its normal with its opening seen along that heading
        (width x cos) a shoulder breadth or more (directions.toml pass_width_m)
        (``oblique`` of :func:`kbs.directions.fold_jog_through_door`)."""
        d = _door_through(self.model, self.nodes, self.end, self.s0, t)
        return d is not None and d.width_m * max(math.cos(math.radians(to_door)), 0.0) >= \
            self.rules.decision("pass_width_m") - 1e-9
