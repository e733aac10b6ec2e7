"""Broken rule files are rejected with the file, the line and what to change (exit 2);
sound ones load, and the rule set's hash follows their content, not their layout."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from kbs.errors import RuleError
from kbs.rulebase import FILES, check_rules, default_rules_dir, load_rules, scan_lines


def copy_rules(tmp_path):
    d = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), d)
    return d


def edit(d, file, old, new, count=1):
    p = d / file
    text = p.read_text()
    assert old in text, f"{old!r} not in {file}"
    p.write_text(text.replace(old, new, count))
    return d


def line_of(d, file, needle):
    for n, line in enumerate((d / file).read_text().splitlines(), 1):
        if needle in line:
            return n
    raise AssertionError(needle)


def test_default_rules_are_sound():
    assert check_rules(None) == []
    rb = load_rules()
    assert set(rb.files) == set(FILES)
    assert len(rb.hash) == 64 and int(rb.hash, 16) >= 0
    assert [b.name for b in rb.bands] == ["straight", "light", "normal", "hard"]
    assert (rb.k, rb.tolerance, rb.turning_threshold_deg) == (3, 1.3, 15.0)


def test_hash_follows_content_not_comments(tmp_path):
    base = load_rules().hash
    d = copy_rules(tmp_path)
    edit(d, "routing.toml", "k = 3", "k = 3   # three, as in the paper\n# more words")
    assert load_rules(d).hash == base
    edit(d, "routing.toml", "k = 3", "k = 5")
    assert load_rules(d).hash != base


def test_env_var_selects_rule_dir(tmp_path, monkeypatch):
    d = edit(copy_rules(tmp_path), "routing.toml", "k = 3", "k = 4")
    monkeypatch.setenv("COGMAP_RULES", str(d))
    assert load_rules().k == 4
    monkeypatch.delenv("COGMAP_RULES")
    assert load_rules().k == 3


BROKEN = [
    # (file, old text, new text, the line to blame (its text), words the message must hold)
    ("directions.toml", "max_deg = 30", "max_deg = 35", "min_deg = 30",
     ["overlap", "'normal' [30, 135)", "'light' [15, 35)", "[30, 35)"]),
    ("directions.toml", "max_deg = 30", "max_deg = 25", "min_deg = 30",
     ["gap", "[25, 30)", "'light'"]),
    ("directions.toml", "max_deg = 180", "max_deg = 170", "max_deg = 170",
     ["gap", "[170, 180]"]),
    ("directions.toml", "min_deg = 0", "min_deg = 5", "min_deg = 5", ["gap", "[0, 5)"]),
    ("directions.toml", 'right = "normal right"', 'rigth = "normal right"', "rigth",
     ["unknown key `rigth`", "`right`"]),
    ("directions.toml", 'turn = "turn {word}', 'turn = "turn {wrd}', "turn = ", ["unknown placeholder {wrd}", "{word}"]),
    ("directions.toml", 'and go {distance} m"', 'and go {distance:.1f} m"', "start = ",
     ["without a format"]),
    ("directions.toml", "settle_m = 2.0", "settle_m = -2.0", "settle_m = -2.0",
     ["out of range"]),
    ("directions.toml", "bypass_max_m = 20.0", "bypass_max_m = 2000", "bypass_max_m = 2000",
     ["too large for metres"]),
    ("directions.toml", "merge_widths = 1.0", "merge_width = 1.0", "merge_width =",
     ["unknown key `merge_width`", "`merge_widths`"]),
    ("directions.toml", 'past the junction and go {distance} m"', 'past {junction}"',
     "continue =", ["unknown placeholder {junction}", "{distance}"]),
    ("directions.toml", 'kinds = ["lift", "stairs", "entrance", "named_room"]',
     'kinds = ["lift", "toilets"]', "kinds = [", ["'toilets' is not a landmark kind", '"named_room"']),
    ("directions.toml", 'at the {landmark} and go', 'at the {place} and go', "turn_at =",
     ["unknown placeholder {place}", "{landmark}"]),
    ("routing.toml", "k = 3", 'k = "3"', "k = ", ["`k` must be a whole number", "without quotes"]),
    ("routing.toml", "tolerance = 1.3", "tolerance = 0.8", "tolerance = 0.8", ["out of range", "1..10"]),
    ("routing.toml", "turning_threshold_deg = 15", "turning_threshold_deg = 1500",
     "turning_threshold_deg", ["not an angle in degrees"]),
    ("routing.toml", "turning_threshold_deg = 15", "turning_threshold_rad = 0.26",
     "turning_threshold_rad", ["write `turning_threshold_deg` in degrees"]),
    ("routing.toml", 'prefer = "fewest_turnings"', 'prefer = "fewest"', "prefer",
     ['"fewest_turnings"', '"shortest"']),
    ("profiles.toml", "min_clear_width_m = 0.8", "min_clear_width_m = 80", "= 80",
     ["too large for metres", "centimetres"]),
    ("profiles.toml", "min_clear_width_m = 0.8", "min_clear_width_cm = 80", "min_clear_width_cm",
     ["write `min_clear_width_m` in metres"]),
    ("profiles.toml", 'default = "walker"', 'default = "runner"', "default =",
     ["names no profile"]),
    ("policies.toml", 'profiles = ["wheelchair", "large-robot"]', 'profiles = ["wheelchairs"]',
     'profiles = ["wheelchairs"]', ["unknown profile 'wheelchairs'"]),
    ("policies.toml", 'tag = "one-way"', 'tag = "one-way"\nwhere = { colour = "red" }',
     "where = { colour", ["field 'colour'", "edge facts do not have", "min_clearance_m"]),
    ("policies.toml", 'direction = "forward"', 'direction = "north"', 'direction = "north"',
     ['"forward"', '"backward"']),
    ("policies.toml", "penalty_factor = 2.0", "penalty = 2.0", "penalty = 2.0",
     ["unknown key `penalty`", "needs `penalty_factor`"]),
    ("doors.toml", "{ordinal} door", "{number} door", "arrival =", ["unknown placeholder {number}"]),
    ("doors.toml", "widest_door_m = 2.0", "widest_door_m = 200", "widest_door_m =",
     ["too large for metres"]),
    ("doors.toml", 'last_corridor = "since_last_turning"', 'last_corridor = "since_last_turn"',
     "last_corridor =",
     ['"since_last_turning"']),
]


@pytest.mark.parametrize("file,old,new,blame,words", BROKEN,
                         ids=[f"{b[0]}:{b[2][:24]}" for b in BROKEN])
def test_broken_rules_name_file_line_and_fix(tmp_path, file, old, new, blame, words):
    d = edit(copy_rules(tmp_path), file, old, new)
    problems = check_rules(d)
    assert problems, "the broken file was accepted"
    mine = [p for p in problems if p[0].endswith(file)]
    assert mine, problems
    expected_line = line_of(d, file, blame)
    text = " | ".join(p[2] for p in mine)
    for w in words:
        assert w in text, (w, mine)
    assert any(p[1] == expected_line for p in mine), (expected_line, mine)
    with pytest.raises(RuleError) as exc:
        load_rules(d)
    assert exc.value.problems == problems


def test_every_problem_is_reported_not_just_the_first(tmp_path):
    d = copy_rules(tmp_path)
    edit(d, "routing.toml", "k = 3", "k = 0")
    edit(d, "directions.toml", "max_deg = 30", "max_deg = 35")
    edit(d, "profiles.toml", "min_clear_width_m = 1.2", "min_clear_width_m = -1")
    files = {p[0].rsplit("/", 1)[-1] for p in check_rules(d)}
    assert files == {"routing.toml", "directions.toml", "profiles.toml"}


def test_toml_syntax_error_gives_its_line(tmp_path):
    d = edit(copy_rules(tmp_path), "routing.toml", "[routing]", "[routing")
    (f, ln, msg), = check_rules(d)
    assert f.endswith("routing.toml") and ln == line_of(d, "routing.toml", "[routing")
    assert "not valid TOML" in msg


def test_missing_and_unknown_files(tmp_path):
    d = copy_rules(tmp_path)
    (d / "doors.toml").unlink()
    (d / "extra.toml").write_text("x = 1\n")
    msgs = {p[0].rsplit("/", 1)[-1]: p[2] for p in check_rules(d)}
    assert "missing" in msgs["doors.toml"] and "rules init" in msgs["doors.toml"]
    assert "unknown rule file" in msgs["extra.toml"]


def test_cli_check_exit_codes(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "kbs", "rules", "check"], capture_output=True,
                        text=True)
    assert ok.returncode == 0 and ok.stdout.startswith("ok:")
    d = edit(copy_rules(tmp_path), "directions.toml", "max_deg = 30", "max_deg = 35")
    bad = subprocess.run([sys.executable, "-m", "kbs", "rules", "check", "--rules", str(d)],
                         capture_output=True, text=True)
    assert bad.returncode == 2
    n = line_of(d, "directions.toml", "min_deg = 30")
    assert f"{d / 'directions.toml'}:{n}: overlap" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_scan_lines_finds_keys_in_arrays_of_tables():
    text = '# c\n[a]\nx = 1\n\n[[b]]\ny = "["\n[[b]]\ny = 2\n[p.q]\nz = 3\n'
    lines = scan_lines(text)
    assert lines["a.x"] == 3 and lines["b[0].y"] == 6 and lines["b[1]"] == 7
    assert lines["b[1].y"] == 8 and lines["p.q.z"] == 10
