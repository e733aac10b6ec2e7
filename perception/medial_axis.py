"""Stage 4: the medial axis of the walkable space as a graph of pixel branches.

:func:`thin` is a distance-ordered homotopic thinning: free pixels are visited in layers of
increasing distance to the boundary and a pixel is deleted when it is *simple* (deleting it
changes no connectivity, 8-connected foreground / 4-connected background) unless it is an
end point on the ridge of the distance transform. Each layer is processed in the four
``(row % 2, col % 2)`` subfields, whose pixels are never neighbours, so a subfield is
deleted at once without breaking topology. Only the pixels of the current layer (and the
few survivors of earlier ones) are touched, as index arrays, and neighbourhood codes are
updated in place: the cost is proportional to the free area, with no per-pixel Python.
The result is one pixel thin, centred to a pixel, and has the topology of the input.

:func:`skeleton_graph` cuts the skeleton into nodes (end pixels, junction clusters) and
branches (ordered pixel runs between two nodes), using sparse matrices for the pixel
adjacency. :func:`medial_graph` adds spur pruning: a branch from a junction to a dead end
shorter than ``spur_factor`` times the clearance at the junction is noise of the outline,
not a passage.

Pixels are ``(col, row)``; arrays (rows, cols); lengths and clearances here are pixels.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
from scipy import ndimage as ndi
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import depth_first_order

__all__ = ["thin", "SkeletonGraph", "skeleton_graph", "medial_graph"]

# neighbour bit i <-> offset (drow, dcol): N, NE, E, SE, S, SW, W, NW
_DIRS = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))
_KERNEL = np.array([[128, 1, 2], [64, 0, 4], [32, 16, 8]], np.float32)


# Lookup tables over the 256 neighbour codes, derived by _derive_luts() (checked by the
# tests): "simple" as a bit set, "effective" code with redundant diagonals dropped.
_SIMPLE_HEX = "7f8f8f8f80008f8fd505dadad505dadad505050500000505d505dadad505dada"
_EFF_HEX = (
    "000102010405040508090a090405040510111211141514151011121114151415"
    "202122212425242528292a292425242510111211141514151011121114151415"
    "404142414445444548494a494445444550515251545554555051525154555455"
    "404142414445444548494a494445444550515251545554555051525154555455"
    "800182018405840588098a098405840590119211941594159011921194159415"
    "a021a221a425a425a829aa29a425a42590119211941594159011921194159415"
    "404142414445444548494a494445444550515251545554555051525154555455"
    "404142414445444548494a494445444550515251545554555051525154555455")


@lru_cache(maxsize=1)
def _luts() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(simple[256] bool, effective[256] uint8, degree[256] uint8) over neighbour codes.

    ``effective`` drops a diagonal neighbour that is also reached through a common
    4-neighbour (so a staircase is a path, not a chain of junctions); ``degree`` counts
    the effective neighbours."""
    simple = np.unpackbits(np.frombuffer(bytes.fromhex(_SIMPLE_HEX), np.uint8)).astype(bool)
    eff = np.frombuffer(bytes.fromhex(_EFF_HEX), np.uint8).copy()
    deg = np.unpackbits(eff[:, None], axis=1).sum(axis=1).astype(np.uint8)
    return simple, eff, deg


def _derive_luts() -> tuple[np.ndarray, np.ndarray]:
    """The tables from first principles: a pixel is simple when its neighbours form one
    8-connected foreground component and one 4-connected background component touching
    it through a 4-neighbour."""
    simple = np.zeros(256, bool)
    eff = np.zeros(256, np.uint8)
    for code in range(256):
        blk = np.zeros((3, 3), bool)
        for i, (dr, dc) in enumerate(_DIRS):
            blk[1 + dr, 1 + dc] = bool(code >> i & 1)
        _, nf = ndi.label(blk, structure=np.ones((3, 3)))
        bg = ~blk
        bg[1, 1] = False
        lb, _ = ndi.label(bg)  # 4-connected background
        touching = {lb[0, 1], lb[1, 0], lb[1, 2], lb[2, 1]} - {0}
        simple[code] = nf == 1 and len(touching) == 1
        e = code
        for d, a, b in ((1, 0, 2), (3, 2, 4), (5, 4, 6), (7, 6, 0)):
            if code >> d & 1 and (code >> a & 1 or code >> b & 1):
                e &= ~(1 << d)
        eff[code] = e
    return simple, eff


def _codes(img: np.ndarray) -> np.ndarray:
    """Neighbour code (uint8) of every pixel of a 0/1 uint8 image (zero border assumed)."""
    return cv2.filter2D(img, cv2.CV_32F, _KERNEL, borderType=cv2.BORDER_CONSTANT).astype(np.uint8)


