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
from dataclasses import dataclass, field, replace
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


# "NAME (KIND KEY)": the handle every suggestion can be asked back as (see _handle_of)
_HANDLE = re.compile(r"^(?P<name>.*?)\s*\(\s*(?P<kind>room|corridor|door|entrance|node)\s+"
                     r"(?P<key>[^()\s]+)\s*\)$", re.I)
# "room 12 on L2", "the kitchen on level 2", "12 at floor L2"
_ON_LEVEL = re.compile(r"^(?P<x>.+?)\s+(?:on|at|in)\s+(?:the\s+)?(?:(?:level|floor|storey)\s+)?"
                       r"(?P<lv>[A-Za-z]{0,3}\s?-?\d{1,3}|[A-Za-z]{1,3}\d{0,3})$", re.I)
# what a person means by part of a name, before doors and graph nodes
_PLACES = ("room", "corridor", "entrance")
# suggestions listed at most; beyond, the message says how many it shows
MAX_LISTED = 12


class AmbiguousPlace(UserError):
    """A name that means several places: ``places`` one per place (its graph node),
    in rank order. Still a :class:`UserError` (exit 2) for callers that do not choose."""

    def __init__(self, message: str, places: list[Place]):
        super().__init__(message)
        self.places = places


def _handle_of(store: Store, info: PlanInfo, p: Place) -> str:
    """What to ask to mean exactly ``p``: its name when the name alone resolves to it,
    else ``NAME (KIND KEY)`` (:data:`_HANDLE`), which :func:`resolve_name` resolves to it."""
    hits = [h for h in store.find_places(info, p.name) if h.match == "exact"]
    nodes = {h.node or f"{h.kind}:{h.key}" for h in hits}
    same = any((h.kind, h.key) == (p.kind, p.key) for h in hits)
    if same and len(nodes) == 1 and (hits[0].kind, hits[0].key) == (p.kind, p.key):
        return p.name
    return f"{p.name} ({p.kind} {p.key})"


def _by_handle(store: Store, info: PlanInfo, text: str) -> Place | None:
    """The place ``NAME (KIND KEY)`` names, when KEY is a KIND of the plan called NAME (an
    empty NAME matches any); None otherwise (the text is then an ordinary name)."""
    m = _HANDLE.match(text.strip())
    if not m:
        return None
    kind, key, name = m.group("kind").lower(), m.group("key"), m.group("name").strip()
    for p in store.find_places(info, key):
        if p.match == "id" and p.kind == kind and p.key.casefold() == key.casefold():
            if not name or normalize(name) in (normalize(p.name), normalize(p.key)) or any(
                    h.kind == kind and h.key == p.key and h.match == "exact"
                    for h in store.find_places(info, name)):
                return replace(p, match="exact")
    return None


def _same_level(info: PlanInfo, level: str) -> bool:
    """``level`` ("L2", "2", "level 2") is the level plan ``info`` shows (or its name)."""
    want = normalize(level).split(" ")
    for have in (info.level, info.name):
        toks = normalize(have or "").split(" ")
        if have and (toks == want or toks[-len(want):] == want and toks[-1].isdigit()):
            return True
    return False


