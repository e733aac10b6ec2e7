"""Finding what a question's words name: plans and places, forgivingly.

A place answers to its name, its aliases and its id (rows of ``place_names``, written by
:func:`kbs.store.to_rows.name_rows`). Names and aliases are matched by their normal form
(:func:`kbs.names.normalize`: case, accents, punctuation, ``room``/``#`` prefixes, leading
zeros), ids as written (:func:`id_norm`). :func:`find_places` tries exact matches, then
names that contain the words asked for, then spelling suggestions, and says which it found
(:attr:`Place.match`). Runs on a :class:`~kbs.store.database.Reader`; standard library only.
"""

from __future__ import annotations

import difflib

from kbs.errors import UserError
from kbs.names import normalize, tokens
from kbs.store.columns import id_norm
from kbs.store.database import Reader
from kbs.store.reads import positions
from kbs.store.values import Place, PlanInfo

#: How places of equal match rank: a room before an entrance, a corridor, a door, a node.
KIND_ORDER = {"room": 0, "entrance": 1, "corridor": 2, "door": 3, "node": 4}


def plan_named(plans: list[PlanInfo], name: str | None, where: str) -> PlanInfo:
    """The plan of ``plans`` called ``name`` (exactly, else by normal form), or the only
    plan when ``name`` is None. :class:`UserError` when there is none, several, or no
    such plan (with spelling suggestions); ``where`` names the knowledge base."""
    if not plans:
        raise UserError(f"the knowledge base {where} holds no plan yet; run "
                        "`cogmap build PLAN` first")
    if name is None:
        if len(plans) == 1:
            return plans[0]
        raise UserError(f"the knowledge base holds {len(plans)} plans "
                        f"({', '.join(p.name for p in plans)}); pass --plan NAME")
    for p in plans:
        if p.name == name:
            return p
    hits = [p for p in plans if normalize(p.name) == normalize(name)]
    if len(hits) == 1:
        return hits[0]
    close = difflib.get_close_matches(name, [p.name for p in plans], n=5, cutoff=0.5)
    hint = f"did you mean {' or '.join(close)}?" if close else \
        f"plans are: {', '.join(p.name for p in plans)}"
    raise UserError(f"no plan called {name!r} in the knowledge base; {hint}")


def places(q: Reader, pid: int, norm: str | None, match: str,
           id_text: str | None = None) -> list[Place]:
    """The places of plan ``pid`` whose name or alias has the normal form ``norm`` (None:
    every name), or whose id is ``id_text``, as :class:`Place` with ``match`` (``exact``
    turns into ``id`` for a row that matched by id). A ``partial`` or ``close`` search
    never matches ids."""
    sql, params = "SELECT * FROM place_names WHERE plan_id = :pid", {"pid": pid}
    if id_text is not None:
        sql += (" AND ((how != 'id' AND norm = :norm) OR (how = 'id' AND norm = :idn))")
        params.update(norm=norm, idn=id_text)
    else:
        if match in ("partial", "close"):  # ids are matched exactly or not at all
            sql += " AND how != 'id'"
        if norm is not None:
            sql += " AND norm = :norm"
            params["norm"] = norm
    rows = q.all(sql + " ORDER BY id", **params)
    pos = positions(q, pid, rows)
    return [Place(r.kind, r.key, r.display, r.node, *pos.get(r.node, (None, None)),
                  "id" if (match == "exact" and r.how == "id") else match, r.name)
            for r in rows]


def find_places(q: Reader, pid: int, text: str) -> list[Place]:
    """The places of plan ``pid`` that ``text`` may name, best first (see
    :meth:`kbs.store.Store.find_places`); empty: nothing like it."""
    norm = normalize(text)
    if not norm:
        return []
    hits = places(q, pid, norm, "exact", id_norm(text))
    if hits:
        return rank(hits)
    rows = q.all("SELECT norm, name FROM place_names WHERE plan_id = :pid AND "
                 "how != 'id'", pid=pid)
    names = sorted({r.norm for r in rows})
    want = tuple(norm.split(" "))
    part = [x for x in names if contains_words(tuple(x.split(" ")), want)]
    if part:
        return rank([p for x in part for p in places(q, pid, x, "partial")])
    # Spelling suggestions, against the normal form and the words as written
    # ("rom 3" is close to "room 3", not to "3").
    variants: dict[str, str] = {}
    for r in rows:
        variants.setdefault(r.norm, r.norm)
        variants.setdefault(" ".join(tokens(r.name)), r.norm)
    asked = " ".join(tokens(text))
    close = difflib.get_close_matches(asked, list(variants), n=6, cutoff=0.6) + \
        difflib.get_close_matches(norm, list(variants), n=6, cutoff=0.6)
    seen_norms = list(dict.fromkeys(variants[c] for c in close))
    return rank([p for x in seen_norms for p in places(q, pid, x, "close")])


def rank(found: list[Place]) -> list[Place]:
    """``found`` best first (exact, id, partial, close; then by :data:`KIND_ORDER`), each
    place once. Stable: suggestions keep their closeness order."""
    order = {"exact": 0, "id": 1, "partial": 2, "close": 3}
    seen: set[tuple[str, str]] = set()
    out: list[Place] = []
    for p in sorted(found, key=lambda p: (order.get(p.match, 9), KIND_ORDER.get(p.kind, 9))):
        if (p.kind, p.key) not in seen:
            seen.add((p.kind, p.key))
            out.append(p)
    return out


def contains_words(name: tuple[str, ...], want: tuple[str, ...]) -> bool:
    """``want`` occurs as a contiguous run of words of ``name``; a trailing number of
    ``want`` must be the trailing word of ``name`` ("2" is not part of "l 2 12")."""
    n, k = len(name), len(want)
    if k == 0 or k >= n:
        return False
    ends = [n - k] if want[-1].isdigit() else range(n - k + 1)
    return any(name[i:i + k] == want for i in ends)
