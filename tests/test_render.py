"""The route picture shows the route a user was told, and nothing that looks like it elsewhere."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import _handplan
from kbs import render


@pytest.fixture(scope="module")
def plan():
    return _handplan.build()


def _route_mask(picture, model, zoom):
    rows, cols = render.picture_size(model.shape, zoom)
    area = picture[:rows, :cols]
    return np.all(area == np.array(render.ROUTE_BGR, np.uint8), axis=2)


def _distance_to(polyline_px, model, zoom):
    """Distance (picture pixels) of every plan-area picture pixel from the polyline."""
    rows, cols = render.picture_size(model.shape, zoom)
    canvas = np.full((rows, cols), 255, np.uint8)
    pts = np.array([render.to_picture(p, zoom) for p in polyline_px])
    cv2.polylines(canvas, [np.round(pts).astype(np.int32)], False, 0, 1)
    return cv2.distanceTransform(canvas, cv2.DIST_L2, 5), pts


@pytest.mark.parametrize("zoom", [2, None])
def test_route_colour_lies_along_the_waypoints_and_nowhere_else(plan, zoom):
    img, model, answer = plan
    picture = render.render_route(img, model, answer, zoom=zoom)
    z = render.zoom_for(model.shape) if zoom is None else zoom
    mask = _route_mask(picture, model, z)
    dist, pts = _distance_to(answer.waypoints_px, model, z)
    assert mask.sum() > 0
    # nowhere far: the bold line is at most a few pixels wide
    assert dist[mask].max() <= 4 * z + 2
    # along: walking the waypoints every 3 picture pixels, the route colour is right there,
    # except where a node or step marker is drawn on top (near the route's nodes)
    marks = np.array([render.to_picture(model.nodes[n].px, z) for n in answer.nodes])
    samples = []
    for a, b in zip(pts, pts[1:]):
        n = max(1, int(math.dist(a, b) // 3))
        samples += [a + (b - a) * k / n for k in range(n)]
    samples = [p for p in samples if np.hypot(*(marks - p).T).min() > 14 * z]
    assert len(samples) > 50
    hits = 0
    for c, r in samples:
        c, r = int(round(c)), int(round(r))
        hits += bool(mask[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2].any())
    assert hits / len(samples) > 0.97


def test_without_an_answer_no_route_is_drawn(plan):
    img, model, _ = plan
    picture = render.render_route(img, model, None, zoom=1)
    assert not _route_mask(picture, model, 1).any()
    # ... but the medial axis is: its colour lies on the edges' centre lines
    axis = np.all(picture[: model.shape[0], : model.shape[1]] == render.AXIS_BGR, axis=2)
    assert axis.sum() > 100


def test_the_candidate_not_chosen_is_not_drawn_as_the_route(plan):
    img, model, answer = plan
    picture = render.render_route(img, model, answer, zoom=1)
    mask = _route_mask(picture, model, 1)
    # the dead-end arm J -> X is only on the other candidate
    x = model.nodes["X"].px
    j = model.nodes["J"].px
    mid = (int((x[0] + j[0]) / 2), int(x[1]))
    assert not mask[mid[1] - 6: mid[1] + 7, mid[0] - 6: mid[0] + 7].any()
    faint = picture[mid[1], mid[0]].astype(int)
    plain = render.render_route(img, model, answer, zoom=1, candidates=False)[mid[1], mid[0]]
    assert np.abs(faint - plain.astype(int)).sum() > 30  # something drawn there, faintly


def test_doors_are_numbered_per_side_as_the_text_counts_them(plan):
    _, model, answer = plan
    labels = render.route_doors(model, answer)
    # main corridor: A (left), C (right), B (left); after the turn at T the count restarts
    assert labels == [("door-a", "L1"), ("door-c", "R1"), ("door-b", "L2"), ("door-d", "L1")]
    td = answer.target_door
    assert dict(labels)[td.door] == f"{td.side[0].upper()}{td.ordinal}"


@pytest.mark.parametrize("z", [2, 12])  # 12: a picture so tall the panel is enlarged
def test_scale_bar_is_a_round_number_of_metres(plan, z):
    img, model, answer = plan
    picture = render.render_route(img, model, answer, zoom=z)
    cols = render.picture_size(model.shape, z)[1]
    assert picture.shape[1] == cols + render.PANEL_WIDTH * render.panel_scale(
        render.picture_size(model.shape, z)[0])
    panel = picture[:, cols:]
    black = np.all(panel == 0, axis=2)
    row = int(np.argmax(black.sum(axis=1)))  # the bar's solid black edge
    run = np.nonzero(black[row])[0]
    assert run.size > 20
    metres = (run.max() - run.min() + 1) * model.scale.m_per_px / z
    mant = metres / 10 ** math.floor(math.log10(metres))
    assert min(abs(mant - m) for m in (1, 2, 5, 10)) < 0.1


def test_write_png_round_trips(plan, tmp_path):
    img, model, answer = plan
    picture = render.render_route(img, model, answer)
    path = render.write_png(tmp_path / "sub" / "route.png", picture)
    back = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert back is not None and np.array_equal(back, picture)


def test_render_command_draws_the_stored_route(plan, tmp_path, capsys):
    from kbs.cli import main
    from kbs.store import Store

    import dataclasses

    from kbs.rulebase import load_rules

    img, model, answer = plan
    cv2.imwrite(str(tmp_path / "handplan.png"), img)
    db = str(tmp_path / "kb.db")
    # stored as a build stores it: under the rule set in force, between graph nodes
    rules = load_rules()
    answer = dataclasses.replace(answer, origin="E", target="rD", rules_hash=rules.hash)
    Store(db).save_plan(model, [answer], rules_hash=rules.hash,
                        profile=rules.default_profile,
                        image_path=str(tmp_path / "handplan.png"))
    out = tmp_path / "route.png"
    assert main(["render", "-o", str(out), "--from", "Entrance", "--to", "D104",
                 "--zoom", "2", "--db", db]) == 0
    # the stored answer, with the text the step numbers match
    assert "1. Start at Entrance, go 9.8 m along the main corridor." in capsys.readouterr().out
    picture = cv2.imread(str(out), cv2.IMREAD_COLOR)
    mask = _route_mask(picture, model, 2)
    dist, _ = _distance_to(answer.waypoints_px, model, 2)
    assert mask.sum() > 200 and dist[mask].max() <= 10
    # a stage view of the same plan
    fig7 = tmp_path / "fig7.png"
    assert main(["render", "-o", str(fig7), "--stage", "labelled", "--db", db]) == 0
    assert cv2.imread(str(fig7)).shape[:2] == render.picture_size(
        model.shape, render.zoom_for(model.shape))
    # a place that is not there: one line, exit 2, no file
    bad = tmp_path / "bad.png"
    assert main(["render", "-o", str(bad), "--from", "Entranse", "--to", "D104",
                 "--db", db]) == 2
    err = capsys.readouterr().err
    assert "did you mean" in err and "Entrance" in err
    assert not bad.exists()


def test_ask_png_on_a_generated_plan_draws_the_answered_route(tmp_path, capsys):
    """Through the CLI as a user runs it: build a generated office, ask for the room with
    the most turnings, and look for the route in the picture."""
    import json

    from kbs.cli import main
    from kbs.store import Store
    from perception.synth import generate

    plan = generate(layout="office", style="blueprint", seed=1)
    files = plan.write(tmp_path, "office")
    db = str(tmp_path / "kb.db")
    assert main(["build", files["image"], "--annotations", files["annotations"],
                 "--db", db, "-q"]) == 0
    far = max((r for r in plan.truth["routes"] if r["from_kind"] == "entrance"),
              key=lambda r: (r["turns"], r["length_m"]))
    png = tmp_path / "route.png"
    capsys.readouterr()
    assert main(["ask", f"how do I reach {far['to']}?", "--db", db, "--json",
                 "--png", str(png)]) == 0
    answer = json.loads(capsys.readouterr().out)
    model = Store(db, create=False).load_model("office")
    z = render.zoom_for(model.shape)
    picture = cv2.imread(str(png), cv2.IMREAD_COLOR)
    rows, cols = render.picture_size(model.shape, z)
    assert picture.shape[0] >= rows and picture.shape[1] == cols + render.PANEL_WIDTH
    mask = _route_mask(picture, model, z)
    wp = [tuple(p) for p in answer["waypoints_px"]]
    dist, pts = _distance_to(wp, model, z)
    assert mask.sum() > 0 and dist[mask].max() <= 4 * z + 2
    # the route runs the length the answer says: the route-coloured pixels cover the
    # waypoint polyline from end to end (its picture length, within the markers' gaps)
    poly_len = sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))
    covered = (cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, 3) <= 1.5)
    on_line = dist <= 0.75
    assert (covered & on_line).sum() >= 0.8 * poly_len


def test_stage_views_show_the_stage_arrays(plan):
    from kbs import stages

    img, model, _ = plan
    arrays = stages.stage_arrays(img, model)
    fig2 = stages.freespace_view(img, arrays)
    blue = np.all(fig2 == stages.BORDER_BGR, axis=2)
    assert np.array_equal(blue, stages.border_pixels(arrays.walkable))
    assert not (np.all(fig2 == 255, axis=2) & ~arrays.free).any()  # white only where free
    fig6 = stages.centrelines_view(img, arrays)
    coloured = (fig6.max(axis=2).astype(int) - fig6.min(axis=2)) > 60
    near_axis = cv2.dilate(arrays.axis.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    assert coloured.any() and not (coloured & ~near_axis).any()


def test_stage_arrays_are_recomputed_by_perception_on_a_generated_plan():
    from kbs import stages
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate(layout="L", style="blueprint", seed=2)
    model = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations)
    arrays = stages.stage_arrays_for(plan.image, model)
    assert arrays.origin == "perception"
    assert arrays.axis.any() and not (arrays.axis & ~arrays.walkable).any()
    # the model's corridor edges run along the recomputed medial axis (sampled every
    # pixel; stubs to doors and entrances leave it, so most, not all)
    near = cv2.distanceTransform((~arrays.axis).astype(np.uint8), cv2.DIST_L2, 3)
    d = []
    for e in model.edges.values():
        if e.kind != "corridor":
            continue
        for a, b in zip(e.polyline_px, e.polyline_px[1:]):
            n = max(1, int(math.dist(a, b)))
            for k in range(n):
                c, r = a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n
                d.append(near[int(round(r)), int(round(c))])
    assert len(d) > 100 and np.mean(np.array(d) <= 3) > 0.8


def test_a_recomputed_stage_that_misses_the_stored_walkable_region_gives_way(monkeypatch):
    """floor302's freespace view showed a balcony strip as the walkable region: the view's
    recomputation read the colour drawing otherwise than the build. A recomputed region that
    misses most of the stored one gives way to the stored model's arrays."""
    from types import SimpleNamespace

    from kbs import stages
    from perception import pipeline
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate(layout="L", style="blueprint", seed=2)
    model = perceive_array(plan.image, plan.truth["m_per_px"], plan.annotations)
    real = pipeline.main_region

    def strip(*a, **k):          # the recomputation finds only a corner of the plan
        r = real(*a, **k)
        w = np.zeros_like(r.walkable)
        w[:20, :20] = r.walkable[:20, :20]
        return SimpleNamespace(free_main=r.free_main, walkable=w, clearance_px=r.clearance_px)

    monkeypatch.setattr(pipeline, "main_region", strip)
    arrays = stages.stage_arrays_for(plan.image, model)
    assert arrays.origin == "model"
    assert (arrays.walkable == (np.asarray(model.labels) > 0)).all()


