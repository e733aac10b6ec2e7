"""Turn words into steps: merge straight stretches into "go N m", word the turns and the
arrival with the rule file's texts.

Pure functions; the engine's rules decide the word of every turn (``classify_turn``) and
call :func:`compose_steps` on the result. Distances in metres, rounded to whole metres in
the text; angles in degrees, positive right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from kbs.answer import Step, step_kind
from kbs.rulebase import AHEAD_DEFAULTS, RuleBase, fill
from kbs.walked import STRIDE_M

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


#: A walk shorter than this (metres) is no step of its own: it rounds to 0 whole metres, less
#: than one stride (about 0.75 m), so "start at Lift2 and go 0 m" or "go through the door and
#: go 0 m" followed by a turn tells the walker nothing they can walk. Such a step is folded
#: into its neighbour (:func:`_fold_short`, docs/angles.md "No 0 m steps").
SHORT_WALK_M = 0.5

#: Decisions of a "continue" that are passing a junction straight on (the rest: a door, or a
#: lift/stairs taken inside one plan, which are never folded away).
JUNCTION = ("", "junction")


def _fold_short(items: list, cum_m: list[float], end: int) -> list:
    """The instructions ``items`` (``(Direction, a)``: the step begins at route position
    ``a``; it ends where the next begins, the last at ``end``) with every non-turn step whose
    walk is under :data:`SHORT_WALK_M` folded into its neighbour, so that what the walker is
    told stays true and no turn is lost or added (``turns`` = the turn steps):

    * a junction passed straight on that close to the next instruction (or the arrival) is
      no step: the step before it walks on over it;
    * a door passed through straight on just before a turn is one step, the turn made
      through the door ("turn normal right through the door", kind ``turn``, the door's id;
      at the turn's node, where the door count restarts); just before a junction passed
      straight on, one "go through the door" step walked on past it; just before another
      door or the arrival, no step (the next door's step, or the arrival, says it);
    * a turn, or a lift/stairs taken, stays a step however short (folding it would change the
      route's turns); but a door passed through straight on that close after a turn through
      a door is that doorway's other side (a thick wall drawn as two doors, floor302 D48 and
      D41 at one station: "turn light left through the door and go 0 m / go through the
      door"): the turn's step walks on over it."""
    out = list(items)
    i = 0
    while i < len(out):
        d, a = out[i]
        b = out[i + 1][1] if i + 1 < len(out) else end
        if (cum_m[b] - cum_m[a] < SHORT_WALK_M and d.kind == "turn" and d.decision == "door"
                and i + 1 < len(out) and out[i + 1][0].kind == "continue"
                and out[i + 1][0].decision == "door"):
            del out[i + 1]
            continue
        if cum_m[b] - cum_m[a] >= SHORT_WALK_M or d.kind != "continue" or \
                d.decision not in JUNCTION + ("door",):
            i += 1
            continue
        nxt = out[i + 1][0] if i + 1 < len(out) else None
        if d.decision == "door" and nxt is not None and nxt.decision != "door":
            if nxt.kind == "turn":
                out[i:i + 2] = [(replace(nxt, decision="door", door=d.door), a)]
                continue
            if nxt.kind == "continue" and nxt.decision in JUNCTION:
                out[i:i + 2] = [(d, a)]
                continue
        del out[i]          # the step before walks on over it
    return out


def compose_steps(nodes: list[str], cum_m: list[float], end: int, directions: list[Direction],
                  rules: RuleBase, origin_name: str,
                  landmarks: dict[str, str] | None = None, fold_start: bool = True) -> list[Step]:
    """Steps from ``nodes[0]`` to ``nodes[end]``: a start step, then one step per
    instruction (:func:`plan_instructions`): a turn whose band does not merge, or a
    "continue" at a decision point passed straight on; everything between two instructions
    is one "go N m".

    ``cum_m[i]`` is the walking distance from ``nodes[0]`` to ``nodes[i]``; ``directions``
    the words at interior positions ``1..end-1`` (any order; one of kind ``leave``, the turn
    out of the origin room's door, words the start step by ``text.start_turn``); ``landmarks`` the name of a
    landmark beside a turn node (:func:`landmarks_near`), worded by ``text.turn_at``.

    No step walks less than :data:`SHORT_WALK_M` unless it is a turn or a ride
    (:func:`_fold_short`); with ``fold_start`` (the walk that starts at the route's origin,
    not the stretch after a ride, whose start :func:`kbs.building.ride_steps` words), a start
    that short, with no turn out of a room's door, is one step with the instruction after
    it: "leave Lift2, turn normal left and go 3 m" (``text.start_turn``), that instruction's
    kind, direction and node (a turn stays a turn: docs/angles.md "No 0 m steps"); a
    junction passed straight on there is no step (the start walks on over it).
    """
    landmarks = landmarks or {}
    if end <= 0:
        return []           # already there: the arrival is the only step
    breaks = [d for d in sorted(directions, key=lambda d: d.index)
              if d.kind != "leave" and (d.kind == "continue" or not d.merge) and 0 < d.index < end]
    items = _fold_short([(d, d.index) for d in breaks], cum_m, end)
    starts = [0] + [a for _, a in items]
    stops = starts[1:] + [end]
    # (a leave at the first instruction's own position: the origin's door lies before the
    # walk's start node, whose turn is that instruction, plan_instructions' door_leave)
    leave = next((d for d in directions if d.kind == "leave" and not d.merge
                  and 0 < d.index <= stops[0]), None)
    # a start under SHORT_WALK_M (a lift's door right at a corridor's corner, a corridor
    # node): the first instruction is the start ("leave Lift2, turn normal left")
    lead = fold_start and leave is None and bool(items) and \
        cum_m[stops[0]] - cum_m[0] < SHORT_WALK_M and \
        (items[0][0].kind == "turn" or items[0][0].decision in JUNCTION + ("door",))
    if lead and items[0][0].kind == "continue" and items[0][0].decision in JUNCTION:
        # a junction right at the start: the start walks on past it (no way to point)
        items, lead = items[1:], False
        starts = [0] + [a for _, a in items]
        stops = starts[1:] + [end]
    if lead:
        starts[1] = 0
    first = metres(cum_m[stops[0]] - cum_m[0])
    text = fill(rules.text("start"), origin=origin_name, distance=first) if leave is None else \
        fill(rules.text("start_turn"), origin=origin_name,
             turn=fill(rules.text("turn"), word=leave.word, distance=first,
                       angle=f"{abs(leave.angle_deg):.0f}", node=leave.node))
    steps = [] if lead else \
        [Step(text=_sentence(text), direction="start",
              angle_deg=0.0 if leave is None else round(leave.angle_deg, 2),
              distance_m=round(cum_m[stops[0]] - cum_m[0], 3), node=nodes[0])]
    # junctions passed straight on one after another are one step: "continue straight past
    # 3 junctions and go 40 m" (the walker needs the next turn, not every side way)
    segs: list[list] = []
    for (d, _), a, b in zip(items, starts[1:], stops[1:]):
        junction = d.kind == "continue" and d.decision in JUNCTION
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
            _article_for(rules.data["directions.toml"]["text"].get("turn_at", TURN_AT_TEXT), at)
        steps.append(Step(text=_sentence(fill(template, word=d.word, landmark=at,
                                              distance=metres(dist),
                                              angle=f"{abs(d.angle_deg):.0f}", node=d.node)),
                          direction=d.word, angle_deg=round(d.angle_deg, 2),
                          distance_m=round(dist, 3), node=d.node))
    if lead:
        # the first instruction is said as leaving the origin: "leave Lift2, turn normal
        # left and go 3 m", keeping its kind (a turn is counted), direction and node
        s = steps[0]
        steps[0] = replace(s, text=_sentence(fill(rules.text("start_turn"), origin=origin_name,
                                                  turn=s.text[:1].lower() + s.text[1:])),
                           kind=s.kind or step_kind(s))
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
    rule: str = ""      # the bend rule (BEND_RULES) that merged its bends; "" for one bend
    why: str = ""       # what that rule found there, in words, for the trace
    at_m: float | None = None   # where the walker turns (walked metres), when that is not
    # at its node: a corner only the walked path makes (tell_walked_corners)


@dataclass(frozen=True)
class DroppedBend:
    """Bends of the centre line that give no instruction: their summed ``angle_deg`` is
    below the threshold (or in a merging band), or ``walked_deg``, the walked path's turn
    across them, is (no turn the walker makes), and no decision is made there. ``rule``
    (a key of :data:`BEND_RULES`) dropped them, ``why`` says what it found."""

    bends: tuple[tuple[str, float], ...]
    angle_deg: float
    walked_deg: float | None = None
    rule: str = ""
    why: str = ""


#: The rules that merge a route's bends into one step or drop them (``Instruction.rule``,
#: ``DroppedBend.rule``): what each says, and the rule-file settings (file, key) it reads.
#: The fact trace names the rule of every MergedBends and DroppedBends fact with these
#: settings' lines (kbs.engine route_turns, ``cogmap why``; docs/angles.md "Which rule
#: merged a bend").
BEND_RULES: dict[str, tuple[str, tuple[tuple[str, str], ...]]] = {
    "corner": ("bends within the decision distance (max(settle_m, merge_widths corridor "
               "widths)) of a group's first bend are one corner, their summed angle",
               (("directions.toml", "decisions.settle_m"),
                ("directions.toml", "decisions.merge_widths"))),
    "settle": ("a heading held less than settle_m between two turns is no turn of its own: "
               "the two are one group again",
               (("directions.toml", "decisions.settle_m"),)),
    "weave": ("two groups the walked path does not both turn at (a strand hop, a weave "
              "round seating) are one group again",
              (("directions.toml", "decisions.settle_m"),
               ("directions.toml", "decisions.merge_widths"))),
    "walked-corner": ("two turns the walked path puts within the decision distance are one "
                      "corner for the walker",
                      (("directions.toml", "decisions.merge_widths"),)),
    "below-threshold": ("a group whose bends sum to less than the turning threshold is no "
                        "turn", (("routing.toml", "routing.turning_threshold_deg"),)),
    "straight-band": ("a group whose summed angle lies in a band with merge = true is "
                      "walked straight on", (("directions.toml", "band"),)),
    "walked-veto": ("a group the walked path (chords settle_m long) crosses turning by less "
                    "than the turning threshold, or the other way, is no turn",
                    (("directions.toml", "decisions.settle_m"),
                     ("routing.toml", "routing.turning_threshold_deg"))),
    "ride": ("a turn at a ride's ends with no bend off them is the ride's own (stepping "
             "into a lift)", ()),
    "close-turns": (f"two turns the walk puts under {SHORT_WALK_M:g} m apart are one turn "
                    "(no 0 m steps)", ()),
    "after-arrival": ("a turn the walker reaches no earlier than the target's door is no "
                      "step: they have arrived", ()),
    "jog-through-door": ("a centre line jogging through a door (two turns the opposite ways "
                         "within settle_m) is the walker's one turn across it, or none",
                         (("directions.toml", "decisions.settle_m"),
                          ("directions.toml", "decisions.pass_width_m"))),
    "walked-only": ("a corner of the walked path (walked_corner_deg or more, the heading "
                    "held settle_m before and after) that no step tells within merge_max_m is "
                    "a turn of its own, told where the walker turns",
                    (("directions.toml", "decisions.walked_corner_deg"),
                     ("directions.toml", "decisions.settle_m"),
                     ("directions.toml", "decisions.merge_max_m"))),
    "walked-straight": ("a turn that the walked path crosses turning by less than the "
                        "turning threshold is none (one of walked_corner_deg or more only "
                        "where the walk is measured 1.5 x settle_m each side of it)",
                        (("directions.toml", "decisions.walked_corner_deg"),
                         ("directions.toml", "decisions.settle_m"),
                         ("routing.toml", "routing.turning_threshold_deg"))),
    "door-ahead": ("a turn onto the target door's node where the door lies ahead is none: "
                   "the walker walks on into it",
                   (("doors.toml", "doors.ahead_deg"), ("doors.toml", "doors.ahead_back_m"))),
}


def _bends_text(bends) -> str:
    return " ".join(f"{n} {a:+.0f}" for n, a in bends)


def wrap_deg(a: float) -> float:
    """An angle in degrees folded into (-180, 180]."""
    a = (a + 180.0) % 360.0 - 180.0
    return 180.0 if a <= -180.0 else a


def _chord_within(room_m: float, away_m: float, settle_m: float) -> float:
    """The length (metres) of the walked veto's chords on either side of a group whose
    neighbouring turn lies ``room_m`` away (the nearer one; walked metres before, the
    centre line's after, as :func:`plan_instructions` measures them) when the chords start
    ``away_m`` from the group: ``settle_m`` cut to ``room_m - away_m``, so that the chord
    ends short of the neighbour's bends, when that leaves at least a stride
    (:data:`kbs.walked.STRIDE_M`, 1 m: a shorter chord turns by degrees as a node moves
    centimetres, and under 0.25 m gives no heading at all); else ``settle_m`` as before (a
    neighbour that close, 0.2 m past a door's turn, is no corner of its own for the chords
    to keep clear of: the two are folded or regrouped as one). A chord reaching round the
    next corner measures part of that corner's turn as this group's: office_a F -> Q, a
    -16 degree jog 2.2 m before a -77 degree corner, away 1 m and a 2 m chord reaching 0.8
    m round the corner, read -33 and was told "turn light left" where the walked path runs
    straight (docs/angles.md "The veto's chords stop short of the next turn")."""
    fit = room_m - away_m
    return min(fit, settle_m) if fit >= STRIDE_M else settle_m


#: Degrees: a group whose bends sum to at least this much is within 30 degrees of a half turn,
#: where its legs' angle (kbs.walked.legs_turn: the legs' headings refine the summed bends by
#: what the corner's rounding hides, by up to a few tens of degrees) wraps past 180 and reads
#: the other side. The bends' sum keeps each bend's own sign there.
HALF_TURN_SIDE_DEG = 150.0


def _side_kept(summed: float, legs: float) -> float:
    """A group's angle (degrees, positive right) from its legs' angle ``legs``, on the side
    of its summed bends ``summed`` when those sum to :data:`HALF_TURN_SIDE_DEG` or more:
    floor302 room AW -> AL, a room crossed diagonally (+83) then a door into the corridor
    (+92), one +175 group whose legs read -177, "turn hard left through the door" where the
    walker turns right (since session 12 that room's turn and its door's are two groups,
    ``rooms`` of :func:`plan_instructions`; a corner drawn in bends summing past 150 keeps
    the rule). Under that the legs may turn a group's side (lab_a_scan room J -> W:
    a centre line's spur to a door and back sums -109, its legs +148 are the walker's right
    turn, +104 walked)."""
    if abs(summed) >= HALF_TURN_SIDE_DEG and summed * legs < 0:
        return math.copysign(abs(legs), summed)
    return legs


def walked_said(net: float, walked: float | None, turning, band_of, margin_deg: float) -> float:
    """The angle (degrees, positive right) said for a turn whose centre line turns ``net``
    and whose walked path turns ``walked`` (None: unknown): the walked one when it is a
    turn itself (``turning``) and disagrees with the centre line's in side, or lies in
    another band (``band_of``: an angle's band name; None compares sides only) by
    ``margin_deg`` or more (a walked path cutting a sharp corner reads it a few tens of
    degrees less: a 150 degree corner of a 2 m corridor stays "hard"); else ``net``. Two
    turns both within 30 degrees of a half turn (:data:`HALF_TURN_SIDE_DEG`) keep ``net``:
    their sides wrap."""
    if walked is None or not turning(walked):
        return net
    if min(abs(net), abs(walked)) >= HALF_TURN_SIDE_DEG:
        return net
    if walked * net < 0.0:
        return walked
    if (band_of is not None and band_of(walked) != band_of(net)
            and abs(abs(walked) - abs(net)) >= margin_deg):
        return walked
    return net


def _settled(g: list[int], angles, threshold_deg: float) -> int:
    """Where group ``g``'s heading has settled (route positions; ``angles[i - 1]`` the bend
    at position ``i``, degrees): its first position after which the bends left sum to under
    ``threshold_deg`` (a few degrees of wiggle after a corner are no part of its turn)."""
    tot = sum(float(angles[i - 1]) for i in g)
    acc = 0.0
    for i in g:
        acc += float(angles[i - 1])
        if abs(tot - acc) < threshold_deg:
            return i
    return g[-1]


def _turn_start(g: list[int], angles, threshold_deg: float) -> int:
    """Where group ``g``'s turn begins (route positions; ``angles[i - 1]`` the bend at
    position ``i``, degrees): its last position before which the bends sum to under
    ``threshold_deg`` (:func:`_settled` from the other end)."""
    acc = 0.0
    out = g[0]
    for i in g:
        if abs(acc) >= threshold_deg:
            break
        out = i
        acc += float(angles[i - 1])
    return out


def _walked_most(g: list[int], at: int, net: float, cum_m, angles, inner, walked_turn,
                 settle_m: float, threshold_deg: float) -> int:
    """The route position of group ``g``'s bends where the walked path turns most on the
    side of the group's turn ``net`` (degrees, positive right), at least ``threshold_deg``;
    else ``at`` (the place chosen before). Each bend's walked turn (``walked_turn(i, i,
    away, chord_m=...)`` of :func:`plan_instructions`) is measured on chords that keep
    clear of the neighbouring bends (``inner``: every bent or decision position; ``cum_m``
    metres along the route): starting a quarter of the room to the nearer neighbour from
    the bend (at most settle_m / 2, metres) and :func:`_chord_within` long, so that each
    bend reads its own turn, not the one a few metres on."""
    bent = [i for i in inner if abs(float(angles[i - 1])) > 1e-6]
    best, best_w = at, None
    for i in g:
        if abs(float(angles[i - 1])) <= 1e-6:
            continue
        k = bent.index(i)
        before = cum_m[i] - cum_m[bent[k - 1]] if k > 0 else math.inf
        after = cum_m[bent[k + 1]] - cum_m[i] if k + 1 < len(bent) else math.inf
        room = min(before, after)
        away = min(settle_m / 2.0, room / 4.0)
        chord = _chord_within(room, away, settle_m) if room < math.inf else settle_m
        w = walked_turn(i, i, away, chord_m=chord)
        if w is None:
            continue
        w = float(w) * (1.0 if net > 0.0 else -1.0)      # on the group's side
        if w >= threshold_deg and (best_w is None or w > best_w):
            best, best_w = i, w
    return best


def plan_instructions(nodes: list[str], cum_m: list[float], angles, start: int, end: int,
                      decisions: dict[int, str], gap_m: list[float], threshold_deg: float,
                      merges, walked_turn=None, walked_m=None,
                      breaks=(), leg_turn=None,
                      doors=(), settle_m: float | None = None, rooms=(),
                      stub: int | None = None, jog_m: float | None = None,
                      jog_width_m: float = math.inf, braids=(),
                      walked_angle=None, walked_leave=None,
                      margin_deg: float = 30.0, band_of=None,
                      corner_max_m: float | None = None, door_leave=None
                      ) -> tuple[list[Instruction], list[DroppedBend]]:
    """Where a walker is told something, from the route's node-by-node heading changes.

    ``angles[i - 1]`` is the turn at ``nodes[i]``; only positions ``start < i < end`` count
    (leaving the origin room and entering the target room are the start and the arrival);
    a turn at ``start`` itself (the origin room's door, ``start > 0``) that reaches the
    threshold is an instruction of kind "leave", said in the start step.
    Bends (non-zero angles) and decision points (``decisions``: index -> what) within
    ``gap_m`` (metres, per position: the larger of the two ends' gaps) along the route of a
    group's FIRST position join it, not transitively (bends each within a hall's width of
    the next are no one corner over many metres), as long as its bends sum to at most 180
    degrees either way (more is two turns the same way round) and a bend against the
    group's turn does not come after the group's heading change held for more than
    ``settle_m`` metres (a staircase, right, 3 m, left, is two turns; given, else the
    smallest ``gap_m``). A group's heading change is the sum of its bends (so a corner drawn
    as two bends is one turn, a weave that swings back within ``settle_m`` is none, and a
    route that overshoots a junction and comes back gives the turn the walker makes, not a
    U-turn). A group is a "turn" when
    ``|sum| >= threshold_deg`` and ``merges(sum)`` is false (its band is not the straight
    one), placed at its first decision point, else at its largest bend; a group holding a
    decision point that is not a turn is a "continue"; any other group is dropped.

    ``walked_turn(first, last, gap)`` (optional) is the heading change of the walked path
    across the group's route positions ``first..last`` (``gap``: the group's distance in
    metres, from its bends to where each chord starts; each chord ``settle_m`` long, or
    ``chord_m`` when given by keyword: shorter, so that neither chord reaches a
    neighbouring turn's bends, :func:`_chord_within`), None when it cannot tell: a group
    the walked path crosses turning by less than ``threshold_deg`` is no turn, however the
    centre line bends there (in a hall the centre
    line weaves between strands round pillars and seating; the walker walks on straight);
    kept as a "continue" at its decision point, its angle is the walked one.

    ``walked_m(i)`` (optional) is the walked distance (metres) to route position ``i``: two
    turns one after the other that the walked path puts closer than the decision distance
    (centre-line bends on either side of a room or a bay, one corner for the walker) are
    one group again, judged as above (not two turns the opposite ways the walked path puts
    more than ``settle_m`` apart).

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

    ``rooms`` are positions of rooms passed through (their bend is where the walker turns
    inside the room, ``kbs.route_walk.room_crossing_px``): the walked path does not join a
    turn holding one with the turn at the door the room is left by (two places the walker
    turns, not one corner drawn as two bends: floor302 room AW -> AL, a room crossed
    diagonally, +83, and its exit door, +92, summed to a "hard right" where the walker turns
    +100 through the door; docs/angles.md "A room crossed is no part of its exit door's
    turn").

    ``corner_max_m`` (metres, optional): two groups holding a door passed through are
    joined again (rule 8, above) only when the joined group spans at most this far along the
    route; None: whatever the span.

    ``stub`` (a route position, optional) is the centre line's step onto the target door's
    node that turns away from the door ahead (``kbs.route_walk._stub_away_from_door``): it
    groups as any bend, but is no part of its group's angle when it turns back against the
    rest of the group's turn (at least ``threshold_deg``) by no more than that (the walker
    walks on to the door; docs/angles.md "The step onto the door's node").

    ``jog_m`` (metres; default ``settle_m``): two bends the opposite ways at two junctions
    (decision points of kind "junction") with the heading held at least this far between
    them are two turns, two choices, whatever the walked path and the arrival say: a link
    between two parallel corridors (right 2 m, left) is no "continue straight past the
    junction", which sends the walker on along the first corridor (docs/angles.md "A
    link between two corridors"), where both junctions' decision distance (``gap_m``: their
    width, at least ``settle_m``) is at most ``jog_width_m``: in a wider hall the walker sees
    across, and the centre line hopping strands at two junctions is no link (a seated
    concourse's braid, 10 m wide); nor at a junction in ``braids`` (route positions with a
    side branch round an obstacle, ``kbs.routing.decision_points``: a strand of the centre
    line round seating, whose hop is no link however narrow the concourse is between its
    rows).

    ``door_leave`` (optional, a callable of no arguments): the origin room's door lies
    metres before the walk's start node (``kbs.building.origin_door_far``: a room node
    joined to a junction by one doorway edge through the door). The leave turn is then
    ``door_leave()``, the walker's turn out of the door (degrees; None: unknown, none
    said), and the centre line's bend at ``start`` (from the door to its node, onto the way
    on) is a turn of its own, grouped and judged as any other: the walker turns there too
    (the hotel's suite #L2-10: right out of its door, 7 m east, left at N6; the turn at N6
    alone was told, as the leave turn). Its instruction shares route position ``start``
    with the leave (the door is no route node).
    """
    breaks = set(breaks)
    doors = set(doors)
    braids = set(braids)
    rooms = set(rooms)
    ride_ends = breaks | {k + 1 for k in breaks}
    out: list[Instruction] = []
    dropped: list[DroppedBend] = []
    # (the start's own bend is a turn of its own when the origin's door lies before it)
    first = start if door_leave is not None and 0 < start < end else start + 1
    inner = [i for i in range(first, end)
             if i in decisions or abs(float(angles[i - 1])) > 1e-6]

    def turning(a: float) -> bool:
        return abs(a) >= threshold_deg and not merges(a)

    def turns_back(total: float, a: float, held_m: float, lim: float | None = None) -> bool:
        # a bend the other way after the group's heading change held for more than
        # settle_m metres (``lim``) is a turn
        # of its own, the start of the next group: a staircase through a hall (right,
        # 3 m, left) is two turns; a weave that swings back within settle_m stays one
        return (turning(total) and total * a < 0.0
                and held_m > (settle if lim is None else lim) + 1e-6)

    def links(sa: float, sb: float) -> bool:
        # the two turns of a link between two corridors: the opposite ways (a jog, on
        # along the parallel corridor) or the same way round to a half turn (back along it)
        return sa * sb < 0.0 or abs(sa + sb) >= HALF_TURN_SIDE_DEG

    def corner_from(i: int) -> float:
        # the bends from position i on within its decision distance, up to a door or a
        # ride: the corner that starts there, however many bends draw it (a link's foot
        # drawn -45 at the junction and -45 a metre on)
        acc = 0.0
        for j in inner:
            if j < i:
                continue
            if j > i and (cum_m[j] - cum_m[i] >= max(gap_m[i], gap_m[j])
                          or any(i <= k < j for k in breaks) or j in doors):
                break
            acc += float(angles[j - 1])
        return acc

    def junctions(x, i) -> bool:
        # the two bends are at junctions of corridors: each a choice (kind "junction")
        return (decisions.get(x) == "junction" and decisions.get(i) == "junction"
                and max(gap_m[x], gap_m[i]) <= jog_width_m + 1e-9
                and x not in braids and i not in braids)

    # settle_m (metres): given, else the floor of every position's gap (route_walk's gap
    # is max(settle_m, merge_widths corridor widths))
    settle = settle_m if settle_m is not None else (min(gap_m) if len(gap_m) else 0.0)
    jog_lim = settle if jog_m is None else jog_m
    groups: list[list[int]] = []
    total = 0.0
    bent = None         # the group's last position with a bend (None: none yet)
    # first positions of groups started where the old chaining would have gone on (a bend
    # within the decision distance of the group's LAST position but not of its first, or
    # one against the turn before, turns_back): the walked path must make both turns,
    # else the two are one group again (below)
    back_at: set[int] = set()
    for i in inner:
        a = float(angles[i - 1])
        if groups:
            first, last = groups[-1][0], groups[-1][-1]
            # a group is one corner: it spans at most the decision distance from its FIRST
            # position (not from its last: bends each within a hall's width of the next
            # would chain over many metres, willow's six bends over 20 m summed to -8), and
            # its bends sum to at most a half turn (two real turns the same way round, 130
            # then 90 degrees, are two turns, not a -140 one)
            if (cum_m[i] - cum_m[last] < max(gap_m[i], gap_m[last])
                    and abs(total + a) <= 180.0 + 1e-6
                    and not any(last <= k < i for k in breaks)
                    and not any(last <= k < i for k in doors)):
                # (bends within a decision distance and settle_m of the arrival chain on
                # as before: the heading after them runs into the target's door, there is
                # no chord of its own to tell two turns apart by the walked path)
                # (a decision point with no bend of its own, or a door passed through,
                # joins as before: it turns nothing, and a door is where its group's step
                # is, "turn normal right through the door", not a turn 1 m before it)
                # (but not a bend the other way at a junction after the heading held for
                # more than settle_m from a junction's turn: a link between two parallel
                # corridors, right 2.6 m and left, is two choices however near the door:
                # lab_a_scan B -> AR, "continue straight past the junction" sent the walker
                # on along the upper corridor)
                jog_here = bent is not None and junctions(bent, i) and (
                    turns_back(total, a, cum_m[i] - cum_m[bent], jog_lim)
                    or (turning(total) and total * a > 0.0 and links(total, corner_from(i))
                        and cum_m[i] - cum_m[bent] >= jog_lim - 1e-6))
                if ((cum_m[end] - cum_m[i] < max(gap_m[i], gap_m[last]) + settle
                     and not jog_here)
                        or abs(a) <= 1e-6 or i in doors
                        or (cum_m[i] - cum_m[first] < max(gap_m[i], gap_m[first])
                            and not (abs(a) > 1e-6 and bent is not None
                                     and turns_back(total, a, cum_m[i] - cum_m[bent]))
                            and not jog_here)):
                    groups[-1].append(i)
                    total += a
                    bent = i if abs(a) > 1e-6 else bent
                    continue
                back_at.add(i)
        groups.append([i])
        total = a
        bent = i if abs(a) > 1e-6 else None

    def summed(g) -> float:
        return round(wrap_deg(sum(float(angles[i - 1]) for i in g)), 2)

    def jog(a, b) -> bool:
        # two turns the opposite ways, each at a junction (a choice: another way leaves
        # there), the heading held at least jog_m between them: a link between two
        # parallel corridors, right and left, is two choices however the walked path
        # angles across it (in a 2 m corridor it bears 40 degrees each way: lab_a_scan
        # B -> AR)
        # Two turns the same way at two junctions that would sum to a turn back (within
        # 30 degrees of a half turn) are a link too: up it and back along the parallel
        # corridor, two choices; one "hard right" there is no way a walker can take at the
        # first junction (lab_a_scan room AA -> AR, -180 round a 2.6 m link)
        sa, sb = summed(a), summed(b)
        held = cum_m[_turn_start(b, angles, threshold_deg)] - \
            cum_m[_settled(a, angles, threshold_deg)]
        # (on one level: the two ends of a ride are no link)
        return (turning(sa) and turning(sb) and links(sa, sb) and held >= jog_lim - 1e-6
                and not any(a[-1] <= r < b[0] for r in breaks)
                and any(junctions(i, j) for i in a for j in b))

    if 0 < start < end and door_leave is not None:
        # the walker's turn out of a door metres before the start node: the leave turn
        a = door_leave()
        if a is not None and turning(a):
            a = round(wrap_deg(a), 2)
            out.append(Instruction(index=start, node=nodes[start], angle_deg=a, kind="leave",
                                   bends=((nodes[start], a),), decision="door"))
    elif 0 < start < end:
        # leaving the origin's room by its door onto the walk: a turn there is said in the
        # first step ("leave 112, turn normal left"), and is no turning of the route
        a = round(wrap_deg(float(angles[start - 1])), 2)
        if turning(a) and walked_leave is not None:
            # the walker's own turn out of the door (its chord after short of the first
            # turn the centre line makes): said where it disagrees with the centre line's
            # (office_a S -> F: the leave turn measured at an opening 7 m on, -67, where
            # the walker walks straight on north; docs/angles.md "The walked turn is said")
            nxt = next((g[0] for g in groups if turning(summed(g))), end)
            wl = walked_leave(nxt)
            if wl is not None and not turning(wl) and abs(a - wl) >= margin_deg:
                a = round(wrap_deg(wl), 2)
            else:
                a = round(walked_said(a, wl, turning, band_of, margin_deg), 2)
        if turning(a):
            out.append(Instruction(index=start, node=nodes[start], angle_deg=a, kind="leave",
                                   bends=((nodes[start], a),), decision="door"))

    def judge(g):
        bends = tuple((nodes[i], round(float(angles[i - 1]), 2)) for i in g
                      if abs(float(angles[i - 1])) > 1e-6)
        # the step onto the door's node is left out when it turns back against the rest of
        # its group's turn by no more than that (larger, it is the group's turn itself, or
        # turns its side: willow room AU -> BF, -16 without its +34 stub, the walker
        # turning right to a 2.5 m opening)
        if stub in g and abs(float(angles[stub - 1])) > 1e-6:
            rest = tuple(x for x in bends if x[0] != nodes[stub])
            r, a_stub = sum(a for _, a in rest), float(angles[stub - 1])
            if turning(r) and r * a_stub < 0.0 and abs(a_stub) <= abs(r) + 1e-6:
                bends = rest
        net = round(wrap_deg(sum(a for _, a in bends)), 2)
        dec = [i for i in g if i in decisions]
        k = next(j for j, x in enumerate(groups) if x is g)     # g's place among the groups
        if leg_turn is not None and turning(net):
            lo = next((groups[j][-1] for j in range(k - 1, -1, -1)
                       if turning(summed(groups[j]))), start)
            hi = next((groups[j][0] for j in range(k + 1, len(groups))
                       if turning(summed(groups[j]))), end)
            legs = leg_turn(g[0], g[-1], net, lo, hi)
            if legs is not None:
                net = round(_side_kept(net, wrap_deg(legs)), 2)
        turn = turning(net)
        gone = ""           # the rule that made a turning group no turn (BEND_RULES)
        w = None
        # a turn of a jog between two junctions is a choice of way, told however little
        # the walked path veers across the link (in a 2 m corridor a 2 m link is crossed at
        # 25 degrees, and "continue straight past 2 junctions" keeps the walker on the
        # first corridor): the veto below does not drop it
        jog_before = turn and k > 0 and jog(groups[k - 1], g)
        jog_after = turn and k + 1 < len(groups) and jog(g, groups[k + 1])
        in_jog = jog_before or jog_after
        near_link = ((jog_before and cum_m[g[0]] - cum_m[groups[k - 1][-1]] < settle + STRIDE_M)
                     or (jog_after and cum_m[groups[k + 1][0]] - cum_m[g[-1]]
                         < settle + STRIDE_M))
        if turn and walked_turn is not None:
            # the walked heading is taken gap_m before and after the group, but not across
            # the turn step before it (its corner is its own: in a wide hall gap_m is
            # several metres, and a chord reaching back round the corner before measures
            # that corner's turn again; warehouse N44 -87 then N18 +28 8 m on)
            away = max(gap_m[i] for i in g)
            before = next((groups[j][-1] for j in range(k - 1, -1, -1)
                           if told.get(groups[j][0], False)), None)
            # nor across the next group the centre line turns at (a staircase's next
            # corner, 3 m on, would cancel this one's turn)
            after = next((groups[j][0] for j in range(k + 1, len(groups))
                          if turning(summed(groups[j]))), None)
            # (from the turn told before: metres as walked where the walked path is known:
            # the veto's chords are taken on it, and it cuts the corner between two turns
            # shorter than the centre line does: warehouse N33 -84 then N32 3.8 m on along the centre
            # line, 2.9 m walked; kept 1.8 m clear by the centre line's metres, the chord
            # before N32 reached back round N33's walked corner and read -59 where the
            # walker walks straight on)
            def apart(x: int, y: int) -> float:
                wx, wy = (walked_m(x), walked_m(y)) if walked_m is not None else (None, None)
                if wx is None or wy is None:
                    return cum_m[y] - cum_m[x]
                return min(wy - wx, cum_m[y] - cum_m[x])
            # (the group after is the centre line's next turn, not one told: its distance
            # stays the centre line's, so a weave round pillars the walker walks straight
            # past is still measured clear of its own bends)
            room = min(apart(before, g[0]) if before is not None else math.inf,
                       cum_m[after] - cum_m[g[-1]] if after is not None else math.inf)
            # (a group whose chord after reaches the arrival keeps its own: heading_change
            # judges the heading into the target's door there)
            chord = settle
            if room < math.inf and cum_m[end] - cum_m[g[-1]] >= away + settle:
                away = max(min(away, room - settle), min(away, settle / 2.0))
                chord = _chord_within(room, away, settle)
            # (a chord cut short by a neighbouring turn is asked for by name: a veto
            # written before chord_m existed takes (first, last, away) and settle_m)
            w = walked_turn(g[0], g[-1], away) if chord >= settle else \
                walked_turn(g[0], g[-1], away, chord_m=chord)
            # the walked path turns there too, and the same way (one swinging back the
            # other way is the walker's next corner seen from this one, not this turn)
            turn = in_jog or w is None or (abs(w) >= threshold_deg
                                           and (w * net > 0.0 or min(abs(w), abs(net)) > 135.0))
            gone = "" if turn else "walked-veto"
            # a turn the walker makes much as drawn: the walked path turns the same way by
            # half the centre line's angle or more, and by twice the turning threshold (a
            # walker easing round seating or across a hall to a door veers by less: -25
            # walked at a -48 bend on the seated concourse, -26 at a -90 strand hop)
            # (not a turn of a link whose other turn lies within a chord and a stride: the
            # chords measure both corners as one, +163 for a right up a 2.1 m link)
            if turn and walked_angle is not None and not near_link:
                # the turn said is the one the walker makes: where the walked heading change
                # over the group (chords clear of its bends and its neighbours') disagrees
                # with the centre line's in side, or by a band and margin_deg, it is said
                # (willow K -> S: a centre-line loop north through a junction summed to
                # -154, "hard left", where the walker turns -55 through the door)
                wa = walked_angle(g[0], g[-1], away) if chord >= settle else \
                    walked_angle(g[0], g[-1], away, chord_m=chord)
                net = round(walked_said(net, wa, turning, band_of, margin_deg), 2)
            solid[g[0]] = (turn and w is not None
                           and abs(w) >= max(abs(net) / 2.0, 2.0 * threshold_deg))
        if turn or dec:
            # a door passed through in the group is where its step is (it is the choice)
            at = next((i for i in g if i in doors), dec[0]) if dec else \
                max(g, key=lambda i: abs(float(angles[i - 1])))
            if turn and not dec and walked_turn is not None and corner_max_m is not None \
                    and cum_m[g[-1]] - cum_m[g[0]] > corner_max_m + 1e-9:
                # a group spanning more than a corner (corner_max_m, a few strides) in an
                # open area, where the decision distance is the area's width: its step is
                # where the walked path turns, not at its largest bend (floor848 room A ->
                # D: +88, -74, +55, +35 over 10 m summed to one right, told at the +88
                # where the walker walks straight on; they turn right 9 m later)
                at = _walked_most(g, at, net, cum_m, angles, inner, walked_turn,
                                  settle, threshold_deg)
            if turn and at in ride_ends:
                # a turn is no step at a ride's ends (the ride step is told there): at its
                # largest bend off them, else it is the ride's own (stepping into a lift)
                off = [i for i in g if i not in ride_ends and abs(float(angles[i - 1])) > 1e-6]
                if off:
                    at = max(off, key=lambda i: abs(float(angles[i - 1])))
                else:
                    turn, gone = False, "ride"
            # a step kept at its decision point where the walked path does not turn (a
            # hall's centre line swinging round an island) is a "continue" with the
            # walker's heading change, not the centre line's turning-band angle
            said = net if turn or w is None else round(wrap_deg(w), 2)
            rule, why = because(g, bends, net, w, gone, kept=True)
            return Instruction(index=at, node=nodes[at], angle_deg=said,
                               kind="turn" if turn else "continue", bends=bends,
                               decision=decisions.get(at, ""), rule=rule, why=why)
        rule, why = because(g, bends, net, w, gone, kept=False)
        return DroppedBend(bends=bends, angle_deg=net,
                           walked_deg=None if w is None else round(w, 2), rule=rule, why=why)

    # the rule a group was joined again by (its first position: (rule, why)), for the trace
    joined: dict[int, tuple[str, str]] = {}

    def because(g, bends, net: float, w, gone: str, kept: bool) -> tuple[str, str]:
        # which bend rule (BEND_RULES) made group g one step, or none, and what it found
        again = joined.get(g[0])
        if gone == "walked-veto":
            return gone, (f"the walked path turns {w:+.0f} across {_bends_text(bends)} "
                          f"(summed {net:+.0f})")
        if gone == "ride":
            return gone, f"{_bends_text(bends)} at a ride's ends: the ride's own turn"
        if kept:
            if again or len(bends) < 2:
                return again or ("", "")
            span, reach = cum_m[g[-1]] - cum_m[g[0]], max(gap_m[i] for i in g)
            if span <= reach + 1e-6:
                return "corner", (f"{len(bends)} bends within {span:.1f} m of the first "
                                  f"(decision distance {reach:.1f} m): one corner")
            # (chained on past the first's reach: near the arrival, or onto a door)
            return "corner", (f"{len(bends)} bends over {span:.1f} m, each within the "
                              f"decision distance of the one before, up to the arrival or a "
                              f"door passed through: one corner")
        if abs(net) < threshold_deg:
            rule, said = "below-threshold", f"{net:+.0f} is under {threshold_deg:g} degrees"
        else:
            rule, said = "straight-band", (f"{net:+.0f} lies in a band that merges"
                                           + (f" ({band_of(net)})" if band_of else ""))
        return (again[0], f"{again[1]}: summed {net:+.0f}, no turn") if again else (rule, said)

    def turn_step(x) -> bool:
        return isinstance(x, Instruction) and x.kind == "turn"

    # whether a group judged so far is a turn step (by its first position): a neighbour
    # the walked path vetoed is no corner the veto's chords must keep clear of
    told: dict[int, bool] = {}
    solid: dict[int, bool] = {}
    judge_ = judge

    def judge(g):
        solid[g[0]] = False
        x = judge_(g)
        told[g[0]] = turn_step(x)
        return x

    judged = [judge(g) for g in groups]

    # a group started where the bends would have chained on (``back_at``: past the
    # decision distance from the group's first bend, or against its turn after it held)
    # stands when the walker makes both turns, or one of them much as drawn (the walked
    # path turning by half its angle or more: the other is the walker's way on past a
    # corner). Else (a hall's centre line hopping between strands round a row of pillars,
    # 2-3 m apart, or weaving round seating, while the walker walks on or veers a little)
    # the two are one group again, judged as one (their bends cancel: no turn)
    # Whatever the walked path says, a heading held less than settle_m between the two
    # (a jog of 1 m each way, told "turn light left and go 1 m, turn light right" when the
    # group's reach from its first bend ended mid-jog) is no turn of its own (issue 11)
    # (held from where the first group's heading settled, _settled: a 6 degree wiggle at a
    # junction 1.7 m past a 89 degree corner is no part of the turn: willow AH -> AY held
    # the heading 3.5 m between a right and a left across the hall, measured from the
    # wiggle 1.8 m)
    # Nor are two groups one again over more than corner_max_m when they hold a door passed
    # through: the joined group's step would be placed at the door, metres from where the
    # walker turns (willow BJ -> BN: a right turn, then a weave to a door 10 m on, told as
    # "turn normal right through the door"); a weave alone still cancels over any length
    k = 0
    while k + 1 < len(groups):
        held = (cum_m[_turn_start(groups[k + 1], angles, threshold_deg)]
                - cum_m[_settled(groups[k], angles, threshold_deg)])
        if (groups[k + 1][0] in back_at
                and ((held < settle - 1e-9 and not jog(groups[k], groups[k + 1]))
                     or (not (turn_step(judged[k]) and turn_step(judged[k + 1]))
                         and not (solid[groups[k][0]] or solid[groups[k + 1][0]])
                         and not jog(groups[k], groups[k + 1])
                         and (corner_max_m is None
                              or cum_m[groups[k + 1][-1]] - cum_m[groups[k][0]]
                              <= corner_max_m + 1e-9
                              or not any(i in doors for i in groups[k] + groups[k + 1]))))
                and abs(sum(float(angles[i - 1]) for i in groups[k] + groups[k + 1]))
                <= 180.0 + 1e-6):
            back_at.discard(groups[k + 1][0])
            ab = groups[k] + groups[k + 1]
            where = f"{nodes[groups[k][0]]} and {nodes[groups[k + 1][0]]}"
            joined[ab[0]] = (("settle", f"the heading held {held:.1f} m between {where}, "
                                        f"under settle_m = {settle:g} m")
                             if held < settle - 1e-9 else
                             ("weave", f"the walker does not make both turns, at {where}"))
            groups[k:k + 2] = [ab]
            judged[k:k + 2] = [judge(ab)]
            k = max(k - 1, 0)
            continue
        k += 1
    if walked_m is not None:
        k = 0
        while k + 1 < len(groups):
            a, b = groups[k], groups[k + 1]
            if (isinstance(judged[k], Instruction) and judged[k].kind == "turn"
                    and isinstance(judged[k + 1], Instruction) and judged[k + 1].kind == "turn"
                    and not any(a[-1] <= r < b[0] for r in breaks)
                    and not any(a[-1] <= r < b[0] for r in doors)
                    # (nor a room's turn inside with the turn through its door out: the
                    # room's bend is already where the walker turns in it, and the door's
                    # is the turn they make there, its own step)
                    and not (b[0] in doors and any(i in rooms for i in a))):
                # measured from where a's heading settled to where b's turn begins (a few
                # degrees of wiggle at either end are no part of a corner: willow room Y ->
                # T, a +0.7 bend 2.2 m walked past a +111 corner began the group of the
                # next corner, -42 and +93 4 m on, and the two read as one +163 "hard")
                wa, wb = walked_m(_settled(a, angles, threshold_deg)), \
                    walked_m(_turn_start(b, angles, threshold_deg))
                near = None if wa is None or wb is None else wb - wa
                total = sum(float(angles[i - 1]) for i in a + b)
                # not two turns the opposite ways the walker walks more than settle_m
                # apart, from the one step's place to the other's (a right into a hall and
                # a left through its door 4 m on: the groups' ends between them are closer)
                ha, hb = walked_m(judged[k].index), walked_m(judged[k + 1].index)
                held = 0.0 if ha is None or hb is None else hb - ha
                if (near is not None and near < max(gap_m[a[-1]], gap_m[b[0]])
                        and abs(total) <= 180.0 + 1e-6 and not jog(a, b)
                        and not (judged[k].angle_deg * judged[k + 1].angle_deg < 0.0
                                 and held > settle + 1e-6)):
                    ab = a + b
                    joined[ab[0]] = ("walked-corner",
                                     f"the walked path puts the turns at {nodes[a[0]]} and "
                                     f"{nodes[b[0]]} {near:.1f} m apart, within the decision "
                                     f"distance {max(gap_m[a[-1]], gap_m[b[0]]):.1f} m")
                    groups[k:k + 2] = [ab]
                    judged[k:k + 2] = [judge(ab)]
                    continue
            k += 1
    out += [x for x in judged if isinstance(x, Instruction)]
    dropped += [x for x in judged if isinstance(x, DroppedBend)]
    return out, dropped


def fold_close_turns(instructions: list[Instruction], dropped: list[DroppedBend], at_m,
                     threshold_deg: float, merges, breaks=(),
                     end: int | None = None) -> tuple[list[Instruction], list[DroppedBend]]:
    """Two turns (or the turn out of the origin room's door, kind "leave", and a turn) that
    the walk puts less than :data:`SHORT_WALK_M` apart are one turn, of their summed angle:
    :func:`plan_instructions` never groups bends across a door passed through, so a door in
    a corridor's corner gave "turn normal right through the door and go 0 m", then "turn
    normal left" where the walker walks straight on through the door. A door or junction
    passed straight on (a "continue") that the walk puts between them, within the same
    half metre, is part of that one turn (its heading change summed in): two rooms passed
    through, the walk turning in each at the door between them, gave "turn normal right and
    go 0 m", then "turn light right through the door" (the door's continue, 0 m on, worded
    into the second turn), for one right turn. At most one door between them, and then
    neither turn at a door of its own (each door keeps its place). ``at_m(i)``: the
    walking distance (metres) to route position ``i`` (the walked path's, as the steps'
    distances). The turns are one instruction at the door passed through if any is one
    (the door is the place), else at the first: a turn when ``|sum| >= threshold_deg`` and
    ``merges(sum)`` is false (a "leave" stays the start's), else a "continue" at a door or
    junction, else dropped. Never across a ride (``breaks``: the edge ``k -> k + 1`` changes
    level). With ``end`` (the arrival's route position; ``at_m(end)``: where the walker
    reaches the target, its door), a turn the walker reaches no earlier than that (within
    the millimetre the steps' distances are rounded to) is no step: they have arrived before
    turning ("turn normal right and go 0 m, you have arrived" said nothing). A turn a few
    centimetres before the target's door is kept: it decides the wall, so the side, the door
    is in (a door just round a corner).
    Run once on a candidate's instructions (kbs.route_walk.candidate_walk), so its
    turnings and its turn steps are the same (docs/angles.md "No 0 m steps")."""
    out = sorted(instructions, key=lambda x: x.index)
    dropped = list(dropped)

    def between(j: int) -> int:
        # the position after out[j] of the next turn, past the decision points passed
        # straight on (a door, a junction: no ride) that the walk puts as near out[j]
        k = j + 1
        while (k < len(out) and out[k].kind == "continue" and out[k].decision in
               JUNCTION + ("door",) and at_m(out[k].index) - at_m(out[j].index) < SHORT_WALK_M):
            k += 1
        return k

    def passable(x, inner, y) -> bool:
        # one place for the folded turn: no door passed through between them, or one when
        # neither turn is at a door of its own (two doors within half a metre keep theirs)
        doors = sum(z.decision == "door" for z in inner)
        return doors == 0 or (doors == 1 and "door" not in (x.decision, y.decision))

    i = 0
    while i + 1 < len(out):
        x, k = out[i], between(i)
        y = out[k] if k < len(out) else None
        run = out[i:k + 1]
        # (a leave at the turn's own position is the turn out of a door metres before it,
        # plan_instructions' door_leave: two turns, the walk between them)
        if not (y is not None and x.kind in ("turn", "leave") and y.kind == "turn"
                and not (x.kind == "leave" and x.index == y.index)
                and at_m(y.index) - at_m(x.index) < SHORT_WALK_M
                and not any(x.index <= r < y.index for r in breaks)
                and passable(x, run[1:-1], y)):
            i += 1
            continue
        # (a door or a junction passed straight on between them, at the same place as the
        # walk puts them, is part of the one turn: willow AY -> Z, a right turn crossing
        # room S40 and one crossing room S36 told "turn normal right and go 0 m, turn light
        # right through the door" round the door between the rooms, one right turn for the
        # walker; its own heading change, under the threshold, is summed in)
        net = round(wrap_deg(sum(z.angle_deg for z in run)), 2)
        bends = tuple(b for z in run for b in z.bends)
        door = next((z for z in run if z.decision == "door"), None)
        place = x if x.kind == "leave" or door is None else door
        turn = abs(net) >= threshold_deg and not merges(net)
        why = (f"the turns at {x.node} and {y.node} are {at_m(y.index) - at_m(x.index):.2f} m "
               f"apart on the walk, under {SHORT_WALK_M:g} m")
        if turn or (place.decision and x.kind != "leave"):
            out[i:k + 1] = [Instruction(index=place.index, node=place.node, angle_deg=net,
                                        kind=x.kind if turn and x.kind == "leave" else
                                        "turn" if turn else "continue",
                                        bends=bends, decision=place.decision,
                                        rule="close-turns", why=f"{why}: one of {net:+.0f}")]
        else:
            # (only x and y turned: a junction between them is passed straight on; the
            # door between them, if any, is the place, kept above)
            out[i:k + 1] = run[1:-1]
            dropped.append(DroppedBend(bends=x.bends + y.bends, angle_deg=net,
                                       rule="close-turns", why=f"{why}: they sum to {net:+.0f}"))
    if end is not None:
        late = [x for x in out if x.kind == "turn" and round(at_m(end) - at_m(x.index), 3) <= 0
                and not any(x.index <= k < end for k in breaks)]
        out = [x for x in out if x not in late]
        dropped += [DroppedBend(bends=x.bends, angle_deg=x.angle_deg, rule="after-arrival",
                                why=f"the turn at {x.node} is reached with the target's door")
                    for x in late]
    return out, dropped


def _bent(x: Instruction) -> float:
    """The centre line's summed bends (degrees, positive right) of step ``x``: the way the
    line jogs there, whatever the walked path made of it."""
    return sum(a for _, a in x.bends)


def fold_jog_through_door(instructions: list[Instruction], at_m, across,
                          threshold_deg: float, merges, within_m: float,
                          breaks=(), oblique=None, end: int | None = None,
                          walk_turns=None) -> list[Instruction]:
    """A centre line jogging through a door: two steps whose bends turn the opposite ways,
    the first a turn or the door passed straight on, the second a turn, with one door
    passed through at or between them, that the walk puts less than ``within_m`` apart
    (metres; ``at_m(i)``: walked metres to route position ``i``; settle_m, the distance a
    heading change must last to be a turn), are the one turn the walker makes across that
    door, or none. ``across(x, y, door, lo, hi)`` gives ``(to_door, total)`` (degrees,
    positive right; None when it cannot tell: the steps stay), the walked heading change
    from before the first step ``x`` to the normal of the door passed through at route
    position ``door`` and to after the second ``y`` (chords within route positions
    ``lo``/``hi``: the turn steps before and after, None: the walk's ends). ``total``
    reaching ``threshold_deg`` (and ``merges`` false) is one turn through the door, of that
    angle; else "go through the door" (a "continue" at it, its angle ``total``). After a
    door passed straight on only the second turn's veto is asked (none: the door's step
    stands alone; one: it stays, the first choice in the space entered). A door the walker
    turns into and back from (``to_door`` and the rest, ``total - to_door``, each a turn,
    the opposite ways: a door in the corridor's side wall, a room crossed diagonally beyond
    it) keeps both steps, unless ``oblique(door, to_door)`` (None: never) says the walker
    passes that doorway on the heading before, ``to_door`` degrees off its normal (its
    opening seen that way wide enough for them: no turn to face it). Nor is the pair asked
    only when the centre line's bends turn the opposite ways: so may the two steps' own
    (walked) angles.

    :func:`plan_instructions` never groups bends across a door passed through and
    :func:`fold_close_turns` joins only turns under :data:`SHORT_WALK_M` apart, so a door
    in a wall across the way, the centre line jogging to it and back, was "turn normal
    right through the door and go 1 m / turn normal left" where the walker bears on
    through it (willow room AC -> V: +107 at the door, -66 0.6 m on, the walker bearing
    +36 right, the door's normal 10 degrees off the way walked), or, the door's own turn
    vetoed, "go through the door and go 1 m / turn light left" where the walker walks
    straight on (two corridors offset by 1.2 m, tests/test_directions_jog_through_door.py).
    A foyer where the walker turns, walks ``within_m`` or more and turns again keeps both
    turns; so do two turns the same way (round a wall's end). Junctions and doors passed
    straight on between them are part of it (at most one door in all: two doors keep their
    places). Never across a ride (``breaks``: the edge ``k -> k + 1`` changes level).
    With ``end`` (the arrival's route position), a pair whose second step is the last turn
    before the arrival, whose centre line turns (its bends summed) where the walked total
    does not, stays when the walked path turns on the way from the first step to the
    arrival (``walk_turns(i)``: a corner of at least ``threshold_deg`` between route
    position ``i`` and the arrival; None: always): the walked heading after it runs into
    the target's door, not along a way, and the centre line's turn is onto the corridor
    the target door is counted along
    (willow room AM -> BC: through a door south, -92 1.6 m on onto a corridor east, BC's
    door 3 m along it; folded to "go through the door", the walker, never told to turn,
    took "the 1st door on your right" facing south). A walk straight on to the arrival
    (stage889 room W -> AG, the target's door ahead) is the jog's.
    docs/angles.md "A jog through a door"."""
    out = sorted(instructions, key=lambda x: x.index)

    def turning(a: float) -> bool:
        return abs(a) >= threshold_deg and not merges(a)

    def opposite(x: Instruction, y: Instruction) -> bool:
        # the centre line jogs (its bends the opposite ways), or the two steps say so: a
        # turn's angle is the walked heading change over its group, which may turn the
        # other way from the line's bends (office_a room S -> J: the door's group bent
        # -62, +30 on the centre line, the walk across the open area bearing +53 right
        # into the door, then "turn normal left" 1 m on where the walker bears left once)
        return _bent(x) * _bent(y) < 0.0 or (x.kind == "turn"
                                             and x.angle_deg * y.angle_deg < 0.0)

    i = 0
    while i + 1 < len(out):
        x = out[i]
        k = i + 1
        while (k < len(out) and out[k].kind == "continue" and out[k].decision in
               JUNCTION + ("door",) and at_m(out[k].index) - at_m(x.index) < within_m):
            k += 1
        y = out[k] if k < len(out) else None
        run = out[i:k + 1]
        doors = [z for z in run if z.decision == "door"]
        got = None
        if (y is not None and y.kind == "turn"
                and (x.kind == "turn" or (x.kind == "continue" and x.decision == "door"))
                and opposite(x, y) and len(doors) == 1
                and at_m(y.index) - at_m(x.index) < within_m
                and not any(x.index <= r < y.index for r in breaks)):
            lo = next((z.index for z in reversed(out[:i]) if z.kind in ("turn", "leave")),
                      None)
            hi = next((z.index for z in out[k + 1:] if z.kind == "turn"), None)
            got = across(x, y, doors[0].index, lo, hi)
        if got is None:
            i += 1
            continue
        to_door, total = got
        rest = wrap_deg(total - to_door)
        total = round(wrap_deg(total), 2)
        if (end is not None and not turning(total) and turning(_bent(x) + _bent(y))
                and not any(z.kind == "turn" and z.index < end for z in out[k + 1:])
                and (walk_turns is None or walk_turns(x.index))):
            i += 1
            continue
        # (a doorway passed obliquely is no side door: office_a room S -> J, across an open
        # area heading NE to a 0.95 m door 53 degrees off, then north up the corridor
        # beyond, was "turn normal right through the door and go 1 m / turn normal left"
        # where the walker bears left once)
        side = (turning(to_door) and turning(rest) and to_door * rest < 0.0
                and not (oblique is not None and oblique(doors[0].index, to_door)))
        if side or (x.kind == "continue" and turning(total)):
            # the walker turns through a door beside the way and back (two turns), or
            # turns in the space entered beyond a door passed straight on (its choice)
            i += 1
            continue
        out[i:k + 1] = [Instruction(index=doors[0].index, node=doors[0].node, angle_deg=total,
                                    kind="turn" if turning(total) else "continue",
                                    bends=tuple(b for z in run for b in z.bends),
                                    decision="door", rule="jog-through-door",
                                    why=f"the centre line jogs through the door at "
                                        f"{doors[0].node} ({x.node} to {y.node}, "
                                        f"{at_m(y.index) - at_m(x.index):.1f} m): the walker "
                                        f"turns {total:+.0f} across it")]
        i += 1
    return out


def _turned_at(x: Instruction, at_m) -> float:
    # walked metres where the step turns: its own corner's (Instruction.at_m) or its node's
    return x.at_m if x.at_m is not None else at_m(x.index)


def drop_walked_straight(instructions: list[Instruction], dropped: list[DroppedBend], at_m,
                         end: int, walked_turn, threshold_deg: float,
                         sharp_deg: float, measured_m: float = math.inf,
                         corners=()) -> tuple[list[Instruction], list[DroppedBend]]:
    """The instructions without the turns the walker does not make: a turn across which
    the walked path turns by less than ``threshold_deg`` (``walked_turn(metres, lo, hi)``:
    its heading change at walked metres ``metres``, chords kept within the steps before and
    after, ``lo`` and ``hi``; None when it cannot tell) is none: at a junction or door a
    "continue" (passed straight on), else dropped (rule ``walked-straight``; the dropped
    bends say so, a "continue" keeps no rule of its own). A turn under ``sharp_deg`` (the
    rule's walked_corner_deg: a light turn, or a shallow normal one) is asked wherever it
    is; a sharper one only with ``measured_m`` of walk or more between it and the steps
    before and after (the walked path's two chords whole: near a step or the arrival a
    chord cut short reads a real corner as straight).
    The centre line bends where the walker walks straight: a room's centre node off the
    walked line (floor848 F -> D, "turn light right" 4 m early on a straight crossing), a
    strand of a hall's axis (stage889 N -> AI, "turn light right" at a door beside the
    walker), a space split perception drew across a passage's bend (stage889 W -> AG,
    "turn normal right through the door", +42, where the walk bends +13 between two
    doors). ``at_m(i)``: walked metres to route position ``i``.

    ``corners``: the walked metres of the walked path's corners (:func:`kbs.walked.corners`).
    The chords stop at a corner nearer another turn (or the leave) than this one, as at the
    steps: a step's node may lie metres from the corner it tells (a leave turn's node at the
    origin's door, its corner 1.4 m on, floor302 Y -> AE: measured from the door, +25 at a
    door on the straight leg after it read +48). A corner nearest this turn is its own,
    wherever its node lies (stage889 C -> L: the left 2.7 m before its node)."""
    out = sorted(instructions, key=lambda x: x.index)
    dropped = list(dropped)

    k = 0
    while k < len(out):
        x = out[k]
        if x.kind != "turn":
            k += 1
            continue
        here = _turned_at(x, at_m)
        # the chords stop at the steps either side and at corners nearer another step
        others = [_turned_at(z, at_m) for z in out
                  if z is not x and z.kind in ("turn", "leave")]
        theirs = [c for c in corners if min((abs(c - o) for o in others), default=math.inf)
                  < abs(c - here)]
        lo = max([0.0] + [_turned_at(z, at_m) for z in out[:k] if z.kind in ("turn", "leave")]
                 + [c for c in theirs if c < here])
        hi = min([at_m(end)] + [_turned_at(z, at_m) for z in out[k + 1:] if z.kind == "turn"]
                 + [c for c in theirs if c > here])
        if abs(x.angle_deg) >= sharp_deg and min(here - lo, hi - here) < measured_m:
            k += 1
            continue
        t = walked_turn(here, lo, hi)
        if t is None or abs(t) >= threshold_deg:
            k += 1
            continue
        why = (f"the walked path turns {t:+.0f} across {x.node}, under the threshold of "
               f"{threshold_deg:g}: the walker walks straight on")
        if x.decision:
            out[k] = replace(x, kind="continue", angle_deg=round(t, 2), rule="", why="")
            k += 1
        else:
            del out[k]
        dropped.append(DroppedBend(bends=x.bends, angle_deg=x.angle_deg, walked_deg=round(t, 2),
                                   rule="walked-straight", why=why))
    return out, dropped


#: degrees: a walked corner this sharp (or a sum of corners past it) turns the walker back
#: the way they came; tell_walked_corners never tells one (issue 11's bar: no reversal of
#: 170 degrees or more that the target does not need)
REVERSAL_DEG = 170.0


def _key(x: Instruction) -> tuple[int, str]:
    # a step's place among a candidate's instructions (a leave and a turn may share one)
    return x.index, x.kind


def tell_walked_corners(instructions: list[Instruction], corners, at_m, nodes: list[str],
                        start: int, end: int, near_m: float, settle_m: float,
                        margin_deg: float, breaks=(), door_m: float | None = None,
                        approach=None, leave_straight: bool = False) -> list[Instruction]:
    """The instructions with every corner of the walked path told, each by one step.

    ``corners`` are the walked path's ``(metres, degrees)`` (:func:`kbs.walked.corners`:
    heading changes held ``settle_m`` both sides, at least the rule's walked_corner_deg);
    ``at_m(i)`` the walked metres to route position ``i``. A corner is told by a turn (or
    the leave turn) the same way within ``near_m`` of it, or by several, whose angles cover
    it with the corners they already tell (to within ``margin_deg``: one "hard right"
    tells one corner, not two 4 m apart; two turns 1 m apart tell the one corner the walk
    rounds them in). A corner no step
    tells is told by the nearer of these two, within ``near_m``:

    * a turn that tells no corner of its own (the other way, or the same way by too
      little): the walker turns the walked path's way there (its angle is the corner's); a
      scanned map's axis spiking off a corridor and back summed +270 into "turn normal
      left" where the walker turns right (lab_a_scan room AA -> AS), a jog through a door
      told -32 where the walker turns -65 (office_a room S -> J; a second turn 1 m on
      would tell one corner twice);
    * a junction or door passed straight on: the walker turns there (its "continue"
      becomes the turn; willow P -> AN: a left at the door the walk passes, not the right
      3 m before it turned left);

    else the route position between the neighbouring steps nearest the corner, with
    ``at_m`` where the walker turns (the steps' distances run to the corner): the centre
    line has no bend there a walker would know (a turn round a wall inside a big room
    whose crossing it draws as one star of edges, stage889 room AA -> E; a hall crossed
    corner to corner, office_a room L -> S).

    A corner within ``settle_m`` of the origin's door (walked metres ``door_m`` when the
    door lies metres before the start node, an Open-RMF lane through it: then a corner at
    the start node itself is told there; else the start position's station) is the leave
    turn's: with none told (the centre line runs straight out of the door where the
    walker turns into the corridor at it: an Open-RMF lane from a room's node through its
    door, hotel room #L2-10 -> #L2-02), the leave turn is told, of the corner's angle
    (the walk's heading into the doorway to its heading on: the walker's own turn, where
    the door's drawn normal may not be); not when ``leave_straight`` (the walker's turn
    from the way the door at the start node faces, measured, is under the threshold: the
    corner is the walk's bend inside the room towards a door in its corner, office_a room
    T -> M and stage889 room F -> AB, where the walker steps out and walks straight on).
    The last corner asked is not told when it turns
    the way ``approach(metres)`` (+1 right, -1 left, 0 neither) says the target door lies
    in the wall alongside the walker coming to it (:func:`kbs.walked.door_alongside`)
    and no corner follows it before the arrival (one that does is the veer into the door,
    its side counted on the leg after the corner):
    they still pass the doors on that side, and
    the arrival step's "the 18th door on your left" tells them where to cross over (a
    seated concourse hugged along its south side for 65 m, then crossed 15 m to a door in
    its north wall). Corners nearer the start (inside the origin's
    room) or within ``settle_m`` of the arrival's station (the veer into the target's door)
    are not asked; nor is a place across a ride (``breaks``). A corner within twice
    ``settle_m`` of the arrival has that veer in its chord after (a door 2 m round a corner
    made the corner's +90 a walked +163): any turn its way near it tells it."""
    out = sorted(instructions, key=lambda x: x.index)

    def station(x: Instruction) -> float:
        # (a leave turn is made at the origin's door)
        if x.kind == "leave" and door_m is not None:
            return door_m
        return _turned_at(x, at_m)

    def near(x: Instruction, s: float) -> bool:
        return abs(station(x) - s) <= near_m

    leave_m = at_m(start) if door_m is None else door_m
    lo_m, hi_m = leave_m + settle_m, at_m(end) - settle_m
    first = leave_m - settle_m if start > 0 else lo_m
    asked = [(s, a) for s, a in corners if first < s < hi_m]
    told: dict[tuple, float] = {}     # a step (_key) -> the |angle| of the corners it tells
    untold = []
    for s, a in sorted(asked, key=lambda c: -abs(c[1])):
        by = sorted((x for x in out if x.kind in ("turn", "leave") and x.angle_deg * a > 0
                     and near(x, s)), key=lambda x: abs(station(x) - s))
        left = [max(abs(x.angle_deg) - told.get(_key(x), 0.0), 0.0) for x in by]
        # (a corner whose chord after reaches into the veer into the target's door has that
        # veer in its angle: a door 2 m round a corner made the corner's +90 a +163)
        veer = s + settle_m > hi_m
        if not by or (sum(left) + margin_deg < abs(a) and not veer):
            untold.append((s, a))
            continue
        need = abs(a)
        for x, free in zip(by, left):
            take = min(free, need) if x is not by[-1] else need
            told[_key(x)] = told.get(_key(x), 0.0) + take
            need -= take
            if need <= 0:
                break
    last = max((c for c in asked if c[0] > lo_m), default=None)
    # (the approach is the walk's last corner before the door: another corner after it, in
    # the veer into the door, means the walker turns again and the door's side is counted
    # on that last leg: willow P -> AN, a left at a door and a right 2 m on into the
    # target's, "the 1st door on your right" with no left turn told)
    beyond = last is not None and any(last[0] < c < at_m(end) for c, _ in corners)
    for s, a in sorted(untold):
        if (s, a) == last and not beyond and approach is not None and approach(s) * a > 0:
            continue
        if abs(a) >= REVERSAL_DEG:
            # a walked corner turning back on itself is no step of its own: a turn back
            # is the route's to need (the rules' half turns), never the walked path's
            continue
        a = round(a, 2)
        why = f"the walked path turns {a:+.0f} at {s:.1f} m, where no step turns so"
        if s <= lo_m:
            # the leave turn's corner: told when no leave turn is, unless the walker's turn
            # from the way the door faces says they walk straight on (the corner is then
            # the walk's bend inside the room, to a door in its corner: office_a T -> M,
            # "leave T, turn normal right" where the walker steps out north and walks on)
            if not any(x.kind == "leave" for x in out) and not leave_straight:
                said = Instruction(index=start, node=nodes[start], angle_deg=a,
                                   kind="leave", bends=((nodes[start], a),),
                                   decision="door", rule="walked-only",
                                   why=f"{why}: the leave turn")
                out.append(said)
                told[_key(said)] = abs(a)
                out.sort(key=lambda x: x.index)
            continue
        # (a turn near it that tells no corner of its own is the walker's turn there: the
        # other way, or the same way by less, office_a S -> J: -32 told through a door for
        # a walked -65, and a second "turn normal left" 1 m on)
        other = [x for x in out if x.kind == "turn" and near(x, s) and _key(x) not in told]
        on = [x for x in out if x.kind == "continue" and near(x, s)]
        # (the nearer of the two: a door passed at the corner, not a turn 3 m before it)
        place = min(other + on, key=lambda x: abs(station(x) - s)) if other or on else None
        if place is not None and not any(place.index - 1 <= r <= place.index for r in breaks):
            said = replace(place, angle_deg=a, kind="turn",
                           bends=place.bends or ((place.node, a),), rule="walked-only",
                           why=f"{why}: at {place.node}"
                               + (f" (its step said {place.angle_deg:+.0f})"
                                  if other else ""))
            out[out.index(place)] = said
            told[_key(said)] = abs(a)
            continue
        before = max((x.index for x in out if station(x) <= s), default=start)
        after = min((x.index for x in out if station(x) > s), default=end)
        # (the start node itself when the door lies before it and no turn is told there)
        own = door_m is not None and not any(x.kind == "turn" and x.index == start for x in out)
        free = [i for i in range(max(before, start) + (0 if own and before <= start else 1),
                                 min(after, end))
                if not any(i - 1 <= r <= i for r in breaks)]
        if not free:
            continue
        i = min(free, key=lambda k: abs(at_m(k) - s))
        said = Instruction(index=i, node=nodes[i], angle_deg=a, kind="turn",
                           bends=((nodes[i], a),), rule="walked-only",
                           why=f"{why}: told at {nodes[i]}, {abs(at_m(i) - s):.1f} m from it",
                           at_m=round(min(max(s, at_m(i - 1)), at_m(i + 1)), 3))
        out.append(said)
        told[_key(said)] = abs(a)
        out.sort(key=lambda x: x.index)
    return out


def place_at_corners(instructions: list[Instruction], corners, at_m, end: int, near_m: float,
                     min_m: float) -> list[Instruction]:
    """The instructions with each turn that tells one corner of the walked path alone
    placed where the walker turns: the turn and the corner (``(metres, degrees)``,
    :func:`kbs.walked.corners`) turn the same way, lie within ``near_m`` of each other, and
    each is the other's nearest (no other turn the same way nearer the corner, no other
    corner nearer the turn, the turn nearest no other corner). Its ``at_m`` is the
    corner's station when that lies ``min_m`` or more from its node's and from the steps
    before and after it and the arrival (route position ``end``): the step distances run
    from corner to corner, in the same order. Its angle stays the centre line's (a corner
    summed over settle_m may take in a jog beside it: "hard" for a plain right angle on
    generated plans). The centre line's nodes of a corridor's corner may lie a metre or
    two from where the walker turns: lab_a_scan room AA -> AS, two rights 2.9 m apart told
    at nodes 1.5 m apart, "turn normal right and go 1 m, turn normal right"; now "... go 3
    m ...". ``at_m(i)``: walked metres to route position ``i``; a leave turn stays at its
    door."""
    out = list(instructions)
    turns = [k for k, x in enumerate(out) if x.kind == "turn" and x.at_m is None]

    def nearest(pool, here, key):
        near = [p for p in pool if abs(key(p) - here) <= near_m]
        return min(near, key=lambda p: abs(key(p) - here)) if near else None

    def teller(c_m, c_deg):
        return nearest([k for k in turns if out[k].angle_deg * c_deg > 0], c_m,
                       lambda j: at_m(out[j].index))

    tellers = [teller(*c) for c in corners]
    for (c_m, c_deg), k in zip(corners, tellers):
        # a turn nearest two corners tells neither alone
        if k is None or tellers.count(k) > 1:
            continue
        x, here = out[k], at_m(out[k].index)
        alike = [c for c in corners if c[1] * c_deg > 0]
        if nearest(alike, here, lambda c: c[0]) != (c_m, c_deg) or abs(c_m - here) < min_m:
            continue
        # never past the steps either side (a door passed, the arrival): no step reordered
        lo = max((_turned_at(z, at_m) for z in out if z.index < x.index), default=-math.inf)
        hi = min([at_m(end)] + [_turned_at(z, at_m) for z in out if z.index > x.index])
        if not lo + min_m <= c_m <= hi - min_m:
            continue
        why = (f"told where the walked path turns {c_deg:+.0f}, "
               f"{abs(c_m - here):.1f} m from {x.node}")
        out[k] = replace(x, at_m=round(c_m, 3), why=f"{x.why}; {why}" if x.why else why)
    return out


# --------------------------------------------------------------------------- landmarks

def _article_for(template: str, landmark: str) -> str:
    """``template`` (``text.turn_at``) for ``landmark``: a name holding a digit is a label
    (Lift2, 104, L2-04) and is said without the template's "the" ("turn left at Lift2", as
    ``text.ride`` says "take Lift2"); a common name keeps it ("at the lobby")."""
    if any(ch.isdigit() for ch in landmark):
        return template.replace("the {landmark}", "{landmark}")
    return template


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
                   route_ends=(), not_tags=(), *, boards=(), unique: bool = False,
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
    nothing a person sees. On a level where the route boards a lift or stairs (``boards``:
    the node ids it rides from), another lift or stairs of the same kind is no landmark
    there: "turn right at Lift2" and then "take Lift1" sends the walker to the wrong door
    (hotel L3, two lifts side by side); the one taken still names the turn to it.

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
    # (level, kind) -> the names of the lifts or stairs the route boards there; a node
    # carrying another one's name (its landing, an Open-RMF entrance) is no landmark there
    taken: dict[tuple[str | None, str], set] = {}
    for b in boards:
        if b in model.nodes:
            taken.setdefault((level(b), model.nodes[b].kind), set()).add(model.nodes[b].name)
    passed_by = {(level(n.id), n.name) for n in model.nodes.values()
                 if n.name and (level(n.id), n.kind) in taken
                 and n.name not in taken[(level(n.id), n.kind)]}
    for n in model.nodes.values():
        if (n.kind in kinds and n.kind != "room" and n.id not in route_ends
                and n.id not in robots and not (n.name and n.name in end_names)
                and (level(n.id), n.name) not in passed_by):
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
