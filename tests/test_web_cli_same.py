"""The CLI and the web API are two front ends of one application (:mod:`kbs.wayfinding`):
for the same question on a generated plan they give the same JSON (``docs/json.md``) and
the same error text, with the exit code / status of each. The plan is ``cogmap synth T``
with a second entrance at the south corridor's end, so that "exit" means two places and a
question without a start chooses among entrances (the JSON's ``from_choice``)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
import yaml

from web_kb import cogmap

pytest.importorskip("fastapi")
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WEB_ONLY = ("profile", "drawing")   # keys the page draws with (docs/web.md)


@pytest.fixture(scope="module")
def kb(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("same")
    code, _, err = cogmap("synth", "T", "-o", str(folder))
    assert code == 0, err
    notes = yaml.safe_load((folder / "T.yaml").read_text())
    truth = json.loads((folder / "T.truth.json").read_text())
    south = next(c for c in truth["corridors"] if c["name"] == "south corridor")
    end = south["centerline_px"][-1]
    notes["entrances"] = [{"name": "west exit", "px": notes["entrances"][0]["px"]},
                          {"name": "south exit", "px": [end[0], end[1] - 4]}]
    (folder / "T.yaml").write_text(yaml.safe_dump(notes))
    db = folder / "kb.db"
    code, out, err = cogmap("build", str(folder / "T.png"), "--annotations",
                            str(folder / "T.yaml"), "--db", str(db), "-q")
    assert code == 0, err
    assert "2 entrances" in out
    return db


@pytest.fixture()
def client(kb):
    from kbs.web.app import create_app

    with TestClient(create_app(str(kb))) as c:   # read-only: derived answers kept in memory
        yield c


def _web(client, path: str, **params) -> dict:
    r = client.get(path, params=params)
    assert r.status_code == 200, r.text
    out = r.json()
    for key in WEB_ONLY:
        out.pop(key, None)
    # read-only, a derived answer says where it is kept: docs/web.md
    if out.get("source", "").startswith("rule engine ("):
        out["source"] = "rule engine"
    return out


def _cli(*args: str) -> dict:
    code, out, err = cogmap(*args, "--json")
    assert code == 0, err
    return json.loads(out)


QUESTIONS = [
    "how do I reach 104",                # stored: from the nearer of the two exits
    "how do I reach room 110?",          # stored, by an alias
    "how do I get to 102 from 109",      # between two rooms: derived now
    "route to the south exit from 101",  # to an entrance
    "where is 105",                      # a where question
]


@pytest.mark.parametrize("question", QUESTIONS)
def test_ask_gives_the_same_json(client, kb, question):
    web = _web(client, "/api/ask", q=question)          # first: the CLI stores what it derives
    cli = _cli("ask", question, "--db", str(kb))
    assert web == cli


def test_a_chosen_start_says_why_in_both(client, kb):
    web = _web(client, "/api/ask", q="how do I reach 112")
    assert web["from_choice"].startswith("the nearest of 2 entrances")
    assert web == _cli("ask", "how do I reach 112", "--db", str(kb))


ROUTES = [
    ("west exit", "103"),
    ("exit", "111"),       # "exit" is two entrances: the one nearest to the target
    ("107", "exit"),       # ... or nearest to the origin
    ("px:60,158", "108"),  # a position: the nearest node
]


@pytest.mark.parametrize("origin,target", ROUTES)
def test_route_gives_the_same_json(client, kb, origin, target):
    web = _web(client, "/api/route", **{"from": origin, "to": target})
    cli = _cli("route", "--from", origin, "--to", target, "--db", str(kb))
    assert web == cli


def test_a_profile_gives_the_same_json(client, kb):
    web = _web(client, "/api/route", **{"from": "west exit", "to": "110",
                                        "profile": "wheelchair"})
    cli = _cli("route", "--from", "west exit", "--to", "110", "--profile", "wheelchair",
               "--db", str(kb))
    assert web == cli and web["source"] == "rule engine"


# (cogmap arguments, web path, web parameters, status)
ERRORS = [
    (("ask", "how do I reach 1O4"), "/api/ask", {"q": "how do I reach 1O4"}, 404),
    (("ask", "where is the moon"), "/api/ask", {"q": "where is the moon"}, 404),
    (("route", "--from", "west exit", "--to", "nowhere"), "/api/route",
     {"from": "west exit", "to": "nowhere"}, 404),
    (("route", "--from", "px:5000,5000", "--to", "101"), "/api/route",
     {"from": "px:5000,5000", "to": "101"}, 404),
    (("route", "--from", "px:1,x", "--to", "101"), "/api/route",
     {"from": "px:1,x", "to": "101"}, 404),
    (("ask", "how do I reach 101", "--profile", "bike"), "/api/ask",
     {"q": "how do I reach 101", "profile": "bike"}, 422),
]


@pytest.mark.parametrize("args,path,params,status", ERRORS)
def test_errors_have_the_same_message(client, kb, args, path, params, status):
    code, out, err = cogmap(*args, "--db", str(kb))
    prefix = f"cogmap {args[0]}: error: "
    assert code == 2 and err.startswith(prefix) and not out, err
    r = client.get(path, params=params)
    assert r.status_code == status
    assert r.json()["error"] == err[len(prefix):].strip()


def test_both_front_ends_answer_through_one_module(kb, monkeypatch):
    """A change in kbs.wayfinding shows in both: neither keeps a copy of the answering."""
    from kbs import wayfinding
    from kbs.web.app import create_app

    real = wayfinding.answer_json
    monkeypatch.setattr(wayfinding, "answer_json",
                        lambda *a, **k: {**real(*a, **k), "marked": True})
    with TestClient(create_app(str(kb))) as c:
        assert c.get("/api/route", params={"from": "west exit", "to": "101"}).json()["marked"]
        assert c.get("/api/ask", params={"q": "how do I reach 101"}).json()["marked"]
    assert _cli("route", "--from", "west exit", "--to", "101", "--db", str(kb))["marked"]
    assert _cli("ask", "how do I reach 101", "--db", str(kb))["marked"]

    def refuse(*a, **k):
        raise wayfinding.UserError("refused by the one implementation")

    monkeypatch.setattr(wayfinding, "find", refuse)
    with TestClient(create_app(str(kb))) as c:
        r = c.get("/api/route", params={"from": "west exit", "to": "102"})
        assert r.status_code == 404 and r.json()["error"] == "refused by the one implementation"
    code, _, err = cogmap("route", "--from", "west exit", "--to", "102", "--db", str(kb))
    assert code == 2 and err.strip() == "cogmap route: error: refused by the one implementation"


def test_answering_a_stored_route_imports_no_opencv_scipy_or_experta(kb):
    """kbs.wayfinding, and the web server through it, read a stored answer without the
    engine, perception or their libraries (nor numpy or SQLAlchemy); the web server
    imports no command module (the commands only parse and print)."""
    code = (
        "import sys\n"
        "from kbs import wayfinding\n"
        "from kbs.store import Store\n"
        f"store = Store({str(kb)!r}, create=False)\n"
        "rules = wayfinding.load_rules(None)\n"
        "with store.snapshot():\n"
        "    kind, ends = wayfinding.question_ends(store, None, 'how do I reach 104')\n"
        "    answer, source = wayfinding.find(store, ends, rules=rules)\n"
        "    out = wayfinding.answer_json(store, ends, answer, source)\n"
        "    ends = wayfinding.route_ends(store, None, 'west exit', '103')\n"
        "    assert wayfinding.find(store, ends, rules=rules)[1] == 'knowledge base'\n"
        "from kbs.web.app import create_app\n"
        f"svc = create_app({str(kb)!r}).state.service\n"
        "web = svc.route(None, 'west exit', '105', None)\n"
        "svc.places('T'), svc.suggest('10', None, 5)\n"
        "cmds = sorted(m for m in sys.modules if m.startswith('kbs.commands'))\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('cv2', 'scipy', 'experta', 'sqlalchemy', 'numpy') "
        "or m in ('kbs.engine', 'perception.pipeline', 'kbs.trace'))\n"
        "print(source, '|', b'knowledge base' in web, heavy, cmds)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    assert r.stdout.strip() == "knowledge base | True [] []", r.stdout + r.stderr