def test_big_plans_are_drawn_reduced_and_the_route_stays_on_its_waypoints(plan):
    from kbs import stages

    img, model, answer = plan
    assert render.zoom_for((20000, 9000)) == pytest.approx(render.MAX_PICTURE_SIDE / 20000)
    assert max(render.picture_size((20000, 9000), render.zoom_for((20000, 9000)))) \
        == render.MAX_PICTURE_SIDE
    z = 0.5
    picture = render.render_route(img, model, answer, zoom=z)
    mask = _route_mask(picture, model, z)
    dist, _ = _distance_to(answer.waypoints_px, model, z)
    assert mask.sum() > 50 and dist[mask].max() <= 5
    for stage in stages.STAGES:
        assert stages.stage_picture(stage, img, model, zoom=z).shape[:2] == \
            render.picture_size(model.shape, z)


def test_route_ends_are_named_for_people(plan):
    _, model, _ = plan
    assert render.place_name(model, "rD") == "D104"          # a room node
    assert render.place_name(model, "ent-1") == "Entrance"   # an entrance id
    assert render.place_name(model, "room-c") == "C103"      # a space id
    assert render.place_name(model, "door-b") == "B102 door"  # a named door
    assert render.place_name(model, "J") == "main corridor"  # an unnamed node: its space
    assert render.place_name(model, "nowhere") == "nowhere"


def test_a_label_s_white_halo_hugs_its_letters():
    # the halo around a name must follow the letters: no white ghost letter beside the text
    img = np.full((60, 400, 3), (200, 120, 220), np.uint8)
    render._text(img, "unnamed room WW", (10, 40), 0.7, (60, 60, 60), 1)
    changed = (img != (200, 120, 220)).any(axis=2)
    dark = (img.max(axis=2) < 150)
    near = cv2.dilate(dark.view(np.uint8), np.ones((5, 5), np.uint8)).view(bool)
    assert dark.any() and not (changed & ~near).any()
