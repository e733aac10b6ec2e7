"""The web server of ``cogmap serve``: the page (``static/``) and the HTTP API (docs/web.md).

:func:`create_app` builds a FastAPI application over one knowledge base. Answers are the
CLI's: both call :mod:`kbs.wayfinding`, and JSON bodies are the CLI's ``--json``
(``docs/json.md``) plus a few keys for drawing. Every client value is a query or path
parameter checked by type and length (422 when it is not), then used only as data: place
and plan names are matched against the knowledge base's names through bound SQL
parameters, and no client value is ever part of a file path (pictures are drawn from the
paths the build recorded; the static files are the package's own). :func:`asgi` puts
:class:`ServedAgain` in front: a request answered before is answered from its bytes.

Read-only unless ``allow_build``: answers the knowledge base lacks are derived once, kept
in memory (:class:`kbs.web.cache.SingleFlight`) and, only with ``allow_build``, stored
as ``cogmap ask`` stores them. Status codes: 200; 404 a place, plan or route that is not
there (the CLI's message); 422 a bad parameter (unknown profile, a step that does not
exist, a value too long); 500 never on purpose.
"""

from __future__ import annotations

import json
import os
import tempfile
import threading
import time
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool

from kbs import __version__
from kbs.errors import UserError
from kbs.web.cache import SingleFlight

STATIC = Path(__file__).with_name("static")
MAX_TEXT = 200      # characters: a place name, a question; longer is no name (422)
GENERATION_TTL_S = 1.0  # how stale the server's view of "which plans, built when" may be


class BadParameter(UserError):
    """A parameter the server refuses (HTTP 422), with the CLI's message."""


def _status(e: UserError) -> int:
    if isinstance(e, BadParameter):
        return 422
    if getattr(e, "exit_code", 2) == 3:
        return 501  # a part of cogmap not built yet
    return 404


