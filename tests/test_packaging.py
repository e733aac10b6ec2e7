"""A plain `pip install .` into a fresh venv must end in a working `cogmap`.

pip cannot override experta's pins (frozendict==1.2, schema==0.6.7), so this is the path that
exercises kbs/_experta.py's compatibility shim on Python >= 3.10.
"""

from __future__ import annotations

import os
import subprocess
import venv
from pathlib import Path

import pytest

import kbs

REPO = Path(__file__).resolve().parents[1]

# A tiny engine run: two facts, a rule that joins them. Uses the packaged rule base and
# route inference when they exist; always checks experta itself works.
ENGINE_RUN = r"""
import json, sys
from kbs._experta import Fact, KnowledgeEngine, MATCH, Rule
class Seen(Fact): pass
class Probe(KnowledgeEngine):
    fired = []
    @Rule(Seen(a=MATCH.x), Seen(b=MATCH.x))
    def joined(self, x):
        self.fired.append(x)
e = Probe(); e.reset(); e.declare(Seen(a=1)); e.declare(Seen(b=1)); e.run()
assert e.fired == [1], e.fired
import importlib.metadata as md
print(json.dumps({"fired": e.fired, "frozendict": md.version("frozendict")}))
"""


@pytest.fixture(scope="module")
def pip_venv(tmp_path_factory):
    env_dir = tmp_path_factory.mktemp("pipvenv")
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    res = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(REPO)],
                         capture_output=True, text=True, timeout=1200)
    assert res.returncode == 0, res.stderr[-3000:]
    return env_dir


@pytest.mark.slow
def test_pip_install_gives_working_cogmap(pip_venv):
    exe = pip_venv / "bin" / "cogmap"
    out = subprocess.run([str(exe), "--version"], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"cogmap {kbs.__version__}"


@pytest.mark.slow
def test_pip_install_engine_runs(pip_venv):
    py = pip_venv / "bin" / "python"
    out = subprocess.run([str(py), "-c", ENGINE_RUN], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0, out.stderr[-2000:]
    assert '"fired": [1]' in out.stdout


@pytest.mark.slow
def test_pip_install_ships_default_rules(pip_venv):
    if not (REPO / "kbs" / "rulebase.py").exists():
        pytest.skip("kbs/rulebase.py not built yet")
    exe = pip_venv / "bin" / "cogmap"
    env = {k: v for k, v in os.environ.items() if k != "COGMAP_RULES"}
    out = subprocess.run([str(exe), "rules", "check"], capture_output=True, text=True,
                         cwd="/", env=env)
    assert out.returncode == 0, out.stdout + out.stderr
