"""What an answer to "how do I reach X?" is: the contract between inference, storage and the CLI.

The rule engine (``kbs/engine.py``) produces a :class:`RouteAnswer`; the knowledge base
stores and loads it; ``ask``/``route`` print it as text or, with ``--json``, as
:meth:`RouteAnswer.to_json` whose keys are a documented, stable schema (``docs/json.md``).
Standard library only: answering from the knowledge base must stay light.

Units: metres for lengths, degrees for angles (signed, positive right), pixels ``(col, row)``
for ``*_px``, map metres ``(x, y)`` for ``*_m`` (see ``cognitive_map/``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Step:
    """One instruction. ``direction`` is a word from the direction bands (``straight``,
    ``normal right``, ...) or ``start``/``arrive`` (``lift``/``stairs`` for a ride to
    another level); ``angle_deg`` the turn that starts the step (0 for start); ``distance_m``
    the walk after the turn; ``node`` where it starts; ``level`` the building level it is on
    (None for a plan that is no level); ``kind`` ``walk`` (the start), ``turn``, ``lift``,
    ``stairs``, ``continue`` (a junction passed straight on) or ``arrive``: the turnings an
    answer counts are exactly its ``turn`` steps. A step stored before kinds were kept has
    ``kind`` "" (:func:`step_kind` tells it from the direction). A step at a door passed
    through (from one space into another on the way: docs/angles.md, "A door passed
    through") has ``door``, the door's id: a turn there keeps its band's word and kind
    ``turn``; going through straight on is ``direction`` ``through``, kind ``continue``."""

    text: str
    direction: str
    angle_deg: float
    distance_m: float
    node: str | None = None
    level: str | None = None
    kind: str = ""
    door: str | None = None


def step_kind(step: Step) -> str:
    """The step's kind, from its direction when it has none stored."""
    if step.kind:
        return step.kind
    return {"start": "walk", "continue": "continue", "through": "continue", "arrive": "arrive",
            "lift": "lift", "stairs": "stairs"}.get(step.direction, "turn")


@dataclass(frozen=True)
class TargetDoor:
    """The door of the target on the last corridor: its side for someone walking toward
    the target and its 1-based ordinal among the doors on that side, in walking order."""

    side: str
    ordinal: int
    door: str | None = None
    of: int | None = None  # how many doors that side of the last corridor has up to the end


@dataclass(frozen=True)
class Candidate:
    """One of the k shortest routes considered, and why it won or lost."""

    nodes: tuple[str, ...]
    length_m: float
    turns: int
    eligible: bool
    chosen: bool
    reason: str


@dataclass(frozen=True)
class Firing:
    """One rule firing: which rule (file and line), on which facts, with what effect."""

    order: int
    rule: str
    source: str | None
    matched: tuple[str, ...]
    asserted: tuple[str, ...] = ()
    retracted: tuple[str, ...] = ()
    note: str = ""

    def format(self) -> str:
        """This firing in the style of CLIPS ``watch rules``: ``FIRE 3 rule [source]:
        matched`` then ``==>`` asserted and ``<==`` retracted facts. Lives here, not in
        kbs.trace, so printing stored firings never imports experta."""
        head = f"FIRE {self.order:>3} {self.rule}" + (f" [{self.source}]" if self.source else "")
        lines = [head + (": " + ", ".join(m.split("(", 1)[0] for m in self.matched)
                         if self.matched else "")]
        if self.note:
            lines.append(f"         {self.note}")
        lines += [f"     uses {m}" for m in self.matched[:12]]
        if len(self.matched) > 12:
            lines.append(f"     uses ... {len(self.matched) - 12} more facts")
        lines += [f"     ==> {a}" for a in self.asserted[:12]]
        if len(self.asserted) > 12:
            lines.append(f"     ==> ... {len(self.asserted) - 12} more facts")
        lines += [f"     <== {r}" for r in self.retracted]
        return "\n".join(lines)


@dataclass(frozen=True)
class RouteAnswer:
    """The optimal route from ``origin`` to ``target`` with its directions."""

    plan: str
    origin: str
    target: str
    nodes: tuple[str, ...]
    waypoints_px: tuple[tuple[float, float], ...]
    waypoints_m: tuple[tuple[float, float], ...]
    length_m: float
    turns: int
    steps: tuple[Step, ...]
    target_door: TargetDoor | None
    candidates: tuple[Candidate, ...]
    rules_hash: str
    firings: tuple[Firing, ...] = field(default=(), compare=False)
    #: the level of each waypoint of a route between levels of a building (empty otherwise)
    waypoint_levels: tuple[str | None, ...] = ()

    @property
    def centreline_length_m(self) -> float:
        """The length of the route along the centre line (the medial axis) it was found
        on: the chosen candidate's length. ``length_m`` is the walked path's, at most this."""
        return next((c.length_m for c in self.candidates if c.chosen), self.length_m)

    def text(self) -> str:
        """The answer in plain language, one step a line, then the totals."""
        lines = [f"{i}. {s.text}" for i, s in enumerate(self.steps, 1)]
        lines.append(f"Total {self.length_m:.1f} m, {self.turns} turning"
                     f"{'' if self.turns == 1 else 's'}.")
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """The stable JSON schema (``docs/json.md``); extend it, never rename its keys."""
        return {
            "schema": SCHEMA_VERSION,
            "plan": self.plan,
            "from": self.origin,
            "to": self.target,
            "nodes": list(self.nodes),
            "waypoints_px": [list(p) for p in self.waypoints_px],
            "waypoints_m": [list(p) for p in self.waypoints_m],
            "length_m": self.length_m,
            "centreline_length_m": self.centreline_length_m,
            "turns": self.turns,
            "steps": [dict(asdict(s), kind=step_kind(s)) for s in self.steps],
            "target_door": asdict(self.target_door) if self.target_door else None,
            "candidates": [dict(asdict(c), nodes=list(c.nodes)) for c in self.candidates],
            "rules_hash": self.rules_hash,
            "waypoint_levels": list(self.waypoint_levels),
            "levels": list(dict.fromkeys(s.level for s in self.steps if s.level)),
        }
