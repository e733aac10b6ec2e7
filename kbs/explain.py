"""Why did cogmap say that? The chain of rule firings and facts behind a route choice, one
direction, or the target door's ordinal, read from a :class:`kbs.answer.RouteAnswer`.

Pure and standard-library only: it works on an answer the engine just derived or one loaded
from the knowledge base (with its firings). A firing's matched facts are named
``f-<id> Type(...)``; the chain follows each matched fact back to the firing that asserted
it (CLIPS' logical support), down to the facts given at the start of the request: the
request, profile, policies and bands from the rule files, and the node positions of the
plan that perception produced.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

from kbs.answer import Firing, RouteAnswer

_FID = re.compile(r"^f-(\d+) ")


def _fid(desc: str) -> str | None:
    m = _FID.match(desc)
    return m.group(1) if m else None


class _Index:
    def __init__(self, answer: RouteAnswer):
        self.firings = list(answer.firings)
        self.by_fact: dict[str, Firing] = {}
        self.fact: dict[str, str] = {}
        for f in self.firings:
            for a in f.asserted:
                fid = _fid(a)
                if fid:
                    self.by_fact[fid] = f
                    self.fact[fid] = a
            for m in f.matched:
                fid = _fid(m)
                if fid:
                    self.fact.setdefault(fid, m)

    def rule(self, name: str) -> list[Firing]:
        return [f for f in self.firings if f.rule == name]

    def support(self, start: list[Firing], depth: int = 99) -> list[Firing]:
        """``start`` and every firing that asserted a fact they matched, recursively."""
        seen: dict[int, Firing] = {}
        todo = [(f, 0) for f in start]
        while todo:
            f, d = todo.pop()
            if f.order in seen:
                continue
            seen[f.order] = f
            if d >= depth:
                continue
            for m in f.matched:
                fid = _fid(m)
                if fid and fid in self.by_fact:
                    todo.append((self.by_fact[fid], d + 1))
        return [seen[k] for k in sorted(seen)]

    def given(self, chain: list[Firing]) -> list[str]:
        """Facts the chain matched that no firing asserted: the request's starting facts."""
        out: dict[str, str] = {}
        for f in chain:
            for m in f.matched:
                fid = _fid(m)
                if fid and fid not in self.by_fact:
                    out[fid] = m
        return [out[k] for k in sorted(out, key=int)]


def _line(f: Firing) -> str:
    src = f" [{f.source}]" if f.source else ""
    return f"  {f.order:>3}. {f.rule}{src}: {f.note}" if f.note else f"  {f.order:>3}. {f.rule}{src}"


# facts listed under one firing of a chain; the rest are counted
_MAX_FACTS = 8


def _facts_text(f: Firing, ix: "_Index") -> list[str]:
    """The facts a firing matched (with the firing that asserted each, or "given") and
    those it asserted: ``f-<id> Type(field=value, ...)``."""
    out = []
    for m in f.matched[:_MAX_FACTS]:
        fid = _fid(m)
        by = ix.by_fact.get(fid) if fid else None
        out.append(f"         uses {m}" + (f"   <- {by.order}. {by.rule}" if by else "   (given)"))
    if len(f.matched) > _MAX_FACTS:
        out.append(f"         uses ... {len(f.matched) - _MAX_FACTS} more facts")
    out += [f"         ==> {a}" for a in f.asserted[:_MAX_FACTS]]
    if len(f.asserted) > _MAX_FACTS:
        out.append(f"         ==> ... {len(f.asserted) - _MAX_FACTS} more facts")
    return out


def _chain_text(ix: _Index, chain: list[Firing], answer: RouteAnswer) -> list[str]:
    lines = ["Chain of firings (each uses facts asserted by the ones above it; "
             "[file:line] is where its parameters are written):"]
    for f in chain:
        lines.append(_line(f))
        lines += _facts_text(f, ix)
    given = ix.given(chain)
    if given:
        lines.append("Given at the start of the request (rule files, question):")
        lines += [f"       {g}" for g in given]
    lines.append(f"Perception facts: the positions and lengths of the nodes and edges of plan "
                 f"{answer.plan!r} ({len(answer.nodes)} nodes on this route); rule set "
                 f"{answer.rules_hash[:12]}.")
    return lines


