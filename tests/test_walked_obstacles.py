"""The walker keeps out of what stands in a space (issue 9's bar: no stored route crosses a
wall line of the drawing). Rooms are stored whole, furniture and free-standing pillars or
partitions given to the room they stand in (issue 13), so the label image alone would let
the walked path run through them; the obstacles ride along in the stored label image and
the walked path is pulled taut around them."""

from __future__ import annotations

import numpy as np

from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from kbs.store import Store, decode_labels_png, encode_labels_png, png16_pixel
from kbs.store.labels_png import decode_obstacles_png
from perception.pipeline import perceive_array
from perception.synth.halls import pillared_hall

from helpers_graph import segments_crossing


def test_obstacles_ride_in_the_label_image_and_old_images_have_none():
    rng = np.random.default_rng(0)
    labels = rng.integers(0, 40, (37, 53)).astype(np.int32)
    obstacles = rng.random((37, 53)) < 0.2
    data = encode_labels_png(labels, obstacles)
    assert np.array_equal(decode_labels_png(data), labels)
    assert np.array_equal(decode_obstacles_png(data), obstacles & (labels > 0))
    r, c = np.argwhere(obstacles & (labels > 0))[0]
    assert png16_pixel(data, int(c), int(r)) == labels[r, c]
    plain = encode_labels_png(labels)
    assert decode_obstacles_png(plain) is None
    assert np.array_equal(decode_labels_png(plain), labels)



def test_the_walked_path_goes_round_the_pillars_a_hall_is_stored_with(tmp_path):
    """Two rows of pillars in an 8 m hall: the pillars are part of the hall's space in the
    label image (its area is the hall's), obstacles to the walker; every route's walked
    path, derived or read back from the knowledge base, passes none of them."""
    img, plan = pillared_hall(3, 8.0, 2)
    m = perceive_array(img, plan.truth["m_per_px"], plan.annotations, name="hall")
    ob = np.asarray(m.obstacles, bool)
    pillars = img < 128
    hall = next(s for s in m.spaces.values() if s.kind == "corridor")
    on_pillars = ob & pillars
    assert on_pillars.sum() >= 0.9 * (pillars & (np.asarray(m.labels) == hall.label)).sum() > 0
    ent = next(e.node for e in m.entrances.values())
    rooms = [s for s in m.spaces.values() if s.kind == "room"]
    answers = infer_routes(m, [(ent, s.node) for s in rooms], load_rules())
    assert answers and all(segments_crossing(ob, a.waypoints_px) == [] for a in answers)
    # through the store: the same obstacles come back, and so does the walk round them
    db = f"sqlite:///{tmp_path / 'kb.db'}"
    st = Store(db)
    st.save_plan(m)
    back = st.load_model("hall", labels=True)
    assert np.array_equal(np.asarray(back.obstacles, bool), ob)
    assert np.array_equal(np.asarray(back.labels), np.asarray(m.labels))
    again = infer_routes(back, [(ent, s.node) for s in rooms[:5]], load_rules())
    assert all(segments_crossing(ob, a.waypoints_px) == [] for a in again)
