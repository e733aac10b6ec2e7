"""Questions people ask and the places they name: "how do I reach room 12?".

:func:`parse_question` turns a sentence into a :class:`Question` (a route or a "where is")
with the words naming the target and, if given, the origin. :func:`resolve_place` turns
such words, or a position, into a :class:`kbs.store.Place` of a plan in the knowledge base:

* a name, alias or id, matched forgivingly (:func:`kbs.names.normalize`: case,
  punctuation, "room 12" / "#L2-12" / "12", leading zeros);
* ``px:COL,ROW`` (image pixels, origin top-left) or ``m:X,Y`` (map metres, y up): the
  nearest graph node in the same space, reachable from the other end of the route.

Never a silently wrong room: a name that matches several places, or only resembles some,
raises :class:`kbs.errors.UserError` ("did you mean ...?", exit 2); a unique partial match
("12" for the only room numbered 12, "L2-12") is taken and the answer names the room.
Reads only the knowledge base (no OpenCV, scipy or experta).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal

from kbs.errors import UserError
from kbs.names import normalize
from kbs.store import Place, PlanInfo, Store

# ----------------------------------------------------------------------------- questions


@dataclass(frozen=True)
class Question:
    """A parsed question. ``readings`` are the ways to split it into ``(target, origin)``
    (origin None: from the entrance), most likely first; :func:`resolve_question` takes the
    first reading whose places all exist."""

    kind: Literal["route", "where"]
    text: str
    readings: tuple[tuple[str, str | None], ...] = field(default=())

    @property
    def target(self) -> str:
        return self.readings[0][0]

    @property
    def origin(self) -> str | None:
        return self.readings[0][1]


_ADJ = r"(?:(?:best|shortest|fastest|quickest|optimal|easiest)\s+)?"
_ROUTE_PREFIXES = [re.compile(p, re.I) for p in (
    r"how\s+(?:(?:do|can|could|should|would|will|shall|might)\s+(?:i|we|you|one|a\s+robot|"
    r"the\s+robot)|to|(?:i|we)\s+(?:can|could|should))"
    r"\s+(?:get|go|walk|reach|find|navigate|drive|make\s+it|head|travel|come|move|roll)"
    r"(?:\s+(?:over|back|down|up))?",
    r"(?:what|which)(?:\s+is|'s|\s+are)?\s+the\s+" + _ADJ + r"(?:way|route|path|directions)",
    r"(?:give\s+me\s+|find\s+|show\s+(?:me\s+)?|plan\s+)?(?:the\s+|a\s+)?" + _ADJ +
    r"(?:route|path|way|directions|navigation)",
    r"(?:take|lead|guide|bring|walk|show|get|direct|navigate|send)\s+(?:me|us|the\s+robot)"
    r"(?:\s+the\s+way)?",
    r"(?:go|get|walk|drive|head|travel|navigate|move)",
    r"reach",
)]
_WHERE = re.compile(r"^(?:where\s*(?:is|are|'s|s)|where\s+(?:can|do)\s+(?:i|we)\s+find|"
                    r"locate|find|show\s+me)\s+(?P<x>.+)$", re.I)
_FROM_FIRST = re.compile(r"^from\s+(?P<o>.+?)\s*,\s*(?P<rest>.+)$", re.I)
_POLITE = re.compile(r"^(?:please|pls|hey|ok|okay|so|and|cogmap)[\s,]+|"
                     r"^(?:(?:can|could|would|will)\s+you\s+)?(?:please\s+)?(?:tell|show)\s+me\s+"
                     r"(?=how|where|what|which|the|a\s)", re.I)

EXAMPLES = ('"how do I reach room 12?"', '"how do I get to the kitchen from the lobby"',
            '"where is L2-12"', '"route to room 12 from the entrance"')


def _clean(text: str) -> str:
    t = " ".join(str(text).replace("\u00a0", " ").split())
    t = t.strip().rstrip("?!. ").strip()
    t = re.sub(r"[\s,]+please$", "", t, flags=re.I)
    prev = None
    while prev != t:
        prev, t = t, _POLITE.sub("", t, count=1).strip()
    return t


def _splits(text: str, word: str) -> list[tuple[str, str]]:
    """Every way to cut ``text`` at `` word `` into two non-empty parts, last cut first."""
    out = []
    for m in re.finditer(rf"\s+{word}\s+", text, re.I):
        a, b = text[:m.start()].strip(" ,"), text[m.end():].strip(" ,")
        if a and b:
            out.append((a, b))
    return out[::-1]


def parse_question(text: str) -> Question:
    """Parse a question in plain English (see :data:`EXAMPLES`).

    ``where is X`` / ``where's X`` / ``locate X`` -> kind ``where``; anything that asks the
    way (``how do I reach X``, ``how do I get to X from Y``, ``route to X from Y``, ``from
    Y, how do I get to X``, ``directions from Y to X``, or just ``X``) -> kind ``route``.
    Raises :class:`UserError` for an empty question.
    """
    t = _clean(text)
    if not t:
        raise UserError("the question is empty; ask e.g. " + " or ".join(EXAMPLES))
    m = _WHERE.match(t)
    if m:
        x = re.sub(r"^the\s+", "", m.group("x").strip(), flags=re.I)
        return Question("where", text, ((x, None),))
    origin_first = None
    m = _FROM_FIRST.match(t)
    if m:
        origin_first, t = m.group("o").strip(), m.group("rest").strip()
    for rx in _ROUTE_PREFIXES:
        m = rx.match(t)
        if m and (m.end() == len(t) or not t[m.end()].isalnum()):
            t = t[m.end():].strip(" ,")
            break
    t = re.sub(r"^(?:to|into|towards?|until|up\s+to|over\s+to)(?:\s+|$)", "", t, flags=re.I)
    if not t:
        raise UserError(f"{text!r}: where to? ask e.g. " + " or ".join(EXAMPLES))
    readings: list[tuple[str, str | None]] = []
    if origin_first:
        readings.append((t, origin_first))
    elif re.match(r"^from\s+", t, re.I):
        body = re.sub(r"^from\s+", "", t, flags=re.I)
        readings += [(b, a) for a, b in _splits(body, "to")]
        readings.append((body, None))
    else:
        readings += [(a, b) for a, b in _splits(t, "from")]
        readings.append((t, None))
    return Question("route", text, tuple(readings))


# ----------------------------------------------------------------------------- places

_COORD = re.compile(r"^\s*(?P<kind>px|m)\s*:\s*(?P<a>[-+]?(?:\d+\.?\d*|\.\d+))\s*[, ]\s*"
                    r"(?P<b>[-+]?(?:\d+\.?\d*|\.\d+))\s*$", re.I)


def parse_position(text: str) -> tuple[str, tuple[float, float]] | None:
    """``("px", (col, row))`` for ``px:COL,ROW``, ``("m", (x, y))`` for ``m:X,Y``, None for
    anything else (a name). A malformed ``px:``/``m:`` raises :class:`UserError`."""
    m = _COORD.match(text)
    if m:
        return m.group("kind").lower(), (float(m.group("a")), float(m.group("b")))
    if re.match(r"^\s*(px|m)\s*:", text, re.I):
        raise UserError(f"{text!r}: write a position as px:COL,ROW (image pixels) or m:X,Y "
                        "(map metres), e.g. px:120,45 or m:3.5,12")
    return None


def _quote_list(names: list[str]) -> str:
    names = [f'"{n}"' for n in names]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def _describe(p: Place) -> str:
    return p.name if p.kind in ("room", "entrance") else f"{p.name} ({p.kind} {p.key})"


def resolve_name(store: Store, info: PlanInfo, text: str, role: str = "place") -> Place:
    """The one place of plan ``info`` that ``text`` names (see the module doc), or
    :class:`UserError` with the candidates ("did you mean ...?")."""
    hits = store.find_places(info, text)
    if not hits:
        rooms = [p.name for p in store.places(info) if p.kind == "room" and p.match == "exact"]
        some = sorted(dict.fromkeys(rooms))[:8]
        listing = f"; rooms include {_quote_list(some)}" if some else ""
        raise UserError(f"no place called {text!r} on plan {info.name}{listing} "
                        f"(`cogmap ask \"where is ...\"` finds a room by name)")
    best = hits[0].match
    if best == "close":
        names = list(dict.fromkeys(_describe(p) for p in hits))[:5]
        raise UserError(f"no place called {text!r} on plan {info.name}; did you mean "
                        f"{_quote_list(names)}?")
    # A name or alias beats an id ("D1" the room over D1 the door); ranked so already.
    top = [p for p in hits if p.match == best]
    # A start place named after the room it stands in or at the door of (an Open-RMF
    # named vertex, see docs/plan-formats.md) shares the room's name: the name means the room.
    rooms = [p for p in top if p.kind == "room"]
    if len(rooms) == 1 and all(p.kind in ("room", "entrance") for p in top):
        top = [p for p in top if p.kind == "room" or p.node == rooms[0].node]
    # Several names for one node (a room and its centre node) are one place.
    by_node = {p.node or f"{p.kind}:{p.key}" for p in top}
    if len(by_node) > 1:
        names = list(dict.fromkeys(_describe(p) for p in top))[:6]
        how = "may mean" if best != "partial" else "is part of the names of"
        raise UserError(f"{text!r} {how} {len(by_node)} places on plan {info.name}: "
                        f"did you mean {_quote_list(names)}? say which")
    place = top[0]
    if best == "partial" and place.kind not in ("room", "corridor", "entrance"):
        # "1" is part of door "D1"'s name, but a person asking for "1" means a room: ask
        raise UserError(f"no room or place called {text!r} on plan {info.name}; did you "
                        f"mean {_quote_list([_describe(place)])}?")
    if place.node is None:
        raise UserError(f"{_describe(place)} on plan {info.name} is not connected to the "
                        f"corridor graph (no door found), so no route leads {role} it; "
                        "check its door in the annotations and rebuild")
    return place


def _components(nodes: list, edges: list[tuple[str, str]]) -> dict[str, str]:
    """node key -> a representative node of its connected component (union-find)."""
    parent = {n.key: n.key for n in nodes}

    def find(x: str) -> str:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for u, v in edges:
        if u in parent and v in parent:
            ru, rv = find(u), find(v)
            if ru != rv:
                parent[ru] = rv
    return {k: find(k) for k in parent}


def resolve_position(store: Store, info: PlanInfo, kind: str, xy: tuple[float, float],
                     text: str, reachable_from: str | None = None) -> Place:
    """The graph node nearest to a position (``kind`` ``px`` or ``m``): in the same space
    as the position when the label image says which, and connected to node
    ``reachable_from`` when given. :class:`UserError` outside the plan or in a wall."""
    px = xy if kind == "px" else info.scale.to_px(xy)
    rows, cols = info.shape
    if not (-0.5 <= px[0] < cols - 0.5 and -0.5 <= px[1] < rows - 0.5) or \
            not all(map(math.isfinite, px)):
        raise UserError(f"{text!r} lies outside plan {info.name} ({cols} x {rows} px, "
                        f"{cols * info.scale.m_per_px:.1f} x {rows * info.scale.m_per_px:.1f} "
                        "m); give a point inside it")
    label = store.label_at(info, px[0], px[1])
    if label == 0:
        raise UserError(f"{text!r} is not in free space on plan {info.name} (a wall or "
                        "outside the walkable region); give a point in a room or corridor")
    nodes, edges = store.graph_nodes(info)
    if reachable_from is not None:
        comp = _components(nodes, edges)
        want = comp.get(reachable_from)
        nodes = [n for n in nodes if comp.get(n.key) == want]
    degree: dict[str, int] = {}
    for u, v in edges:
        degree[u] = degree.get(u, 0) + 1
        degree[v] = degree.get(v, 0) + 1
    nodes = [n for n in nodes if degree.get(n.key)]
    if not nodes:
        raise UserError(f"plan {info.name} has no graph node reachable from there")
    space = store.space_of_label(info, label) if label else None
    same = [n for n in nodes if space is not None and n.space == space]
    pool = same or nodes
    near = min(pool, key=lambda n: (n.px[0] - px[0]) ** 2 + (n.px[1] - px[1]) ** 2)
    dist_m = math.dist(near.px, px) * info.scale.m_per_px
    m = info.scale.to_m(px)
    return Place("point", text.strip(), f"{text.strip()} (node {near.key}, {dist_m:.1f} m away)",
                 near.key, (float(px[0]), float(px[1])), m, "exact", text.strip())


def resolve_place(store: Store, info: PlanInfo, text: str, role: str = "place",
                  reachable_from: str | None = None) -> Place:
    """A ``--from``/``--to`` place: a name, ``px:COL,ROW`` or ``m:X,Y``."""
    pos = parse_position(text)
    if pos is not None:
        return resolve_position(store, info, pos[0], pos[1], text, reachable_from)
    return resolve_name(store, info, text, role)


def default_origin(store: Store, info: PlanInfo, target: Place) -> Place:
    """Where a route starts when the question does not say: the plan's entrance; with
    several, the one nearest to ``target`` by the stored all-pairs distances, leaving out
    a start place named like the target (the named vertex at its door)."""
    ents = [e for e in store.entrances(info) if e.node]
    # a start place named like the target is its doorstep, not where a route starts
    own = normalize(target.name)
    ents = [e for e in ents if normalize(e.name) != own] or ents
    if not ents:
        raise UserError(f"plan {info.name} has no entrance to start from; say where from, "
                        f"e.g. \"how do I reach {target.name} from ROOM\"")
    if len(ents) == 1:
        return ents[0]
    dist = {e.key: store.distance(info, e.node, target.node) for e in ents}
    known = [e for e in ents if dist[e.key] is not None]
    return min(known, key=lambda e: dist[e.key]) if known else ents[0]


def resolve_question(store: Store, info: PlanInfo, q: Question) -> tuple[Place | None, Place]:
    """``(origin, target)`` places of a route question (origin None: the caller picks the
    entrance), or ``(None, target)`` for a "where" question; tries each reading of the
    question in turn and raises the first reading's error when none resolves."""
    first_error: UserError | None = None
    for target_text, origin_text in q.readings:
        try:
            target = resolve_place(store, info, target_text, "to")
            origin = None
            if origin_text is not None:
                origin = resolve_place(store, info, origin_text, "from")
            return origin, target
        except UserError as e:
            first_error = first_error or e
    assert first_error is not None
    raise first_error
