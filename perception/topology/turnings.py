"""Where a corridor turns: each centre-line branch straightened into stretches, the
corners between them (turning nodes, where the stretches before and after intersect) and
dead ends extended to their end wall.
"""

from __future__ import annotations

import math

import numpy as np

from perception.topology.builder import _Builder
from perception.topology.geometry import (_cum, _fit_line, _line_intersection, _median,
                                          _point_at, _project, _sample, simplify,
                                          value_at)


def straighten(b: _Builder, branches, sk_node: dict[int, str], clearance_px: np.ndarray,
               free: np.ndarray, robot_radius_m: float, turn_tolerance: float,
               min_turn_deg: float) -> dict[str, float]:
    """Each branch as straight stretches (Douglas-Peucker at ``turn_tolerance`` of its
    median clearance), a dead end capped at its end wall, corners of at least
    ``min_turn_deg`` cut into turning nodes; the branches become edges of ``b``. Returns
    turning node id -> its angle (degrees, positive right)."""
    turning_info: dict[str, float] = {}
    r_px = robot_radius_m / b.s
    for pts, u, v in branches:
        pts = np.asarray(pts, float)
        nu, nv = sk_node[u], sk_node[v]
        ends = [end for end in ("v", "u")
                if b.nodes[nv if end == "v" else nu]["kind"] == "dead_end" and u != v]
        cl = _sample(clearance_px, pts, 1.0)
        half = _median(cl) if cl.size else 1.0
        raw = _trim_dead_end_tips(pts, ends, half)
        keep = _simplified(raw, cl, half, r_px, turn_tolerance, clearance_px)
        keep = _drop_end_bends(raw, keep, ends, half, min_turn_deg)
        corner_pts = _corners(raw, keep, half, min_turn_deg, clearance_px, r_px)
        # the straight stretches run into each corner point (its simplified vertices, on
        # the medial axis' rounded corner, are replaced by it)
        vs = [raw[k] for k in keep]
        for p_, _, g0, g1 in reversed(corner_pts):
            vs[g0:g1 + 1] = [np.asarray(p_, float)]
        pts, caps = _cap_dead_ends(b, np.asarray(vs, float), ends, nu, nv, free, clearance_px)
        # --- turnings: corners of the straightened line, cut at their foot on it
        cuts = []
        for px, ang, _, _ in corner_pts:
            _, s_at, _, _ = _project(pts, (float(px[0]), float(px[1])))
            tid = b.node("turning", px)
            turning_info[tid] = ang
            cuts.append((s_at, tid))
        eid = b.edge(nu, nv, pts)
        b.edges[eid]["cap_u"], b.edges[eid]["cap_v"] = caps["u"], caps["v"]
        if cuts:
            # cut at the corner's foot on the centre line; the turning node itself sits
            # where the straight stretches intersect (the corridor's corner)
            b.split(eid, cuts)
    return turning_info


def _trim_dead_end_tips(pts: np.ndarray, ends, half: float) -> np.ndarray:
    """The branch without the last half width before each dead end of ``ends`` ("v", "u"):
    it follows the end's shape (an opening, a door by the end wall), not the corridor's
    line; the cap (:func:`_cap_dead_ends`) replaces it."""
    for end in ends:
        if len(pts) < 3:
            continue
        q = pts if end == "v" else pts[::-1]
        cq = _cum(q)
        if cq[-1] > 3.0 * half:
            q = q[cq <= cq[-1] - half]
            pts = q if end == "v" else q[::-1]
    return pts


def _simplified(pts: np.ndarray, cl: np.ndarray, half: float, r_px: float,
                turn_tolerance: float, clearance_px: np.ndarray) -> np.ndarray:
    """Indices of the vertices kept when the centre line becomes straight stretches:
    Douglas-Peucker at a tolerance tied to the corridor's half width, so pixel zig-zag, scan
    noise and the dents of door openings vanish; tighter if straightening would cut closer
    to a wall than the robot (radius ``r_px``) may go."""
    floor_cl = min(float(cl.min()) if cl.size else 0.0, r_px + 0.5) - 0.5
    keep = np.arange(len(pts))
    for tol in (max(1.0, turn_tolerance * half), max(1.0, 0.25 * half), 0.0):
        keep = simplify(pts, tol) if tol > 0 else np.arange(len(pts))
        ps = pts[keep]
        if tol == 0.0 or float(_sample(clearance_px, ps, 0.5).min()) >= floor_cl:
            break
    return keep


