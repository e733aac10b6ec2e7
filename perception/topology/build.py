"""The topology stage in order: branches cleaned, straightened into turnings, doors
attached, rooms linked, places put on the graph, the records assembled
(:func:`build_topology`; the package docstring says what each step does).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from cognitive_map import Scale
from perception.topology.assemble import finish
from perception.topology.branches import (_drop_doorway_spurs, merge_close_junctions, merge_two_way,
                                          refine_junctions)
from perception.topology.builder import _Builder
from perception.topology.doors import attach_doors
from perception.topology.doorways import link_rooms
from perception.topology.geometry import _cum
from perception.topology.places import place_entrances
from perception.topology.records import DoorIn, Point, RoomIn, Topology
from perception.topology.shortcuts import TURNING_THRESHOLD_DEG, add_hall_shortcuts
from perception.topology.turnings import straighten


def build_topology(branches: Sequence[tuple[np.ndarray, int, int]], node_px: np.ndarray,
                   node_degree: np.ndarray, *, scale: Scale, clearance_px: np.ndarray,
                   free: np.ndarray, labels: np.ndarray, space_ids: dict[int, str],
                   corridor_labels: set[int], doors: Sequence[DoorIn], rooms: Sequence[RoomIn],
                   entrances: Sequence[tuple[str, str, Point]] = (), robot_radius_m: float = 0.0,
                   turn_tolerance: float = 0.5, min_turn_deg: float = 15.0,
                   straight_deg: float = 35.0, min_piece_m: float = 1.0,
                   boxes: list | None = None, halls: Sequence[RoomIn] = (),
                   turning_threshold_deg: float = TURNING_THRESHOLD_DEG) -> Topology:
    """Build the model graph (see module doc).

    ``branches``: ``(polyline px (k, 2) float from node u to node v, u, v)`` in full-resolution
    pixels; ``node_px`` (n, 2); ``node_degree`` (n,). ``clearance_px``: free-space distance
    transform (px); ``free``: bool free mask (walls False); ``labels``: int32 space labels;
    ``space_ids``: label -> space id; ``corridor_labels``: labels of corridor spaces.
    ``entrances``: ``(entrance id, name, px)``. ``robot_radius_m``: doorways narrower than
    the robot get no edge. ``turn_tolerance``: Douglas-Peucker tolerance in corridor
    half-widths; ``min_turn_deg``: smallest heading change that is a turning;
    ``straight_deg``: largest bend that continues a corridor run through a junction;
    ``min_piece_m``: isolated centre-line stubs shorter than this are dropped. ``boxes``:
    ``scipy.ndimage.find_objects(labels)`` if already computed. ``halls``: the corridor
    spaces' label points (their poles); one left with no centre line of its own (its
    medial axis pruned away, or narrower than the robot where it is cut to the walkable
    region) while a door opens onto it gets a node there, joined to each of its doors as a
    room's node is (a hall behind a door is still a way to the rooms off it).
    """
    b = _Builder(scale, clearance_px, free, labels, space_ids)
    s = scale.m_per_px
    if boxes is None:  # bounding box of every space, for routes inside rooms
        from scipy import ndimage as ndi
        boxes = ndi.find_objects(labels)
    branches, node_degree = _drop_doorway_spurs(branches, node_px, node_degree, doors, s, clearance_px)
    branches = merge_two_way(branches, node_degree)
    # a lone stub (dead end to dead end, shorter than min_piece_m) is a scrap of corridor
    # space cut off by rooms, not a corridor
    branches = [(p, u, v) for p, u, v in branches
                if not (node_degree[u] <= 1 and node_degree[v] <= 1 and u != v
                        and _cum(np.asarray(p, float))[-1] * s < min_piece_m)]
    branches, node_px = refine_junctions(branches, node_px, node_degree, clearance_px, free)
    branches, node_px, node_degree = merge_close_junctions(branches, node_px, node_degree,
                                                           clearance_px)
    used = {u for _, u, _ in branches} | {v for _, _, v in branches}
    sk_node: dict[int, str] = {}
    for i, deg in enumerate(node_degree):
        if i not in used:
            continue
        kind = "junction" if deg >= 3 else ("dead_end" if deg <= 1 else "waypoint")
        sk_node[i] = b.node(kind, node_px[i])
    turning_info = straighten(b, branches, sk_node, clearance_px, free, robot_radius_m,
                              turn_tolerance, min_turn_deg)
    lined = {b.space_of_edge(e["pts"]) for e in b.edges.values() if e["kind"] == "corridor"}
    at_doors = {x for d in doors for x in d.labels}
    hubs = [h for h in halls if h.label in corridor_labels and h.label not in lined
            and h.label in at_doors]
    hub_labels = frozenset(h.label for h in hubs)
    door_recs = attach_doors(b, doors, corridor_labels, hub_labels, robot_radius_m, boxes)
    room_node = link_rooms(b, door_recs, rooms, robot_radius_m, boxes, hubs=hubs)
    ent_nodes = place_entrances(b, entrances, room_node, corridor_labels, boxes)
    # the way a person walks across an open space, where the graph's way is a detour
    turning_info.update(add_hall_shortcuts(b, door_recs, corridor_labels, robot_radius_m,
                                           turning_threshold_deg))
    # a hall's node is no room's: the space stays a corridor with no room node
    room_node = {k: v for k, v in room_node.items() if k not in hub_labels}
    return finish(b, door_recs, room_node, ent_nodes, turning_info, corridor_labels,
                  straight_deg, robot_radius_m)