class Service:
    """What the endpoints share: the knowledge base (one connection per worker thread),
    the rule base, and the caches."""

    def __init__(self, db: str | None, *, allow_build: bool, rules_dir: str | None,
                 cache_size: int):
        from kbs.rulebase import load_rules
        from kbs.store import Store, database_url

        self.url = database_url(db)
        self.allow_build = allow_build
        self.rules = load_rules(rules_dir)
        self._local = threading.local()
        self.answers = SingleFlight(cache_size)
        self.pictures = SingleFlight(64)   # pictures and node positions, per plan build
        self._gen: tuple[float, tuple] = (0.0, ())
        self._gen_lock = threading.Lock()
        # whole JSON responses by (path, raw query string): the event loop answers a repeat
        # of a request without routing or parameter parsing (FastAPI's cost per request)
        self._served: dict[tuple[str, bytes], tuple[tuple, bytes]] = {}
        self._served_size = cache_size
        self._refresher: threading.Thread | None = None
        self._stop = threading.Event()
        self._tmpdir = tempfile.TemporaryDirectory(prefix="cogmap-serve-")  # route pictures
        self._tmp = self._tmpdir.name
        first = Store(self.url, create=False)  # says how to build one when there is none
        self._local.store = first
        if not first.plans():
            raise UserError(f"the knowledge base {first.path or self.url} holds no plan yet; "
                            "run `cogmap build PLAN` first")

    # -- the knowledge base ------------------------------------------------------------

    @property
    def store(self):
        s = getattr(self._local, "store", None)
        if s is None:
            from kbs.store import Store

            s = self._local.store = Store(self.url, create=False)
        return s

    def generation(self) -> tuple:
        """Which plans the knowledge base holds and when each was built (re-read at most
        every :data:`GENERATION_TTL_S`): part of every cache key, so a rebuild shows."""
        now = time.monotonic()
        stamp, gen = self._gen
        if now - stamp < GENERATION_TTL_S:
            return gen
        with self._gen_lock:
            if now - self._gen[0] >= GENERATION_TTL_S:
                gen = tuple((p.id, p.name, p.built_at) for p in self.store.plans())
                self._gen = (time.monotonic(), gen)
            return self._gen[1]

    def _refresh_generations(self) -> None:
        while not self._stop.wait(GENERATION_TTL_S / 2):
            try:
                self._gen = (time.monotonic(),
                             tuple((p.id, p.name, p.built_at) for p in self.store.plans()))
            except Exception:  # noqa: BLE001 - a request re-reads it and reports the error
                self._gen = (0.0, self._gen[1])

    def start(self) -> None:
        """Re-read the generation every half :data:`GENERATION_TTL_S` on a thread of its own,
        so that requests served from memory never wait for it (nor leave the event loop)."""
        if self._refresher is None and self._served_size:
            self._stop.clear()
            self._refresher = threading.Thread(target=self._refresh_generations,
                                               name="cogmap-generation", daemon=True)
            self._refresher.start()

    def stop(self) -> None:
        self._stop.set()
        if self._refresher is not None:
            self._refresher.join(5)
            self._refresher = None

    def fresh_generation(self) -> tuple | None:
        """The generation when read less than :data:`GENERATION_TTL_S` ago, else None."""
        stamp, gen = self._gen
        return gen if stamp and time.monotonic() - stamp < GENERATION_TTL_S else None

    def served(self, path: str, query: bytes) -> bytes | None:
        """The JSON body answered before to this very request (path and query string), while
        the knowledge base's generation is the same; else None."""
        hit = self._served.get((path, query))
        if hit is None:
            return None
        gen = self.fresh_generation()
        return hit[1] if gen is not None and hit[0] == gen else None

    def serve_again(self, path: str, query: bytes, gen: tuple, body: bytes) -> None:
        """Keep a 200 answer for :meth:`served` (at most the cache size; oldest out)."""
        if not self._served_size:
            return
        if len(self._served) >= self._served_size:
            self._served.pop(next(iter(self._served)), None)
        self._served[(path, query)] = (gen, body)

    def profile(self, profile: str | None) -> str:
        from kbs.wayfinding import check_profile

        try:
            return check_profile(self.rules, profile)
        except UserError as e:
            raise BadParameter(str(e)) from None

    # -- listings ----------------------------------------------------------------------

    def buildings(self) -> list[dict]:
        """Every building (its levels lowest first) and every plan on its own as a
        building of one level."""
        store = self.store
        with store.snapshot():
            plans = store.plans()
            out = [{"name": b, "kind": "building",
                    "levels": [self._level(p) for p in store.levels(b)]}
                   for b in sorted({p.building for p in plans if p.building})]
            out += [{"name": p.name, "kind": "plan", "levels": [self._level(p)]}
                    for p in plans if not p.building]
        return out

    def _level(self, p) -> dict:
        rows, cols = p.shape
        return {"plan": p.name, "level": p.level, "elevation_m": p.elevation_m,
                "size_px": [cols, rows], "m_per_px": p.scale.m_per_px,
                "image": f"/api/plans/{p.name}/image.png", "built_at": p.built_at}

    def places(self, plan: str) -> list[dict]:
        from kbs.wayfinding import place_list

        store = self.store
        with store.snapshot():
            return place_list(store, store.plan(plan))

    def suggest(self, text: str, plan: str | None, limit: int) -> dict:
        """Places whose names start with, equal or contain what was typed (the forgiving
        names of ``cogmap ask``), and "did you mean" spellings when nothing matches."""
        from kbs import building_answers as ba
        from kbs.wayfinding import place_list
        from kbs.names import normalize

        store = self.store
        with store.snapshot():
            plans = ba.scope(store, plan)
            want = normalize(text)
            rows: list[tuple[int, dict]] = []
            counts: dict[str, int] = {}
            listed = {p.id: place_list(store, p) for p in plans}
            for entries in listed.values():
                for e in entries:
                    counts[e["name"]] = counts.get(e["name"], 0) + 1
            rank = {"exact": 0, "id": 0, "prefix": 1, "partial": 2, "close": 3}
            for info in plans:
                by_id = {(e["kind"], e["id"]): e for e in listed[info.id]}
                by_key = {e["id"]: e for e in listed[info.id]}
                seen = set()
                hits = [(h.match, by_key.get(h.key)) for h in store.find_places(info, text)
                        if h.kind != "node"] if want else []
                # as one types: the start of a name, an alias or "NAME on LEVEL"
                on = f" on {info.level}" if info.level else ""
                hits += [("prefix", e) for e in listed[info.id] if want and any(
                    normalize(n).startswith(want)
                    for n in [e["name"], *e["aliases"], e["name"] + on])]
                for match, e in hits:
                    if e is None or (e["kind"], e["id"]) in seen or (e["kind"], e["id"]) \
                            not in by_id or e["kind"] == "node":
                        continue
                    seen.add((e["kind"], e["id"]))
                    ask = e["name"] if counts[e["name"]] == 1 or not info.level else \
                        f"{e['name']} on {info.level}"
                    rows.append((rank.get(match, 2), {
                        "name": e["name"], "ask": ask, "kind": e["kind"], "id": e["id"],
                        "plan": info.name, "level": info.level, "match": match}))
        rows.sort(key=lambda r: (r[0], _kind_rank(r[1]["kind"]), _natural(r[1]["name"]),
                                 r[1]["level"] or ""))
        found = [r for _, r in rows]
        sure = [r for r in found if r["match"] != "close"]
        out = {"query": text, "places": (sure or found)[:limit], "did_you_mean": None}
        if not sure and found:
            names = list(dict.fromkeys(r["name"] for r in found))[:5]
            out["did_you_mean"] = names
        return out

    # -- answers -----------------------------------------------------------------------

    def route(self, plan: str | None, origin: str | None, target: str, profile: str | None
              ) -> bytes:
        """The route answer as JSON bytes (cached; derived once when not stored)."""
        return self.route_of(plan, origin, target, profile)[1]

    def route_of(self, plan, origin, target, profile) -> tuple[tuple, bytes]:
        """``(generation, JSON bytes)`` of :meth:`route`."""
        profile = self.profile(profile)
        gen = self.generation()
        key = ("route", plan, origin, target, profile, self.rules.hash, gen)
        return gen, self.answers.get(key, lambda: self._answer(
            plan, lambda store: _route_ends(store, plan, origin, target), profile))

    def ask(self, plan: str | None, question: str, profile: str | None) -> bytes:
        return self.ask_of(plan, question, profile)[1]

    def ask_of(self, plan, question, profile) -> tuple[tuple, bytes]:
        """``(generation, JSON bytes)`` of :meth:`ask`."""
        profile = self.profile(profile)
        gen = self.generation()
        key = ("ask", plan, question, profile, self.rules.hash, gen)
        return gen, self.answers.get(key, lambda: self._answer(
            plan, lambda store: _question_ends(store, plan, question), profile))

    def cached(self, kind: str, plan: str | None, *args) -> tuple[tuple, bytes] | None:
        """``(generation, body)`` of an answer already in memory (the event loop serves it
        without a worker thread), else None. ``args``: what :meth:`route` / :meth:`ask`
        take after ``plan``."""
        profile = args[-1] or self.rules.default_profile
        gen = self.fresh_generation()
        if profile not in self.rules.profiles or gen is None:
            return None   # checked (and the generation re-read) on a worker thread
        hit = self.answers.peek((kind, plan, *args[:-1], profile, self.rules.hash, gen))
        return (gen, hit[1]) if hit is not None and hit[0] else None

    def _answer(self, plan, resolve, profile: str) -> bytes:
        from kbs import wayfinding

        store = self.store
        with store.snapshot():
            ends = resolve(store)
            if not isinstance(ends, wayfinding.Ends):   # a "where" question
                return _dumps(wayfinding.where_json(store, ends.info, ends.place))
            answer, source = wayfinding.find(store, ends, rules=self.rules, profile=profile)
            out = wayfinding.answer_json(store, ends, answer, source)
            out["profile"] = profile
            out["drawing"] = _drawing(store, ends, answer, self.node_px)
        if self.allow_build:
            wayfinding.keep(store, ends, answer, source, rules=self.rules, profile=profile)
        elif source == "rule engine":
            out["source"] = "rule engine (kept in the server's memory; read-only)"
        return _dumps(out)

    def node_px(self, store, info) -> dict:
        """``{node id: (col, row)}`` of a plan (kept per build: 2/3 of an answer's time
        was reading them)."""
        return self.pictures.get(("nodes", info.id, info.built_at), lambda: {
            g.key: g.px for g in store.graph_nodes(info)[0]})

    def why(self, plan: str | None, origin: str | None, target: str, what: str,
            profile: str | None) -> dict:
        from kbs import wayfinding
        from kbs.explain import explain

        profile = self.profile(profile)
        key = ("why", plan, origin, target, profile, self.rules.hash, self.generation())

        def derive():
            store = self.store
            with store.snapshot():
                ends = _route_ends(store, plan, origin, target)
                answer, source = wayfinding.find_with_firings(store, ends, rules=self.rules,
                                                             profile=profile)
                notes = wayfinding.route_notes(store, ends, answer)
            if self.allow_build:
                wayfinding.keep(store, ends, answer, source, rules=self.rules, profile=profile)
            return ends, answer, source, notes

        ends, answer, source, notes = self.answers.get(key, derive)
        try:
            text = explain(answer, what, notes)
        except ValueError as e:
            raise BadParameter(str(e)) from None
        return {"from_name": ends.origin.place.name, "to_name": ends.target.place.name,
                "what": what, "profile": profile, "source": source,
                "heading": wayfinding.why_heading(ends, source),
                "steps": [s.text for s in answer.steps], "text": text}

    # -- pictures and exports ----------------------------------------------------------

    def plan_png(self, plan: str) -> bytes:
        """The plan's cognitive map picture (rooms tinted, centre lines, doors), the plan
        area only: plan pixel (c, r) is at ((c + 0.5) z - 0.5, ...) of it (kbs.render)."""
        info = self.store.plan(plan)
        return self.pictures.get(("plan", info.id, info.built_at), lambda: self._plan_png(info))

    def _plan_png(self, info) -> bytes:
        import cv2

        from kbs import render

        model = self.store.load_model(info, labels=True)
        image, _ = render.plan_image([model.source, info.image_path], model)
        pic = render.render_route(image, model, None, candidates=False)
        rows, cols = render.picture_size(model.shape, render.zoom_for(model.shape))
        return _png(cv2, pic[:rows, :cols])

    def route_png(self, plan: str | None, origin: str | None, target: str,
                  profile: str | None) -> bytes:
        from kbs import wayfinding

        profile = self.profile(profile)
        key = ("route.png", plan, origin, target, profile, self.rules.hash, self.generation())

        def draw():
            from kbs import render

            store = self.store
            with store.snapshot():
                ends = _route_ends(store, plan, origin, target)
                answer, _ = wayfinding.find(store, ends, rules=self.rules, profile=profile)
            fd, path = tempfile.mkstemp(suffix=".png", dir=self._tmp)
            os.close(fd)
            try:
                if answer.waypoint_levels:
                    render.building_route_png(path, store, answer)
                else:
                    render.route_png(path, store, ends.origin.info, answer)
                return Path(path).read_bytes()
            finally:
                os.unlink(path)

        return self.pictures.get(key, draw)

    def graph(self, plan: str, fmt: str) -> bytes:
        from kbs import export

        store = self.store
        info = store.plan(plan)
        model = store.load_model(info)
        if fmt == "geojson":
            return export.dumps(export.to_geojson(model)).encode()
        return export.to_graphml(model).encode()


