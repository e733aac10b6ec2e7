"""perception.heap: the heap pad is set once per process, and can be switched off."""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CODE = "from perception.heap import keep_heap; print(keep_heap(), keep_heap())"


def _run(env_extra: dict) -> str:
    env = dict(os.environ, **env_extra)
    r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, cwd=ROOT,
                       env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc",
                    reason="mallopt is glibc's")
def test_the_heap_pad_is_set_on_glibc():
    assert _run({"COGMAP_HEAP_PAD_MB": "64"}) == "True True"


def test_the_heap_pad_can_be_switched_off_and_bad_values_are_ignored():
    assert _run({"COGMAP_HEAP_PAD_MB": "0"}) == "False False"
    assert _run({"COGMAP_HEAP_PAD_MB": "lots"}) == "False False"
