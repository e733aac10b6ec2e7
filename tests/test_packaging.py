"""A plain `pip install .` into a fresh venv must end in a working `cogmap`.

pip cannot override experta's pins (frozendict==1.2, schema==0.6.7), so this is the path that
exercises kbs/_experta.py's compatibility shim on Python >= 3.10.
"""

from __future__ import annotations

import json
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
    # pip honours experta's pin, so this is the frozendict 1.2 that needs kbs/_experta.py
    assert '"frozendict": "1.2"' in out.stdout


@pytest.mark.slow
def test_pip_install_ships_default_rules(pip_venv):
    exe = pip_venv / "bin" / "cogmap"
    env = {k: v for k, v in os.environ.items() if k not in ("COGMAP_RULES", "COGMAP_DB")}
    out = subprocess.run([str(exe), "rules", "check"], capture_output=True, text=True,
                         cwd="/", env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "default_rules" in out.stdout + out.stderr  # the packaged copy, not a checkout


@pytest.mark.slow
def test_pip_installed_demo_and_route_work_end_to_end(pip_venv, tmp_path):
    # perception -> engine -> knowledge base -> answer -> picture, from the installed wheel
    exe = str(pip_venv / "bin" / "cogmap")
    env = {k: v for k, v in os.environ.items() if k not in ("COGMAP_RULES", "COGMAP_DB")}
    demo = subprocess.run([exe, "demo"], capture_output=True, text=True, cwd=tmp_path, env=env,
                          timeout=600)
    assert demo.returncode == 0, demo.stdout[-2000:] + demo.stderr[-2000:]
    assert (tmp_path / "knowledge.db").is_file()
    assert (tmp_path / "out" / "demo_route.png").stat().st_size > 10_000
    route = subprocess.run([exe, "route", "--from", "entrance", "--to", "107", "--json"],
                           capture_output=True, text=True, cwd=tmp_path, env=env)
    assert route.returncode == 0, route.stderr
    answer = json.loads(route.stdout)
    assert answer["target_door"]["side"] in ("left", "right")
    assert answer["target_door"]["ordinal"] >= 1
    assert answer["length_m"] > 0 and answer["steps"][-1]["direction"] == "arrive"
