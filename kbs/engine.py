"""The rule engine: an experta ``KnowledgeEngine`` that derives the optimal route, its
directions and the target door for one request (the paper's modules E-H).

Facts are what one request reasons about, never the whole graph or pixels (experta's joins
compare every new fact with every stored one): the request, the profile and policies, the
direction bands, the edge costs stage by stage, the k candidate routes and their turning
counts, the chosen route's turns, the doors of its last corridor, the steps. Graph work
(edge costs, Yen's k shortest paths, angles, sides) runs in numpy/scipy
(``kbs/routing.py``, ``kbs/route_walk.py``, ``kbs/doors.py``) inside the rules, whose
parameters all come from the rule files (``kbs/rulebase.py``). Every firing is recorded
(``kbs/trace.py``) and returned in ``RouteAnswer.firings``.

**Facts carry the chain.** Each rule fires because the facts it needs exist, never because
of its salience (salience only says which of two applicable rules runs first;
``COGMAP_SALIENCE=equal`` or ``shuffle:SEED`` overrides every salience and must give the
same answers, ``tests/test_engine_salience.py``):

    apply_profile     Request + Profile              -> Costs(stage=0), GraphFiltered
    apply_policy      Costs(stage=i) + Policy(index=i) for the profile
                                                     -> PolicyApplied, Costs(stage=i+1)
    skip_policy       Costs(stage=i) + Policy(index=i) not for the profile -> Costs(stage=i+1)
    costs_ready       Costs(stage=s), no Policy(index=s) -> CostsReady (every policy applied)
    k_shortest        Request + CostsReady           -> Candidate x k, CandidatesFound
    count_turnings    Candidate                      -> Turns
    judge_length      Candidate + Candidate(rank=1)  -> Eligibility
    beats             two eligible candidates        -> Beaten
    choose            every Candidate has its Eligibility and Turns -> Choice
    route_turns       Choice + its Candidate, Turns  -> RouteWalk, Turn per instruction,
                                                        MergedBends, DroppedBends
    classify_turn     Turn + Band (angle in band)    -> Direction
    last_corridor     RouteWalk                      -> LastCorridor, CorridorDoor per door
    count_doors       LastCorridor + target CorridorDoor -> TargetDoorFact (side, ordinal)
    compose_steps     RouteWalk + every Turn has its Direction -> StepFact.., StepsDone
    arrival(_without_door)  StepsDone + TargetDoorFact (or LastCorridor without door)
                                                     -> Arrival

Large values (edge cost arrays, a candidate's walk, the walked path) are carried by the
facts as :class:`kbs.trace.Ref` handles: written once by the rule that asserts the fact,
read-only after, shown in the trace by their label. The model, its graph arrays and the
rule base are the request's immutable context. A rule that needs a whole set of facts
(``choose``, ``count_doors``, ``compose_steps``) waits for a pattern that says the set is
complete and then reads it with :meth:`kbs.trace.TracingEngine.gather`, which records the
facts read as matched, so the trace holds them.

Units: metres, degrees (positive right), pixels ``(col, row)``.
"""

from __future__ import annotations

import os
import random
from dataclasses import replace
from typing import Callable, Iterable, Mapping

from kbs import building as bld
from kbs import directions as dirs
from kbs import doors as doormod
from kbs import routing
from kbs._experta import AS, FORALL, MATCH, TEST, Fact, Rule
from kbs.answer import Candidate as AnswerCandidate
from kbs.answer import Firing, RouteAnswer, Step, TargetDoor
from kbs.errors import UserError
from kbs.route_walk import (  # noqa: F401  (public names of this module before the split)
    CandidateWalk, candidate_walk, walk_clearance, walked_of, waypoints,
)
from kbs.rulebase import RuleBase
from kbs.trace import Ref, TracingEngine
from cognitive_map import PlanModel

SALIENCE_ENV = "COGMAP_SALIENCE"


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
    """The profile's clearance has been applied to the edge costs: profile, closed (edges)."""


class Costs(Fact):
    """Edge costs (metres, a :class:`kbs.routing.Costs` behind ``costs``) after the profile
    and the policies with index < ``stage``."""


class PolicyApplied(Fact):
    """A policy changed ``edges`` edges: name, index, edges."""


class CostStages(Fact):
    """How many cost stages a request has: ``n`` = the policies and the expert cost rules
    (forbid, penalise, prefer of expert.toml), applied in that order."""


class ExpertApplied(Fact):
    """An expert cost rule changed ``edges`` edges: name, kind, edges."""


class Caution(Fact):
    """An expert ``say`` rule's sentence for step ``order``: text, rule."""


class CostsReady(Fact):
    """Every policy of the rule base has been applied or found not for the profile:
    ``costs`` are final; ``policies`` how many were looked at."""


class Candidate(Fact):
    """One of the k shortest simple routes: rank (1 = cheapest), nodes, path (node
    indices), edges (edge indices), length_m, cost_m (metres: the length plus the penalties
    this candidate pays beyond those every candidate pays alike)."""


class CandidatesFound(Fact):
    """Yen ran: n candidates."""


class NoRoute(Fact):
    """No walkable route under the profile and policies."""


class Turns(Fact):
    """A candidate's turnings: rank, turns (count), at (route indices), nodes, walk (its
    :class:`kbs.route_walk.CandidateWalk`)."""


class Eligibility(Fact):
    """Whether a candidate is within the length tolerance: rank, eligible, ratio, cost_m."""


class Beaten(Fact):
    """Candidate ``rank`` loses to candidate ``by``."""


class Choice(Fact):
    """The optimal candidate: rank, reason."""


class RouteWalk(Fact):
    """The chosen route as walked: rank, nodes, end (route index where the approach ends),
    at (its turnings' route indices), rides (where it changes level), cum_m (walked metres
    to each route node), instructions (how many Turn facts it has), walked (the walked path or
    None)."""


