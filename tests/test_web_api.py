"""The HTTP API of ``cogmap serve`` (FastAPI's TestClient, no socket): the CLI's answers and
messages as JSON, status codes, suggestions, read-only by default, one derivation for
concurrent identical requests, hostile input kept out. Knowledge base: tests/web_kb.py."""

from __future__ import annotations

import hashlib
import json
import struct
import threading
import warnings
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor

import pytest

from web_kb import cogmap, stairs_kb

pytest.importorskip("fastapi")
with warnings.catch_warnings():  # Starlette 1.x would have httpx2 here; httpx works as well
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient  # noqa: E402


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    return stairs_kb(tmp_path_factory)


@pytest.fixture(scope="module")
def client(kb):
    from kbs.web.app import create_app

    with TestClient(create_app(str(kb))) as c:
        yield c


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def _sha(path) -> str:
    """The knowledge base's bytes, its write-ahead log included (a write lands there)."""
    h = hashlib.sha256(path.read_bytes())
    wal = path.with_name(path.name + "-wal")
    if wal.exists():
        h.update(wal.read_bytes())
    return h.hexdigest()


def test_buildings_list_levels_lowest_first_with_their_pictures(client):
    body = client.get("/api/buildings").json()
    assert [b["name"] for b in body] == ["tower"]
    levels = body[0]["levels"]
    assert [lv["level"] for lv in levels] == ["F0", "F1"]
    from kbs.render import zoom_for

    for lv in levels:
        r = client.get(lv["image"])
        assert r.status_code == 200 and r.headers["content-type"] == "image/png"
        cols, rows = lv["size_px"]
        z = zoom_for((rows, cols))   # the plan area only: the page draws over it
        assert _png_size(r.content) == (round(cols * z), round(rows * z))


def test_route_between_levels_is_the_cli_answer(client, kb):
    api = client.get("/api/route", params={"to": "110 on F1"})
    assert api.status_code == 200, api.text
    a = api.json()
    code, out, err = cogmap("ask", "how do I reach 110 on F1", "--db", str(kb), "--json")
    assert code == 0, err
    cli = json.loads(out)
    for key in ("nodes", "steps", "length_m", "turns", "from_name", "to_name", "from_level",
                "to_level", "building", "waypoint_levels", "rules_hash"):
        assert a[key] == cli[key], key
    assert [s["kind"] for s in a["steps"]].count("stairs") == 1
    # the drawing: each level's stretch, and the step numbers where steps start
    assert [d["level"] for d in a["drawing"]] == ["F0", "F1"]
    assert sum(len(d["points_px"]) for d in a["drawing"]) == len(a["waypoints_px"])
    numbered = sorted(s["n"] for d in a["drawing"] for s in d["steps"])
    assert numbered == [i for i, s in enumerate(a["steps"], 1) if s["node"]]
    # asked as a question, the same route
    q = client.get("/api/ask", params={"q": "how do I reach 110 on F1"}).json()
    assert q["nodes"] == a["nodes"] and q["steps"] == a["steps"]


def test_route_on_one_level_from_a_named_place(client, kb):
    a = client.get("/api/route", params={"from": "101 on F0", "to": "108 on F0"}).json()
    code, out, err = cogmap("route", "--from", "101 on F0", "--to", "108 on F0", "--db",
                            str(kb), "--json")
    assert code == 0, err
    assert a["nodes"] == json.loads(out)["nodes"] and a["plan"] == "tower_F0"
    assert "from_level" not in a and len(a["drawing"]) == 1


def test_where_question_is_the_cli_json(client, kb):
    a = client.get("/api/ask", params={"q": "where is 103 on F1"}).json()
    code, out, _ = cogmap("ask", "where is 103 on F1", "--db", str(kb), "--json")
    assert a == json.loads(out)


def _cli_error(kb, *args) -> str:
    code, _, err = cogmap(*args, "--db", str(kb))
    assert code == 2
    prefix = f"cogmap {args[0]}: error: "
    assert err.startswith(prefix)
    return err[len(prefix):].strip()


def test_errors_are_json_with_the_cli_message_and_status(client, kb):
    r = client.get("/api/route", params={"to": "nowhere"})
    assert r.status_code == 404
    assert r.json()["error"] == _cli_error(kb, "route", "--from", "entrance", "--to", "nowhere")
    r = client.get("/api/route", params={"to": "104"})  # on both levels: say which
    assert r.status_code == 404 and "on 2 levels" in r.json()["error"]
    r = client.get("/api/route", params={"to": "110 on F1", "profile": "bike"})
    assert r.status_code == 422
    assert r.json()["error"] == _cli_error(kb, "ask", "how do I reach 110 on F1",
                                           "--profile", "bike")
    assert client.get("/api/route").status_code == 422                  # no "to"
    r = client.get("/api/route", params={"to": "x" * 201})
    assert r.status_code == 422 and "'to'" in r.json()["error"]
    r = client.get("/api/why", params={"to": "104 on F0", "step": 99})
    assert r.status_code == 422 and "step 99 does not exist" in r.json()["error"]
    assert client.get("/api/why", params={"to": "104 on F0", "step": "two"}).status_code == 422
    r = client.get("/api/plans/no_such_plan/places")
    assert r.status_code == 404 and "no plan called 'no_such_plan'" in r.json()["error"]


