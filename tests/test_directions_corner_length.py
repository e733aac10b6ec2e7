"""A corner is no longer than a few metres (directions.toml ``[decisions] merge_max_m``;
docs/angles.md rule 8, "A corner is a few strides long"): two groups of bends holding a
door passed through are joined again (the walker makes only one of the turns) only when
the joined group spans at most that far. A hand-made centre line (route positions, metres along it, bends): no generated
plan of the benchmark's layouts joins groups over more than 4 m whose answer changes, so
the test is on the case's shape, as willow BJ -> BN drew it (audit 4 item 13)."""

from __future__ import annotations

import numpy as np

from kbs.directions import plan_instructions
from kbs.rulebase import load_rules

RULES = load_rules()


def test_a_turn_is_not_moved_onto_a_door_beyond_the_corner():
    """In a 3 m wide hall the centre line turns +79 (two bends, 1 m apart: the walker turns
    right there, +35 walked), then weaves -60 +35 round the islands and bends +25 at a door
    passed through 6.5 m on. The weave began within the decision distance of the corner's
    last bend, so it is a group of its own (with the door) that the walked path does not
    make, and rule 8 joined the two again into one +79 placed at the door: "go through ...
    turn normal right through the door", told 6.5 m late (willow BJ -> BN: nine bends over
    14 m, +99 told at a door 10 m on). A corner is no longer than merge_max_m (4 m): the turn
    is told at its place and the door is passed straight on."""
    cum = [0.0, 10.0, 11.0, 13.5, 15.0, 16.5, 25.0]
    angles = np.array([40.0, 39.0, -60.0, 35.0, 25.0, 0.0])   # at positions 1..6
    decisions = {5: "door"}

    def walked(first, last, away, chord_m=None):
        # the walker turns right at the corner and walks on through the weave
        return 35.0 if first <= 2 else 0.0

    instr, _ = plan_instructions(
        [f"N{i}" for i in range(7)], cum, angles, 0, 6, decisions, [3.0] * 7,
        RULES.turning_threshold_deg, lambda a: RULES.band_for(a).merge, walked,
        lambda i: cum[i], doors=(5,), settle_m=RULES.decision("settle_m"),
        corner_max_m=RULES.decision("merge_max_m"))
    turns = [(x.index, x.kind) for x in instr]
    assert turns == [(1, "turn"), (5, "continue")], turns