class Turn(Fact):
    """The chosen route's instruction at index/node: angle_deg (positive right), kind,
    decision, prev, next, door (the door passed through there, decision "door")."""


def _by(fact) -> str:
    """ " by <rule> [<settings>]: <why>" of a MergedBends or DroppedBends fact, for the
    trace note (kbs.explain reads it back for ``cogmap why --step``)."""
    if not fact.get("rule"):
        return ""
    return f" by {fact['rule']}" + (f" [{fact['settings']}]" if fact["settings"] else "") + \
        f": {fact['why']}"


class MergedBends(Fact):
    """Bends of the centre line summed into the instruction at node ``at``: bends, angle_deg;
    rule (the bend rule that merged them, kbs.directions.BEND_RULES), settings (the lines
    of the rule-file settings it reads), why (what it found there)."""


class DroppedBends(Fact):
    """Bends of the centre line that give no instruction: bends, angle_deg (their sum),
    walked_deg (the walked path's turn across them, when that is why); rule, settings, why:
    the bend rule that dropped them, as for MergedBends."""


class Direction(Fact):
    """The word for a turn: index, node, word, angle_deg, band, merge, kind, decision, door."""


class LastCorridor(Fact):
    """Where the last corridor starts (index, node) and the target door ("" if none);
    through, through_node: the last door passed through at or before its start and where
    ("" if none: counting never reaches back past it)."""


class CorridorDoor(Fact):
    """A door beside the last corridor: door, node, side, position_m, target, ahead."""


class TargetDoorFact(Fact):
    """The target door: door, side, ordinal, of."""


class StepFact(Fact):
    """One instruction: order, text, direction, angle_deg, distance_m, node, level, kind,
    door (the door passed through where it starts, "" if none)."""


class StepsDone(Fact):
    """All steps composed: n."""


class Arrival(Fact):
    """The last instruction: text, direction, angle_deg, distance_m, node, level, kind."""


def about(what: str, produces: tuple = (), reads: tuple[tuple[str, str], ...] = (),
          gathers: tuple = ()):
    """Declare, next to a rule, what it does, the fact types it may assert, the rule-file
    entries ``(file, key)`` it takes its parameters from and the fact types it
    :meth:`~kbs.trace.TracingEngine.gather` reads (``cogmap rules list/graph``; the types it
    matches are read from its patterns, :func:`kbs.rule_network.rule_network`)."""
    def mark(fn):
        fn._about = (what, tuple(produces), tuple(reads), tuple(gathers))
        return fn
    return mark


def _step_fields(s: Step) -> dict:
    return {"text": s.text, "direction": s.direction, "angle_deg": s.angle_deg,
            "distance_m": s.distance_m, "node": s.node, "level": s.level, "kind": s.kind,
            "door": s.door or ""}


