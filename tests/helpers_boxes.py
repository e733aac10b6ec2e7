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