def _route_ends(store, plan, origin, target):
    from kbs.wayfinding import route_ends

    return route_ends(store, plan, origin, target)


def _question_ends(store, plan, question):
    from kbs.wayfinding import question_ends

    return question_ends(store, plan, question)[1]


def _drawing(store, ends, answer, node_px) -> list[dict]:
    """For the page: per plan the route walked there (plan pixels) and where each step
    starts, numbered as the text numbers them (1 = the first step)."""
    from kbs.building import split

    info = ends.origin.info
    by_level = {p.level: p for p in store.levels(info.building)} if ends.between else {}
    parts: dict[str, dict] = {}

    def part(level):
        plan = by_level[level] if ends.between else info
        return parts.setdefault(plan.name, {"plan": plan.name, "level": plan.level,
                                            "points_px": [], "steps": [], "_info": plan})

    levels = answer.waypoint_levels or [None] * len(answer.waypoints_px)
    for lv, p in zip(levels, answer.waypoints_px):
        part(lv)["points_px"].append([round(p[0], 2), round(p[1], 2)])
    positions: dict[str, dict] = {}
    for n, step in enumerate(answer.steps, 1):
        if not step.node:
            continue
        lv, key = split(step.node) if ends.between else (None, step.node)
        if ends.between and lv not in by_level:
            continue
        d = part(lv)
        pos = positions.get(d["plan"])
        if pos is None:
            pos = positions[d["plan"]] = node_px(store, d["_info"])
        if key in pos:
            d["steps"].append({"n": n, "px": [round(pos[key][0], 2), round(pos[key][1], 2)],
                               "text": step.text})
    for d in parts.values():
        del d["_info"]
    return list(parts.values())