def _step_of(f: Fact) -> Step:
    return Step(text=f["text"], direction=f["direction"], angle_deg=f["angle_deg"],
                distance_m=f["distance_m"], node=f["node"], level=f["level"], kind=f["kind"],
                door=f.get("door") or None)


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
    """The rules of one request on ``model`` with the rule base ``rules``; :meth:`ask`.
    ``saliences`` (rule name -> salience) overrides the rules' saliences, e.g. to show that
    the answers do not depend on them; default: ``$COGMAP_SALIENCE`` (``equal`` or
    ``shuffle:SEED``), else the saliences written on the rules."""

    def __init__(self, model: PlanModel, rules: RuleBase,
                 watch: Callable[[Firing], None] | None = None,
                 saliences: Mapping[str, int] | None = None):
        if saliences is None:
            saliences = salience_override(os.environ.get(SALIENCE_ENV, ""))
        self.model = model
        self.rules = rules      # before experta's __init__: get_rules() compiles expert.toml
        self.graph = routing.graph_of(model)
        super().__init__(watch=watch, saliences=saliences)

    def get_rules(self):
        return super().get_rules() + [r for _, r in compiled_rules(self.rules)]

    def _src(self, file: str, key: str) -> str:
        return self.rules.source(file, key)

    def _bend_rule(self, rule: str) -> dict:
        # a bend rule's name and the lines of the settings it reads, for the trace
        if not rule:
            return {}
        return {"rule": rule, "settings": ", ".join(f"{self.rules.source(f, k)} {k}"
                                                    for f, k in dirs.BEND_RULES[rule][1])}

    # -- edge costs: the profile, then each policy in the order of the rule files
    @Rule(Request(profile=MATCH.p),
          Profile(name=MATCH.p, min_clear_width_m=MATCH.w, source=MATCH.src),
          salience=100)
    @about("close edges narrower than the profile's clear width, and doorways through "
           "narrower doors; price lift and stairs links", (Costs, GraphFiltered),
           (("profiles.toml", "profile"), ("routing.toml", "vertical")))
    def apply_profile(self, p, w, src):
        costs = routing.Costs.of(self.graph)
        closed = routing.close_narrow(self.graph, self.model, costs, w)
        self.explain(src, f"profile {p}: {len(closed)} edges narrower than {w:g} m closed")
        v = self.rules.vertical
        n = bld.vertical_costs(self.model, self.graph.edge_ids, costs.fwd, costs.bwd, v)
        if n:
            self.explain(self._src("routing.toml", "vertical"),
                         f"{n} lift and stairs links priced: a lift {v['lift_wait_m']:g} m + "
                         f"{v['lift_per_floor_m']:g} m a floor, stairs "
                         f"{v['stairs_per_floor_m']:g} m a floor")
        self.declare(GraphFiltered(profile=p, closed=len(closed)),
                     Costs(stage=0, costs=Ref(costs.frozen(), f"costs of profile {p}")))

    @Rule(Request(profile=MATCH.p), Costs(stage=MATCH.i, costs=MATCH.c),
          AS.pol << Policy(index=MATCH.i),
          TEST(lambda p, pol: _for_profile(p, pol["profiles"], pol["except_profiles"])),
          salience=90)
    @about("forbid, penalise or make one-way the edges/doors with a policy's tag, for the "
           "profiles it names", (PolicyApplied, Costs), (("policies.toml", "policy"),))
    def apply_policy(self, p, i, c, pol):
        name, src = pol["name"], pol["source"]
        pol = self.rules.policies[i]
        costs = c.value.copy()
        affected = routing.apply_policy(self.graph, self.model, costs, pol)
        what = {"forbid": "forbidden", "penalise": "penalised",
                "one_way": f"made one-way ({pol.direction})"}[pol.action]
        self.explain(src, f"policy {name!r}: {len(affected)} edges {what}"
                     + (f" (tag {pol.tag})" if pol.tag else ""))
        self.declare(PolicyApplied(name=name, index=i, edges=len(affected)),
                     Costs(stage=i + 1, costs=Ref(costs.frozen(), f"costs after policy {name!r}")
                           if affected else c))

    @Rule(Request(profile=MATCH.p), Costs(stage=MATCH.i, costs=MATCH.c),
          AS.pol << Policy(index=MATCH.i),
          TEST(lambda p, pol: not _for_profile(p, pol["profiles"], pol["except_profiles"])),
          salience=90)
    @about("a policy not for the walking profile leaves the costs as they are", (Costs,),
           (("policies.toml", "policy"),))
    def skip_policy(self, p, i, c, pol):
        name, src = pol["name"], pol["source"]
        self.explain(src, f"policy {name!r} is not for profile {p}")
        self.declare(Costs(stage=i + 1, costs=c))

    @Rule(Costs(stage=MATCH.s, costs=MATCH.c), CostStages(n=MATCH.s), salience=85)
    @about("the costs are ready once every policy and expert cost rule has been applied or "
           "skipped", (CostsReady,), (("policies.toml", "policy"),))
    def costs_ready(self, s, c):
        self.explain(self.rules.display("policies.toml"),
                     f"all {s} cost stages looked at ({len(self.rules.policies)} policies, "
                     f"{s - len(self.rules.policies)} expert rules): the edge costs are final")
        self.declare(CostsReady(costs=c, policies=s))

    # -- candidates
    @Rule(Request(origin=MATCH.o, target=MATCH.t, profile=MATCH.p),
          CostsReady(costs=MATCH.c), salience=80)
    @about("the k shortest simple routes (Yen, scipy) on the final costs become Candidate "
           "facts; penalties every candidate pays alike are not compared",
           (Candidate, CandidatesFound, NoRoute),
           (("routing.toml", "routing.k"), ("policies.toml", "policy")))
    def k_shortest(self, o, t, p, c):
        g = self.graph
        dg = routing.digraph(g, c.value)
        k = self.rules.k
        paths = routing.k_shortest_paths(dg, g.index[o], g.index[t], k)
        clear = walk_clearance(self.model, self.rules, p)
        found = []
        for path, cost in paths:
            edges = routing.path_edges(dg, path)
            found.append((path, edges, float(g.length[edges].sum()) if edges else 0.0, cost))
        # a penalty every candidate pays alike (the origin's and the target's own doorway
        # edges under policies.toml "not through rooms", stairs all of them take) decides
        # nothing: it is taken off, so the length tolerance and the reasons compare what
        # differs
        common = max(0.0, min((cost - length for _, _, length, cost in found), default=0.0))
        self.explain(self._src("routing.toml", "routing.k"),
                     f"Yen: {len(paths)} of k = {k} shortest simple routes {o} -> {t}"
                     + (f"; every one pays {common:.1f} m of penalties alike (policies.toml): "
                        "not compared" if common > 1e-6 else ""))
        facts = []
        for rank, (path, edges, length, cost) in enumerate(found, 1):
            facts.append(Candidate(rank=rank, nodes=tuple(g.ids[i] for i in path),
                                   path=tuple(int(i) for i in path),
                                   edges=tuple(int(j) for j in edges),
                                   length_m=round(length, 3), cost_m=round(cost - common, 3),
                                   clear_m=clear))
        facts.append(CandidatesFound(n=len(paths)))
        if not paths:
            facts.append(NoRoute(origin=o, target=t, profile=p))
        self.declare(*facts)

    @Rule(Candidate(rank=MATCH.r, path=MATCH.path, edges=MATCH.edges, clear_m=MATCH.clear),
          salience=70)
    @about("count a candidate's turnings: its turn instructions (bends closer than the "
           "decision distance summed; |sum| >= the threshold)", (Turns,),
           (("routing.toml", "routing.turning_threshold_deg"), ("directions.toml", "decisions")))
    def count_turnings(self, r, path, edges, clear):
        # turnings of the corridor walk: leaving the origin room and entering the target
        # room through their doors are not turnings (they are the start and the arrival);
        # a turning is a turn instruction (kbs.directions.plan_instructions): bends closer
        # than the decision distance are summed, a weave that swings back is none
        walk = candidate_walk(self.model, self.rules, self.graph, list(path), list(edges), clear)
        nodes = [self.graph.ids[i] for i in path]
        thr = self.rules.turning_threshold_deg
        instr = walk.instructions
        at = tuple(x.index for x in instr if x.kind == "turn")
        self.explain(self._src("routing.toml", "routing.turning_threshold_deg"),
                     f"route {r}: {len(at)} turnings (summed |angle| >= {thr:g} degrees)"
                     + (": " + ", ".join(f"{x.node} {x.angle_deg:+.0f}" for x in instr
                                         if x.kind == "turn")[:400]
                        if at else ""))
        self.declare(Turns(rank=r, turns=len(at), at=at, nodes=tuple(nodes[i] for i in at),
                           walk=Ref(walk, f"walk of route {r}: {len(instr)} instructions")))

    @Rule(Candidate(rank=MATCH.r, cost_m=MATCH.c), Candidate(rank=1, cost_m=MATCH.c1),
          salience=70)
    @about("a candidate more than tolerance x the shortest is not eligible", (Eligibility,),
           (("routing.toml", "routing.tolerance"),))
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
    @about("an eligible candidate beats another with more turnings (ties: shorter)", (Beaten,),
           (("routing.toml", "routing.prefer"),))
    def beats(self, mode, src, a, b, ta, tb, ca, cb):
        if mode == "shortest" or ta == tb:
            why = f"as many turnings ({ta}) but {'shorter' if ca < cb else 'ranked first'}" \
                if ta == tb else ("shorter" if ca < cb else "ranked first")
        else:
            why = f"{ta} turning{'s' * (ta != 1)} against {tb}"
        self.explain(src, f"route {a} beats route {b}: {why}")
        self.declare(Beaten(rank=b, by=a, reason=why))

    @Rule(Preference(mode=MATCH.mode, source=MATCH.src), CandidatesFound(n=MATCH.n),
          TEST(lambda n: n > 0),
          FORALL(Candidate(rank=MATCH.q), Eligibility(rank=MATCH.q), Turns(rank=MATCH.q)),
          salience=60)
    @about("once every candidate is judged, the eligible one no other beats is the optimal "
           "route", (Choice,), (("routing.toml", "routing.prefer"),),
           gathers=(Eligibility, Turns, Candidate))
    def choose(self, mode, src, n):
        # the set is complete (the FORALL above): read it; the same order `beats` uses
        elig = {f["rank"]: f for f in self.gather(Eligibility)}
        turns = {f["rank"]: f["turns"] for f in self.gather(Turns)}
        cands = {f["rank"]: f for f in self.gather(Candidate)}
        best = None
        for q in sorted(q for q in elig if elig[q]["eligible"]):
            if best is None or _better(mode, turns[q], elig[q]["cost_m"], q,
                                       turns[best], elig[best]["cost_m"], best):
                best = q
        reason = self._choice_reason(best, cands, turns, elig)
        self.explain(src, reason)
        self.declare(Choice(rank=best, reason=reason))

    def _choice_reason(self, r: int, cands, turns, elig) -> str:
        t = turns[r]
        n = len(cands)
        if r == 1:
            rivals = [q for q in cands if q != 1 and elig[q]["eligible"]]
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
    @Rule(Choice(rank=MATCH.r),
          Candidate(rank=MATCH.r, nodes=MATCH.ns, path=MATCH.path, edges=MATCH.edges,
                    clear_m=MATCH.clear),
          Turns(rank=MATCH.r, at=MATCH.at, walk=MATCH.w), salience=50)
    @about("the chosen route is walked taut; its instructions become Turn facts: bends closer "
           "than the decision distance summed (MergedBends), those that cancel dropped "
           "(DroppedBends), junctions passed straight on a 'continue'",
           (RouteWalk, Turn, MergedBends, DroppedBends),
           (("directions.toml", "decisions"),))
    def route_turns(self, r, ns, path, edges, clear, at, w):
        nodes = list(ns)
        walk = w.value
        end = doormod.approach_end(self.model, nodes)
        # the chosen route is walked taut: its steps' distances and length are walked ones
        walked = walk.walked if walk.walked is not False else \
            walked_of(self.model, self.graph, list(path), list(edges), clear)
        cum = walked.node_m.tolist() if walked is not None else list(walk.cum_m)
        if walked is not None and 0 < end < len(nodes) - 1 and \
                not isinstance(self.model, bld.BuildingModel):
            # the walk ends where the walker reaches the target door (kbs.walked.arrival_m),
            # not abreast of its node on the centre line: the last step is walked to it
            from kbs.walked import arrival_m

            door = doormod.target_door(self.model, nodes, end)
            reach = None if door is None else arrival_m(walked, self.model.scale.m_per_px,
                                                        door.centre_px, cum[end - 1],
                                                        cum[end + 1])
            cum[end] = cum[end] if reach is None else reach
        instr, dropped = walk.instructions, walk.dropped
        # a turn only the walked path makes is told where the walker turns, not at its node
        # (kbs.directions.tell_walked_corners): the steps' distances run to that corner
        for x in instr:
            if x.at_m is not None and walked is not None and 0 < x.index < len(cum) - 1:
                cum[x.index] = min(max(x.at_m, cum[x.index - 1]), cum[x.index + 1])
        # one Turn per instruction, with the summed angle of the bends it stands for; the
        # bends merged into it and those dropped are facts too, so the trace shows them
        # a door passed through is a decision point of its own (kbs.doors, issue 11): its
        # Turn names the door
        through = doormod.doors_passed_through(self.model, nodes, end)
        turns = [Turn(index=x.index, node=x.node, angle_deg=x.angle_deg, kind=x.kind,
                      decision=x.decision, prev=nodes[x.index - 1], next=nodes[x.index + 1],
                      door=through.get(x.index, "") if x.decision == "door" else "")
                 for x in instr]
        merged = [MergedBends(at=x.node, angle_deg=x.angle_deg,
                              bends=tuple(f"{n} {a:+.0f}" for n, a in x.bends),
                              why=x.why, **self._bend_rule(x.rule))
                  for x in instr if len(x.bends) > 1 or x.rule]
        gone = [DroppedBends(angle_deg=d.angle_deg,
                             bends=tuple(f"{n} {a:+.0f}" for n, a in d.bends[:12]),
                             why=d.why, **self._bend_rule(d.rule),
                             **({} if d.walked_deg is None else {"walked_deg": d.walked_deg}))
                for d in dropped]
        src = self.rules.decision_source("settle_m")
        note = (f"route {r}: {len(instr)} instructions ({sum(x.kind == 'turn' for x in instr)} "
                f"turns, {sum(x.kind == 'continue' for x in instr)} continue) from "
                f"{sum(len(x.bends) for x in instr) + sum(len(d.bends) for d in dropped)} "
                f"bends; bends within max(settle_m = {self.rules.decision('settle_m'):g} m, "
                f"merge_widths = {self.rules.decision('merge_widths'):g} corridor widths) "
                f"of a group's first bend summed (a turn back after settle_m is the next "
                f"turn): {len(merged)} merged, {len(dropped)} dropped")
        parts = [f"merged {' '.join(m['bends'])} into {m['angle_deg']:+.0f} at {m['at']}"
                 f"{_by(m)}" for m in merged]
        parts += [f"dropped {' '.join(d['bends'])} (sum {d['angle_deg']:+.0f}"
                  + (f"; the walked path turns {d['walked_deg']:+.0f}" if "walked_deg" in d
                     else "") + f"){_by(d)}"
                  for d in gone[:12]]
        self.explain(src, note + ("; " + "; ".join(parts) if parts else ""))
        label = "walked path" if walked is not None else "no walked path (centre line)"
        self.declare(RouteWalk(rank=r, nodes=ns, edges=edges, end=end, at=at,
                               rides=tuple(walk.rides),
                               cum_m=tuple(round(x, 6) for x in cum), instructions=len(turns),
                               walked=Ref(walked, f"{label} of route {r}")),
                     *turns, *merged, *gone)

    # whole facts bound (AS), not field by field: each bound field is a Rete node every
    # fact of the type passes through (docs/benchmarks.md, "Inference")
    @Rule(AS.t << Turn(), AS.b << Band(),
          TEST(lambda t, b: _in_band(t["angle_deg"], b["lo"], b["hi"], b["closed_top"])),
          salience=40)
    @about("a turn's angle -> the word of the band it lies in", (Direction,),
           (("directions.toml", "band"),))
    def classify_turn(self, t, b):
        i, n, a, kind, decision = (t[k] for k in ("index", "node", "angle_deg", "kind",
                                                  "decision"))
        door = t.get("door", "")
        band, lo, hi, top, right, left, merge, src, renamed = (
            b[k] for k in ("name", "lo", "hi", "closed_top", "right", "left", "merge", "source",
                           "renamed_by"))
        word = left if a < 0 else right
        what = "turning" if abs(a) >= self.rules.turning_threshold_deg else "node"
        self.explain(src, f"{word}: angle {a:.0f} degrees at {what} {n} lies in band "
                          f"[{lo:g}, {hi:g}{']' if top else ')'} of {src.rsplit(':', 1)[0]} "
                          f"line {src.rsplit(':', 1)[-1]}"
                          + (f" (its words from the rename rule at {renamed})" if renamed else "")
                          + (f"; at door {door}, passed through ("
                             + ("a turn" if kind == "turn" else "straight on, no turn") + ")"
                             if door else ""))
        self.declare(Direction(index=i, node=n, word=word, angle_deg=a, band=band, merge=merge,
                               kind=kind, decision=decision, door=door))

    # -- door counting
    @Rule(RouteWalk(nodes=MATCH.ns, end=MATCH.end, at=MATCH.at, rides=MATCH.rides,
                    cum_m=MATCH.cum, walked=MATCH.w), salience=40)
    @about("find the last corridor and the doors beside it, with their sides",
           (LastCorridor, CorridorDoor),
           (("doors.toml", "doors.last_corridor"), ("doors.toml", "doors.ignore_tags"),
            ("doors.toml", "doors.ahead_deg"), ("doors.toml", "doors.ahead_back_m"),
            ("doors.toml", "doors.ahead_offset_m")))
    def last_corridor(self, ns, end, at, rides, cum, w):
        nodes = list(ns)
        door = doormod.target_door(self.model, nodes, end)
        d = self.rules.doors
        start = doormod.last_corridor_start(self.model, nodes, end, list(at), d["last_corridor"])
        if rides:   # the last corridor is on the target's level, after the last ride
            start = max(start, min(rides[-1] + 1, end))
        # counting restarts after the last door passed through (issue 11's contract): the
        # stretch starts there at the latest, and a door back on its far side is not counted
        through = doormod.doors_passed_through(self.model, nodes, end)
        last = max((i for i in through if i <= start), default=None)
        via = through[last] if last is not None else ""
        at_door = via and last == start
        where = (f"counting starts at door {via}, passed through at {nodes[start]}" if at_door
                 else f"counting starts at {nodes[start]}, after door {via}, passed through at "
                      f"{nodes[last]}" if via else "")
        walked = w.value
        seen = doormod.seen_doors(self.model, nodes, list(cum), start, end, door,
                                  d.get("ignore_tags", ()),
                                  path=None if walked is None else walked.px.tolist(),
                                  path_levels=() if walked is None else walked.levels,
                                  ahead=self.rules.door_ahead)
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
                     f"({d['last_corridor']}"
                     + (f"; {where}: doors back beyond it are not counted" if via else "")
                     + f"): {len(seen)} doors beside it, {len(ahead)} beyond"
                     + (f"; target door {door.id} on the {side}, {len(counted)} doors on that "
                        f"side up to it, {beyond} beyond" if door else "; no target door"))
        self.declare(LastCorridor(start=start, start_node=nodes[start], end=end,
                                  door=door.id if door else "", beyond=beyond, through=via,
                                  through_node=nodes[last] if via else ""),
                     *[CorridorDoor(door=s.door, node=s.node, side=s.side,
                                    position_m=s.position_m, target=s.target, ahead=s.ahead,
                                    name=s.name or "")
                       for s in counted])

    @Rule(AS.lc << LastCorridor(door=MATCH.d, beyond=MATCH.beyond),
          CorridorDoor(door=MATCH.d, target=True, side=MATCH.side, position_m=MATCH.pos),
          salience=30)
    @about("the target door's ordinal among the doors on its side, in walking order",
           (TargetDoorFact,), (("doors.toml", "doors"),), gathers=(CorridorDoor,))
    def count_doors(self, lc, d, beyond, side, pos):
        via, at = lc.get("through", ""), lc.get("through_node", "")
        since = ("" if not via else
                 f" since door {via}, passed through at {at} (counting starts there)"
                 if at == lc["start_node"] else
                 f" from {lc['start_node']}, after door {via}, passed through at {at} (doors "
                 "back beyond it are not counted)")
        # last_corridor asserts every CorridorDoor with the LastCorridor: the set is complete
        walked = sorted(self.gather(CorridorDoor, side=side), key=lambda f: f["position_m"])
        ordinal = 1 + sum(1 for f in walked if f["position_m"] < pos)
        # the door ahead (doors.toml ahead_deg, ahead_back_m) is the only one: ordinal 1,
        # no "of" (it is none of the side doors)
        of = len(walked) + beyond if side != doormod.AHEAD else None
        listing = ", ".join(f"{f['door']}{' (target)' if f['target'] else ''}"
                            for f in walked[:12]) + (" ..." if len(walked) > 12 else "")
        if side == doormod.AHEAD:
            deg, back, off = self.rules.door_ahead
            self.explain(self._src("doors.toml", "doors"),
                         f"the door ahead: {d}'s wall faces the walker within {deg:g} degrees "
                         f"of head-on (their heading from the route {back:g} m before it) and "
                         f"its centre lies within {off:g} m of their line; not counted among "
                         "the doors on either side"
                         + (f"; the last corridor{since.replace(' since', ', from', 1)}"
                            if since else ""))
        else:
            self.explain(self._src("doors.toml", "doors"),
                         f"{dirs.ordinal(ordinal)} door on the {side}: doors on the {side} of "
                         f"the last corridor{since} in walking order: {listing}; {of} on that "
                         "side in all")
        self.declare(TargetDoorFact(door=d, side=side, ordinal=ordinal, of=of))

    # -- steps and arrival
    @Rule(RouteWalk(nodes=MATCH.ns, end=MATCH.end, rides=MATCH.rides, cum_m=MATCH.cum),
          FORALL(Turn(index=MATCH.i), Direction(index=MATCH.i)),
          salience=10)
    @about("once every turn has its word: one step per instruction (a turn, or a 'continue' "
           "at a junction passed straight on), the walk between two one 'go N m'; a landmark "
           "beside a turn names it", (StepFact, StepsDone),
           (("directions.toml", "text"), ("directions.toml", "landmarks")),
           gathers=(Direction,))
    def compose_steps(self, ns, end, rides, cum):
        nodes = list(ns)
        found = [dirs.Direction(index=f["index"], node=f["node"], word=f["word"],
                                angle_deg=f["angle_deg"], merge=f["merge"], kind=f["kind"],
                                decision=f["decision"], door=f.get("door", ""))
                 for f in sorted(self.gather(Direction), key=lambda f: f["index"])]
        origin = self.model.nodes[nodes[0]]
        kinds, within = self.rules.landmarks
        turn_nodes = [d.node for d in found if d.kind == "turn" and not d.merge
                      and d.decision != "door"]
        unique, min_conf = self.rules.landmark_names
        unusable: dict[str, str] = {}
        marks = dirs.landmarks_near(self.model, turn_nodes, kinds, within,
                                     (nodes[0], nodes[-1]), self.rules.landmark_not_tags,
                                     boards=[nodes[k] for k in rides], unique=unique, min_ocr_confidence=min_conf,
                                     skipped=unusable) \
            if kinds and turn_nodes else {}
        marks = {n: self.rules.place_word(v) for n, v in marks.items()}   # expert renames
        def compose(sub, *args, **kw):
            # only the walk from the route's origin folds a short start into its first
            # instruction ("leave Lift2, turn normal left"): the stretch after a ride is
            # worded by ride_steps ("leave the lift, turn left")
            return dirs.compose_steps(sub, *args, **kw,
                                      fold_start=list(sub) == nodes[:len(sub)])

        steps = bld.ride_steps(self.model, nodes, list(rides), compose, self.rules,
                               list(cum), end, found, origin.name or origin.id,
                               landmarks=marks)
        self.explain(self._src("directions.toml", "text"),
                     f"{len(steps)} steps: one per instruction, the walk between two "
                     "instructions one 'go N m'"
                     + ("; landmarks (directions.toml [landmarks]): "
                        + ", ".join(f"{n} at the {v}" for n, v in marks.items()) if marks else "")
                     + ("; not landmarks: " + ", ".join(f"the {k} ({v})" for k, v in unusable.items())
                        if unusable else ""))
        self.declare(*[StepFact(order=i, **_step_fields(s)) for i, s in enumerate(steps, 1)],
                     StepsDone(n=len(steps)))

    @Rule(Request(target=MATCH.t), StepsDone(),
          TargetDoorFact(door=MATCH.d, side=MATCH.side, ordinal=MATCH.o, of=MATCH.of),
          salience=5)
    @about("the last step names the target door: 'the 3rd door on your left', 'the door "
           "ahead'", (Arrival,), (("doors.toml", "doors.arrival"),
                                  ("doors.toml", "doors.arrival_ahead")))
    def arrival(self, t, d, side, o, of):
        node = self.model.nodes[t]
        door = self.model.doors[d]
        step = dirs.arrival_step(self.rules, node.id, node.name or node.id, side=side,
                                 ordinal_n=o, door=door.name or door.id, of=of)
        key = "doors.arrival_ahead" if side == doormod.AHEAD else "doors.arrival"
        self.explain(self._src("doors.toml", key), step.text)
        self.declare(Arrival(**_step_fields(step)))

    @Rule(Request(target=MATCH.t), StepsDone(), LastCorridor(door=""), salience=5)
    @about("the last step when the target is not behind a corridor door", (Arrival,),
           (("doors.toml", "doors.arrival_without_door"),))
    def arrival_without_door(self, t):
        node = self.model.nodes[t]
        step = dirs.arrival_step(self.rules, node.id, node.name or node.id)
        self.explain(self._src("doors.toml", "doors.arrival_without_door"), step.text)
        self.declare(Arrival(**_step_fields(step)))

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
        facts = [Request(origin=origin, target=target, profile=profile),
                 Profile(name=profile, min_clear_width_m=prof.min_clear_width_m,
                         source=prof.source),
                 Preference(mode=rules.prefer, source=self._src("routing.toml", "routing.prefer"))]
        facts += [Policy(name=p.name, index=i, profiles=p.profiles,
                         except_profiles=p.except_profiles, source=p.source)
                  for i, p in enumerate(rules.policies)]
        facts += [Band(name=b.name, lo=b.min_deg, hi=b.max_deg, closed_top=b.closed_top,
                       right=b.right, left=b.left, merge=b.merge, source=b.source,
                       renamed_by=b.renamed_by)
                  for b in rules.bands]
        facts.append(CostStages(n=len(rules.policies) + len(_cost_rules(rules))))
        self.declare(*facts)
        self.run()
        return self._answer(origin, target, profile)

    def _final(self, cls) -> list:
        """The facts of type ``cls`` once the run is over (the answer is read from them)."""
        return [f for f in self.facts.values() if isinstance(f, cls)]

    def _answer(self, origin: str, target: str, profile: str) -> RouteAnswer:
        model, g = self.model, self.graph
        if self._final(NoRoute):
            closed = [f"{f['name']} ({f['edges']} edges)" for f in self._final(PolicyApplied)
                      if f["edges"]]
            gf = self._final(GraphFiltered)
            cut = _cut_off(model, g, origin, target)
            if cut:
                raise UserError(cut)
            raise UserError(
                f"no walkable route from {origin} to {target} in plan {model.name!r} for "
                f"profile {profile!r}"
                + (f"; {gf[0]['closed']} edges too narrow" if gf and gf[0]["closed"] else "")
                + (f"; policies: {', '.join(closed)}" if closed else "")
                + "; try another profile or edit the policies")
        choice = self._final(Choice)[0]
        r = choice["rank"]
        cands = sorted(self._final(Candidate), key=lambda f: f["rank"])
        turns = {f["rank"]: f for f in self._final(Turns)}
        elig = {f["rank"]: f for f in self._final(Eligibility)}
        beaten = {}
        for f in self._final(Beaten):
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
                by = sorted(beaten.get(q, []), key=lambda f: (f["by"] != r, f["by"]))
                reason = (f"beaten by route {by[0]['by']}: {by[0]['reason']}" if by
                          else "not chosen")
            out_cands.append(AnswerCandidate(nodes=tuple(c["nodes"]), length_m=c["length_m"],
                                             turns=turns[q]["turns"], eligible=elig[q]["eligible"],
                                             chosen=q == r, reason=reason))
        chosen = cands[r - 1]
        nodes = list(chosen["nodes"])
        walked = self._final(RouteWalk)[0]["walked"].value
        if walked is not None:
            wp_px = [(round(float(c), 3), round(float(rr), 3)) for c, rr in walked.px]
            wp_levels = list(walked.levels) or [model.level] * len(wp_px)
            length = round(walked.length_m, 3)
        else:
            wp_px, wp_levels = waypoints(model, nodes, [g.edge_ids[j] for j in chosen["edges"]])
            length = chosen["length_m"]
        said: dict[int, list[str]] = {}
        for f in sorted(self._final(Caution), key=lambda f: f.get("__factid__", 0)):
            if f["text"] not in said.setdefault(f["order"], []):
                said[f["order"]].append(f["text"])
        steps = [_step_of(f) for f in sorted(self._final(StepFact), key=lambda f: f["order"])]
        steps = [replace(s, text="; ".join([s.text] + said[i])) if i in said else s
                 for i, s in enumerate(steps, 1)]
        steps += [_step_of(f) for f in self._final(Arrival)]
        steps = bld.step_kinds(model, steps)
        building = isinstance(model, bld.BuildingModel)
        scales = [model.levels[lv].scale for lv in wp_levels] if building \
            else [model.scale] * len(wp_px)
        td = self._final(TargetDoorFact)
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