def resolve_name(store: Store, info: PlanInfo, text: str, role: str = "place",
                 near: Place | None = None) -> Place:
    """The one place of plan ``info`` that ``text`` names (see the module doc), or
    :class:`UserError` with the candidates ("did you mean ...?"); every candidate is
    listed as a text that, asked as written, resolves to exactly that place.

    ``text`` may be ``NAME (KIND KEY)`` (how suggestions are written) or end in a level
    (``room 12 on L2``). A name shared by several entrances ("entrance") means the one
    nearest to ``near`` by the stored walking distances, returned with ``match="nearest"``.
    """
    handled = _by_handle(store, info, text)
    if handled is not None:
        return _connected(handled, info, role)
    m = _ON_LEVEL.match(text.strip())
    if m and not any(h.match in ("exact", "id") for h in store.find_places(info, text)):
        if not _same_level(info, m.group("lv")):
            raise UserError(f"{text!r}: plan {info.name} shows level {info.level or info.name}, "
                            f"not {m.group('lv')}; ask on that level's plan (--plan NAME)")
        x = m.group("x").strip()
        with_level = f"{m.group('lv')} {' '.join(normalize(x).split())}"
        hits = store.find_places(info, with_level)
        if hits and hits[0].match in ("exact", "id"):
            return resolve_name(store, info, with_level, role, near)
        return resolve_name(store, info, x, role, near)
    hits = store.find_places(info, text)
    if not hits:
        rooms = [p for p in store.places(info) if p.kind == "room" and p.match == "exact"
                 and p.matched == p.name]
        some = sorted(_groups(rooms), key=lambda p: p.name)[:8]
        listing = (f"; rooms include {_quote_list([_handle_of(store, info, p) for p in some])}"
                   if some else "")
        raise UserError(f"no place called {text!r} on plan {info.name}{listing} "
                        f"(`cogmap ask \"where is ...\"` finds a room by name)")
    best = hits[0].match
    if best == "close":
        one = _groups(hits)[:5]
        raise UserError(f"no place called {text!r} on plan {info.name}; did you mean "
                        f"{_quote_list([_handle_of(store, info, p) for p in one])}?")
    # A name or alias beats an id ("D1" the room over D1 the door); ranked so already.
    top = [p for p in hits if p.match == best]
    if best == "partial" and any(p.kind in _PLACES for p in top):
        # "room 12" is part of "#L2-12" and of door "L2_door12": a person means the room
        top = [p for p in top if p.kind in _PLACES]
    if best == "partial" and re.match(r"\s*room\b", text, re.I) and \
            any(p.kind == "room" for p in top):
        # "room B" is part of "unnamed room B" and of "corridor B": the asker said room
        top = [p for p in top if p.kind == "room"]
    # A start place named after the room it stands in or at the door of (an Open-RMF
    # named vertex, see docs/plan-formats.md) shares the room's name: the name means the room.
    rooms = [p for p in top if p.kind == "room"]
    if len(rooms) == 1 and all(p.kind in ("room", "entrance") for p in top):
        top = [p for p in top if p.kind == "room" or p.node == rooms[0].node]
    # Several names for one node (a room and its centre node) are one place.
    groups = _groups(top)
    if len(groups) > 1:
        if near is not None and near.node and all(p.kind == "entrance" for p in groups):
            chosen = nearest_entrance(store, info, groups, near)
            if chosen is not None:
                return chosen
        how = "may mean" if best != "partial" else "is part of the names of"
        shown = groups[:MAX_LISTED]
        of = f" ({len(shown)} of them)" if len(shown) < len(groups) else ""
        raise AmbiguousPlace(
            f"{text!r} {how} {len(groups)} places on plan {info.name}{of}: did you mean "
            f"{_quote_list([_handle_of(store, info, p) for p in shown])}? say which", groups)
    place = groups[0]
    if best == "partial" and place.kind not in ("room", "corridor", "entrance"):
        # "1" is part of door "D1"'s name, but a person asking for "1" means a room: ask
        raise UserError(f"no room or place called {text!r} on plan {info.name}; did you "
                        f"mean {_quote_list([_handle_of(store, info, place)])}?")
    return _connected(place, info, role)


def _groups(places: list[Place]) -> list[Place]:
    """One place per graph node (the first, i.e. best ranked, of each), in order."""
    out, seen = [], set()
    for p in places:
        k = p.node or f"{p.kind}:{p.key}"
        if k not in seen:
            seen.add(k)
            out.append(p)
    return out


def _connected(place: Place, info: PlanInfo, role: str) -> Place:
    if place.node is None:
        raise UserError(f"{_describe(place)} on plan {info.name} is not connected to the "
                        f"corridor graph (no door found), so no route leads {role} it; "
                        "check its door in the annotations and rebuild")
    return place


