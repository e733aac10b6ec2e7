"""The stored label image's extra pixels: free specks apart from the segmented free space,
clutter standing apart from the walls, and an occupancy map's furniture, each given to
the space beside it (docs/rooms.md, "The stored label image")."""

from __future__ import annotations

import cv2
import numpy as np

from perception.rooms.fill import _fill_holes_near


def attach_stray_free(labels: np.ndarray, free: np.ndarray, m_per_px: float,
                      reach_m: float = 1.0, clutter_m: float = 4.0,
                      clutter: np.ndarray | None = None,
                      furniture: list | None = None) -> np.ndarray:
    """``labels`` (int32, rows x cols; 0 = no space) with two kinds of pixels no space held
    given to the space beside them, in place:

    * free pixels apart from the segmented free space (scan noise in a wall, a pixel boxed
      in by furniture): the label of the nearest labelled pixel within ``reach_m`` (farther
      ones stay 0);
    * clutter: obstacle components under ``clutter_m`` across standing apart from every
      wall (furniture, small unknown patches, scan specks standing in a room; the ROSE²
      idea: what is not structure is part of the room it stands in, as the ground truth
      draws rooms): the label of the nearest labelled pixel within ``clutter_m / 2``.
      Walls, and furniture standing against a wall, belong to the wall's component and
      stay 0. ``clutter``: that mask (:attr:`Segmentation.clutter`), when known; else it is
      found here, among the obstacles around ``labels``' spaces.
    * ``furniture`` (:func:`perception.wall_lines.furniture_pieces`, or None): an
      occupancy map's grey shapes thicker than a wall, standing against a wall or not:
      each piece whole the label most labelled pixels around it carry (a piece with none
      around it: the nearest labelled pixel within ``clutter_m / 2``, as clutter).

    ``free`` bool (rows, cols). The pixels are found in 64 px tiles, so only windows around
    them are transformed."""
    if clutter is None:
        from perception.wall_lines import clutter_mask, structure

        clutter = clutter_mask(labels > 0, structure(labels > 0, m_per_px, clutter_m))
    # (clutter is not free, so no space holds it yet)
    if furniture:
        clutter = clutter | _give_furniture(labels, furniture)
    _fill_holes_near(labels, clutter, clutter_m / 2 / m_per_px)
    at = np.flatnonzero(free.ravel() & (labels.ravel() == 0))
    if at.size:
        # most specks touch a space within a few pixels: the largest label in a window
        # of 4 px (0.2 m at 5 cm) around each settles them; the rest look for their
        # nearest space
        rows, cols = labels.shape
        k = min(4, max(1, int(reach_m / m_per_px)))
        rr, cc = np.divmod(at, cols)
        d = np.arange(-k, k + 1)
        wr = np.clip(rr[:, None, None] + d[None, :, None], 0, rows - 1)
        wc = np.clip(cc[:, None, None] + d[None, None, :], 0, cols - 1)
        got = labels[wr, wc].reshape(at.size, -1).max(axis=1)
        np.put(labels, at, got)  # (in place, whatever the strides)
        rest = at[got == 0]
        if rest.size:
            hole = np.zeros(labels.shape, bool)
            hole.ravel()[rest] = True
            _fill_holes_near(labels, hole, reach_m / m_per_px)
    return labels


def _give_furniture(labels: np.ndarray, pieces) -> np.ndarray:
    """Each piece of furniture (``(row0, col0, mask)``,
    :func:`perception.wall_lines.furniture_pieces`) takes, whole where no space holds it
    yet, the label most of the labelled pixels around it carry (in place): the room it
    stands in is the one it faces, even against a wall thinner than the piece is deep,
    where the room behind the wall is nearer to its far pixels. Returns the pixels of the
    pieces with no labelled pixel around them (bool (rows, cols), for the nearest-space
    fill)."""
    rest = np.zeros(labels.shape, bool)
    one = np.ones((3, 3), np.uint8)
    for r0, c0, piece in pieces:
        r1, c1 = r0 + piece.shape[0], c0 + piece.shape[1]
        lab = labels[r0:r1, c0:c1]
        around = lab[cv2.dilate(piece.view(np.uint8), one).view(bool) & ~piece]
        around = around[around > 0]
        hole = piece & (lab == 0)
        if around.size:
            lab[hole] = np.bincount(around).argmax()
        else:
            rest[r0:r1, c0:c1] |= hole
    return rest