def explain_route(answer: RouteAnswer) -> str:
    """Why this route: the candidates and the firings that chose among them."""
    ix = _Index(answer)
    chosen = next((c for c in answer.candidates if c.chosen), None)
    choose = ix.rule("choose")
    head = choose[-1].note if choose and choose[-1].note else (chosen.reason if chosen else "")
    lines = [head[:1].upper() + head[1:] + ("." if head and not head.endswith(".") else "")]
    lines.append(f"Candidates ({len(answer.candidates)}, shortest first):")
    for i, c in enumerate(answer.candidates, 1):
        lines.append(f"  route {i}: {c.length_m:.1f} m, {c.turns} turning"
                     f"{'' if c.turns == 1 else 's'}, {'eligible' if c.eligible else 'not eligible'}"
                     f" -- {c.reason}")
    if not answer.firings:
        lines.append("(no firings stored with this answer; derive it again to trace it)")
        return "\n".join(lines)
    chain = ix.support(choose + ix.rule("beats"))
    lines += _chain_text(ix, chain, answer)
    return "\n".join(lines)


#: One merged group in the route_turns firing's note (kbs.engine, ``_by``): "merged <bends>
#: into <angle> at <node>[ by <rule> [<settings>]: <why>]", parts separated by "; ".
_MERGED = re.compile(r"merged (?P<bends>[^;]+?) into (?P<angle>[+-]?\d+) at (?P<at>[^\s;]+)"
                     r"(?: by (?P<rule>[\w-]+)(?: \[(?P<settings>[^\]]*)\])?: (?P<why>[^;]*))?"
                     r"(?=; |$)")


#: One dropped group in that note: "dropped <bends> (sum <angle>[; the walked path turns
#: <walked>])[ by <rule> [<settings>]: <why>]".
_DROPPED = re.compile(r"dropped (?P<bends>[^;(]+?) \(sum (?P<angle>[+-]?\d+)"
                      r"(?:; the walked path turns (?P<walked>[+-]?\d+))?\)"
                      r"(?: by (?P<rule>[\w-]+)(?: \[(?P<settings>[^\]]*)\])?: (?P<why>[^;]*))?"
                      r"(?=; |$)")


def _dropped_text(ix: "_Index", answer: RouteAnswer, n: int) -> list[str]:
    """The bends of the centre line on step ``n``'s stretch (from its node up to the next
    step's) that give no step, each with the bend rule that dropped it."""
    nodes = list(answer.nodes)
    here = answer.steps[n - 1].node
    nxt = next((s.node for s in answer.steps[n:] if s.node in nodes), None)
    lo = nodes.index(here) if here in nodes else 0
    hi = nodes.index(nxt) if nxt is not None else len(nodes)
    on = set(nodes[lo:hi])
    out = []
    for f in ix.rule("route_turns"):
        for got in _DROPPED.finditer(f.note):
            if not set(got["bends"].split()[0::2]) & on:     # "<node> <angle>" pairs
                continue
            line = f"  dropped {got['bends']} (summed {got['angle']} degrees"
            line += (f", the walked path turns {got['walked']})" if got["walked"] else ")")
            if got["rule"]:
                line += f" by the bend rule {got['rule']!r}" + \
                    (f" [{got['settings']}]" if got["settings"] else "") + f": {got['why']}"
            out.append(line)
    return (["bends of the centre line on this step that give no step of their own:"] + out
            if out else [])