def _png(cv2, picture) -> bytes:
    ok, buf = cv2.imencode(".png", picture, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:
        raise UserError("cannot encode the picture")
    return buf.tobytes()


def _dumps(obj: Any) -> bytes:
    return json.dumps(obj, ensure_ascii=False, separators=(",", ":")).encode()


def _kind_rank(kind: str) -> int:
    return {"room": 0, "place": 1, "lift": 2, "stairs": 2, "corridor": 3, "door": 4}.get(kind, 5)


def _natural(name: str) -> tuple:
    import re

    return tuple(int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name))


# --------------------------------------------------------------------------- the app

def _text(description: str, *, alias: str | None = None, required: bool = False):
    default = ... if required else None
    return Query(default, alias=alias, min_length=1, max_length=MAX_TEXT,
                 description=description)


def create_app(db: str | None = None, *, allow_build: bool = False, rules_dir: str | None = None,
               cache_size: int = 2048) -> FastAPI:
    """The application over the knowledge base ``db`` (see :func:`kbs.store.database_url`)."""
    svc = Service(db, allow_build=allow_build, rules_dir=rules_dir, cache_size=cache_size)

    @asynccontextmanager
    async def lifespan(app):
        svc.start()
        try:
            yield
        finally:
            svc.stop()

    app = FastAPI(title="cogmap", version=__version__, docs_url=None, redoc_url=None,
                  lifespan=lifespan,
                  description="How do I reach room X? Routes, steps and their reasons from "
                              "a cogmap knowledge base. JSON keys: docs/json.md and "
                              "docs/web.md. Errors: `{\"error\": message}` with 404 (no such "
                              "place, plan or route) or 422 (a bad parameter).")
    app.state.service = svc

    @app.exception_handler(UserError)
    async def user_error(request: Request, e: UserError):
        return JSONResponse({"error": str(e), "status": _status(e)}, status_code=_status(e))

    @app.exception_handler(RequestValidationError)
    async def bad_request(request: Request, e: RequestValidationError):
        problems = []
        for err in e.errors():
            where = ".".join(str(x) for x in err.get("loc", ())[1:]) or "request"
            problems.append(f"parameter {where!r}: {err.get('msg', 'invalid')}")
        return JSONResponse({"error": "; ".join(problems), "status": 422}, status_code=422)

    plan_q = _text("a plan's name, or a level of the building to ask about (default: the "
                   "only building or plan)")
    profile_q = _text("who walks (rules/profiles.toml), e.g. wheelchair")

    # -- pages
    @app.get("/", include_in_schema=False)
    async def index():
        return FileResponse(STATIC / "index.html")

    @app.get("/buildings/{name}", include_in_schema=False)
    async def building_page(name: str):
        return FileResponse(STATIC / "building.html")

    @app.get("/why", include_in_schema=False)
    async def why_page():
        return FileResponse(STATIC / "why.html")

    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    from swagger_ui_bundle import swagger_ui_path

    app.mount("/swagger", StaticFiles(directory=swagger_ui_path), name="swagger")

    @app.get("/docs", include_in_schema=False)
    async def docs():
        return get_swagger_ui_html(openapi_url="/openapi.json", title="cogmap API",
                                   swagger_js_url="/swagger/swagger-ui-bundle.js",
                                   swagger_css_url="/swagger/swagger-ui.css",
                                   swagger_favicon_url="/swagger/favicon-32x32.png")

    # -- API
    @app.get("/api/ping", summary="a bare static answer (the benchmark's baseline)")
    async def ping():
        return {"ok": True}

    @app.get("/api/buildings", summary="the buildings (and plans on their own) with levels")
    def buildings():
        return svc.buildings()

    @app.get("/api/profiles", summary="who may walk: the rule base's profiles")
    async def profiles():
        r = svc.rules
        return {"default": r.default_profile,
                "profiles": [{"name": n, "description": getattr(p, "description", "")}
                             for n, p in r.profiles.items()]}

    @app.get("/api/plans/{plan}/places", summary="every place a question can name "
             "(as `cogmap places --json`)")
    def places(plan: str):
        return svc.places(_path_text(plan))

    @app.get("/api/suggest", summary="places matching what was typed, with did-you-mean")
    def suggest(q: str = _text("what was typed", required=True), plan: str | None = plan_q,
                limit: int = Query(10, ge=1, le=50)):
        return svc.suggest(q, plan, limit)

    @app.get("/api/route", summary="the optimal route (as `cogmap route --json`)")
    async def route(request: Request,
                    to: str = _text("where the route ends", required=True),
                    origin: str | None = _text("where it starts (default: the entrance)",
                                               alias="from"),
                    profile: str | None = profile_q, plan: str | None = plan_q):
        return await _json(svc, request, "route", plan, origin, to, profile)

    @app.get("/api/ask", summary="answer a question (as `cogmap ask --json`)")
    async def ask(request: Request,
                  q: str = _text('the question, e.g. "how do I reach 110"', required=True),
                  profile: str | None = profile_q, plan: str | None = plan_q):
        return await _json(svc, request, "ask", plan, q, profile)

    @app.get("/api/why", summary="why this route, step or door (as `cogmap why`)")
    def why(to: str = _text("where the route ends", required=True),
            origin: str | None = _text("where it starts (default: the entrance)", alias="from"),
            step: int | None = Query(None, ge=1, le=10000, description="why step N"),
            door: bool = Query(False, description="why the target door's ordinal"),
            profile: str | None = profile_q, plan: str | None = plan_q):
        what = "door" if door else f"step {step}" if step is not None else "route"
        return svc.why(plan, origin, to, what, profile)

    @app.get("/api/plans/{plan}/image.png", summary="the plan's cognitive map picture",
             response_class=Response)
    def plan_png(plan: str):
        return Response(svc.plan_png(_path_text(plan)), media_type="image/png")

    @app.get("/api/route.png", summary="the route drawn on the plan (as `cogmap route --png`)",
             response_class=Response)
    def route_png(to: str = _text("where the route ends", required=True),
                  origin: str | None = _text("where it starts", alias="from"),
                  profile: str | None = profile_q, plan: str | None = plan_q):
        return Response(svc.route_png(plan, origin, to, profile), media_type="image/png")

    @app.get("/api/plans/{plan}/graph.geojson", summary="the graph, Nav2 Route Server GeoJSON",
             response_class=Response)
    def graph_geojson(plan: str):
        return Response(svc.graph(_path_text(plan), "geojson"), media_type="application/geo+json")

    @app.get("/api/plans/{plan}/graph.graphml", summary="the graph as GraphML",
             response_class=Response)
    def graph_graphml(plan: str):
        return Response(svc.graph(_path_text(plan), "graphml"), media_type="application/xml")

    return app


