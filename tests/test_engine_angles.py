"""Turn angle -> direction word through the engine, in the style of OSRM's turn tests: one
row per angle, every 5 degrees from -175 to 180 (positive = right), with the default bands
and with edited ones."""

from __future__ import annotations

import shutil

import pytest

from helpers_graph import angle_model
from kbs.engine import infer_route
from kbs.rulebase import default_rules_dir, load_rules

# default rules/directions.toml: straight |a| < 15, light [15, 30), normal [30, 135),
# hard [135, 180]
DEFAULT_TABLE = [
    (-175, 'hard left'    ), (-170, 'hard left'    ), (-165, 'hard left'    ), (-160, 'hard left'    ),
    (-155, 'hard left'    ), (-150, 'hard left'    ), (-145, 'hard left'    ), (-140, 'hard left'    ),
    (-135, 'hard left'    ), (-130, 'normal left'  ), (-125, 'normal left'  ), (-120, 'normal left'  ),
    (-115, 'normal left'  ), (-110, 'normal left'  ), (-105, 'normal left'  ), (-100, 'normal left'  ),
    ( -95, 'normal left'  ), ( -90, 'normal left'  ), ( -85, 'normal left'  ), ( -80, 'normal left'  ),
    ( -75, 'normal left'  ), ( -70, 'normal left'  ), ( -65, 'normal left'  ), ( -60, 'normal left'  ),
    ( -55, 'normal left'  ), ( -50, 'normal left'  ), ( -45, 'normal left'  ), ( -40, 'normal left'  ),
    ( -35, 'normal left'  ), ( -30, 'normal left'  ), ( -25, 'light left'   ), ( -20, 'light left'   ),
    ( -15, 'light left'   ), ( -10, 'straight'     ), (  -5, 'straight'     ), (   0, 'straight'     ),
    (   5, 'straight'     ), (  10, 'straight'     ), (  15, 'light right'  ), (  20, 'light right'  ),
    (  25, 'light right'  ), (  30, 'normal right' ), (  35, 'normal right' ), (  40, 'normal right' ),
    (  45, 'normal right' ), (  50, 'normal right' ), (  55, 'normal right' ), (  60, 'normal right' ),
    (  65, 'normal right' ), (  70, 'normal right' ), (  75, 'normal right' ), (  80, 'normal right' ),
    (  85, 'normal right' ), (  90, 'normal right' ), (  95, 'normal right' ), ( 100, 'normal right' ),
    ( 105, 'normal right' ), ( 110, 'normal right' ), ( 115, 'normal right' ), ( 120, 'normal right' ),
    ( 125, 'normal right' ), ( 130, 'normal right' ), ( 135, 'hard right'   ), ( 140, 'hard right'   ),
    ( 145, 'hard right'   ), ( 150, 'hard right'   ), ( 155, 'hard right'   ), ( 160, 'hard right'   ),
    ( 165, 'hard right'   ), ( 170, 'hard right'   ), ( 175, 'hard right'   ), ( 180, 'hard right'   ),
    # band edges: closed at the lower end, open at the upper
    (14.99, 'straight'), (-14.99, 'straight'), (-15, 'light left'), (29.99, 'light right'),
    (134.99, 'normal right'), (-135, 'hard left'), (179.99, 'hard right'), (1, 'straight'),
]

# edited bands, OSRM's vocabulary: straight < 20, slight [20, 40), plain [40, 120),
# sharp [120, 170), U-turn [170, 180] (one word for both sides)
EDITED_BANDS = '''
[[band]]
name = "straight"
min_deg = 0
max_deg = 20
word = "straight"
merge = true

[[band]]
name = "slight"
min_deg = 20
max_deg = 40
right = "slight right"
left = "slight left"

[[band]]
name = "turn"
min_deg = 40
max_deg = 120
right = "right"
left = "left"

[[band]]
name = "sharp"
min_deg = 120
max_deg = 170
right = "sharp right"
left = "sharp left"

[[band]]
name = "u-turn"
min_deg = 170
max_deg = 180
word = "make a U-turn"

[text]
start = "from {origin} go {distance} m"
turn = "{word}, then {distance} m"
'''