def rule_names() -> list[str]:
    """The engine's own rules, in the order they are written."""
    return [name for name, _ in _rules()]


def _rules(rules: RuleBase | None = None):
    """(name, experta Rule) of the engine's rules, then those compiled from ``rules``'
    expert.toml."""
    out = []
    for name, v in vars(RouteEngine).items():
        if isinstance(v, Rule) and hasattr(getattr(v, "_wrapped", None), "_about"):
            out.append((name, v))
    return out + (compiled_rules(rules) if rules is not None else [])


# --------------------------------------------------------------------------- expert.toml

def _cost_rules(rules: RuleBase) -> list:
    from kbs.rule_kinds import COST_KINDS
    return [r for r in rules.expert_rules if r.kind in COST_KINDS]


_COMPILED: dict[str, list] = {}     # compiled expert rules per rule base (hash and directory)


def compiled_rules(rules: RuleBase) -> list:
    """The experta rules compiled from the rule base's expert.toml (cached per rule set):
    a forbid/penalise/prefer rule is a cost stage after the policies (``Costs(stage=s)`` ->
    ``Costs(stage=s+1)``); a say rule adds a Caution to each step that walks a matching
    edge or passes a matching door, once the steps are done. Rename rules change the Band
    facts and landmark words a request starts with (:attr:`RuleBase.bands`,
    :meth:`RuleBase.place_word`) and compile to no rule."""
    key = f"{rules.hash}:{rules.dir}"       # the sources name the rule files' paths
    got = _COMPILED.get(key)
    if got is not None:
        return got
    out = []
    for j, r in enumerate(_cost_rules(rules)):
        out.append(_compile_cost(r, len(rules.policies) + j))
    for j, r in enumerate(x for x in rules.expert_rules if x.kind == "say"):
        out.append(_compile_say(r, j))
    if len(_COMPILED) > 16:
        _COMPILED.clear()
    _COMPILED[key] = out
    return out