#: a dead end's last bend reaching farther off the corridor's line than this many half
#: widths (one corridor width: a door or an opening in the side wall near the end lies a
#: half width off the line, and the tip's last half width is trimmed) is a leg of the
#: space, not the medial axis' tip drawn toward the opening (_drop_end_bends)
END_BEND_REACH = 2.0


def _drop_end_bends(raw: np.ndarray, keep: np.ndarray, ends, half: float,
                    min_turn_deg: float) -> np.ndarray:
    """``keep`` without a dead end's last stretch bent off the corridor's line (the medial
    axis tip drawn toward a door or an opening near the end wall): that is no corner, the
    cap continues the corridor's line to the wall. A stretch whose end lies more than
    :data:`END_BEND_REACH` half widths (one corridor width) off the line before it is
    kept: such a tip would run through the corridor's side wall, so the space goes on that
    way, a leg of its own (the suite's 1.8 x 5 m hall entered 1 m from its end: the
    line from the door turns into the hall's length, 2.5 m to its dead end after the
    tip's trim; dropped, the hall was a 2 m stub across it and the walker's turn into the
    hall was lost)."""
    for end in ends:
        k = keep if end == "v" else keep[::-1]
        while len(k) >= 3:
            q = raw[k[-3:]]
            last = math.hypot(*(q[2] - q[1]))
            d0, d1 = q[1] - q[0], q[2] - q[1]
            ang = abs(math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)))
            off = abs(d0[0] * d1[1] - d0[1] * d1[0]) / max(math.hypot(*d0), 1e-9)
            if last < 3.0 * half and ang >= min_turn_deg and off <= END_BEND_REACH * half:
                k = k[:-1]
            else:
                break
        keep = k if end == "v" else k[::-1]
    return keep