def nearest_entrance(store: Store, info: PlanInfo, entrances: list[Place],
                     near: Place) -> Place | None:
    """The entrance of ``entrances`` with the shortest stored walk to (or from) ``near``,
    with ``match="nearest"``; None when no distance is stored for any."""
    best, best_d = None, math.inf
    for e in entrances:
        if not e.node:
            continue
        d = store.distance(info, e.node, near.node)
        if d is None:
            d = store.distance(info, near.node, e.node)
        if d is not None and d < best_d:
            best, best_d = e, d
    return replace(best, match="nearest") if best is not None else None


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
                  reachable_from: str | None = None, near: Place | None = None) -> Place:
    """A ``--from``/``--to`` place: a name, ``px:COL,ROW`` or ``m:X,Y``. ``near``: the
    other end of the route, which picks the nearest of several entrances a name means."""
    pos = parse_position(text)
    if pos is not None:
        return resolve_position(store, info, pos[0], pos[1], text, reachable_from)
    return resolve_name(store, info, text, role, near=near)


def default_origin(store: Store, info: PlanInfo, target: Place) -> Place:
    """Where a route starts when the question does not say: the plan's entrance; with
    several, the one nearest to ``target`` by the stored all-pairs distances, leaving out
    a start place named like the target (the named vertex at its door). A choice among
    several comes back with ``match="nearest"`` (or ``"first"`` when no distance is
    stored), so the answer can say which entrance it starts from and why."""
    ents = _start_places(store, info, target)
    if not ents:
        raise UserError(f"plan {info.name} has no entrance to start from; say where from, "
                        f"e.g. \"how do I reach {target.name} from ROOM\"")
    if len(ents) == 1:
        return ents[0]
    return nearest_entrance(store, info, ents, target) or replace(ents[0], match="first")


def _start_places(store: Store, info: PlanInfo, target: Place) -> list[Place]:
    """The entrances a route to ``target`` may start at: all with a graph node but one
    named like the target (by any of its names), which is its doorstep."""
    ents = [e for e in store.entrances(info) if e.node]
    if len(ents) <= 1:  # the only entrance either way: no need to read every name (a
        return ents     # plan's place names were 85 % of a web answer read anew)
    own = {normalize(p.matched) for p in store.places(info)
           if (p.kind, p.key) == (target.kind, target.key)} | {normalize(target.name)}
    return [e for e in ents if normalize(e.name) not in own] or ents


def origin_note(store: Store, info: PlanInfo, origin: Place, target: Place) -> str | None:
    """Why a route starts where it does when cogmap chose among several entrances:
    ``"the nearest of 3 entrances to #L2-12"``; None when the asker named the start."""
    if origin.match not in ("nearest", "first"):
        return None
    n = len(_start_places(store, info, target))
    if origin.match == "first":
        return f"the first of {n} entrances; no walking distance to {target.name} is stored"
    return f"the nearest of {n} entrances to {target.name}"


def resolve_question(store: Store, info: PlanInfo, q: Question) -> tuple[Place | None, Place]:
    """``(origin, target)`` places of a route question (origin None: the caller picks the
    entrance), or ``(None, target)`` for a "where" question; tries each reading of the
    question in turn and raises the first reading's error when none resolves. An origin
    that means several entrances ("from the entrance") is the one nearest to the target;
    a target that does ("to the exit") the one nearest to the origin."""
    first_error: UserError | None = None
    for target_text, origin_text in q.readings:
        try:
            try:
                target = resolve_place(store, info, target_text, "to")
            except AmbiguousPlace as e:
                if origin_text is None or not all(p.kind == "entrance" for p in e.places):
                    raise
                origin = resolve_place(store, info, origin_text, "from")
                return origin, resolve_place(store, info, target_text, "to", near=origin)
            origin = None
            if origin_text is not None:
                origin = resolve_place(store, info, origin_text, "from", near=target)
            return origin, target
        except UserError as e:
            first_error = first_error or e
    assert first_error is not None
    raise first_error