def _compile_cost(er, stage: int):
    import numpy as np

    from kbs.rule_kinds import matching_edges

    def fire(self, p, c):
        if not er.for_profile(p):
            self.explain(er.source, f"expert rule {er.name!r} is not for profile {p}")
            self.declare(Costs(stage=stage + 1, costs=c))
            return
        js = np.array(matching_edges(self.graph, self.model, er), dtype=np.int64)
        costs = c.value.copy()
        if js.size:
            routing.change_costs(costs, js, er.kind, er.factor, er.penalty_m)
        what = {"forbid": "forbidden", "penalise": "penalised", "prefer": "preferred"}[er.kind]
        self.explain(er.source, f"expert rule {er.name!r}: {js.size} {er.on} edges {what}")
        self.declare(ExpertApplied(name=er.name, kind=er.kind, edges=int(js.size)),
                     Costs(stage=stage + 1, costs=Ref(costs.frozen(), f"costs after {er.name!r}")
                           if js.size else c))

    name = f"{er.kind}_{stage}"
    fire.__name__ = name
    fire._about = (f"expert rule {er.name!r} ({er.source}): {er.kind} {er.on}s where "
                   + _when_text(er.when), (ExpertApplied, Costs),
                   (("expert.toml", f"rule[{er.index}]"),), ())
    return name, Rule(Request(profile=MATCH.p), Costs(stage=stage, costs=MATCH.c),
                      salience=88)(fire)


