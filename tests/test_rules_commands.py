"""`cogmap rules list | show | init` as an expert uses them."""

from __future__ import annotations

from kbs.cli import main
from kbs.rulebase import FILES, load_rules


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_list_names_every_entry_with_its_line(capsys):
    code, out, _ = run(capsys, "rules", "list")
    assert code == 0
    rb = load_rules()
    assert f"[line {rb.line('directions.toml', 'band[2]')}]" in out
    for word in ("normal right / normal left", "tolerance = 1.3", "staff only", "wheelchair",
                 "classify_turn", "k_shortest", "not through rooms"):
        assert word in out, word
    # every wording an expert can change is listed, with its line
    for key in rb.data["directions.toml"]["text"]:
        assert f"text.{key} " in out and f"[line {rb.line('directions.toml', f'text.{key}')}]" in out, key


def test_show_a_band_prints_its_text_from_the_file(capsys):
    code, out, _ = run(capsys, "rules", "show", "normal")
    assert code == 0
    assert "|angle| in [30, 135)" in out
    assert 'right = "normal right"' in out and 'right = "light right"' not in out


def test_show_unknown_suggests(capsys):
    code, _, err = run(capsys, "rules", "show", "nrmal")
    assert code == 2 and "did you mean normal" in err


def test_init_copies_defaults_then_refuses_to_overwrite(tmp_path, capsys):
    d = tmp_path / "mine"
    code, out, _ = run(capsys, "rules", "init", str(d))
    assert code == 0 and sorted(p.name for p in d.iterdir()) == sorted(FILES)
    assert load_rules(d).hash == load_rules().hash
    (d / "routing.toml").write_text((d / "routing.toml").read_text().replace("k = 3", "k = 5"))
    code, _, err = run(capsys, "rules", "init", str(d))
    assert code == 2 and "--force" in err
    assert "k = 5" in (d / "routing.toml").read_text()


def test_rules_option_is_used_by_list(tmp_path, capsys):
    d = tmp_path / "mine"
    run(capsys, "rules", "init", str(d))
    p = d / "directions.toml"
    p.write_text(p.read_text().replace('right = "hard right"', 'right = "sharp right"'))
    code, out, _ = run(capsys, "rules", "list", "--rules", str(d))
    assert code == 0 and "sharp right" in out and str(d) in out
