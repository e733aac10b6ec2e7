"""The rule engine: an experta ``KnowledgeEngine`` that derives the optimal route, its
directions and the target door for one request (the paper's modules E-H).

Facts are what one request reasons about, never the whole graph or pixels (experta's joins
compare every new fact with every stored one): the request, the profile and policies, the
direction bands, the k candidate routes and their turning counts, the chosen route's turns,
the doors of its last corridor. Graph work (edge costs, Yen's k shortest paths, angles,
sides) runs in numpy/scipy (``kbs/routing.py``, ``kbs/doors.py``) inside the rules, whose
parameters all come from the rule files (``kbs/rulebase.py``). Every firing is recorded
(``kbs/trace.py``) and returned in ``RouteAnswer.firings``.

Rule chain, by salience (highest first)::

    apply_profile     Request + Profile            -> GraphFiltered    (narrow edges closed)
    apply_policy      Request + GraphFiltered + Policy (for this profile) -> PolicyApplied
    k_shortest        Request + GraphFiltered      -> Candidate x k    (scipy yen)
    count_turnings    Candidate                    -> Turns            (turn instructions)
    judge_length      Candidate + shortest Candidate -> Eligibility    (tolerance)
    beats             two eligible candidates      -> Beaten           (fewer turnings / shorter)
    choose            eligible, not Beaten         -> Choice
    route_turns       Choice + Candidate           -> Turn per instruction, MergedBends,
                                                      DroppedBends
    classify_turn     Turn + Band (angle in band)  -> Direction
    last_corridor     Choice + Candidate + Turns   -> LastCorridor, CorridorDoor per door
    count_doors       target CorridorDoor          -> TargetDoor       (side, ordinal)
    compose_steps     Choice + Directions          -> Step per instruction
    arrival(_without_door)  StepsDone (+ TargetDoor) -> Arrival

Units: metres, degrees (positive right), pixels ``(col, row)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from kbs import building as bld
from kbs import directions as dirs
from kbs import doors as doormod
from kbs import routing
from kbs._experta import MATCH, NOT, TEST, Fact, Rule
from kbs.answer import Candidate as AnswerCandidate
from kbs.answer import Firing, RouteAnswer, TargetDoor
from kbs.errors import UserError
from kbs.rulebase import RuleBase
from kbs.trace import TracingEngine
from perception.model import PlanModel


# --------------------------------------------------------------------------- facts

class Request(Fact):
    """A route question: origin and target node ids, the profile walking."""


class Profile(Fact):
    """The walking profile: name, min_clear_width_m, source (rule file line)."""


class Policy(Fact):
    """One policy of the rule files: name, index, profiles, except_profiles, source."""


class Preference(Fact):
    """How candidates compare: mode ("fewest_turnings" | "shortest"), source."""


class Band(Fact):
    """A direction band: name, lo, hi (|angle| degrees, [lo, hi)), closed_top, right,
    left, merge, source."""


class GraphFiltered(Fact):
    """The profile's clearance has been applied to the edge costs."""


class PolicyApplied(Fact):
    """A policy changed ``edges`` edges."""


class Candidate(Fact):
    """One of the k shortest simple routes: rank (1 = cheapest), nodes, length_m, cost_m."""


class CandidatesFound(Fact):
    """Yen ran: n candidates."""


class NoRoute(Fact):
    """No walkable route under the profile and policies."""


class Turns(Fact):
    """A candidate's turnings: rank, turns (count), at (route indices), nodes."""


class Eligibility(Fact):
    """Whether a candidate is within the length tolerance: rank, eligible, ratio, cost_m."""


class Beaten(Fact):
    """Candidate ``rank`` loses to candidate ``by``."""


class Choice(Fact):
    """The optimal candidate: rank, reason."""


class Turn(Fact):
    """The chosen route's turn at index/node: angle_deg (positive right)."""


class MergedBends(Fact):
    """Bends of the centre line summed into the instruction at node ``at``: bends, angle_deg."""


class DroppedBends(Fact):
    """Bends of the centre line that give no instruction: bends, angle_deg (their sum),
    walked_deg (the walked path's turn across them, when that is why)."""


class Direction(Fact):
    """The word for a turn: index, node, word, angle_deg, band, merge."""


class LastCorridor(Fact):
    """Where the last corridor starts (index, node) and the target door ("" if none)."""


class CorridorDoor(Fact):
    """A door beside the last corridor: door, node, side, position_m, target, ahead."""


class TargetDoorFact(Fact):
    """The target door: door, side, ordinal, of."""


class StepFact(Fact):
    """One instruction: order, text, direction, distance_m."""


class StepsDone(Fact):
    """All steps composed: n."""


class Arrival(Fact):
    """The last instruction's text."""