def _compile_say(er, j: int):
    from kbs.rule_kinds import matching_doors, matching_edges

    def fire(self, ns, es):
        nodes = list(ns)
        steps = sorted(self.gather(StepFact), key=lambda f: f["order"])
        # route position where each step starts (steps start in walking order)
        starts, at = [], 0
        for f in steps:
            if f["node"] in nodes[at:]:
                at = nodes.index(f["node"], at)
            starts.append(at)
        if er.on == "edge":
            hit = set(matching_edges(self.graph, self.model, er))
            pos = [k for k, e in enumerate(es) if e in hit]
        else:
            doors = matching_doors(self.model, er)
            pos = [i for i, n in enumerate(nodes) if n in doors]
        orders = sorted({steps[max(q for q, s in enumerate(starts) if s <= k)]["order"]
                         for k in pos} if steps else set())
        self.explain(er.source, f"expert rule {er.name!r}: {len(pos)} matching {er.on}s on the "
                     f"route" + (f"; said at step{'s' * (len(orders) > 1)} "
                                 + ", ".join(map(str, orders)) if orders else ""))
        if orders:
            self.declare(*[Caution(order=o, text=er.text, rule=er.name) for o in orders])

    name = f"say_{j}"
    fire.__name__ = name
    fire._about = (f"expert rule {er.name!r} ({er.source}): say {er.text!r} at the step "
                   f"that passes {er.on}s where " + _when_text(er.when), (Caution,),
                   (("expert.toml", f"rule[{er.index}]"),), (StepFact,))
    return name, Rule(StepsDone(), RouteWalk(nodes=MATCH.ns, edges=MATCH.es), salience=3)(fire)


