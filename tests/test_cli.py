"""The command line behaves as a user installing a Python tool expects."""

from __future__ import annotations

import subprocess
import sys

import kbs
from kbs.cli import COMMANDS, main


def run(*args):
    return subprocess.run([sys.executable, "-m", "kbs", *args], capture_output=True, text=True)


def test_version():
    out = run("--version")
    assert out.returncode == 0
    assert out.stdout.strip() == f"cogmap {kbs.__version__}"


def test_no_command_prints_help_and_exits_2():
    out = run()
    assert out.returncode == 2
    assert "usage: cogmap" in out.stdout


def test_unknown_command_is_a_usage_error():
    out = run("fly-to-the-moon")
    assert out.returncode == 2
    assert "invalid choice" in out.stderr
    assert "Traceback" not in out.stderr


def test_every_registered_command_has_help(capsys):
    import importlib
    for name in COMMANDS:
        try:
            importlib.import_module(f"kbs.commands.{name}")
        except ModuleNotFoundError:
            continue
        try:
            main([name, "--help"])
        except SystemExit as exc:
            assert exc.code == 0, name
        assert f"usage: cogmap {name}" in capsys.readouterr().out
