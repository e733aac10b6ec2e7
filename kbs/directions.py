"""Turn words into steps: merge straight stretches into "go N m", word the turns and the
arrival with the rule file's texts.

Pure functions; the engine's rules decide the word of every turn (``classify_turn``) and
call :func:`compose_steps` on the result. Distances in metres, rounded to whole metres in
the text; angles in degrees, positive right.
"""

from __future__ import annotations

from dataclasses import dataclass

from kbs.answer import Step
from kbs.rulebase import AHEAD_DEFAULTS, RuleBase, fill

AHEAD = "ahead"   # kbs.doors.AHEAD: the target door's side when it is the door ahead


@dataclass(frozen=True)
class Direction:
    """The word a band gave the turn at route position ``index`` (node ``node``)."""

    index: int
    node: str
    word: str
    angle_deg: float
    merge: bool
    kind: str = "turn"      # "turn" or "continue" (a decision point passed straight on)
    decision: str = ""      # "junction", "door", or the lift/stairs kind of a change of level
    door: str = ""          # the door passed through there (decision "door"), its id


# The wording of a decision point passed straight on when directions.toml has no
# ``text.continue`` (rule bases written before it existed).
CONTINUE_TEXT = "continue straight past the junction and go {distance} m"
CONTINUE_MANY_TEXT = "continue straight past {count} junctions and go {distance} m"
TURN_AT_TEXT = "turn {word} at the {landmark} and go {distance} m"
# ... and of a door passed through (issue 11), when directions.toml has no text.through /
# text.through_turn (rule bases written before them)
THROUGH_TEXT = "go through the door and go {distance} m"
THROUGH_TURN_TEXT = "turn {word} through the door and go {distance} m"
THROUGH = "through"   # the direction of a step through a door passed straight on