def test_a_wheelchair_gets_no_route_over_the_stairs(client, kb):
    r = client.get("/api/route", params={"to": "110 on F1", "profile": "wheelchair"})
    assert r.status_code == 404
    assert "no walkable route" in r.json()["error"] and "no stairs on wheels" in r.json()["error"]
    # on the ground floor, no stairs on the way: the wheelchair is routed
    ok = client.get("/api/route", params={"to": "104 on F0", "profile": "wheelchair"})
    assert ok.status_code == 200 and ok.json()["profile"] == "wheelchair"


def test_suggestions_as_one_types_with_did_you_mean(client):
    s = client.get("/api/suggest", params={"q": "11"}).json()
    names = [p["name"] for p in s["places"]]
    assert names[:2] == ["110", "110"] and {"111", "112", "113"} <= set(names)
    assert {p["ask"] for p in s["places"] if p["name"] == "110"} == {"110 on F0", "110 on F1"}
    assert s["did_you_mean"] is None
    s = client.get("/api/suggest", params={"q": "110 on F"}).json()   # typing the level
    assert [p["ask"] for p in s["places"]] == ["110 on F0", "110 on F1"]
    s = client.get("/api/suggest", params={"q": "the stairs", "plan": "tower_F1"}).json()
    assert s["places"][0]["kind"] == "stairs"
    s = client.get("/api/suggest", params={"q": "corridr"}).json()
    assert s["did_you_mean"] == ["corridor A"]
    assert all(p["match"] == "close" for p in s["places"])
    s = client.get("/api/suggest", params={"q": "zzzz"}).json()
    assert s["places"] == [] and s["did_you_mean"] is None


def test_why_is_the_fact_trace_of_cogmap_why(client, kb):
    w = client.get("/api/why", params={"to": "104 on F0"}).json()
    code, out, err = cogmap("why", "--to", "104", "--plan", "tower_F0", "--db", str(kb))
    assert code == 0, err
    assert w["text"] in out and w["text"].strip()
    step = client.get("/api/why", params={"to": "104 on F0", "step": 1}).json()
    code, out, err = cogmap("why", "--to", "104", "--plan", "tower_F0", "--step", "1", "--db",
                            str(kb))
    assert step["text"] in out and step["text"] != w["text"]
    between = client.get("/api/why", params={"to": "110 on F1"})
    assert between.status_code == 200 and between.json()["steps"][2].startswith("Take the stairs")
    # the CLI explains a route between levels as the page does, from the same look-up
    code, out, err = cogmap("why", "--to", "110 on F1", "--db", str(kb))
    assert code == 0, err
    assert out.startswith(between.json()["heading"]) and between.json()["text"] in out


def test_places_and_graph_exports_are_the_cli_exports(client, kb, tmp_path):
    places = client.get("/api/plans/tower_F1/places").json()
    code, out, _ = cogmap("places", "--plan", "tower_F1", "--json", "--db", str(kb))
    assert places == json.loads(out)
    for fmt in ("geojson", "graphml"):
        r = client.get(f"/api/plans/tower_F1/graph.{fmt}")
        assert r.status_code == 200
        path = tmp_path / f"g.{fmt}"
        code, _, err = cogmap("export", "graph", "--plan", "tower_F1", "-o", str(path),
                              "--db", str(kb))
        assert code == 0, err
        assert r.content == path.read_bytes()
    ET.fromstring(client.get("/api/plans/tower_F1/graph.graphml").content)


