"""Stage 5: from the centre-line branches to the cognitive map's nodes and edges.

Input is a :class:`~perception.medial_axis.SkeletonGraph` of the corridors' walkable space
(in full-resolution pixels), the clearance image, the space labels and the doorways.
Output: :class:`cognitive_map` nodes, edges, turnings, junctions, doors, corridors.

* **Turnings**: each branch is simplified with Douglas-Peucker at a tolerance of
  ``turn_tolerance`` x its median clearance (so pixel zig-zag and scan noise are not
  turns, at any orientation); simplified vertices closer together than a corridor width
  are one corner; a corner whose heading changes by at least ``min_turn_deg`` becomes a
  turning node, placed where the straight stretches before and after it intersect.
* **Junctions**: skeleton nodes where three or more branches meet; **dead ends**: where
  one does. A dead-end edge is extended along its last heading to the end wall (stopping
  half a pixel short), so corridor lengths run wall to wall; the extension is left out
  of the edge's ``min_clearance_m`` (nobody needs to stand against the end wall).
* **Doors**: each doorway on a corridor is projected onto the nearest centre-line edge of
  that corridor; all doors on an edge split it in order, the first piece keeping the
  edge's id and direction. ``offset_m`` is the distance from the original edge's ``u``;
  ``side`` is :func:`cognitive_map.side_of` for walking that edge ``u -> v``. A door
  between two rooms gets a node at its centre.
* **Rooms**: a node at the room's label point (annotated, else its pole of
  inaccessibility), joined to each door node by a ``doorway`` edge (door node -> door
  centre -> room node; routed around walls inside the room where the straight line is
  not free). Doorways narrower than the robot get no edge.
* **Corridors**: maximal runs of corridor edges, continued through two-way nodes and
  straight on through junctions (``straight_deg``).

Pixels are ``(col, row)`` floats; metres via :class:`cognitive_map.Scale`.

The stage is split by what each step does: :mod:`~perception.topology.branches` (junctions
refined, spurs dropped), :mod:`~perception.topology.turnings` (straight stretches, corners,
dead-end caps), :mod:`~perception.topology.doors` (where doors attach),
:mod:`~perception.topology.doorways` (room nodes and doorway edges),
:mod:`~perception.topology.places` (entrances and named places),
:mod:`~perception.topology.assemble` and :mod:`~perception.topology.corridors` (the model's
records and the corridor runs), on :mod:`~perception.topology.geometry` and the graph under
construction (:mod:`~perception.topology.builder`). :func:`build_topology` runs them in
order; this package's names below are the public API.
"""

from perception.topology.build import build_topology
from perception.topology.geometry import simplify
from perception.topology.records import DoorIn, RoomIn, Topology

__all__ = ["DoorIn", "RoomIn", "build_topology", "simplify", "Topology"]