def _when_text(when) -> str:
    return " and ".join(f"{f} {'=' if op == '=' else op} {v!r}" for f, op, v in when) or "-"


def salience_override(spec: str) -> dict[str, int] | None:
    """Saliences from ``$COGMAP_SALIENCE``: ``""`` none (the rules' own), ``equal`` all 0,
    ``shuffle:SEED`` a random permutation of 0..n-1 over the rules (seeded)."""
    spec = (spec or "").strip()
    if not spec:
        return None
    names = rule_names()
    if spec == "equal":
        return dict.fromkeys(names, 0)
    if spec.startswith("shuffle:"):
        order = list(range(len(names)))
        random.Random(int(spec.split(":", 1)[1])).shuffle(order)
        return dict(zip(names, order))
    raise UserError(f"${SALIENCE_ENV}={spec!r}: give 'equal' or 'shuffle:SEED' (or unset it)")


def rule_docs() -> dict[str, tuple[str, tuple[tuple[str, str], ...]]]:
    """name -> (what it does, the rule-file entries it reads), from the declarations next
    to the rules (:func:`about`)."""
    return {name: (r._wrapped._about[0], r._wrapped._about[2]) for name, r in _rules()}


RULE_DOCS = rule_docs()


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


def _place_of(model: PlanModel, node: str) -> str:
    """How a question names node ``node``'s place: its room's or space's name, else its own."""
    nd = model.nodes[node]
    sp = getattr(model, "spaces", {}).get(nd.space) if nd.space else None
    return (sp.name if sp is not None and sp.name else nd.name) or node


def _cut_off(model: PlanModel, graph, origin: str, target: str) -> str | None:
    """The error to give when no edges at all join ``origin`` and ``target`` (node ids):
    which of the two is cut off from the rest of the plan (the smaller part: a room drawn
    with no door, a space the drawing closes), and what to do; None when they are joined
    and a profile or policy closed the way."""
    label = routing.parts(graph)
    part = {n: label[graph.index[n]] for n in (origin, target)}
    if part[origin] == part[target]:
        return None
    size = {n: int((label == part[n]).sum()) for n in part}
    lone = min((origin, target), key=size.get)     # the smaller part (the origin on a tie)
    return (f"no walkable route from {_place_of(model, origin)} to {_place_of(model, target)} "
            f"on plan {model.name!r}: no way at all joins them, {_place_of(model, lone)} is cut "
            f"off from the rest of the plan, no door the plan shows opens onto it "
            f"({size[lone]} of the plan's {graph.n} graph nodes "
            f"are on its side). If the building has a door there, list the plan's doors in an "
            f"annotation file (`doors:`, all of them: the list replaces "
            f"door detection; docs/plan-formats.md) and build again")