# The engine's rules for `cogmap rules list/show`: name -> (what it does, the rule-file
# entries it takes its parameters from). Keep in step with the methods below.
RULE_DOCS: dict[str, tuple[str, tuple[tuple[str, str], ...]]] = {
    "apply_profile": ("close edges narrower than the profile's clear width, and doorways "
                      "through narrower doors", (("profiles.toml", "profile"),)),
    "apply_policy": ("forbid, penalise or make one-way the edges/doors with a policy's tag, "
                     "for the profiles it names", (("policies.toml", "policy"),)),
    "k_shortest": ("the k shortest simple routes (Yen, scipy) become Candidate facts",
                   (("routing.toml", "routing.k"),)),
    "count_turnings": ("count a candidate's turnings: its turn instructions (bends closer "
                       "than the decision distance summed; |sum| >= the threshold)",
                       (("routing.toml", "routing.turning_threshold_deg"),
                        ("directions.toml", "decisions"))),
    "judge_length": ("a candidate more than tolerance x the shortest is not eligible",
                     (("routing.toml", "routing.tolerance"),)),
    "beats": ("an eligible candidate beats another with more turnings (ties: shorter)",
              (("routing.toml", "routing.prefer"),)),
    "choose": ("the eligible candidate nobody beats is the optimal route",
               (("routing.toml", "routing.prefer"),)),
    "route_turns": ("the chosen route's instructions become Turn facts: bends closer than the "
                    "decision distance summed (MergedBends), those that cancel dropped "
                    "(DroppedBends), junctions passed straight on a 'continue'",
                    (("directions.toml", "decisions"),)),
    "classify_turn": ("a turn's angle -> the word of the band it lies in",
                      (("directions.toml", "band"),)),
    "last_corridor": ("find the last corridor and the doors beside it, with their sides",
                      (("doors.toml", "doors.last_corridor"), ("doors.toml", "doors.ignore_tags"))),
    "count_doors": ("the target door's ordinal among the doors on its side, in walking order",
                    (("doors.toml", "doors"),)),
    "compose_steps": ("one step per instruction (a turn, or a 'continue' at a junction "
                      "passed straight on), the walk between two one 'go N m'; a landmark "
                      "beside a turn names it",
                      (("directions.toml", "text"), ("directions.toml", "landmarks"))),
    "arrival": ("the last step names the target door: 'the 3rd door on your left'",
                (("doors.toml", "doors.arrival"),)),
    "arrival_without_door": ("the last step when the target is not behind a corridor door",
                             (("doors.toml", "doors.arrival_without_door"),)),
}


def _better(mode: str, ta: int, ca: float, ra: int, tb: int, cb: float, rb: int) -> bool:
    """Does candidate a beat candidate b? Fewest turnings then cost (or cost only), then rank."""
    if mode == "shortest":
        return (ca, ra) < (cb, rb)
    return (ta, round(ca, 6), ra) < (tb, round(cb, 6), rb)


def _in_band(a: float, lo: float, hi: float, top: bool) -> bool:
    a = abs(a)
    return lo <= a < hi or (top and a == hi)


def _for_profile(p: str, profiles, except_profiles) -> bool:
    return (not profiles or p in profiles) and p not in except_profiles


# --------------------------------------------------------------------------- the engine

