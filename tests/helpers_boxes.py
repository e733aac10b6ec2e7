"""A plan drawn box by box for topology tests: a free mask and its space labels.

Pixels row/col; a box is cols ``c0..c1`` and rows ``r0..r1`` (exclusive ends), all free and
given space label ``k``."""

from __future__ import annotations

import numpy as np


def box_canvas(shape: tuple[int, int]):
    """``(free, labels, box)``: an empty bool mask and int32 labels of ``shape``, and
    ``box(c0, c1, r0, r1, k)`` that frees a box and labels it ``k``."""
    free = np.zeros(shape, bool)
    lab = np.zeros(shape, np.int32)

    def box(c0, c1, r0, r1, k):
        free[r0:r1, c0:c1] = True
        lab[r0:r1, c0:c1] = k

    return free, lab, box


def gapped_model(free, lab, gaps, spaces_of, rooms, corridors, entrance, *, name: str,
                 m_per_px: float, robot_m: float, label_px=None):
    """A plan model from a box canvas (:func:`box_canvas`) whose spaces are still closed:
    ``gaps`` ``(c0, c1, r0, r1, k)`` are the door openings cut through the walls (freed and
    labelled ``k``, the room's), ``spaces_of[i]`` the two space labels door ``i`` joins (0.9 m
    doors), ``rooms`` {label: name}, ``corridors`` {label: (name, label point px)} (the
    corridor spaces, centre lines through them), ``entrance`` its point (px, on a corridor).
    The real stages run on it (:func:`perception.pipeline.centre_lines`,
    :func:`perception.topology.build_topology`). ``label_px`` overrides rooms' label points
    (default: the room's box centroid). Returns ``(model, topology, door centres px, room
    label points px)``; pixels ``(col, row)``."""
    import cv2

    from cognitive_map import Entrance, PlanModel, Scale, Space
    from perception.pipeline import centre_lines
    from perception.topology import DoorIn, RoomIn, build_topology

    thin = lab.copy()
    for a, z, p, q, k in gaps:
        free[p:q, a:z] = True
        lab[p:q, a:z] = k
    centre = [((a + z) / 2, (p + q) / 2) for a, z, p, q, _ in gaps]
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = np.isin(thin, list(corridors))
    node_px, node_deg, branches = centre_lines(corr, m_per_px,
                                               walkable=(clear * m_per_px >= robot_m) & corr)
    label_pt = {k: tuple(float(v) for v in np.argwhere(thin == k).mean(axis=0)[::-1])
                for k in rooms}
    label_pt.update(label_px or {})
    scale = Scale(m_per_px, free.shape[0])
    doors = [DoorIn(c, 0.9, tuple(spaces_of[i])) for i, c in enumerate(centre)]
    top = build_topology(branches, node_px, node_deg, scale=scale, clearance_px=clear, free=free,
                         labels=lab, space_ids={i: f"S{i}" for i in range(1, int(lab.max()) + 1)},
                         corridor_labels=set(corridors), doors=doors,
                         rooms=[RoomIn(k, f"S{k}", n, label_pt[k]) for k, n in rooms.items()],
                         entrances=[("EN1", "entrance", entrance)], robot_radius_m=robot_m)
    spaces = {f"S{k}": Space(f"S{k}", "room", n, k, label_pt[k], 5.0, (), (), top.room_nodes[k])
              for k, n in rooms.items()}
    for k, (n, p) in corridors.items():
        spaces[f"S{k}"] = Space(f"S{k}", "corridor", n, k, p, 10.0)
    ent = Entrance("EN1", "entrance", entrance, top.entrance_nodes["EN1"])
    model = PlanModel(name=name, source="<test>", shape=free.shape, scale=scale,
                      robot_radius_m=robot_m, nodes=top.nodes, edges=top.edges, doors=top.doors,
                      spaces=spaces, corridors=top.corridors, turnings=top.turnings,
                      junctions=top.junctions, entrances={"EN1": ent}, labels=lab)
    return model, top, centre, label_pt