EDITED_TABLE = [
    (-175, 'make a U-turn'), (-170, 'make a U-turn'), (-165, 'sharp left'   ), (-160, 'sharp left'   ),
    (-155, 'sharp left'   ), (-150, 'sharp left'   ), (-145, 'sharp left'   ), (-140, 'sharp left'   ),
    (-135, 'sharp left'   ), (-130, 'sharp left'   ), (-125, 'sharp left'   ), (-120, 'sharp left'   ),
    (-115, 'left'         ), (-110, 'left'         ), (-105, 'left'         ), (-100, 'left'         ),
    ( -95, 'left'         ), ( -90, 'left'         ), ( -85, 'left'         ), ( -80, 'left'         ),
    ( -75, 'left'         ), ( -70, 'left'         ), ( -65, 'left'         ), ( -60, 'left'         ),
    ( -55, 'left'         ), ( -50, 'left'         ), ( -45, 'left'         ), ( -40, 'left'         ),
    ( -35, 'slight left'  ), ( -30, 'slight left'  ), ( -25, 'slight left'  ), ( -20, 'slight left'  ),
    ( -15, 'straight'     ), ( -10, 'straight'     ), (  -5, 'straight'     ), (   0, 'straight'     ),
    (   5, 'straight'     ), (  10, 'straight'     ), (  15, 'straight'     ), (  20, 'slight right' ),
    (  25, 'slight right' ), (  30, 'slight right' ), (  35, 'slight right' ), (  40, 'right'        ),
    (  45, 'right'        ), (  50, 'right'        ), (  55, 'right'        ), (  60, 'right'        ),
    (  65, 'right'        ), (  70, 'right'        ), (  75, 'right'        ), (  80, 'right'        ),
    (  85, 'right'        ), (  90, 'right'        ), (  95, 'right'        ), ( 100, 'right'        ),
    ( 105, 'right'        ), ( 110, 'right'        ), ( 115, 'right'        ), ( 120, 'sharp right'  ),
    ( 125, 'sharp right'  ), ( 130, 'sharp right'  ), ( 135, 'sharp right'  ), ( 140, 'sharp right'  ),
    ( 145, 'sharp right'  ), ( 150, 'sharp right'  ), ( 155, 'sharp right'  ), ( 160, 'sharp right'  ),
    ( 165, 'sharp right'  ), ( 170, 'make a U-turn'), ( 175, 'make a U-turn'), ( 180, 'make a U-turn'),
]


def word_through_engine(angle, rules):
    """The direction the engine gives the turn at B of A -> B -> C (10 m legs): the turn
    step's word, or "straight" when the bend gives no step (and the trace drops it)."""
    ans = infer_route(angle_model(angle), "A", "C", rules)
    turn_steps = [s for s in ans.steps if s.direction not in ("start", "arrive")]
    fired = [a for f in ans.firings if f.rule == "classify_turn" for a in f.asserted]
    if turn_steps:
        (step,) = turn_steps
        assert step.node == "B" and step.distance_m == pytest.approx(10.0)
        assert abs(step.angle_deg - angle) < 0.01
        return step.direction
    # merged: one "go 20 m" step; a non-zero angle still went through a band
    assert [s.direction for s in ans.steps] == ["start", "arrive"]
    assert ans.steps[0].distance_m == pytest.approx(20.0)
    dropped = [a for f in ans.firings if f.rule == "route_turns" for a in f.asserted
               if "DroppedBends(" in a]
    assert fired == []              # a bend that gives no step is not worded
    if angle == 0:
        assert dropped == []        # exactly straight on: not a bend at all
    else:                           # the trace says it was dropped, with its angle
        (desc,) = dropped
        assert f"B {angle:+.0f}" in desc
    return "straight"


@pytest.fixture(scope="module")
def default_rules():
    return load_rules()


@pytest.fixture(scope="module")
def edited_rules(tmp_path_factory):
    d = tmp_path_factory.mktemp("rules")
    shutil.copytree(default_rules_dir(), d, dirs_exist_ok=True)
    (d / "directions.toml").write_text(EDITED_BANDS)
    return load_rules(d)


@pytest.mark.parametrize("angle,word", DEFAULT_TABLE)
def test_default_bands(default_rules, angle, word):
    assert word_through_engine(angle, default_rules) == word


@pytest.mark.parametrize("angle,word", EDITED_TABLE)
def test_edited_bands(edited_rules, angle, word):
    assert word_through_engine(angle, edited_rules) == word


def test_edited_texts_word_the_steps(edited_rules):
    ans = infer_route(angle_model(-90), "A", "C", edited_rules)
    assert [s.text for s in ans.steps[:2]] == ["From A go 10 m", "Left, then 10 m"]


def test_classify_firing_names_band_file_and_line(default_rules):
    ans = infer_route(angle_model(87), "A", "C", default_rules)
    (f,) = [f for f in ans.firings if f.rule == "classify_turn"]
    line = default_rules.line("directions.toml", "band[2]")
    assert f.note == ("normal right: angle 87 degrees at turning B lies in band [30, 135) of "
                      f"rules/directions.toml line {line}")
    assert f.source == f"rules/directions.toml:{line}"
    text = (default_rules_dir() / "directions.toml").read_text().splitlines()
    assert text[line - 1] == "[[band]]" and text[line] == 'name = "normal"'