def thin(mask: np.ndarray, order: np.ndarray, *, ridge_tol: float = 0.5) -> np.ndarray:
    """One-pixel skeleton of ``mask`` (bool, rows x cols) with the same topology.

    ``order``: float32 distance (pixels) to the mask's boundary; pixels are peeled in
    layers of ``floor(order)``. An end point is kept when it lies on the ridge of
    ``order`` (within ``ridge_tol`` of its 3x3 maximum), so corridors keep their centre
    line to their dead ends while corner branches and outline noise recede.
    """
    simple, eff, deg = _luts()
    h, w = mask.shape
    wp = w + 2
    img = np.zeros((h + 2, wp), np.uint8)
    img[1:-1, 1:-1] = mask
    code = _codes(img).ravel()
    opad = np.zeros((h + 2, wp), np.float32)
    opad[1:-1, 1:-1] = np.where(mask, order, 0)
    ridge = (opad >= cv2.dilate(opad, np.ones((3, 3), np.uint8)) - ridge_tol).ravel()
    # LUT[ridge * 256 + code]: deletable
    end = deg[eff] == 1
    lut = np.concatenate([simple, simple & ~end])
    rid = ridge.astype(np.uint16) << 8

    flat = np.flatnonzero(img)
    if flat.size == 0:
        return np.zeros(mask.shape, bool)
    layer = np.minimum(opad.ravel()[flat], 16000).astype(np.uint16)
    rows, cols = np.divmod(flat, wp)
    # sort key layer*4 + subfield; 16-bit so numpy's stable sort is a radix sort
    key = (layer << 2) | ((rows & 1) << 1 | (cols & 1)).astype(np.uint16)
    srt = np.argsort(key, kind="stable")
    flat = flat[srt]
    key = key[srt]
    nkeys = int(key[-1]) + 1
    bounds = np.searchsorted(key, np.arange(nkeys + 1, dtype=np.uint16))
    offs = np.array([dr * wp + dc for dr, dc in _DIRS], np.int64)
    clear_bit = np.array([~(1 << ((i + 4) % 8)) & 0xFF for i in range(8)], np.uint8)

    carry: list[np.ndarray] = [np.empty(0, np.int64) for _ in range(4)]
    for lay in range(nkeys // 4 + 1):
        cand = []
        for s in range(4):
            k = lay * 4 + s
            new = flat[bounds[k]:bounds[k + 1]] if k < nkeys else flat[:0]
            cand.append(np.concatenate([carry[s], new]) if carry[s].size else new)
        # a subfield needs a look only when its codes may have changed since its last one:
        # deleting pixels of one subfield changes the codes of the other three only
        dirty = [True] * 4
        for _ in range(64):
            changed = 0
            for s in range(4):
                c = cand[s]
                if c.size == 0 or not dirty[s]:
                    continue
                dirty[s] = False
                dl = lut[rid[c] | code[c]]
                d = c[dl]
                if d.size:
                    changed += d.size
                    for i in range(8):
                        code[d + offs[i]] &= clear_bit[i]
                    cand[s] = c[~dl]
                    dirty = [True] * 4
                    dirty[s] = False
            if not changed:
                break
        carry = cand
    out = np.zeros((h + 2) * wp, bool)
    for s in range(4):
        out[carry[s]] = True
    return out.reshape(h + 2, wp)[1:-1, 1:-1]


@dataclass
class SkeletonGraph:
    """A skeleton cut into nodes and branches.

    ``node_px`` float (n, 2) ``(col, row)`` (a junction cluster's mean pixel);
    ``node_degree`` int (n,) number of branch ends at the node (1 dead end, >= 3 junction,
    2 a node kept to cut a loop); ``branches`` list of ``(u, v, px)`` with ``px`` int (k, 2)
    ``(col, row)`` the branch pixels ordered from node u to node v (nodes excluded);
    ``mask`` the skeleton it was built from.
    """

    node_px: np.ndarray
    node_degree: np.ndarray
    branches: list[tuple[int, int, np.ndarray]]
    mask: np.ndarray

    def polyline(self, b: int) -> np.ndarray:
        """Branch ``b`` from node u to node v, both included, float (k, 2) ``(col, row)``."""
        u, v, px = self.branches[b]
        return np.vstack([self.node_px[u][None], px.astype(float), self.node_px[v][None]])


def _components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected components of the graph on vertices 0..n-1 with edges ``a[i]-b[i]``: each
    vertex labelled with the smallest vertex of its component (the order
    scipy.sparse.csgraph.connected_components numbers them in), by hooking roots onto
    smaller ones and pointer jumping: a few vector steps, no sparse matrix to build."""
    lab = np.arange(n)
    while a.size:
        la, lb = lab[a], lab[b]
        diff = la != lb
        if not diff.any():
            break
        la, lb = la[diff], lb[diff]
        np.minimum.at(lab, np.maximum(la, lb), np.minimum(la, lb))
        while True:
            nxt = lab[lab]
            if np.array_equal(nxt, lab):
                break
            lab = nxt
    return lab


def skeleton_graph(skel: np.ndarray, forced: np.ndarray | None = None) -> SkeletonGraph:
    """Nodes and branches of a one-pixel skeleton (bool rows x cols), see
    :class:`SkeletonGraph`. ``forced`` (bool, same shape) marks pixels that must be nodes;
    a cycle without any node gets one node on it."""
    _, eff_lut, deg_lut = _luts()
    h, w = skel.shape
    wp = w + 2
    img = np.zeros((h + 2, wp), np.uint8)
    img[1:-1, 1:-1] = skel
    flat = np.flatnonzero(img)
    n = flat.size
    if n == 0:
        return SkeletonGraph(np.zeros((0, 2)), np.zeros(0, int), [], skel)
    eff = eff_lut[_codes(img).ravel()[flat]]
    deg = deg_lut[eff]
    rows, cols = np.divmod(flat, wp)
    px = np.stack([cols - 1, rows - 1], axis=1)

    # pixel links (each once: E, SE, S, SW)
    a_list, b_list = [], []
    for bit in (2, 3, 4, 5):
        has = np.flatnonzero(eff >> bit & 1)
        dr, dc = _DIRS[bit]
        tgt = flat[has] + dr * wp + dc
        a_list.append(has)
        b_list.append(np.searchsorted(flat, tgt))
    la = np.concatenate(a_list)
    lb = np.concatenate(b_list)

    node = deg != 2
    if forced is not None:
        fpad = np.zeros((h + 2, wp), bool)
        fpad[1:-1, 1:-1] = forced
        node |= fpad.ravel()[flat]
    # node clusters: components over node-node links
    nn = node[la] & node[lb]
    comp = _components(n, la[nn], lb[nn])
    node_idx = np.flatnonzero(node)
    cl_ids, cl_of = np.unique(comp[node_idx], return_inverse=True)
    ncl = cl_ids.size
    cluster = np.full(n, -1, np.int64)
    cluster[node_idx] = cl_of
    cnt = np.bincount(cl_of, minlength=ncl)
    node_px = np.stack([np.bincount(cl_of, px[node_idx, 0], ncl), np.bincount(cl_of, px[node_idx, 1], ncl)],
                       axis=1) / np.maximum(cnt, 1)[:, None]

    # branches: components over branch-branch links
    br = ~node
    bb = br[la] & br[lb]
    bcomp = _components(n, la[bb], lb[bb])
    # branch pixel <-> node cluster attachments
    m1 = br[la] & node[lb]
    m2 = node[la] & br[lb]
    att_pix = np.concatenate([la[m1], lb[m2]])
    att_cl = np.concatenate([cluster[lb[m1]], cluster[la[m2]]])
    bidx = np.flatnonzero(br)
    if bidx.size:
        lab_with_att = np.unique(bcomp[att_pix]) if att_pix.size else np.empty(0, int)
        all_labs = np.unique(bcomp[bidx])
        lonely = np.setdiff1d(all_labs, lab_with_att)
        if lonely.size:  # pure cycles: put a node on each and start again
            labs, first = np.unique(bcomp[bidx], return_index=True)
            pick = bidx[first[np.isin(labs, lonely)]]
            fmask = np.zeros(skel.shape, bool) if forced is None else forced.copy()
            fmask[px[pick, 1], px[pick, 0]] = True
            return skeleton_graph(skel, fmask)

    # degree of each cluster = number of attachments
    node_degree = np.bincount(att_cl, minlength=ncl).astype(int)

    branches: list[tuple[int, int, np.ndarray]] = []
    if bidx.size:
        # one start pixel per branch: an attached pixel (paths always have one)
        o = np.lexsort((att_pix, bcomp[att_pix]))
        ap, ac = att_pix[o], att_cl[o]
        labs_sorted = bcomp[ap]
        first_pos = np.flatnonzero(np.r_[True, labs_sorted[1:] != labs_sorted[:-1]])
        starts = ap[first_pos]
        # DFS from a super source through every start pixel: each branch comes out in order
        src = n
        ga = np.concatenate([la[bb], np.full(starts.size, src)])
        gb = np.concatenate([lb[bb], starts])
        g = coo_matrix((np.ones(ga.size, np.int8), (ga, gb)), shape=(n + 1, n + 1)).tocsr()
        order = depth_first_order(g, src, directed=False, return_predecessors=False)[1:]
        olab = bcomp[order]
        srt = np.argsort(olab, kind="stable")
        order, olab = order[srt], olab[srt]
        cut = np.flatnonzero(np.r_[True, olab[1:] != olab[:-1], True])
        # attachments per branch pixel
        att_by_pix: dict[int, list[int]] = {}
        for p_, c_ in zip(ap.tolist(), ac.tolist()):
            att_by_pix.setdefault(p_, []).append(c_)
        for j in range(cut.size - 1):
            seq = order[cut[j]:cut[j + 1]]
            s_att = att_by_pix.get(int(seq[0]), [])
            e_att = att_by_pix.get(int(seq[-1]), [])
            if not s_att:
                continue
            u = s_att[0]
            if seq.size == 1:
                v = s_att[1] if len(s_att) > 1 else u
            else:
                v = e_att[0] if e_att else u
            branches.append((u, v, px[seq]))
    # direct node-node adjacency between clusters cannot happen (they merge), so done
    return SkeletonGraph(node_px, node_degree, branches, skel)


#: a spur whose tip keeps this share of its junction's clearance is never pruned
KEEP_CLEARANCE = 0.8


def _branch_len(px: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    pts = np.vstack([a[None], px.astype(float), b[None]])
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def medial_graph(mask: np.ndarray, order: np.ndarray, clearance_px: np.ndarray, *,
                 keep: np.ndarray | None = None, spur_factor: float = 1.5,
                 rounds: int = 4) -> SkeletonGraph:
    """Thin ``mask`` (see :func:`thin`, ordered by ``order``), keep only the skeleton
    pixels inside ``keep`` (the robot-centre region: a passage narrower than the robot
    is cut there), build the graph and prune spurs: a branch between a dead end and a
    junction shorter than ``spur_factor`` x the junction's clearance (``clearance_px`` at
    the junction, pixels) is removed. Repeated ``rounds`` times, since pruning can leave
    new short spurs.

    The work is done on the mask's bounding box (one pixel wider, cut at even rows and
    columns so the thinning's subfields are the same): the result is that of the whole
    image, shifted back."""
    full_shape = mask.shape
    rows = np.flatnonzero(mask.any(axis=1))
    r0 = c0 = 0
    if rows.size:
        r0, r1 = max(0, int(rows[0]) - 1) & ~1, min(full_shape[0], int(rows[-1]) + 2)
        cols = np.flatnonzero(mask[r0:r1].any(axis=0))
        c0, c1 = max(0, int(cols[0]) - 1) & ~1, min(full_shape[1], int(cols[-1]) + 2)
        if (r1 - r0) * (c1 - c0) < 0.9 * mask.size:
            mask, order, clearance_px = mask[r0:r1, c0:c1], order[r0:r1, c0:c1], clearance_px[r0:r1, c0:c1]
            keep = keep[r0:r1, c0:c1] if keep is not None else None
        else:
            r0 = c0 = 0
    g = _medial_graph(mask, order, clearance_px, keep, spur_factor, rounds)
    if mask.shape == full_shape:
        return g
    skel = np.zeros(full_shape, bool)
    skel[r0:r0 + mask.shape[0], c0:c0 + mask.shape[1]] = g.mask
    shift = np.array([c0, r0])
    return SkeletonGraph(g.node_px + shift, g.node_degree,
                         [(u, v, px + shift) for u, v, px in g.branches], skel)


def _medial_graph(mask, order, clearance_px, keep, spur_factor, rounds) -> SkeletonGraph:
    skel = thin(mask, order)
    if keep is not None:
        skel &= keep
    g = skeleton_graph(skel)
    for _ in range(rounds):
        drop = []
        for u, v, px in g.branches:
            du, dv = g.node_degree[u], g.node_degree[v]
            if (du == 1) == (dv == 1) or max(du, dv) < 3:
                continue
            j = u if dv == 1 else v
            tip = v if dv == 1 else u
            jc = g.node_px[j]
            cj = float(clearance_px[int(round(jc[1])), int(round(jc[0]))])
            tc = g.node_px[tip]
            ct = float(clearance_px[int(round(tc[1])), int(round(tc[0]))])
            length = _branch_len(px, g.node_px[u], g.node_px[v])
            # a spur into a corner or a notch narrows to its tip; one that keeps the
            # junction's clearance to its end, over half of it or more, is the hall going on
            # (a wide hall's open end, where its doors are), not a bulge of the wall (a stub
            # of a few pixels is skeleton noise either way)
            if ct >= KEEP_CLEARANCE * cj and length >= 0.5 * cj:
                continue
            if length < spur_factor * cj:
                drop.append((px, tip))
        if not drop:
            break
        skel = skel.copy()
        for px, tip in drop:
            if px.size:
                skel[px[:, 1], px[:, 0]] = False
            t = g.node_px[tip]
            skel[int(round(t[1])), int(round(t[0]))] = False
        # a stub pixel left at the junction is a spur itself and goes in the next round
        g = skeleton_graph(skel)
    return g