def _cap_dead_ends(b: _Builder, pts: np.ndarray, ends, nu: str, nv: str, free: np.ndarray,
                   clearance_px: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
    """The line extended at each dead end of ``ends`` to its end wall (the dead-end node
    moved there), and the length (px) of each cap, left out of the edge's clearance."""
    caps = {"u": 0.0, "v": 0.0}
    for end in ends:
        nid = nv if end == "v" else nu
        ext = _extend_to_wall(pts if end == "v" else pts[::-1], free, clearance_px)
        if ext is None:
            continue
        if end == "v":
            pts = np.vstack([pts, ext[None]])
        else:
            pts = np.vstack([ext[None], pts])
        b.nodes[nid]["px"] = (float(ext[0]), float(ext[1]))
        caps[end] = float(np.hypot(*(ext - (pts[-2] if end == "v" else pts[1]))))
    return pts, caps


#: a corner point nearer a wall than this share of its corridor's half width is no corner
#: of the corridor (a square corner's meeting point has the full half width)
CORNER_CLEARANCE = 0.5


def _keeps_clear(clearance_px: np.ndarray, centre: np.ndarray, lines, r_px: float) -> bool:
    """Do the straight ``lines`` (a polyline, px) keep the robot's clearance ``r_px`` (or as
    much as the stretch of ``centre`` line they replace keeps, if less; within half a
    pixel)? The lines to a corner point must not cut a jamb or a wall end the centre line
    bends round."""
    if len(centre) == 0:
        return True
    least = min(float(_sample(clearance_px, centre, 1.0).min()), r_px) - 0.5
    return float(_sample(clearance_px, np.asarray(lines, float), 0.5).min()) >= least


def _corners(raw: np.ndarray, keep: np.ndarray, half: float, min_turn_deg: float,
             clearance_px: np.ndarray, r_px: float):
    """Corners of the simplified polyline ``raw[keep]``: [(corner px, angle, first, last)]
    with first..last the simplified vertices the corner replaces. Simplified
    vertices within a corridor width of each other are one corner. The corner point is
    where lines fitted to the raw centre line before and after it intersect (away from the
    rounded medial axis at the corner itself)."""
    if len(keep) < 3:
        return []
    cum = _cum(raw)
    v = raw[keep]
    sv = cum[keep]
    merge = 2.0 * max(half, 1.0)
    groups: list[list[int]] = []
    for i in range(1, len(keep) - 1):
        if groups and sv[i] - sv[groups[-1][-1]] < merge:
            groups[-1].append(i)
        else:
            groups.append([i])
    out = []
    for g in groups:
        a, z = g[0] - 1, g[-1] + 1
        d0 = v[g[0]] - v[a]
        d1 = v[z] - v[g[-1]]
        ang = math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0[0] * d1[0] + d0[1] * d1[1]))
        if abs(ang) < min_turn_deg:
            continue
        lines = []
        for lo, hi, d in ((sv[a], sv[g[0]] - 1.5 * half, d0), (sv[g[-1]] + 1.5 * half, sv[z], d1)):
            sel = raw[(cum >= lo) & (cum <= hi)]
            if len(sel) >= 3 and hi - lo >= 2.0:
                lines.append(_fit_line(sel))
            else:
                lines.append((v[a] if d is d0 else v[z], d / max(np.hypot(*d), 1e-9)))
        p = _line_intersection(lines[0][0], lines[0][1], lines[1][0], lines[1][1])
        mid = _point_at(raw, 0.5 * (sv[g[0]] + sv[g[-1]]))
        # the stretches' meeting point is the corridor's corner when it lies in the open;
        # in a hall whose centre line loops round pillars it can land on a wall, where
        # no one walks: the centre line's own corner then. It lies up to a corridor width
        # from the rounded centre line, farther at a corner sharper than a right angle:
        # the medial axis leaves each leg cot(alpha / 2) half widths before the corner
        # (alpha the angle between the legs; docs/angles.md), 2.7 at 140
        # degrees, so the corner there is some 2 m from the centre line of a 2 m corridor
        alpha = math.radians(180.0 - min(abs(ang), 179.0))
        reach = 2.0 * max(half, 1.0) * max(1.0, 1.0 / math.tan(alpha / 2.0))
        if p is None or np.hypot(*(p - mid)) > reach or \
                value_at(clearance_px, p) < CORNER_CLEARANCE * half or \
                not _keeps_clear(clearance_px, raw[(cum >= sv[a]) & (cum <= sv[z])],
                                 [v[a], p, v[z]], r_px):
            p = mid
        out.append((p, ang, g[0], g[-1]))
    return out


def _extend_to_wall(pts: np.ndarray, free: np.ndarray, clear: np.ndarray) -> np.ndarray | None:
    """The point where the polyline's last heading meets the wall (half a pixel short), at
    most 2.5 clearances away; None if the tip is not a clean dead end."""
    tip = pts[-1]
    h, w = free.shape
    c_tip = float(clear[min(max(int(round(tip[1])), 0), h - 1), min(max(int(round(tip[0])), 0), w - 1)])
    if c_tip <= 1.0:
        return None
    cum = _cum(pts)
    # heading of the last straight stretch (the line is already simplified)
    back = pts[-2] if len(pts) >= 2 and cum[-1] - cum[-2] >= c_tip else \
        _point_at(pts, max(0.0, cum[-1] - max(4.0, 3.0 * c_tip)))
    d = tip - back
    n = math.hypot(*d)
    if n < 1e-6:
        return None
    d = d / n
    steps = np.arange(0.5, 2.5 * c_tip + 0.5, 0.5)
    q = tip[None] + steps[:, None] * d[None]
    r = np.rint(q[:, 1]).astype(int)
    c = np.rint(q[:, 0]).astype(int)
    inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
    ok = np.zeros(len(q), bool)
    ok[inside] = free[r[inside], c[inside]]
    bad = np.flatnonzero(~ok)
    last = (bad[0] if bad.size else len(q)) - 1
    if last < 0:
        return None
    return q[last]