class RouteEngine(TracingEngine):
    """The rules of one request. Set :attr:`model` and :attr:`rules`, then :meth:`ask`."""

    def __init__(self, model: PlanModel, rules: RuleBase,
                 watch: Callable[[Firing], None] | None = None):
        super().__init__(watch=watch)
        self.model = model
        self.rules = rules
        self.graph = routing.graph_of(model)

    # -- helpers used by the rules
    def _src(self, file: str, key: str) -> str:
        return self.rules.source(file, key)

    def _facts(self, cls) -> list:
        return [f for f in self.facts.values() if isinstance(f, cls)]

    # -- graph filtering
    @Rule(Request(profile=MATCH.p),
          Profile(name=MATCH.p, min_clear_width_m=MATCH.w, source=MATCH.src),
          salience=100)
    def apply_profile(self, p, w, src):
        state = self._state
        closed = routing.close_narrow(self.graph, self.model, state["costs"], w)
        self.explain(src, f"profile {p}: {len(closed)} edges narrower than {w:g} m closed")
        v = self.rules.vertical
        n = bld.vertical_costs(self.model, self.graph.edge_ids, state["costs"].fwd,
                               state["costs"].bwd, v)
        if n:
            self.explain(self._src("routing.toml", "vertical"),
                         f"{n} lift and stairs links priced: a lift {v['lift_wait_m']:g} m + "
                         f"{v['lift_per_floor_m']:g} m a floor, stairs "
                         f"{v['stairs_per_floor_m']:g} m a floor")
        self.declare(GraphFiltered(profile=p, closed=len(closed)))

    @Rule(Request(profile=MATCH.p), GraphFiltered(),
          Policy(name=MATCH.name, index=MATCH.i, profiles=MATCH.profiles,
                 except_profiles=MATCH.exc, source=MATCH.src),
          TEST(lambda p, profiles, exc: _for_profile(p, profiles, exc)),
          salience=90)
    def apply_policy(self, p, name, i, src, profiles, exc):
        pol = self.rules.policies[i]
        affected = routing.apply_policy(self.graph, self.model, self._state["costs"], pol)
        what = {"forbid": "forbidden", "penalise": "penalised",
                "one_way": f"made one-way ({pol.direction})"}[pol.action]
        self.explain(src, f"policy {name!r}: {len(affected)} edges {what}"
                     + (f" (tag {pol.tag})" if pol.tag else ""))
        self.declare(PolicyApplied(name=name, edges=len(affected)))

    # -- candidates
    @Rule(Request(origin=MATCH.o, target=MATCH.t, profile=MATCH.p), GraphFiltered(),
          NOT(CandidatesFound()), salience=80)
    def k_shortest(self, o, t, p):
        g = self.graph
        dg = routing.digraph(g, self._state["costs"])
        self._state["digraph"] = dg
        k = self.rules.k
        paths = routing.k_shortest_paths(dg, g.index[o], g.index[t], k)
        self.explain(self._src("routing.toml", "routing.k"),
                     f"Yen: {len(paths)} of k = {k} shortest simple routes {o} -> {t}")
        for rank, (path, cost) in enumerate(paths, 1):
            edges = routing.path_edges(dg, path)
            length = float(g.length[edges].sum()) if edges else 0.0
            self._state["paths"][rank] = (path, edges)
            self.declare(Candidate(rank=rank, nodes=tuple(g.ids[i] for i in path),
                                   length_m=round(length, 3), cost_m=round(cost, 3)))
        self.declare(CandidatesFound(n=len(paths)))
        if not paths:
            self.declare(NoRoute(origin=o, target=t, profile=p))

    @Rule(Candidate(rank=MATCH.r, nodes=MATCH.ns), salience=70)
    def count_turnings(self, r, ns):
        nodes = list(ns)
        path, edges = self._state["paths"][r]
        # turnings of the corridor walk: leaving the origin room and entering the target
        # room through their doors are not turnings (they are the start and the arrival);
        # a turning is a turn instruction (kbs.directions.plan_instructions): bends closer
        # than the decision distance are summed, a weave that swings back is none
        walk = candidate_walk(self.model, self.rules, self.graph, path, edges,
                              self._state["clear_m"])
        self._state["rides"][r] = walk.rides
        if walk.walked is not False:       # pulled taut already (False: not yet)
            self._state["walked"][r] = walk.walked
        thr = self.rules.turning_threshold_deg
        instr = walk.instructions
        at = tuple(x.index for x in instr if x.kind == "turn")
        self._state["angles"][r] = walk.angles
        self._state["instructions"][r] = (instr, walk.dropped)
        self._state["cum"][r] = walk.cum_m
        self.explain(self._src("routing.toml", "routing.turning_threshold_deg"),
                     f"route {r}: {len(at)} turnings (summed |angle| >= {thr:g} degrees)"
                     + (": " + ", ".join(f"{x.node} {x.angle_deg:+.0f}" for x in instr
                                         if x.kind == "turn")[:400]
                        if at else ""))
        self.declare(Turns(rank=r, turns=len(at), at=at, nodes=tuple(nodes[i] for i in at)))

    @Rule(Candidate(rank=MATCH.r, cost_m=MATCH.c), Candidate(rank=1, cost_m=MATCH.c1),
          salience=70)
    def judge_length(self, r, c, c1):
        tol = self.rules.tolerance
        ratio = c / c1 if c1 > 0 else 1.0
        ok = ratio <= tol + 1e-9
        self.explain(self._src("routing.toml", "routing.tolerance"),
                     f"route {r}: {ratio:.3f} x the shortest; "
                     + ("eligible" if ok else f"not eligible (tolerance {tol:g})"))
        self.declare(Eligibility(rank=r, eligible=ok, ratio=round(ratio, 4), cost_m=c))

    @Rule(Preference(mode=MATCH.mode, source=MATCH.src),
          Eligibility(rank=MATCH.a, eligible=True, cost_m=MATCH.ca), Turns(rank=MATCH.a, turns=MATCH.ta),
          Eligibility(rank=MATCH.b, eligible=True, cost_m=MATCH.cb), Turns(rank=MATCH.b, turns=MATCH.tb),
          TEST(lambda mode, a, b, ta, tb, ca, cb: a != b and _better(mode, ta, ca, a, tb, cb, b)),
          salience=65)
    def beats(self, mode, src, a, b, ta, tb, ca, cb):
        if mode == "shortest" or ta == tb:
            why = f"as many turnings ({ta}) but {'shorter' if ca < cb else 'ranked first'}" \
                if ta == tb else ("shorter" if ca < cb else "ranked first")
        else:
            why = f"{ta} turnings against {tb}"
        self.explain(src, f"route {a} beats route {b}: {why}")
        self.declare(Beaten(rank=b, by=a, reason=why))

    @Rule(Candidate(rank=MATCH.r, length_m=MATCH.length),
          Eligibility(rank=MATCH.r, eligible=True), Turns(rank=MATCH.r, turns=MATCH.t),
          NOT(Beaten(rank=MATCH.r)), NOT(Choice()), salience=60)
    def choose(self, r, length, t):
        reason = self._choice_reason(r)
        self.explain(self._src("routing.toml", "routing.prefer"), reason)
        self.declare(Choice(rank=r, reason=reason))

    def _choice_reason(self, r: int) -> str:
        cands = {c["rank"]: c for c in self._facts(Candidate)}
        turns = {f["rank"]: f["turns"] for f in self._facts(Turns)}
        elig = {f["rank"]: f["eligible"] for f in self._facts(Eligibility)}
        t = turns[r]
        n = len(cands)
        if r == 1:
            rivals = [q for q in cands if q != 1 and elig.get(q)]
            if not rivals:
                return (f"route 1 chosen: the shortest, {t} turning{'s' * (t != 1)}; "
                        + ("no other candidate" if n == 1 else "no other candidate within the "
                           f"length tolerance of {self.rules.tolerance:g}"))
            fewest = min(turns[q] for q in rivals)
            if self.rules.prefer == "shortest":
                return f"route 1 chosen: the shortest ({self.rules.prefer})"
            return (f"route 1 chosen: the shortest, {t} turning{'s' * (t != 1)}"
                    f"{' against ' + str(fewest) + ' or more' if fewest > t else ', as few as any other'}")
        c1, cr = cands[1]["cost_m"], cands[r]["cost_m"]
        pct = (cr - c1) / cr * 100 if cr > 0 else 0.0
        penalised = any(abs(c["cost_m"] - c["length_m"]) > 1e-6 for c in cands.values())
        what = "the cheapest after penalties" if penalised else "the shortest"
        return (f"route {r} chosen: {t} turning{'s' * (t != 1)} against {turns[1]} for route 1 "
                f"({what}, {pct:.0f} % {'cheaper' if penalised else 'shorter'})")

    # -- directions
    @Rule(Choice(rank=MATCH.r), Candidate(rank=MATCH.r, nodes=MATCH.ns), salience=50)
    def route_turns(self, r, ns):
        nodes = list(ns)
        end = doormod.approach_end(self.model, nodes)
        self._state["end"] = end
        instr, dropped = self._state["instructions"][r]
        # the chosen route is walked taut: its steps' distances and length are walked ones
        if r not in self._state["walked"]:
            path, edges = self._state["paths"][r]
            self._state["walked"][r] = walked_of(self.model, self.graph, path, edges,
                                                 self._state["clear_m"])
        walked = self._state["walked"][r]
        if walked is not None:
            self._state["cum"][r] = walked.node_m.tolist()
        # one Turn per instruction, with the summed angle of the bends it stands for; the
        # bends merged into it and those dropped are facts too, so the trace shows them
        turns = [Turn(index=x.index, node=x.node, angle_deg=x.angle_deg, kind=x.kind,
                      decision=x.decision, prev=nodes[x.index - 1], next=nodes[x.index + 1])
                 for x in instr]
        merged = [MergedBends(at=x.node, angle_deg=x.angle_deg,
                              bends=tuple(f"{n} {a:+.0f}" for n, a in x.bends))
                  for x in instr if len(x.bends) > 1]
        gone = [DroppedBends(angle_deg=d.angle_deg,
                             bends=tuple(f"{n} {a:+.0f}" for n, a in d.bends[:12]),
                             **({} if d.walked_deg is None else {"walked_deg": d.walked_deg}))
                for d in dropped]
        src = self.rules.decision_source("settle_m")
        note = (f"route {r}: {len(instr)} instructions ({sum(x.kind == 'turn' for x in instr)} "
                f"turns, {sum(x.kind == 'continue' for x in instr)} continue) from "
                f"{sum(len(x.bends) for x in instr) + sum(len(d.bends) for d in dropped)} "
                f"bends; bends closer than max(settle_m = {self.rules.decision('settle_m'):g} m, "
                f"merge_widths = {self.rules.decision('merge_widths'):g} corridor widths) "
                f"summed: {len(merged)} merged, {len(dropped)} dropped")
        parts = [f"merged {' '.join(m['bends'])} into {m['angle_deg']:+.0f} at {m['at']}"
                 for m in merged[:6]]
        parts += [f"dropped {' '.join(d['bends'])} (sum {d['angle_deg']:+.0f}"
                  + (f"; the walked path turns {d['walked_deg']:+.0f}" if "walked_deg" in d
                     else "") + ")"
                  for d in gone[:6]]
        self.explain(src, note + ("; " + "; ".join(parts) if parts else ""))
        if turns or merged or gone:
            self.declare(*turns, *merged, *gone)

    @Rule(Turn(index=MATCH.i, node=MATCH.n, angle_deg=MATCH.a),
          Band(name=MATCH.band, lo=MATCH.lo, hi=MATCH.hi, closed_top=MATCH.top,
               right=MATCH.right, left=MATCH.left, merge=MATCH.merge, source=MATCH.src),
          TEST(lambda a, lo, hi, top: _in_band(a, lo, hi, top)), salience=40)
    def classify_turn(self, i, n, a, band, lo, hi, top, right, left, merge, src):
        word = left if a < 0 else right
        kind = "turning" if abs(a) >= self.rules.turning_threshold_deg else "node"
        self.explain(src, f"{word}: angle {a:.0f} degrees at {kind} {n} lies in band "
                          f"[{lo:g}, {hi:g}{']' if top else ')'} of {src.rsplit(':', 1)[0]} "
                          f"line {src.rsplit(':', 1)[-1]}")
        self.declare(Direction(index=i, node=n, word=word, angle_deg=a, band=band, merge=merge))

    # -- door counting
    @Rule(Choice(rank=MATCH.r), Candidate(rank=MATCH.r, nodes=MATCH.ns),
          Turns(rank=MATCH.r, at=MATCH.at), salience=40)
    def last_corridor(self, r, ns, at):
        nodes = list(ns)
        end = doormod.approach_end(self.model, nodes)
        cum = self._cum(r)
        door = doormod.target_door(self.model, nodes, end)
        d = self.rules.doors
        start = doormod.last_corridor_start(self.model, nodes, end, list(at), d["last_corridor"])
        rides = self._state["rides"].get(r, [])
        if rides:   # the last corridor is on the target's level, after the last ride
            start = max(start, min(rides[-1] + 1, end))
        walked = self._state["walked"].get(r)
        seen = doormod.seen_doors(self.model, nodes, cum, start, end, door, d.get("ignore_tags", ()),
                                  path=None if walked is None else walked.px.tolist())
        ahead = doormod.doors_ahead(self.model, nodes, end, self.rules.turning_threshold_deg,
                                    d.get("ignore_tags", ())) if door is not None else []
        # only the doors on the target door's side take part in counting: assert those
        side = next((x.side for x in seen if x.target), None)
        if door is not None and side is None:
            door = None      # the walk starts at the target door: nothing to count
        counted = [x for x in seen if x.side == side]
        beyond = sum(1 for x in ahead if x.side == side)
        self.explain(self._src("doors.toml", "doors.last_corridor"),
                     f"last corridor from {nodes[start]} to {nodes[end]} "
                     f"({d['last_corridor']}): {len(seen)} doors beside it, {len(ahead)} beyond"
                     + (f"; target door {door.id} on the {side}, {len(counted)} doors on that "
                        f"side up to it, {beyond} beyond" if door else "; no target door"))
        self.declare(LastCorridor(start=start, start_node=nodes[start], end=end,
                                  door=door.id if door else "", beyond=beyond))
        self.declare(*[CorridorDoor(door=s.door, node=s.node, side=s.side,
                                    position_m=s.position_m, target=s.target, ahead=s.ahead,
                                    name=s.name or "")
                       for s in counted])

    @Rule(LastCorridor(door=MATCH.d, beyond=MATCH.beyond),
          CorridorDoor(door=MATCH.d, target=True, side=MATCH.side, position_m=MATCH.pos),
          salience=30)
    def count_doors(self, d, beyond, side, pos):
        walked = sorted((f for f in self._facts(CorridorDoor) if f["side"] == side),
                        key=lambda f: f["position_m"])
        ordinal = 1 + sum(1 for f in walked if f["position_m"] < pos)
        of = len(walked) + beyond
        listing = ", ".join(f"{f['door']}{' (target)' if f['target'] else ''}"
                            for f in walked[:12]) + (" ..." if len(walked) > 12 else "")
        self.explain(self._src("doors.toml", "doors"),
                     f"{dirs.ordinal(ordinal)} door on the {side}: doors on the {side} of the "
                     f"last corridor in walking order: {listing}; {of} on that side in all")
        self.declare(TargetDoorFact(door=d, side=side, ordinal=ordinal, of=of))

    # -- steps and arrival
    @Rule(Choice(rank=MATCH.r), Candidate(rank=MATCH.r, nodes=MATCH.ns), NOT(StepsDone()),
          salience=10)
    def compose_steps(self, r, ns):
        nodes = list(ns)
        end = self._state.get("end", doormod.approach_end(self.model, nodes))
        turn_of = {t["index"]: t for t in self._facts(Turn)}
        found = [dirs.Direction(index=f["index"], node=f["node"], word=f["word"],
                                angle_deg=f["angle_deg"], merge=f["merge"],
                                kind=turn_of[f["index"]]["kind"] if f["index"] in turn_of
                                else "turn",
                                decision=turn_of[f["index"]]["decision"] if f["index"] in turn_of
                                else "")
                 for f in self._facts(Direction)]
        origin = self.model.nodes[nodes[0]]
        kinds, within = self.rules.landmarks
        ends = {self.model.nodes[n].space for n in (nodes[0], nodes[-1])} - {None}
        turn_nodes = [d.node for d in found if d.kind == "turn" and not d.merge]
        marks = dirs.landmarks_near(self.model, turn_nodes, kinds, within, ends) \
            if kinds and turn_nodes else {}
        steps = bld.ride_steps(self.model, nodes, self._state["rides"].get(r, []),
                               dirs.compose_steps, self.rules, self._cum(r), end, found,
                               origin.name or origin.id, landmarks=marks)
        self._state["steps"] = steps
        self.explain(self._src("directions.toml", "text"),
                     f"{len(steps)} steps: one per instruction, the walk between two "
                     "instructions one 'go N m'"
                     + ("; landmarks (directions.toml [landmarks]): "
                        + ", ".join(f"{n} at the {v}" for n, v in marks.items()) if marks else ""))
        self.declare(*[StepFact(order=i, text=s.text, direction=s.direction,
                                distance_m=s.distance_m) for i, s in enumerate(steps, 1)])
        self.declare(StepsDone(n=len(steps)))

    @Rule(StepsDone(), TargetDoorFact(door=MATCH.d, side=MATCH.side, ordinal=MATCH.o,
                                      of=MATCH.of), salience=5)
    def arrival(self, d, side, o, of):
        t = self.model.nodes[self._state["target"]]
        door = self.model.doors[d]
        step = dirs.arrival_step(self.rules, t.id, t.name or t.id, side=side, ordinal_n=o,
                                 door=door.name or door.id, of=of)
        self._state["arrival"] = step
        self.explain(self._src("doors.toml", "doors.arrival"), step.text)
        self.declare(Arrival(text=step.text))

    @Rule(StepsDone(), LastCorridor(door=""), salience=5)
    def arrival_without_door(self):
        t = self.model.nodes[self._state["target"]]
        step = dirs.arrival_step(self.rules, t.id, t.name or t.id)
        self._state["arrival"] = step
        self.explain(self._src("doors.toml", "doors.arrival_without_door"), step.text)
        self.declare(Arrival(text=step.text))

    def _cum(self, r: int) -> list[float]:
        """Walked distance (metres) from the start to each node of candidate ``r``: along
        the walked path when there is one, else along the centre line."""
        return self._state["cum"][r]

    # -- one request
    def ask(self, origin: str, target: str, profile: str | None = None) -> RouteAnswer:
        rules, model = self.rules, self.model
        profile = profile or rules.default_profile
        for nid, what in ((origin, "origin"), (target, "target")):
            if nid not in model.nodes:
                raise UserError(f"{what} {nid!r} is not a node of plan {model.name!r}")
        profiles = rules.profiles
        if profile not in profiles:
            raise UserError(f"unknown profile {profile!r}; the rule base defines "
                            + ", ".join(sorted(profiles)), path=rules.display("profiles.toml"))
        self.reset()
        prof = profiles[profile]
        self._state = {"costs": routing.Costs.of(self.graph), "paths": {}, "angles": {},
                       "instructions": {}, "walked": {}, "cum": {}, "target": target,
                       "rides": {},
                       "clear_m": walk_clearance(model, rules, profile)}
        facts = [Request(origin=origin, target=target, profile=profile),
                 Profile(name=profile, min_clear_width_m=prof.min_clear_width_m,
                         source=prof.source),
                 Preference(mode=rules.prefer, source=self._src("routing.toml", "routing.prefer"))]
        facts += [Policy(name=p.name, index=i, profiles=p.profiles,
                         except_profiles=p.except_profiles, source=p.source)
                  for i, p in enumerate(rules.policies)]
        facts += [Band(name=b.name, lo=b.min_deg, hi=b.max_deg, closed_top=b.closed_top,
                       right=b.right, left=b.left, merge=b.merge, source=b.source)
                  for b in rules.bands]
        self.declare(*facts)
        self.run()
        return self._answer(origin, target, profile)

    def _answer(self, origin: str, target: str, profile: str) -> RouteAnswer:
        model, g = self.model, self.graph
        if self._facts(NoRoute):
            closed = [f"{f['name']} ({f['edges']} edges)" for f in self._facts(PolicyApplied)
                      if f["edges"]]
            gf = self._facts(GraphFiltered)
            raise UserError(
                f"no walkable route from {origin} to {target} in plan {model.name!r} for "
                f"profile {profile!r}"
                + (f"; {gf[0]['closed']} edges too narrow" if gf and gf[0]["closed"] else "")
                + (f"; policies: {', '.join(closed)}" if closed else "")
                + "; try another profile or edit the policies")
        choice = self._facts(Choice)[0]
        r = choice["rank"]
        cands = sorted(self._facts(Candidate), key=lambda f: f["rank"])
        turns = {f["rank"]: f for f in self._facts(Turns)}
        elig = {f["rank"]: f for f in self._facts(Eligibility)}
        beaten = {}
        for f in self._facts(Beaten):
            beaten.setdefault(f["rank"], []).append(f)
        out_cands = []
        for c in cands:
            q = c["rank"]
            if q == r:
                reason = "chosen: " + choice["reason"].split(" chosen: ", 1)[-1]
            elif not elig[q]["eligible"]:
                reason = (f"not eligible: {(elig[q]['ratio'] - 1) * 100:.0f} % longer than the "
                          f"shortest (tolerance {self.rules.tolerance:g})")
            else:
                by = sorted(beaten.get(q, []), key=lambda f: f["by"] != r)
                reason = (f"beaten by route {by[0]['by']}: {by[0]['reason']}" if by
                          else "not chosen")
            out_cands.append(AnswerCandidate(nodes=tuple(c["nodes"]), length_m=c["length_m"],
                                             turns=turns[q]["turns"], eligible=elig[q]["eligible"],
                                             chosen=q == r, reason=reason))
        path, edges = self._state["paths"][r]
        nodes = [g.ids[i] for i in path]
        walked = self._state["walked"].get(r)
        if walked is not None:
            wp_px = [(round(float(c), 3), round(float(rr), 3)) for c, rr in walked.px]
            wp_levels = list(walked.levels) or [model.level] * len(wp_px)
            length = round(walked.length_m, 3)
        else:
            wp_px, wp_levels = _waypoints(model, nodes, [g.edge_ids[j] for j in edges])
            length = cands[r - 1]["length_m"]
        steps = list(self._state["steps"])
        if "arrival" in self._state:
            steps.append(self._state["arrival"])
        steps = bld.step_kinds(model, steps)
        building = isinstance(model, bld.BuildingModel)
        scales = [model.levels[lv].scale for lv in wp_levels] if building \
            else [model.scale] * len(wp_px)
        td = self._facts(TargetDoorFact)
        target_door = (TargetDoor(side=td[0]["side"], ordinal=td[0]["ordinal"], door=td[0]["door"],
                                  of=td[0]["of"]) if td else None)
        return RouteAnswer(
            plan=model.name, origin=origin, target=target, nodes=tuple(nodes),
            waypoints_px=tuple(wp_px),
            waypoints_m=tuple(tuple(round(v, 3) for v in sc.to_m(p)) for p, sc in zip(wp_px, scales)),
            waypoint_levels=tuple(wp_levels) if building else (),
            length_m=length, turns=turns[r]["turns"], steps=tuple(steps),
            target_door=target_door, candidates=tuple(out_cands), rules_hash=self.rules.hash,
            firings=tuple(self.firings))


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
    one pure function (``bench.engine_speed.bare_route`` calls it too)."""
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
    # a room the route passes through is crossed from door to door, not via its centre
    # node (an artefact of the room's star of edges): there, the centre is put on the line
    # between its neighbours, so the turns are at the doors, where the walker makes them
    px = graph.px[path].copy()
    for i in range(1, len(nodes) - 1):
        if model.nodes[nodes[i]].kind == "room":
            px[i] = (px[i - 1] + px[i + 1]) / 2.0
    # a route between levels: each level's stretch measured alone, no turn at a ride
    rides = bld.vertical_positions(model, [graph.edge_ids[j] for j in edges]) \
        if isinstance(model, bld.BuildingModel) else []
    cabins = tuple(k for k in rides if model.nodes[nodes[k]].kind == "lift")
    angles = np.round(bld.turn_angles_by_level(routing.turn_angles, px, graph.length[edges],
                                               rules.merge_within_m, anchor, rides, cabins), 2)
    # bends are grouped by their distance along the centre line (where they are drawn)
    cum = [0.0] + np.cumsum(graph.length[edges]).tolist() if edges else [0.0]
    decisions = routing.decision_points(graph, model, path,
                                        stub_max_m=rules.decision("stub_max_m"),
                                        bypass_max_m=rules.decision("bypass_max_m"))
    settle, widths = rules.decision("settle_m"), rules.decision("merge_widths")
    # a corridor's (or hall's) width is twice the clearance of its centre line; a room
    # centre's clearance is no corridor width (two turns through a room are two turns)
    gap = [settle if model.nodes[n].kind == "room" else
           max(settle, widths * 2.0 * float(model.nodes[n].clearance_m)) for n in nodes]
    # a turn is one the walked path makes too (kbs.walked.heading_change); the path is
    # pulled only for a candidate with a turn to check
    walk: dict = {}

    def veto(a: int, b: int, g: float):
        from kbs.walked import heading_change

        if "w" not in walk:
            walk["w"] = walked_of(model, graph, path, edges, clear_m)
        w = walk["w"]
        if w is None:
            return None
        if "normal" not in walk:
            door = doormod.target_door(model, nodes, end)
            mine = doormod.walker_labels(model, nodes, s0, end)
            walk["normal"] = doormod.door_normal(model, door, mine) if door and mine else None
            walk["door"] = door.centre_px if door else None
        wm = w.node_m
        return heading_change(w, model.scale.m_per_px, float(wm[a]), float(wm[b]), g, settle,
                              float(wm[s0]), float(wm[end]), walk["normal"], walk["door"])

    instr, dropped = dirs.plan_instructions(nodes, cum, angles, s0, end, decisions, gap,
                                            rules.turning_threshold_deg,
                                            lambda a: rules.band_for(a).merge,
                                            veto if model.labels is not None else None)
    return CandidateWalk(angles, cum, instr, dropped, rides, walk.get("w", False))


def walked_of(model: PlanModel, graph, path: list[int], edges: list[int], clear_m: float):
    """The walked path of a route (kbs.walked.walked_path; a building's level by level,
    kbs.building.walked_by_level), None without free space."""
    if isinstance(model, bld.BuildingModel) and edges:
        return bld.walked_by_level(model, [graph.ids[i] for i in path],
                                   [graph.edge_ids[j] for j in edges], clear_m)
    if model.labels is None or not edges:
        return None
    from kbs.walked import walked_path

    nodes = [graph.ids[i] for i in path]
    pts, node_at = _centreline(model, nodes, [graph.edge_ids[j] for j in edges])
    return walked_path(model.labels, model.scale.m_per_px, pts, node_at, clear_m)


def walk_clearance(model: PlanModel, rules: RuleBase, profile: str) -> float:
    """The walked path's clearance from walls (metres): half the profile's clear width, at
    least the robot radius the plan was perceived with (a person keeps about that much)."""
    return max(rules.profiles[profile].min_clear_width_m / 2.0,
               float(model.robot_radius_m or 0.0))


def _centreline(model: PlanModel, nodes: list[str],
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


def _waypoints(model: PlanModel, nodes: list[str], edge_ids: list[str]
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


# --------------------------------------------------------------------------- public API

def infer_route(model: PlanModel, origin: str, target: str, rules: RuleBase, *,
                profile: str | None = None,
                watch: Callable[[Firing], None] | None = None) -> RouteAnswer:
    """The optimal route ``origin -> target`` (node ids of ``model``) with its directions,
    target door, candidates and the firings that derived it. ``watch(firing)`` is called as
    each rule fires. Raises :class:`UserError` for unknown nodes/profiles or no route."""
    return RouteEngine(model, rules, watch=watch).ask(origin, target, profile)


def infer_routes(model: PlanModel, pairs: Iterable[tuple[str, str]], rules: RuleBase, *,
                 profile: str | None = None,
                 watch: Callable[[Firing], None] | None = None) -> list[RouteAnswer]:
    """:func:`infer_route` for each ``(origin, target)``, one engine reset per request."""
    eng = RouteEngine(model, rules, watch=watch)
    return [eng.ask(o, t, profile) for o, t in pairs]


def distances(model: PlanModel, node_ids, sources=None) -> dict[tuple[str, str], float]:
    """Walking distances in metres from ``sources`` (default: all of ``node_ids``) to
    ``node_ids`` (scipy); see :func:`kbs.routing.distances`."""
    return routing.distances(model, node_ids, sources)


__all__ = ["infer_route", "infer_routes", "distances", "RouteEngine"]