def explain_step(answer: RouteAnswer, n: int) -> str:
    """Why step ``n`` (1-based) says what it says: its band, angle and distance."""
    if not 1 <= n <= len(answer.steps):
        raise ValueError(f"step {n} does not exist; this answer has steps 1..{len(answer.steps)}")
    step = answer.steps[n - 1]
    lines = [f"Step {n}: {step.text!r}"]
    ix = _Index(answer)
    if step.direction == "arrive":
        return "\n".join(lines + [explain_door(answer)])
    if step.direction == "start":
        nxt = answer.steps[n] if n < len(answer.steps) else None
        lines.append(f"start at {step.node}: walk {step.distance_m:.1f} m"
                     + (f" to {nxt.node}, where the next instruction begins" if nxt and nxt.node
                        else ""))
        lines += _dropped_text(ix, answer, n)
        # the turn out of the origin room's door the step says ("leave 104, turn ...")
        leave = [f for f in ix.rule("classify_turn")
                 if any(" kind=leave," in a for a in f.asserted)]
        if leave:
            lines.append("the turn out of the origin room's door (docs/angles.md, "
                         f"\"Leaving a room\"): {leave[-1].note}")
            lines += [f"  from {m}" for m in leave[-1].matched if " Turn(" in m]
            lines += _chain_text(ix, ix.support(leave[-1:] + ix.rule("compose_steps")), answer)
        return "\n".join(lines)
    fire = None
    for f in ix.rule("classify_turn"):
        if any(f"node={step.node}," in a for a in f.asserted):
            fire = f
    if fire is None:
        lines.append("(no firing stored for this step; derive the route again to trace it)")
        return "\n".join(lines)
    lines.append(fire.note)
    lines += [f"  from {m}" for m in fire.matched if " Turn(" in m]
    for f in ix.rule("route_turns"):
        for got in _MERGED.finditer(f.note):
            if got["at"] != step.node:
                continue
            lines.append(f"  the bends summed into it: {got['bends']}, {got['angle']} degrees")
            if got["rule"]:
                lines.append(f"  merged by the bend rule {got['rule']!r}"
                             + (f" [{got['settings']}]" if got["settings"] else "")
                             + f": {got['why']}")
    lines += _dropped_text(ix, answer, n)
    # sentences expert.toml `say` rules added to this step (Caution facts)
    said = [f for f in ix.firings if any(f"Caution(order={n}," in x for x in f.asserted)]
    for f in said:
        lines.append(f"  said by {f.rule} [{f.source}]: {f.note}")
    # the turn's word, the firing that made the steps of the words, and the say rules
    chain = ix.support([fire] + ix.rule("compose_steps") + said)
    lines += _chain_text(ix, chain, answer)
    return "\n".join(lines)


def explain_door(answer: RouteAnswer, notes: Sequence["DoorNote"] = ()) -> str:
    """Why the target door is "the n-th on your side" (the doors counted, in walking order)
    or "the door ahead" (the rule that found its wall facing the walker); with ``notes``
    (:class:`DoorNote`), that the target door, or another the route goes through, is
    declared by the plan's source where its drawing shows wall."""
    td = answer.target_door
    if td is None:
        return ("The route does not end at a door on a corridor, so no door is counted."
                + _notes_text(notes))
    ix = _Index(answer)
    count = ix.rule("count_doors")
    if td.side == "ahead":
        # the door in the wall facing the walker where the last leg ends (docs/angles.md)
        head = (f"The target door {td.door} is the door ahead: its wall faces you where "
                "the walk ends, so it is none of the doors on your left or right.")
    else:
        head = (f"The target door {td.door} is the {td.ordinal}"
                f"{_suffix(td.ordinal)} door on your {td.side}"
                + (f" ({td.of} doors on that side of the last corridor)." if td.of else "."))
    lines = [head]
    mine = [n for n in notes if n.target]
    if mine:
        n = mine[0]
        lines.append(f"It is {n.name or n.door}, declared in the building file ({n.source}) but "
                     f"not drawn: the drawing{_of_level(n)} shows closed wall where it is "
                     f"declared (tagged {n.tag!r}; kept where the building file declares it).")
    if count:
        lines.append(count[-1].note)
        chain = ix.support(count)
        lines += _chain_text(ix, chain, answer)
    return "\n".join(lines) + _notes_text([n for n in notes if not n.target])


def _suffix(n: int) -> str:
    return "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")


