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
from typing import Callable

from kbs._experta import Fact, KnowledgeEngine
from kbs.answer import Firing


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


class TracingEngine(KnowledgeEngine):
    """A KnowledgeEngine that records each firing. A rule method may call
    :meth:`explain` to give its firing a source (rule file and line) and a note."""

    def __init__(self, watch: Callable[[Firing], None] | None = None):
        super().__init__()
        self.watch = watch
        self.firings: list[Firing] = []
        self.asserted_count = 0
        self._cur: dict | None = None

    def reset(self, **kwargs):
        self.firings = []
        self.asserted_count = 0
        self._cur = None
        super().reset(**kwargs)

    # -- recording
    def explain(self, source: str | None = None, note: str = "") -> None:
        if self._cur is not None:
            if source:
                self._cur["source"] = source
            if note:
                self._cur["note"] = note

    def declare(self, *facts):
        # one call for all: experta updates the agenda once per call when not running
        last = super().declare(*facts)
        self.asserted_count += len(facts)
        if self._cur is not None:
            self._cur["asserted"].extend(describe(f) for f in facts)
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
            name = getattr(rule, "_wrapped", None)
            name = getattr(name, "__name__", None) or getattr(rule, "__name__", "rule")
            facts = sorted((f for f in activation.facts if type(f).__name__ != "InitialFact"),
                           key=lambda f: getattr(f, "__factid__", -1))
            matched = tuple(describe(f) for f in facts)
            self._cur = {"source": None, "note": "", "asserted": [], "retracted": []}
            try:
                rule(self, **{k: v for k, v in activation.context.items()
                              if not k.startswith("__")})
            finally:
                cur, self._cur = self._cur, None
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
