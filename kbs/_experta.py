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

__all__ = ["experta", "AS", "EXISTS", "FORALL", "MATCH", "NOT", "TEST", "W", "Fact", "Field", "KnowledgeEngine",
           "L", "Rule", "P", "DefFacts", "DepthStrategy"]