def test_route_picture_is_the_cli_picture(client, kb, tmp_path):
    r = client.get("/api/route.png", params={"to": "110 on F1"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    path = tmp_path / "r.png"
    code, _, err = cogmap("ask", "how do I reach 110 on F1", "--db", str(kb), "--png", str(path))
    assert code == 0, err
    assert _png_size(r.content) == _png_size(path.read_bytes())


def test_openapi_docs_are_served_without_a_cdn(client):
    page = client.get("/docs")
    assert page.status_code == 200
    assert "/swagger/swagger-ui-bundle.js" in page.text and "cdn" not in page.text.lower()
    assert client.get("/swagger/swagger-ui-bundle.js").status_code == 200
    spec = client.get("/openapi.json").json()
    for path in ("/api/buildings", "/api/plans/{plan}/places", "/api/route", "/api/ask",
                 "/api/why", "/api/route.png", "/api/plans/{plan}/image.png",
                 "/api/plans/{plan}/graph.geojson", "/api/plans/{plan}/graph.graphml"):
        assert path in spec["paths"], path
    assert {p["name"] for p in spec["paths"]["/api/route"]["get"]["parameters"]} >= \
        {"from", "to", "profile", "plan"}


def test_the_page_and_its_files_are_served(client):
    page = client.get("/buildings/tower")
    assert page.status_code == 200 and "/static/app.js" in page.text
    for f in ("app.js", "style.css", "why.js"):
        assert client.get(f"/static/{f}").status_code == 200
    assert "http" not in client.get("/static/app.js").text.replace("http://www.w3.org", "")


def test_hostile_input_stays_data(client, kb):
    before = _sha(kb)
    for plan in ("../../etc/passwd", "tower_F0'; DROP TABLE plans; --", "%00"):
        r = client.get(f"/api/plans/{plan}/places")
        assert r.status_code in (404, 422), (plan, r.status_code)
    assert client.get("/static/../app.py").status_code == 404
    assert client.get("/static/%2e%2e/app.py").status_code == 404
    r = client.get("/api/route", params={"to": "'; DROP TABLE routes; --"})
    assert r.status_code == 404 and "no place called" in r.json()["error"]
    r = client.get("/api/route", params={"to": "110 on F1", "plan": "../kb.db"})
    assert r.status_code == 404
    assert _sha(kb) == before
    assert client.get("/api/buildings").json()[0]["name"] == "tower"


def test_read_only_by_default_and_derived_once_for_concurrent_requests(kb, monkeypatch):
    """A route the knowledge base lacks: derived once for eight simultaneous requests,
    kept in memory, and the knowledge base file is not touched."""
    import kbs.engine
    from kbs.web.app import create_app

    calls = []
    real = kbs.engine.infer_route
    gate = threading.Event()

    def counting(*a, **k):
        calls.append(1)
        gate.wait(5)            # hold the first derivation so the others arrive meanwhile
        return real(*a, **k)

    monkeypatch.setattr(kbs.engine, "infer_route", counting)
    before = _sha(kb)
    app = create_app(str(kb))
    svc = app.state.service
    params = {"from": "113 on F1", "to": "102 on F1"}   # no stored route between two rooms
    with TestClient(app) as c, ThreadPoolExecutor(8) as pool:
        futures = [pool.submit(c.get, "/api/route", params=params) for _ in range(8)]
        threading.Timer(1.0, gate.set).start()
        answers = [f.result() for f in futures]
    assert all(r.status_code == 200 for r in answers)
    assert len({r.content for r in answers}) == 1
    assert len(calls) == 1 and svc.answers.computed == 1
    assert "read-only" in answers[0].json()["source"]
    assert _sha(kb) == before


def test_allow_build_stores_a_derived_answer(kb, tmp_path):
    import sqlite3

    from kbs.store import Store
    from kbs.web.app import create_app

    copy = tmp_path / "kb.db"
    with sqlite3.connect(kb) as src, sqlite3.connect(copy) as dst:
        src.backup(dst)
    app = create_app(str(copy), allow_build=True)
    with TestClient(app) as c:
        r = c.get("/api/route", params={"from": "112 on F0", "to": "105 on F0"})
    assert r.status_code == 200 and r.json()["source"] == "rule engine"
    code, out, err = cogmap("route", "--from", "112 on F0", "--to", "105 on F0", "--db",
                            str(copy), "--json")
    assert code == 0 and json.loads(out)["source"] == "knowledge base"
    assert Store(str(copy), create=False).plans()


def test_serve_without_a_knowledge_base_says_how_to_build_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("COGMAP_DB", raising=False)
    code, _, err = cogmap("serve")
    assert code == 2
    assert "no knowledge base at" in err and "cogmap build" in err
    assert not (tmp_path / "knowledge.db").exists()


def test_ask_does_not_load_the_web_stack(kb):
    """`cogmap ask` starts light: FastAPI, uvicorn and Starlette load only in `serve`."""
    import subprocess
    import sys

    code = ("import sys, io, contextlib\nfrom kbs.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main(['ask', 'how do I reach 104 on F0', '--db', {str(kb)!r}]) == 0\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('fastapi', 'uvicorn', 'starlette', 'pydantic', 'kbs.web')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_a_plan_on_its_own_is_a_building_of_one_level(tmp_path):
    """A hand-made corridor plan (tests/kb_plans.py) with no stored routes: listed as a
    one-level building, suggested by its forgiving names, routed by the rule engine (kept in
    memory, read-only) with the steps of `cogmap route`, its picture drawn from the spaces."""
    from kb_plans import corridor_plan

    from kbs.store import Store
    from kbs.web.app import create_app

    db = tmp_path / "one.db"
    with Store(str(db)) as st:
        st.save_plan(corridor_plan(["Lobby", "Room 2", "Kitchen", "Room 4"], name="corr"))
    with TestClient(create_app(str(db))) as c:
        b = c.get("/api/buildings").json()
        assert [(x["name"], x["kind"], [lv["plan"] for lv in x["levels"]]) for x in b] == \
            [("corr", "plan", ["corr"])]
        s = c.get("/api/suggest", params={"q": "kit"}).json()
        assert [p["ask"] for p in s["places"]] == ["Kitchen"]
        s = c.get("/api/suggest", params={"q": "kitchn"}).json()
        assert s["did_you_mean"] == ["Kitchen"]
        r = c.get("/api/route", params={"to": "room 04"})
        assert r.status_code == 200, r.text
        a = r.json()
        assert a["to_name"] == "Room 4" and a["source"].startswith("rule engine")
        assert [d["plan"] for d in a["drawing"]] == ["corr"]
        img = c.get("/api/plans/corr/image.png")
        assert img.status_code == 200 and img.content[:4] == b"\x89PNG"
    code, out, err = cogmap("route", "--from", "Entrance", "--to", "room 04", "--db", str(db),
                            "--json")
    assert code == 0, err
    assert json.loads(out)["steps"] == a["steps"]


def test_serve_says_when_the_port_is_taken(kb):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        code, _, err = cogmap("serve", "--db", str(kb), "--port", str(port))
    assert code == 2
    assert err.strip() == (f"cogmap serve: error: cannot listen on 127.0.0.1:{port}: Address "
                           "already in use; pass another --port or --host")


def test_a_repeated_request_is_served_from_memory_until_the_plan_is_rebuilt(tmp_path):
    """`cogmap serve` answers a request it answered before from the same bytes, without the
    framework (kbs.web.app.ServedAgain); a rebuild of the plan is seen within a second."""
    import time

    from kb_plans import corridor_plan

    from kbs.store import Store
    from kbs.web.app import GENERATION_TTL_S, asgi, create_app

    db = tmp_path / "one.db"
    with Store(str(db)) as st:
        st.save_plan(corridor_plan(["Lobby", "Room 2", "Kitchen", "Room 4"], name="corr"))
    app = create_app(str(db))
    svc = app.state.service
    computed = []
    real = svc.route_of

    def counting(*a):
        computed.append(a)
        return real(*a)

    svc.route_of = counting
    with TestClient(asgi(app)) as c:
        first = c.get("/api/route", params={"to": "room 04"})
        assert first.status_code == 200 and len(computed) == 1
        for _ in range(3):   # the same request again: the same bytes, nothing recomputed
            again = c.get("/api/route", params={"to": "room 04"})
            assert again.content == first.content
            assert again.headers["content-type"] == "application/json"
        assert len(computed) == 1 and svc.answers.computed == 1
        # an error is never served from memory; a valid request differently spelled is
        # answered by the framework (then kept as well)
        assert c.get("/api/route", params={"to": "nowhere"}).status_code == 404
        assert c.get("/api/route", params={"to": "Room 4"}).json()["nodes"] == \
            first.json()["nodes"]
        assert len(computed) == 3
        with Store(str(db)) as st:   # rebuilt meanwhile: one room more, another build time
            st.save_plan(corridor_plan(["Lobby", "Room 2", "Kitchen", "Room 4", "Room 5"],
                                       name="corr"))
        time.sleep(GENERATION_TTL_S * 1.6)
        rebuilt = c.get("/api/route", params={"to": "room 04"})
        assert rebuilt.status_code == 200 and len(computed) == 4
        assert svc.answers.computed == 4   # derived anew for the new build (the error: 1)
        assert c.get("/api/route", params={"to": "room 5"}).status_code == 200


def test_concurrent_identical_questions_are_derived_once(kb, monkeypatch):
    """/api/ask as /api/route: a question whose answer is not stored, asked by eight
    clients at once, runs the rule engine once."""
    import kbs.engine
    from kbs.web.app import create_app

    calls = []
    real = kbs.engine.infer_route
    gate = threading.Event()

    def counting(*a, **k):
        calls.append(1)
        gate.wait(5)
        return real(*a, **k)

    monkeypatch.setattr(kbs.engine, "infer_route", counting)
    params = {"q": "how do I get to 105 on F0 from 111 on F0"}
    with TestClient(create_app(str(kb))) as c, ThreadPoolExecutor(8) as pool:
        futures = [pool.submit(c.get, "/api/ask", params=params) for _ in range(8)]
        threading.Timer(1.0, gate.set).start()
        answers = [f.result() for f in futures]
    assert [r.status_code for r in answers] == [200] * 8, answers[0].text
    assert len({r.content for r in answers}) == 1 and len(calls) == 1
