"""Import experta on any supported Python.

experta 1.9.4 pins ``frozendict==1.2``, whose ``class frozendict(collections.Mapping)`` fails
on Python >= 3.10 where the ABCs live only in ``collections.abc``. The uv lock overrides the
pin (frozendict >= 2.4); a plain ``pip install .`` cannot override pins, so before importing
experta we give ``collections`` back the few ABC names frozendict 1.2 looks up. Everything
that needs experta imports it from here.
"""

from __future__ import annotations

import collections
import collections.abc

for _name in ("Mapping", "MutableMapping", "Sequence", "Iterable", "Callable", "Hashable"):
    if not hasattr(collections, _name):
        setattr(collections, _name, getattr(collections.abc, _name))

import experta  # noqa: E402
from experta import (  # noqa: E402,F401
    AS, EXISTS, FORALL, MATCH, NOT, TEST, W, Fact, Field, KnowledgeEngine, L, Rule, P, DefFacts,
)
from experta.strategies import DepthStrategy  # noqa: E402,F401
from experta.matchers.rete.check import TypeCheck  # noqa: E402
from experta.matchers.rete.nodes import BusNode  # noqa: E402
from experta.matchers.rete.token import Token  # noqa: E402


class TypedBusNode(BusNode):
    """experta's root node, handing a fact only to the alpha branches that test for its
    type. experta's root passes every fact to every branch (one a fact type the rules
    match, some twenty), each of which copies the token and rejects it unless
    ``type(fact)`` is its type: the same tokens reach the same branches in the same order,
    with a dictionary look-up instead of the rejections."""

    def _route(self, fact_type) -> list:
        got = self._by_type.get(fact_type)
        if got is None:
            # a branch whose first test is not a type test takes every fact
            got = [c for c in self.children
                   if not isinstance(c.node.matcher, TypeCheck)
                   or c.node.matcher.fact_type is fact_type]
            self._by_type[fact_type] = got
        return got

    def add(self, fact):
        token = Token.valid(fact)
        for child in self._route(type(fact)):
            child.callback(token)

    def remove(self, fact):
        token = Token.invalid(fact)
        for child in self._route(type(fact)):
            child.callback(token)


def route_by_type(engine) -> None:
    """Make ``engine``'s Rete root a :class:`TypedBusNode` (after its network is built;
    an engine whose matcher has no plain BusNode root is left as it is)."""
    root = getattr(getattr(engine, "matcher", None), "root_node", None)
    if type(root) is BusNode and all(hasattr(c.node, "matcher") for c in root.children):
        root.__class__ = TypedBusNode
        root._by_type = {}

__all__ = ["experta", "AS", "EXISTS", "FORALL", "MATCH", "NOT", "TEST", "W", "Fact", "Field", "KnowledgeEngine",
           "L", "Rule", "P", "DefFacts", "DepthStrategy", "route_by_type"]
