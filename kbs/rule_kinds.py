"""Rules an expert adds (``rules/expert.toml``): a closed set of kinds, with conditions over
documented fields of the plan's edges and doors, compiled into experta rules at load time
(``kbs/engine.py``) and never executed as code. ``docs/rules.md`` ("Rules an expert adds")
has one worked example per kind.

Kinds (``kind``):

* ``forbid``   the matching edges (or the doorways through the matching doors) are closed
* ``penalise`` their cost is ``factor`` (>= 1) times their length plus ``penalty_m`` metres
* ``prefer``   their cost is ``factor`` (0 < factor < 1) times their length: routes through
               them look shorter (the walked length is unchanged)
* ``say``      the step that walks such an edge or passes such a door gets the sentence
               ``text`` ("mind the ramp")
* ``rename``   a band's words (``band``, ``right``, ``left``) or the word for a place kind in
               the landmark texts (``place_kind``, ``word``)

Conditions (``when``): a table ``field = test`` over the fields of :data:`FIELDS`, all of
which must hold. A test is a value (equality; for a set field: the set holds it), or a table
with one of the operators of :data:`OPERATORS`: ``{ has = "ramp" }`` (a set field holds it),
``{ in = ["C1", "C2"] }`` (the value is one of them), ``{ min = 0.8, max = 1.2 }`` (a number
in the range, ends included). Units: metres.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

KINDS = ("forbid", "penalise", "prefer", "say", "rename")
COST_KINDS = ("forbid", "penalise", "prefer")
TARGETS = ("edge", "door")

# field -> (type, what it is); "set" fields are tested with `has` or equality (membership)
FIELDS: dict[str, dict[str, tuple[str, str]]] = {
    "edge": {
        "id": ("str", "the edge id"),
        "kind": ("str", "corridor, doorway, room, lift or stairs"),
        "corridor": ("str", "the id of the corridor it runs along (C1), if any"),
        "tags": ("set", "its tags (stairs, one-way, ramp, ... from annotations or RMF lanes)"),
        "length_m": ("num", "its length in metres"),
        "min_clearance_m": ("num", "its narrowest wall distance in metres"),
        "space": ("set", "the names of the spaces it lies in: its corridor's and those of "
                         "its two ends (north corridor, 101)"),
    },
    "door": {
        "id": ("str", "the door id"),
        "name": ("str", "the door's name (D12), if any"),
        "width_m": ("num", "its clear width in metres"),
        "tags": ("set", "its tags (staff-only, hinged, ... from annotations or RMF doors)"),
        "side": ("str", "left or right, walking its corridor edge from u to v"),
        "space": ("set", "the names of the two spaces it joins"),
    },
}
OPERATORS = {"has": "a set field holds the value", "in": "the value is one of a list",
             "min": "a number at least this", "max": "a number at most this"}

# the keys each kind takes (besides name, kind, on, when)
KIND_KEYS = {
    "forbid": ("profiles", "except_profiles"),
    "penalise": ("factor", "penalty_m", "profiles", "except_profiles"),
    "prefer": ("factor", "profiles", "except_profiles"),
    "say": ("text",),
    "rename": ("band", "right", "left", "place_kind", "word"),
}
COMMON_KEYS = ("name", "kind", "on", "when")


@dataclass(frozen=True)
class ExpertRule:
    """One rule of ``expert.toml``, checked (:func:`check`) and parsed."""

    name: str
    kind: str
    source: str                       # file:line
    index: int = 0                    # its place in expert.toml (rule[index])
    on: str = ""
    when: tuple[tuple[str, str, Any], ...] = ()   # (field, operator, value); "=" equality
    factor: float = 1.0
    penalty_m: float = 0.0
    text: str = ""
    band: str = ""
    right: str = ""
    left: str = ""
    place_kind: str = ""
    word: str = ""
    profiles: tuple[str, ...] = ()
    except_profiles: tuple[str, ...] = ()

    def for_profile(self, profile: str) -> bool:
        return (not self.profiles or profile in self.profiles) \
            and profile not in self.except_profiles


def _conditions(when: dict) -> tuple[tuple[str, str, Any], ...]:
    out = []
    for f, test in sorted(when.items()):
        if isinstance(test, dict):
            for op, v in sorted(test.items()):
                out.append((f, op, tuple(v) if isinstance(v, list) else v))
        else:
            out.append((f, "=", test))
    return tuple(out)


def parse(data: dict, source) -> tuple[ExpertRule, ...]:
    """The rules of a checked ``expert.toml`` (``source(i)`` -> file:line of rule ``i``)."""
    out = []
    for i, r in enumerate(data.get("rule", [])):
        kw = {k: r[k] for k in ("factor", "penalty_m", "text", "band", "right", "left",
                                "place_kind", "word") if k in r}
        for k in ("profiles", "except_profiles"):
            if k in r:
                kw[k] = tuple(r[k])
        out.append(ExpertRule(name=r["name"], kind=r["kind"], source=source(i), index=i,
                              on=r.get("on", ""), when=_conditions(r.get("when", {})), **kw))
    return tuple(out)


def holds(fields: dict[str, Any], when) -> bool:
    """Do all conditions ``when`` hold for an object with these field values?"""
    for f, op, v in when:
        have = fields.get(f)
        if op == "=":
            ok = v in have if isinstance(have, (frozenset, set, tuple)) else have == v
        elif op == "has":
            ok = isinstance(have, (frozenset, set, tuple)) and v in have
        elif op == "in":
            ok = have in v if not isinstance(have, (frozenset, set, tuple)) \
                else bool(set(have) & set(v))
        elif op == "min":
            ok = isinstance(have, (int, float)) and have >= v
        elif op == "max":
            ok = isinstance(have, (int, float)) and have <= v
        else:       # check() refuses any other operator
            ok = False
        if not ok:
            return False
    return True


def _space_name(model, sid) -> str | None:
    sp = model.spaces.get(sid) if sid is not None else None
    return sp.name if sp is not None else None


def edge_fields(model, eid: str) -> dict[str, Any]:
    """The :data:`FIELDS` ``edge`` values of edge ``eid`` of ``model``."""
    e = model.edges[eid]
    spaces = {_space_name(model, model.nodes[n].space) for n in (e.u, e.v)}
    spaces = (spaces | {_space_name(model, e.corridor)}) - {None}
    return {"id": e.id, "kind": e.kind, "corridor": e.corridor, "tags": e.tags,
            "length_m": e.length_m, "min_clearance_m": e.min_clearance_m,
            "space": frozenset(spaces)}


def door_fields(model, door) -> dict[str, Any]:
    """The :data:`FIELDS` ``door`` values of ``door``."""
    spaces = {_space_name(model, s) for s in door.spaces} - {None}
    return {"id": door.id, "name": door.name, "width_m": door.width_m, "tags": door.tags,
            "side": door.side, "space": frozenset(spaces)}


def matching_edges(graph, model, rule: ExpertRule) -> list[int]:
    """Indices of the graph edges a cost or say rule acts on: the edges whose fields meet
    ``when`` (``on = "edge"``), or the doorway edges through the doors that do (``"door"``);
    memoised per graph."""
    key = ("expert", rule.on, rule.when)
    got = graph.memo.get(key)
    if got is None:
        if rule.on == "edge":
            got = [j for j, eid in enumerate(graph.edge_ids)
                   if holds(edge_fields(model, eid), rule.when)]
        else:
            from kbs.routing import doorway_edges

            got = doorway_edges(graph, model, (d for d in model.doors.values()
                                               if holds(door_fields(model, d), rule.when)))
        graph.memo[key] = got
    return got


def matching_doors(model, rule: ExpertRule) -> set[str]:
    """Node ids of the doors whose fields meet ``when`` (a ``say`` rule on doors)."""
    return {d.node for d in model.doors.values()
            if d.node is not None and holds(door_fields(model, d), rule.when)}


# --------------------------------------------------------------------------- checking

def _close(word, known) -> str:
    near = difflib.get_close_matches(str(word), list(known), n=1)
    return f"did you mean {near[0]!r}? " if near else ""


def check(c, data: dict, bands: set[str], profiles: set[str] | None) -> None:
    """Every problem of ``expert.toml`` into checker ``c`` (kbs.rulebase._Checker): unknown
    keys, kinds, targets, fields and operators, each with file:line and what to write."""
    for key in data:
        if key != "rule":
            c.add(key, f"unknown table {key!r}; expert rules are [[rule]] tables")
    rules = data.get("rule", [])
    if not isinstance(rules, list):
        c.add("rule", "expert rules are [[rule]] tables (double brackets)")
        return
    names = set()
    for i, r in enumerate(rules):
        path = f"rule[{i}]"
        if not isinstance(r, dict):
            c.add(path, "each rule is a [[rule]] table")
            continue
        kind = r.get("kind")
        if not isinstance(r.get("name"), str) or not r.get("name"):
            c.add(path, "a rule needs name = \"...\" (shown in traces)")
        elif r["name"] in names:
            c.add(f"{path}.name", f"two rules are called {r['name']!r}; give each its own name")
        else:
            names.add(r["name"])
        if kind not in KINDS:
            c.add(f"{path}.kind" if "kind" in r else path,
                  f"unknown kind {kind!r}; {_close(kind, KINDS)}write kind = one of "
                  + ", ".join(KINDS) if kind is not None
                  else "a rule needs kind = one of " + ", ".join(KINDS))
            continue
        allowed = set(COMMON_KEYS) | set(KIND_KEYS[kind])
        for k in r:
            if k not in allowed:
                c.add(f"{path}.{k}", f"unknown key {k!r} for a {kind} rule; "
                      f"{_close(k, allowed)}keys: " + ", ".join(sorted(allowed)))
        if kind == "rename":
            _check_rename(c, path, r, bands)
            continue
        on = r.get("on")
        if on not in TARGETS:
            c.add(f"{path}.on" if "on" in r else path,
                  f"on = {on!r} is not a target; write on = \"edge\" or on = \"door\""
                  if on is not None else "a rule needs on = \"edge\" or on = \"door\"")
        when = r.get("when")
        if not isinstance(when, dict) or not when:
            c.add(f"{path}.when" if "when" in r else path,
                  "a rule needs when = { field = value, ... } to say which "
                  f"{on if on in TARGETS else 'edge'}s it acts on")
        elif on in TARGETS:
            _check_when(c, f"{path}.when", when, on)
        if kind == "penalise":
            f, m = r.get("factor", 1.0), r.get("penalty_m", 0.0)
            if "factor" not in r and "penalty_m" not in r:
                c.add(path, "a penalise rule needs factor = (>= 1) and/or penalty_m = (metres)")
            elif not _num(f) or f < 1 or not _num(m) or m < 0:
                c.add(f"{path}.factor" if "factor" in r else f"{path}.penalty_m",
                      "penalise: factor >= 1 and penalty_m >= 0 metres (prefer is for "
                      "factors below 1)")
        if kind == "prefer":
            f = r.get("factor")
            if not _num(f) or not 0 < f < 1:
                c.add(f"{path}.factor" if "factor" in r else path,
                      "a prefer rule needs 0 < factor < 1 (0.8: such edges count 20 % "
                      "shorter); for factors >= 1 write kind = \"penalise\"")
        if kind == "say":
            t = r.get("text")
            if not isinstance(t, str) or not t.strip():
                c.add(f"{path}.text" if "text" in r else path,
                      "a say rule needs text = \"...\" (the sentence added to the step)")
            elif any(ch in t for ch in "{}") or any(ord(ch) < 32 for ch in t):
                c.add(f"{path}.text", "text is said as written: no {placeholders} or "
                      "control characters")
        for key in ("profiles", "except_profiles"):
            v = r.get(key, [])
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                c.add(f"{path}.{key}", f"{key} is a list of profile names")
            elif profiles is not None:
                for name in v:
                    if name not in profiles:
                        c.add(f"{path}.{key}", f"unknown profile {name!r}; {_close(name, profiles)}"
                              "profiles.toml defines " + ", ".join(sorted(profiles)))


def _num(v) -> bool:
    import math
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_when(c, path: str, when: dict, on: str) -> None:
    known = FIELDS[on]
    for f, test in when.items():
        if f not in known:
            c.add(path, f"unknown {on} field {f!r}; {_close(f, known)}{on} fields: "
                  + ", ".join(known))
            continue
        ftype = known[f][0]
        if isinstance(test, dict):
            if not test:
                c.add(path, f"`{f}` = {{}} tests nothing; write a value or an operator")
            for op, v in test.items():
                if op not in OPERATORS:
                    c.add(path, f"unknown operator {op!r} in `{f}`; {_close(op, OPERATORS)}"
                          "operators: " + ", ".join(f"{k} ({w})" for k, w in OPERATORS.items()))
                elif op in ("min", "max") and (ftype != "num" or not _num(v)):
                    c.add(path, f"`{f}.{op}` needs a number field and a number; {f} is "
                          + {"num": "a number", "set": "a set", "str": "a word"}[ftype])
                elif op == "has" and (ftype != "set" or not isinstance(v, str)):
                    c.add(path, f"`{f}.has` needs a set field (tags, space) and a word")
                elif op == "in" and (not isinstance(v, list) or not v
                                     or not all(isinstance(x, (str, int, float)) for x in v)):
                    c.add(path, f"`{f}.in` needs a list of values, e.g. in = [\"C1\", \"C2\"]")
        elif not isinstance(test, (str, int, float, bool)) or \
                (ftype == "num" and not _num(test)):
            c.add(path, f"`{f}` must be a single value to compare (or an operator table)")


def _check_rename(c, path: str, r: dict, bands: set[str]) -> None:
    if "band" in r:
        if r["band"] not in bands:
            c.add(f"{path}.band", f"unknown band {r['band']!r}; {_close(r['band'], bands)}"
                  "directions.toml defines " + ", ".join(sorted(bands)))
        if not any(isinstance(r.get(k), str) and r[k].strip() for k in ("right", "left")):
            c.add(path, "a band rename needs right = \"...\" and/or left = \"...\"")
        if "place_kind" in r or "word" in r:
            c.add(path, "rename either a band (band, right, left) or a place kind "
                        "(place_kind, word), not both in one rule")
    elif "place_kind" in r:
        if not isinstance(r.get("word"), str) or not r["word"].strip():
            c.add(path, "a place-kind rename needs word = \"...\"")
    else:
        c.add(path, "a rename rule needs band = \"<band>\" (with right/left) or "
                    "place_kind = \"<kind>\" (with word)")