def ordinal(n: int) -> str:
    """1 -> "1st", 2 -> "2nd", 3 -> "3rd", 11 -> "11th", 22 -> "22nd"."""
    if 10 <= n % 100 <= 20:
        suffix = "th"
    else:
        suffix = {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def metres(d: float) -> str:
    """A walking distance (metres) as the text says it: whole metres rounded half up (2.5
    m is "3", as a reader rounds; Python's ``round`` rounds half to even and said "2"), at
    least 1 when not zero. Rounded to the millimetre first, as the step's ``distance_m``,
    so the text is the whole metres of the distance the JSON reports (2.4996 m, reported
    2.5, is "3")."""
    if d <= 0:
        return "0"
    return str(max(1, int(round(float(d), 3) + 0.5)))   # d > 0: int() is floor


def _sentence(text: str) -> str:
    text = text.strip()
    return text[:1].upper() + text[1:] if text else text


def compose_steps(nodes: list[str], cum_m: list[float], end: int, directions: list[Direction],
                  rules: RuleBase, origin_name: str,
                  landmarks: dict[str, str] | None = None) -> list[Step]:
    """Steps from ``nodes[0]`` to ``nodes[end]``: a start step, then one step per
    instruction (:func:`plan_instructions`): a turn whose band does not merge, or a
    "continue" at a decision point passed straight on; everything between two instructions
    is one "go N m".

    ``cum_m[i]`` is the walking distance from ``nodes[0]`` to ``nodes[i]``; ``directions``
    the words at interior positions ``1..end-1`` (any order; one of kind ``leave``, the turn
    out of the origin room's door, words the start step by ``text.start_turn``); ``landmarks`` the name of a
    landmark beside a turn node (:func:`landmarks_near`), worded by ``text.turn_at``.
    """
    landmarks = landmarks or {}
    if end <= 0:
        return []           # already there: the arrival is the only step
    breaks = [d for d in sorted(directions, key=lambda d: d.index)
              if d.kind != "leave" and (d.kind == "continue" or not d.merge) and 0 < d.index < end]
    starts = [0] + [d.index for d in breaks]
    stops = starts[1:] + [end]
    first = metres(cum_m[stops[0]] - cum_m[0])
    leave = next((d for d in directions if d.kind == "leave" and not d.merge
                  and 0 < d.index < stops[0]), None)
    text = fill(rules.text("start"), origin=origin_name, distance=first) if leave is None else \
        fill(rules.text("start_turn"), origin=origin_name,
             turn=fill(rules.text("turn"), word=leave.word, distance=first,
                       angle=f"{abs(leave.angle_deg):.0f}", node=leave.node))
    steps = [Step(text=_sentence(text), direction="start",
                  angle_deg=0.0 if leave is None else round(leave.angle_deg, 2),
                  distance_m=round(cum_m[stops[0]] - cum_m[0], 3), node=nodes[0])]
    # junctions passed straight on one after another are one step: "continue straight past
    # 3 junctions and go 40 m" (the walker needs the next turn, not every side way)
    segs: list[list] = []
    for d, a, b in zip(breaks, starts[1:], stops[1:]):
        junction = d.kind == "continue" and d.decision in ("", "junction")
        if junction and segs and segs[-1][3]:
            segs[-1][2] = b
            segs[-1][4] += 1
        else:
            segs.append([d, a, b, junction, 1])
    texts = rules.data["directions.toml"]["text"]
    for d, a, b, junction, count in segs:
        dist = cum_m[b] - cum_m[a]
        if d.decision == "door":
            # a door passed through: "go through the door" straight on (no turn), or "turn
            # normal left through the door" (a turn, counted in turns); no landmark, the
            # door is the place (docs/angles.md, "A door passed through")
            turn = d.kind == "turn"
            text = texts.get("through_turn", THROUGH_TURN_TEXT) if turn else \
                texts.get("through", THROUGH_TEXT)
            steps.append(Step(text=_sentence(fill(text, word=d.word, distance=metres(dist),
                                                  angle=f"{abs(d.angle_deg):.0f}",
                                                  node=d.node, door=d.door)),
                              direction=d.word if turn else THROUGH,
                              angle_deg=round(d.angle_deg, 2), distance_m=round(dist, 3),
                              node=d.node, kind="turn" if turn else "continue",
                              door=d.door or None))
            continue
        if d.kind == "continue":
            # a lift, stairs or other change of level: taken, never "past the junction"
            text = (rules.text("take") if not junction else
                    texts.get("continue", CONTINUE_TEXT) if count == 1 else
                    texts.get("continue_many", CONTINUE_MANY_TEXT))
            steps.append(Step(text=_sentence(fill(text, distance=metres(dist), node=d.node,
                                                  angle=f"{abs(d.angle_deg):.0f}",
                                                  how=d.decision, landmark=d.decision,
                                                  count=count)),
                              direction="continue", angle_deg=round(d.angle_deg, 2),
                              distance_m=round(dist, 3), node=d.node))
            continue
        at = landmarks.get(d.node)
        template = rules.text("turn") if at is None else \
            rules.data["directions.toml"]["text"].get("turn_at", TURN_AT_TEXT)
        steps.append(Step(text=_sentence(fill(template, word=d.word, landmark=at,
                                              distance=metres(dist),
                                              angle=f"{abs(d.angle_deg):.0f}", node=d.node)),
                          direction=d.word, angle_deg=round(d.angle_deg, 2),
                          distance_m=round(dist, 3), node=d.node))
    return steps


def arrival_step(rules: RuleBase, target: str, target_name: str, side: str | None = None,
                 ordinal_n: int | None = None, door: str | None = None,
                 of: int | None = None) -> Step:
    """The last step: "the target is the 3rd door on your left", "the target is the door
    ahead" (``side`` :data:`AHEAD`), or the arrival without a door (the rule file's
    ``arrival`` / ``arrival_ahead`` / ``arrival_without_door``)."""
    d = rules.doors
    if side == AHEAD:
        # the door in the wall straight ahead: no side, no count (docs/angles.md)
        text = fill(d.get("arrival_ahead", AHEAD_DEFAULTS["arrival_ahead"]), door=door or "",
                    target=target_name)
    elif side is not None and ordinal_n is not None:
        text = fill(d["arrival"], ordinal=ordinal(ordinal_n), side=side, door=door or "",
                    target=target_name, of="" if of is None else str(of))
    else:
        text = fill(d["arrival_without_door"], target=target_name)
    return Step(text=_sentence(text), direction="arrive", angle_deg=0.0, distance_m=0.0,
                node=target)


# --------------------------------------------------------------------------- instructions

@dataclass(frozen=True)
class Instruction:
    """Where a step begins: route position ``index`` (node ``node``), the summed heading
    change ``angle_deg`` of the bends merged into it (degrees, (-180, 180], positive right),
    ``kind`` "turn" (|angle| reaches the threshold and its band does not merge) or
    "continue" (a decision point passed straight on); ``bends`` the ``(node, angle)`` pairs
    summed; ``decision`` what makes the place a decision point ("junction", "lift", "") ."""

    index: int
    node: str
    angle_deg: float
    kind: str
    bends: tuple[tuple[str, float], ...]
    decision: str = ""


@dataclass(frozen=True)
class DroppedBend:
    """Bends of the centre line that give no instruction: their summed ``angle_deg`` is
    below the threshold (or in a merging band), or ``walked_deg``, the walked path's turn
    across them, is (no turn the walker makes), and no decision is made there."""

    bends: tuple[tuple[str, float], ...]
    angle_deg: float
    walked_deg: float | None = None


def wrap_deg(a: float) -> float:
    """An angle in degrees folded into (-180, 180]."""
    a = (a + 180.0) % 360.0 - 180.0
    return 180.0 if a <= -180.0 else a


def plan_instructions(nodes: list[str], cum_m: list[float], angles, start: int, end: int,
                      decisions: dict[int, str], gap_m: list[float], threshold_deg: float,
                      merges, walked_turn=None, walked_m=None,
                      breaks=(), leg_turn=None,
                      doors=()) -> tuple[list[Instruction], list[DroppedBend]]:
    """Where a walker is told something, from the route's node-by-node heading changes.

    ``angles[i - 1]`` is the turn at ``nodes[i]``; only positions ``start < i < end`` count
    (leaving the origin room and entering the target room are the start and the arrival);
    a turn at ``start`` itself (the origin room's door, ``start > 0``) that reaches the
    threshold is an instruction of kind "leave", said in the start step.
    Bends (non-zero angles) and decision points (``decisions``: index -> what) closer along
    the route than ``gap_m`` (metres, per position: the larger of the two ends' gaps) form
    one group (as long as its bends sum to at most 180 degrees either way: more is two turns
    the same way round), whose heading change is the sum of its bends (so a corner drawn as two bends
    is one turn, a weave that swings back is none, and a route that overshoots a junction
    and comes back gives the turn the walker makes, not a U-turn). A group is a "turn" when
    ``|sum| >= threshold_deg`` and ``merges(sum)`` is false (its band is not the straight
    one), placed at its first decision point, else at its largest bend; a group holding a
    decision point that is not a turn is a "continue"; any other group is dropped.

    ``walked_turn(first, last, gap)`` (optional) is the heading change of the walked path
    across the group's route positions ``first..last`` (``gap``: the group's distance in
    metres), None when it cannot tell: a group the walked path crosses turning by less than
    ``threshold_deg`` is no turn, however the centre line bends there (in a hall the centre
    line weaves between strands round pillars and seating; the walker walks on straight).

    ``walked_m(i)`` (optional) is the walked distance (metres) to route position ``i``: two
    turns one after the other that the walked path puts closer than the decision distance
    (centre-line bends on either side of a room or a bay, one corner for the walker) are
    one group again, judged as above.

    ``leg_turn(first, last, net, lo, hi)`` (optional) is the angle between the legs of a
    group whose summed bends ``net`` make a turn: the centre line's heading before it and
    after it over their straight lengths, away from the corner's rounding, not beyond the
    neighbouring turns (route positions ``lo`` and ``hi``, else the walk's ends), None when
    it cannot tell. It is the group's angle when given: a sharp corner's rounding spreads
    its bends over more than the decision distance, and the bends left outside the group
    (a few degrees each) would be missing from its sum.

    ``breaks`` are positions ``k`` where the route changes level (the edge from ``k`` to
    ``k + 1`` is a ride, no walking length): no group spans one, as bends on two floors are
    no one corner; a turn placed at a ride's end (its decision point) is placed at its
    largest bend off it, else it is no turn (the ride's own).

    ``doors`` are positions of doors passed through (``kbs.doors.doors_passed_through``,
    decision points of kind "door"): no group spans one (the bends up to the door and at
    it are the turn through the door, those beyond it the next choice, in the space
    entered: two steps), a group holding one is placed there, and the walked path does not
    join turns across one.
    """
    breaks = set(breaks)
    doors = set(doors)
    ride_ends = breaks | {k + 1 for k in breaks}
    out: list[Instruction] = []
    dropped: list[DroppedBend] = []
    if 0 < start < end:
        # leaving the origin's room by its door onto the walk: a turn there is said in the
        # first step ("leave 112, turn normal left"), and is no turning of the route
        a = round(wrap_deg(float(angles[start - 1])), 2)
        if abs(a) >= threshold_deg and not merges(a):
            out.append(Instruction(index=start, node=nodes[start], angle_deg=a, kind="leave",
                                   bends=((nodes[start], a),), decision="door"))
    inner = [i for i in range(start + 1, end)
             if i in decisions or abs(float(angles[i - 1])) > 1e-6]
    groups: list[list[int]] = []
    total = 0.0
    for i in inner:
        a = float(angles[i - 1])
        if groups:
            last = groups[-1][-1]
            # a group is one corner: its bends sum to at most a half turn (two real turns
            # the same way round, 130 then 90 degrees, are two turns, not a -140 one)
            if (cum_m[i] - cum_m[last] < max(gap_m[i], gap_m[last])
                    and abs(total + a) <= 180.0 + 1e-6
                    and not any(last <= k < i for k in breaks)
                    and not any(last <= k < i for k in doors)):
                groups[-1].append(i)
                total += a
                continue
        groups.append([i])
        total = a

    def summed(g) -> float:
        return round(wrap_deg(sum(float(angles[i - 1]) for i in g)), 2)

    def turning(a: float) -> bool:
        return abs(a) >= threshold_deg and not merges(a)

    def judge(g):
        bends = tuple((nodes[i], round(float(angles[i - 1]), 2)) for i in g
                      if abs(float(angles[i - 1])) > 1e-6)
        net = round(wrap_deg(sum(a for _, a in bends)), 2)
        dec = [i for i in g if i in decisions]
        if leg_turn is not None and turning(net):
            k = next(j for j, x in enumerate(groups) if x is g)
            lo = next((groups[j][-1] for j in range(k - 1, -1, -1)
                       if turning(summed(groups[j]))), start)
            hi = next((groups[j][0] for j in range(k + 1, len(groups))
                       if turning(summed(groups[j]))), end)
            legs = leg_turn(g[0], g[-1], net, lo, hi)
            if legs is not None:
                net = round(wrap_deg(legs), 2)
        turn = turning(net)
        w = None
        if turn and walked_turn is not None:
            w = walked_turn(g[0], g[-1], max(gap_m[i] for i in g))
            turn = w is None or abs(w) >= threshold_deg
        if turn or dec:
            # a door passed through in the group is where its step is (it is the choice)
            at = next((i for i in g if i in doors), dec[0]) if dec else \
                max(g, key=lambda i: abs(float(angles[i - 1])))
            if turn and at in ride_ends:
                # a turn is no step at a ride's ends (the ride step is told there): at its
                # largest bend off them, else it is the ride's own (stepping into a lift)
                off = [i for i in g if i not in ride_ends and abs(float(angles[i - 1])) > 1e-6]
                if off:
                    at = max(off, key=lambda i: abs(float(angles[i - 1])))
                else:
                    turn = False
            return Instruction(index=at, node=nodes[at], angle_deg=net,
                               kind="turn" if turn else "continue", bends=bends,
                               decision=decisions.get(at, ""))
        return DroppedBend(bends=bends, angle_deg=net,
                           walked_deg=None if w is None else round(w, 2))

    judged = [judge(g) for g in groups]
    if walked_m is not None:
        k = 0
        while k + 1 < len(groups):
            a, b = groups[k], groups[k + 1]
            if (isinstance(judged[k], Instruction) and judged[k].kind == "turn"
                    and isinstance(judged[k + 1], Instruction) and judged[k + 1].kind == "turn"
                    and not any(a[-1] <= r < b[0] for r in breaks)
                    and not any(a[-1] <= r < b[0] for r in doors)):
                near = walked_m(b[0]) - walked_m(a[-1])
                total = sum(float(angles[i - 1]) for i in a + b)
                if (near is not None and near < max(gap_m[a[-1]], gap_m[b[0]])
                        and abs(total) <= 180.0 + 1e-6):
                    ab = a + b
                    groups[k:k + 2] = [ab]
                    judged[k:k + 2] = [judge(ab)]
                    continue
            k += 1
    out += [x for x in judged if isinstance(x, Instruction)]
    dropped += [x for x in judged if isinstance(x, DroppedBend)]
    return out, dropped


# --------------------------------------------------------------------------- landmarks

def _named(name: str | None) -> bool:
    """A room name a walker can see and say ("kitchen", "meeting room"), not a number or a
    placeholder ("112", "room 112", "unnamed room J")."""
    if not name or name.lower().startswith("unnamed"):
        return False
    return any(len(w) >= 3 and w.isalpha() and w.lower() != "room" for w in name.split())


def _name_key(name: str) -> str:
    """A name as a walker reads it: case and spacing do not tell two places apart."""
    return " ".join(name.split()).casefold()


def _ocr_confidence(space) -> float | None:
    """The OCR confidence (0..1) of the name ``space`` is called by, when that name was read
    off the plan (``names[0]``, source ``ocr``); None for a name from an annotation, a YAML
    or a model that does not say where its names came from."""
    names = getattr(space, "names", ()) or ()
    first = names[0] if names else None
    if first is None or first.source != "ocr" or first.name != space.name:
        return None
    return first.confidence


def landmarks_near(model, node_ids: list[str], kinds, within_m: float,
                   route_ends=(), not_tags=(), *, unique: bool = False,
                   min_ocr_confidence: float | None = None,
                   skipped: dict[str, str] | None = None) -> dict[str, str]:
    """For each of ``node_ids`` (turn nodes), the nearest landmark within ``within_m``
    metres (straight-line, map metres), as the step names it: a node whose kind is in
    ``kinds`` (``lift``, ``stairs``, ``entrance``, ...: its name, else its kind) or, with
    ``named_room`` in ``kinds``, the door node of a room with a name (the room's name).
    The route's own origin and target (``route_ends``, node ids), their rooms and any node
    carrying their name (a lift's cabin beside its landing) are never landmarks: "start at the entrance ... turn left at the entrance" tells nothing. A room
    names a turn only by a door that opens onto the space the turn node is in (the turn
    node's ``space``; any when it has none): the walker sees that door at the turn, not a
    room's door behind a wall or in the space beyond a door. A named
    place with one of ``not_tags`` (an Open-RMF charger, parking spot or cleaning zone: a
    place for robots) is no landmark either: "turn right at the clean_waiting_area" names
    nothing a person sees.

    A room's name must be one a person can use (directions.toml ``[landmarks]``): with
    ``unique``, no other space (room or corridor) of the same level is called by it (case
    and spacing aside: "DEPTO" printed on every flat names none of them), and when it was
    read off the plan by OCR its confidence must be at least ``min_ocr_confidence`` (None:
    any; "ilk", a misreading at 0.54). ``skipped``, when given, is filled with each room
    name left out for that, and why (``{name: reason}``), for the fact trace."""
    import math

    from kbs.building import split

    # a building's levels share one frame of metres: a landmark is one of the same level
    level = (lambda key: split(key)[0]) if getattr(model, "levels", None) else (lambda key: None)
    kinds = set(kinds)
    exclude_spaces = {model.nodes[n].space for n in route_ends} - {None}
    # the same place by another node: an Open-RMF lift's landing (where the walk starts)
    # and its cabin node both carry the lift's name ("start at Lift2 ... turn left at the
    # Lift2", hotel L2)
    end_names = {model.nodes[n].name for n in route_ends if n in model.nodes} - {None, ""}
    # (metres, name, level, spaces the door opens onto: None for a node kind, why the name
    # is no landmark: None when it is one)
    places: list[tuple[tuple[float, float], str, str | None, frozenset | None,
                       str | None]] = []
    robots = {e.node for e in getattr(model, "entrances", {}).values()
              if e.node and set(e.tags) & set(not_tags)}
    for n in model.nodes.values():
        if (n.kind in kinds and n.kind != "room" and n.id not in route_ends
                and n.id not in robots and not (n.name and n.name in end_names)):
            places.append((n.m, n.name or n.kind, level(n.id), None, None))
    if "named_room" in kinds:
        # how many spaces of each level are called by each name (rooms and corridors: a
        # corridor called "DEPTO" makes the name no better a landmark)
        called: dict[tuple[str | None, str], int] = {}
        for sid, sp in model.spaces.items():
            if sp.name:
                key = (level(sid), _name_key(sp.name))
                called[key] = called.get(key, 0) + 1
        usable: dict[str, str | None] = {}

        def unusable(sid: str, sp) -> str | None:
            if sid in usable:
                return usable[sid]
            why = None
            n = called.get((level(sid), _name_key(sp.name)), 0)
            conf = _ocr_confidence(sp)
            if unique and n > 1:
                why = f"{n} spaces on the plan are called so (directions.toml [landmarks] unique)"
            elif (min_ocr_confidence is not None and conf is not None
                  and conf < min_ocr_confidence - 1e-12):
                why = (f"read by OCR at confidence {conf:.2f}, under min_ocr_confidence "
                       f"{min_ocr_confidence:g} (directions.toml [landmarks])")
            usable[sid] = why
            return why

        for d in model.doors.values():
            if d.node is None or d.node not in model.nodes:
                continue
            for sid in d.spaces:
                sp = model.spaces.get(sid)
                if (sp is not None and sp.kind == "room" and sid not in exclude_spaces
                        and _named(sp.name)):
                    places.append((model.nodes[d.node].m, sp.name, level(d.node),
                                   frozenset(d.spaces), unusable(sid, sp)))
    out = {}
    for nid in node_ids:
        here, lv = model.nodes[nid].m, level(nid)
        # a room is a landmark of a turn only by a door onto the space the turn is in:
        # one the walker sees there, not one through a wall (a suite's room beside a
        # corridor's corner, behind the suite's hall)
        at = model.nodes[nid].space
        seen = [(math.dist(here, p), name, why) for p, name, plv, onto, why in places
                if plv == lv and (onto is None or at is None or at in onto)]
        best = min(((dd, name) for dd, name, why in seen if why is None), default=None)
        if best is not None and best[0] <= within_m:
            out[nid] = best[1]
        if skipped is not None:
            # the names a person cannot use that would have named this turn (nearer than
            # the landmark it got, within within_m)
            reach = min(within_m, best[0]) if best is not None else within_m
            for dd, name, why in sorted(seen):
                if why is not None and dd < reach:
                    skipped.setdefault(name, why)
    return out