def explain(answer: RouteAnswer, what: str = "route",
            notes: Sequence["DoorNote"] = ()) -> str:
    """``what``: ``"route"`` (the choice), ``"step N"`` (one direction) or ``"door"``.
    ``notes``: the doors of the route its source declares and the drawing does not show
    (:func:`kbs.wayfinding.route_notes`), said after the route's choice and the door's
    count."""
    w = what.strip().lower()
    if w == "route":
        return explain_route(answer) + _notes_text(notes)
    if w == "door":
        return explain_door(answer, notes)
    m = re.fullmatch(r"step\s*(\d+)", w)
    if m:
        return explain_step(answer, int(m.group(1)))
    raise ValueError(f"cannot explain {what!r}; ask for 'route', 'step N' or 'door'")


# ------------------------------------------------------ doors declared but not drawn

#: The tag perception gives a door its source declares (an Open-RMF building YAML) where the
#: level's drawing shows closed wall: ``perception.rmf.NOT_DRAWN_TAG`` (written again here:
#: answering never imports perception; tests/test_why_not_drawn.py checks they agree).
NOT_DRAWN_TAG = "not drawn"


@dataclass(frozen=True)
class DoorNote:
    """A door the route goes through (or starts or ends at) that its plan's source declares
    and the drawing does not show. ``door`` is the door's id as the answer names doors
    (``L1/D4`` on a route between levels, like ``target_door.door``), ``name`` its own name,
    ``level`` its level (None for a plan that is no level), ``tag`` the tag that says so,
    ``target`` whether it is the target's door, ``between`` whether the route crosses
    levels (the sentence then names the level)."""

    door: str
    name: str | None
    level: str | None
    tag: str = NOT_DRAWN_TAG
    target: bool = False
    between: bool = False
    source: str = "Open-RMF YAML"

    def text(self) -> str:
        """The note line ``cogmap route`` prints under the answer."""
        what = f"door {self.name or self.door}"
        if self.between and self.level:
            what += f" (level {self.level})"
        if self.target:
            what += ", the target's door,"
        return (f"Note: {what} is declared in the building file but the drawing shows wall "
                "there.")

    def to_json(self) -> dict[str, Any]:
        """One entry of the answer's ``notes`` (docs/json.md)."""
        return {"kind": "door not drawn", "door": self.door, "name": self.name,
                "level": self.level, "tag": self.tag, "target": self.target,
                "text": self.text()}


def doors_through(nodes: Sequence[str], space_of: Mapping[str, str | None],
                  doors: Iterable[Any], target: str | None = None) -> list[Any]:
    """The doors a route walks through, in walking order: each door (a
    :class:`cognitive_map.Door`, or anything with ``id``, ``node`` and ``spaces``) whose node
    is on the route with the route's nodes around it (the one before, the node itself, the
    one after) in both the spaces it joins, or whose node starts or ends the route; and the
    door ``target`` (the target's door, an id) wherever its node lies. A door node on a
    corridor's centre line the route walks past has the corridor on both sides: not passed.
    ``nodes`` and ``space_of`` (node id -> space id) are one plan's (local ids)."""
    at: dict[str, list[int]] = {}
    for i, k in enumerate(nodes):
        at.setdefault(k, []).append(i)
    last = len(nodes) - 1
    out: list[tuple[int, Any]] = []
    for d in doors:
        where = at.get(d.node, []) if d.node else []
        hit = None
        for i in where:
            around = {space_of.get(nodes[j]) for j in (i - 1, i, i + 1) if 0 <= j <= last}
            if i in (0, last) or set(d.spaces) <= around:
                hit = i
                break
        if hit is None and target is not None and d.id == target:
            hit = where[-1] if where else last
        if hit is not None:
            out.append((hit, d))
    out.sort(key=lambda p: p[0])
    return [d for _, d in out]


def _of_level(n: DoorNote) -> str:
    return f" of level {n.level}" if n.level else ""


def _notes_text(notes: Sequence[DoorNote]) -> str:
    if not notes:
        return ""
    lines = [""]
    for n in notes:
        lines.append(f"The route goes through door {n.name or n.door}, which the building file "
                     f"({n.source}) declares but the drawing{_of_level(n)} does not show: "
                     f"closed wall where it is declared (tagged {n.tag!r}).")
    return "\n".join(lines)