def _path_text(text: str) -> str:
    if not 1 <= len(text) <= MAX_TEXT:
        raise BadParameter(f"a plan name has 1 to {MAX_TEXT} characters, not {len(text)}")
    return text


async def _json(svc: Service, request: Request, kind: str, plan, *args) -> Response:
    """A cached answer straight from memory; otherwise found or derived on a worker thread
    (a knowledge-base read or the rule engine must not hold up the event loop). Kept for
    :class:`ServedAgain` to answer the same request again."""
    hit = svc.cached(kind, plan, *args)
    if hit is None:
        hit = await run_in_threadpool(getattr(svc, kind + "_of"), plan, *args)
    gen, body = hit
    svc.serve_again(request.scope["path"], request.scope.get("query_string", b""), gen, body)
    return Response(body, media_type="application/json")


_SERVED_PATHS = frozenset(("/api/route", "/api/ask"))


def asgi(app: FastAPI) -> "ServedAgain":
    """What ``cogmap serve`` runs: ``app`` (:func:`create_app`) behind :class:`ServedAgain`,
    outermost, so that a repeated request skips every layer of the framework."""
    return ServedAgain(app, app.state.service)


class ServedAgain:
    """ASGI middleware: a ``GET /api/route`` or ``/api/ask`` whose path and query string
    were answered before (200, same knowledge-base generation, :meth:`Service.served`) is
    answered from those bytes at once, without routing, parameter validation or a
    response object: what a stored answer costs the server is then less than FastAPI's
    own bare endpoint (docs/benchmarks.md). A query string answered before was valid then
    and means the same now, so nothing is skipped that could change the answer."""

    def __init__(self, app, service: Service):
        self.app = app
        self.service = service
        self.state = getattr(app, "state", None)   # app.state.service, as on the app

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http" and scope["path"] in _SERVED_PATHS and \
                scope["method"] == "GET":
            body = self.service.served(scope["path"], scope.get("query_string", b""))
            if body is not None:
                await send({"type": "http.response.start", "status": 200,
                            "headers": [(b"content-type", b"application/json"),
                                        (b"content-length", str(len(body)).encode())]})
                await send({"type": "http.response.body", "body": body})
                return
        await self.app(scope, receive, send)
