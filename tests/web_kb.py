"""A knowledge base for the web tests: two generated floors (the L layout) joined by
annotated stairs at the corridor's dead end, built as levels F0, F1 of building "tower"
(as tests/test_building.py::test_floor_images_with_shared_stairs_make_one_building).
Built once per test session (about 25 s) and shared by the web test modules."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import yaml

_BUILT: dict[str, Path] = {}


def cogmap(*args: str) -> tuple[int, str, str]:
    """Run ``cogmap ARGS`` in this process: ``(exit code, stdout, stderr)``."""
    from kbs.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def stairs_kb(tmp_path_factory) -> Path:
    """The SQLite file of the two-level building (built on first use)."""
    if "kb" in _BUILT and _BUILT["kb"].exists():
        return _BUILT["kb"]
    folder = tmp_path_factory.mktemp("web_kb")
    db = folder / "kb.db"
    for level in ("F0", "F1"):
        sub = folder / level
        code, _, err = cogmap("synth", "L", "-o", str(sub))
        assert code == 0, err
        notes = yaml.safe_load((sub / "L.yaml").read_text())
        truth = json.loads((sub / "L.truth.json").read_text())
        end = truth["corridors"][0]["centerline_px"][-1]   # the corridor's dead end
        notes["links"] = [{"id": "S", "kind": "stairs", "px": [end[0], end[1] - 10],
                           "name": "the stairs"}]
        (sub / "L.yaml").write_text(yaml.safe_dump(notes))
        code, _, err = cogmap("build", str(sub / "L.png"), "--annotations", str(sub / "L.yaml"),
                              "--db", str(db), "--building", "tower", "--level", level,
                              "--name", f"tower_{level}", "-q")
        assert code == 0, err
    _BUILT["kb"] = db
    return db
