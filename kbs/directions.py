"""Turn words into steps: merge straight stretches into "go N m", word the turns and the
arrival with the rule file's texts.

Pure functions; the engine's rules decide the word of every turn (``classify_turn``) and
call :func:`compose_steps` on the result. Distances in metres, rounded to whole metres in
the text; angles in degrees, positive right.
"""

from __future__ import annotations

from dataclasses import dataclass

from kbs.answer import Step
from kbs.rulebase import RuleBase, fill


@dataclass(frozen=True)
class Direction:
    """The word a band gave the turn at route position ``index`` (node ``node``)."""

    index: int
    node: str
    word: str
    angle_deg: float
    merge: bool


def ordinal(n: int) -> str:
    """1 -> "1st", 2 -> "2nd", 3 -> "3rd", 11 -> "11th", 22 -> "22nd"."""
    if 10 <= n % 100 <= 20:
        suffix = "th"
    else:
        suffix = {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def metres(d: float) -> str:
    """A walking distance as the text says it: whole metres, at least 1 when not zero."""
    if d <= 0:
        return "0"
    return str(max(1, int(round(d))))


def _sentence(text: str) -> str:
    text = text.strip()
    return text[:1].upper() + text[1:] if text else text


def compose_steps(nodes: list[str], cum_m: list[float], end: int, directions: list[Direction],
                  rules: RuleBase, origin_name: str) -> list[Step]:
    """Steps from ``nodes[0]`` to ``nodes[end]``: a start step, then one step per turn whose
    band does not merge; a merged (straight) node adds its distance to the step before.

    ``cum_m[i]`` is the walking distance from ``nodes[0]`` to ``nodes[i]``; ``directions``
    the words at interior positions ``1..end-1`` (any order).
    """
    if end <= 0:
        return []           # already there: the arrival is the only step
    breaks = [d for d in sorted(directions, key=lambda d: d.index)
              if not d.merge and 0 < d.index < end]
    starts = [0] + [d.index for d in breaks]
    stops = starts[1:] + [end]
    steps = [Step(text=_sentence(fill(rules.text("start"), origin=origin_name,
                                      distance=metres(cum_m[stops[0]] - cum_m[0]))),
                  direction="start", angle_deg=0.0,
                  distance_m=round(cum_m[stops[0]] - cum_m[0], 3), node=nodes[0])]
    for d, a, b in zip(breaks, starts[1:], stops[1:]):
        dist = cum_m[b] - cum_m[a]
        steps.append(Step(text=_sentence(fill(rules.text("turn"), word=d.word,
                                              distance=metres(dist),
                                              angle=f"{abs(d.angle_deg):.0f}", node=d.node)),
                          direction=d.word, angle_deg=round(d.angle_deg, 2),
                          distance_m=round(dist, 3), node=d.node))
    return steps


def arrival_step(rules: RuleBase, target: str, target_name: str, side: str | None = None,
                 ordinal_n: int | None = None, door: str | None = None,
                 of: int | None = None) -> Step:
    """The last step: "the target is the 3rd door on your left", or the arrival without a
    door (the rule file's ``arrival`` / ``arrival_without_door``)."""
    d = rules.doors
    if side is not None and ordinal_n is not None:
        text = fill(d["arrival"], ordinal=ordinal(ordinal_n), side=side, door=door or "",
                    target=target_name, of="" if of is None else str(of))
    else:
        text = fill(d["arrival_without_door"], target=target_name)
    return Step(text=_sentence(text), direction="arrive", angle_deg=0.0, distance_m=0.0,
                node=target)
