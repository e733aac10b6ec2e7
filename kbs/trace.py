"""The fact trace: every rule firing with the facts it matched, asserted and retracted.

experta has no CLIPS-style ``watch`` or logical support, so :class:`TracingEngine` (a
``KnowledgeEngine`` subclass) runs the agenda itself and records each firing as a
:class:`kbs.answer.Firing`: the order, the rule, where its parameters are written in the rule
files (``rules/directions.toml:23``), the facts it matched, the facts it asserted or
retracted and a note in plain words. :func:`watch_printer` prints firings as they happen,
like CLIPS ``(watch rules)``. Facts are named ``f-<id> Type(field=value, ...)``; long values
are shortened so a line stays readable.
"""

from __future__ import annotations

import sys
from typing import Callable, Mapping

from kbs._experta import DepthStrategy, Fact, KnowledgeEngine, route_by_type
from kbs.answer import Firing


class Ref:
    """A large value a fact carries by reference (edge cost arrays, a candidate's walk, a
    walked path): written once by the rule that asserts the fact and never changed after
    (arrays are made read-only), hashed and compared by identity, shown in the trace by its
    ``label`` as ``<label>``. ``value`` is the object."""

    __slots__ = ("value", "label")

    def __init__(self, value, label: str):
        self.value = value
        self.label = label

    def __repr__(self) -> str:
        return f"<{self.label}>"

    __str__ = __repr__


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"
    if isinstance(v, (tuple, list)) or type(v).__name__ == "frozenlist":
        items = list(v)
        if len(items) > 6:
            return "(" + ", ".join(_short(x) for x in items[:3]) + f", ... {items[-1]}; " \
                   f"{len(items)} items)"
        return "(" + ", ".join(_short(x) for x in items) + ")"
    if isinstance(v, str):
        return v if len(v) <= 60 else v[:57] + "..."
    return str(v)


def describe(fact: Fact) -> str:
    """``f-3 Candidate(rank=2, length_m=41.2, ...)``: a fact as the trace shows it."""
    fid = getattr(fact, "__factid__", None)
    body = ", ".join(f"{k}={_short(v)}" for k, v in fact.as_dict().items()
                     if not str(k).startswith("_"))
    name = type(fact).__name__
    return f"f-{fid} {name}({body})" if fid is not None else f"{name}({body})"


def _rule_name(rule) -> str:
    name = getattr(rule, "_wrapped", None)
    return getattr(name, "__name__", None) or getattr(rule, "__name__", "rule")


class _SalienceStrategy(DepthStrategy):
    """experta's depth strategy (salience, then the newest facts first) with the saliences
    of ``override`` (rule name -> salience) instead of those written on the rules."""

    def __init__(self, override: Mapping[str, int]):
        super().__init__()
        self.override = dict(override)

    def get_key(self, activation):
        sal = self.override.get(_rule_name(activation.rule), activation.rule.salience)
        return (sal, sorted((f["__factid__"] for f in activation.facts), reverse=True))


class TracingEngine(KnowledgeEngine):
    """A KnowledgeEngine that records each firing. A rule method may call
    :meth:`explain` to give its firing a source (rule file and line) and a note, and
    :meth:`gather` to read a set of facts its patterns proved complete. ``saliences``
    (rule name -> salience) replaces the saliences written on the rules."""

    def __init__(self, watch: Callable[[Firing], None] | None = None,
                 saliences: Mapping[str, int] | None = None):
        super().__init__()
        route_by_type(self)     # the same matching, without rejecting each fact ~20 times
        if saliences is not None:
            self.strategy = _SalienceStrategy(saliences)
        self.watch = watch
        self.firings: list[Firing] = []
        self.asserted_count = 0
        self._cur: dict | None = None
        self._desc: dict[int, str] = {}

    def reset(self, **kwargs):
        self.firings = []
        self.asserted_count = 0
        self._cur = None
        self._desc = {}
        super().reset(**kwargs)

    def _describe(self, fact) -> str:
        # facts never change: each is described once per request
        fid = getattr(fact, "__factid__", None)
        d = self._desc.get(fid) if fid is not None else None
        if d is None:
            d = describe(fact)
            if fid is not None:
                self._desc[fid] = d
        return d

    # -- recording
    def explain(self, source: str | None = None, note: str = "") -> None:
        if self._cur is not None:
            if source:
                self._cur["source"] = source
            if note:
                self._cur["note"] = note

    def gather(self, cls, **fields) -> list:
        """The facts of type ``cls`` whose ``fields`` equal the given values, in fact-id
        order; recorded as matched by the current firing (a fact-set query, like CLIPS'
        ``find-all-facts``: call it only once a pattern says the set is complete)."""
        out = [f for f in self.facts.values() if isinstance(f, cls)
               and all(f.get(k) == v for k, v in fields.items())]
        if self._cur is not None:
            self._cur["read"].extend(out)
        return out

    def declare(self, *facts):
        # one call for all: experta updates the agenda once per call when not running
        last = super().declare(*facts)
        self.asserted_count += len(facts)
        if self._cur is not None:
            self._cur["asserted"].extend(self._describe(f) for f in facts)
        return last

    def retract(self, idx_or_declared_fact):
        fact = idx_or_declared_fact
        if not isinstance(fact, Fact):
            fact = self.facts.get(fact)
        if self._cur is not None and fact is not None:
            self._cur["retracted"].append(describe(fact))
        return super().retract(idx_or_declared_fact)

    def run(self, steps=float("inf")):
        """experta's ``run`` loop, with each firing recorded (and passed to ``watch``)."""
        self.running = True
        while steps > 0 and self.running:
            added, removed = self.get_activations()
            self.strategy.update_agenda(self.agenda, added, removed)
            activation = self.agenda.get_next()
            if activation is None:
                break
            steps -= 1
            rule = activation.rule
            name = _rule_name(rule)
            facts = [f for f in activation.facts if type(f).__name__ != "InitialFact"]
            self._cur = {"source": None, "note": "", "asserted": [], "retracted": [],
                         "read": []}
            try:
                rule(self, **{k: v for k, v in activation.context.items()
                              if not k.startswith("__")})
            finally:
                cur, self._cur = self._cur, None
                seen = {id(f) for f in facts}
                facts += [f for f in cur["read"] if id(f) not in seen and not seen.add(id(f))]
                facts.sort(key=lambda f: getattr(f, "__factid__", -1))
                matched = tuple(self._describe(f) for f in facts)
                firing = Firing(order=len(self.firings) + 1, rule=name, source=cur["source"],
                                matched=matched, asserted=tuple(cur["asserted"]),
                                retracted=tuple(cur["retracted"]), note=cur["note"])
                self.firings.append(firing)
                if self.watch is not None:
                    self.watch(firing)
        self.running = False


def format_firing(f: Firing) -> str:
    """One firing in the style of CLIPS ``watch rules`` (see :meth:`Firing.format`)."""
    return f.format()


def watch_printer(stream=None) -> Callable[[Firing], None]:
    """A ``watch`` callback printing each firing as it happens (for ``--trace``)."""
    out = stream or sys.stderr

    def _print(f: Firing) -> None:
        print(format_firing(f), file=out, flush=True)

    return _print
