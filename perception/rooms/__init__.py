"""Doorways and rooms: split the free space of a plan into spaces joined by doorways.

Stage 3 of perception. :func:`segment_spaces` takes a boolean free-space mask and its scale
and returns a :class:`Segmentation`: a label image (0 = not free, 1..n = space), the kind of
every space (``"room"`` or ``"corridor"``) and the doorways between spaces.

Coordinates: pixel ``(col, row)``, origin top-left, the centre of pixel ``(c, r)`` at
``(c, r)``. Lengths are metres in every parameter (``*_m``, ``*_m2``) and pixels in every
result field named ``*_px``; ``m_per_px`` converts.

Method (``docs/rooms.md``):

* **Doors given** (annotations): each door is cut across its narrowest chord through its
  centre (the shortest free run through the centre over all orientations) and the free
  space is labelled into components.
* **Doors detected**: a doorway is a saddle of the Euclidean distance transform (EDT): a
  local minimum of clearance along the centre line between two wider spaces. The watershed
  of the EDT gives one basin per clearance maximum; neighbouring basins are merged from the
  widest connection down (a persistence hierarchy) unless the connection is a doorway (its
  width within ``door_width_m`` and both sides wider by ``door_contrast`` / ``door_rise_m``)
  or a gap too narrow to be a door between two such spaces. Fragments smaller than
  ``min_space_m2`` are then merged into the neighbour they are most widely open to.
  Openings wider than a door (up to ``opening_m``) cut where the narrowing is clear
  (``opening_contrast``), and gaps in straight wall lines (:mod:`perception.wall_lines`)
  cut rooms shallower than their opening (bays); a corridor is not split by them. With
  ``room_seeds_px`` two seeds never end in one space: their basins are kept apart at the
  narrowest place between them.
* **Corridor or room**: a space is a corridor when it is long for its width
  (``area / width**2 >= corridor_elongation``, width = 4 x mean clearance, which is exact
  for a strip), or moderately long with three or more doorways.

Only numpy, scipy and OpenCV; loops run over candidate doorways and regions, never pixels.

The package's modules, by what they do: :mod:`~perception.rooms.segment` (the assembly,
:func:`segment_spaces`), :mod:`~perception.rooms.continuation` (walls made whole across
door-wide gaps first, chords across corridors), :mod:`~perception.rooms.doorways` (saddles,
their chords, cuts and labelling), :mod:`~perception.rooms.openings` (cuts wider than a door: clear
narrowings, wall-line gaps), :mod:`~perception.rooms.given_doors`,
:mod:`~perception.rooms.merging` (fragments across cuts), :mod:`~perception.rooms.kinds`
(corridor or room), :mod:`~perception.rooms.chords` (rays, narrowest chords, sides),
:mod:`~perception.rooms.fill` (labels for cut lines, slits and holes),
:mod:`~perception.rooms.label_image` (the stored label image's specks, clutter and
furniture) and :mod:`~perception.rooms.spaces` (the result types). Their underscored
functions are the package's own; the API is what this module exports.
"""

from perception.rooms.label_image import attach_stray_free
from perception.rooms.segment import segment_spaces
from perception.rooms.spaces import Doorway, Segmentation

__all__ = ["Doorway", "Segmentation", "segment_spaces", "attach_stray_free"]
