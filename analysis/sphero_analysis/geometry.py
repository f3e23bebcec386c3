"""Spherocylinder geometry for drawings and checks (SPEC section 1), vectorised with numpy.

- Nearest Lees-Edwards image of j seen from i: with d = r_i - r_j,
  k = round(dy / L); dy -= k L; dx -= k gamma L; dx -= L round(dx / L).
- Shortest spine-spine distance r: 0 when the spines cross (tested first, since the endpoint
  formula gives a spurious positive distance then), otherwise the smallest of the four
  endpoint-to-segment distances.  Closest points P_i, P_j and n = (P_i - P_j) / r.
- i and j touch when r < d = R_i + R_j; the force on i is F = (1/d)(1 - r/d) n.

This is independent of the C++ kernel (a plain re-implementation of the stated rules), so a
drawing shows the contacts the rules define, and tests can compare the two.
"""
import numpy as np


def nearest_image(dx, dy, L, gamma):
    """(dx, dy) = r_i - r_j reduced to the nearest Lees-Edwards image of j."""
    dx = np.asarray(dx, dtype=float).copy()
    dy = np.asarray(dy, dtype=float).copy()
    k = np.round(dy / L)
    dy -= k * L
    dx -= k * gamma * L
    dx -= L * np.round(dx / L)
    return dx, dy


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _point_segment(px, py, cx, cy, ux, uy, A):
    """Closest point on segment c + t u (|t| <= A) to p: (qx, qy, dist)."""
    t = np.clip((px - cx) * ux + (py - cy) * uy, -A, A)
    qx, qy = cx + t * ux, cy + t * uy
    return qx, qy, np.hypot(px - qx, py - qy)


def spine_distance(ci, ui, Ai, cj, uj, Aj):
    """Shortest distance between spines i (centre ci, unit direction ui, half-length Ai) and j.

    Arrays broadcast (shape [..., 2] for points/directions).  Returns (r, Pi, Pj, crossed):
    closest points on the spines, and whether they cross (r = 0 then; Pi = Pj = the crossing).
    """
    ci, ui, cj, uj = (np.asarray(a, dtype=float) for a in (ci, ui, cj, uj))
    Ai, Aj = np.asarray(Ai, dtype=float), np.asarray(Aj, dtype=float)
    shape = np.broadcast_shapes(ci.shape[:-1], ui.shape[:-1], cj.shape[:-1], uj.shape[:-1],
                                Ai.shape, Aj.shape)
    cix, ciy = np.broadcast_to(ci[..., 0], shape), np.broadcast_to(ci[..., 1], shape)
    uix, uiy = np.broadcast_to(ui[..., 0], shape), np.broadcast_to(ui[..., 1], shape)
    cjx, cjy = np.broadcast_to(cj[..., 0], shape), np.broadcast_to(cj[..., 1], shape)
    ujx, ujy = np.broadcast_to(uj[..., 0], shape), np.broadcast_to(uj[..., 1], shape)
    Ai, Aj = np.broadcast_to(Ai, shape), np.broadcast_to(Aj, shape)

    best_r = np.full(shape, np.inf)
    Pix, Piy = np.zeros(shape), np.zeros(shape)
    Pjx, Pjy = np.zeros(shape), np.zeros(shape)
    for sgn in (-1.0, 1.0):
        # End of i against segment j.
        ex, ey = cix + sgn * Ai * uix, ciy + sgn * Ai * uiy
        qx, qy, r = _point_segment(ex, ey, cjx, cjy, ujx, ujy, Aj)
        m = r < best_r
        best_r = np.where(m, r, best_r)
        Pix, Piy = np.where(m, ex, Pix), np.where(m, ey, Piy)
        Pjx, Pjy = np.where(m, qx, Pjx), np.where(m, qy, Pjy)
        # End of j against segment i.
        ex, ey = cjx + sgn * Aj * ujx, cjy + sgn * Aj * ujy
        qx, qy, r = _point_segment(ex, ey, cix, ciy, uix, uiy, Ai)
        m = r < best_r
        best_r = np.where(m, r, best_r)
        Pix, Piy = np.where(m, qx, Pix), np.where(m, qy, Piy)
        Pjx, Pjy = np.where(m, ex, Pjx), np.where(m, ey, Pjy)

    # Crossing: proper intersection of the two lines within both segments, or collinear overlap.
    wx, wy = cjx - cix, cjy - ciy
    den = _cross(uix, uiy, ujx, ujy)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = _cross(wx, wy, ujx, ujy) / den
        t = _cross(wx, wy, uix, uiy) / den
    proper = (np.abs(den) > 1e-12) & (np.abs(s) <= Ai) & (np.abs(t) <= Aj)
    collinear = (np.abs(den) <= 1e-12) & (np.abs(_cross(wx, wy, uix, uiy)) <= 1e-12) & (
        np.abs(wx * uix + wy * uiy) <= Ai + Aj)
    crossed = proper | (collinear & (best_r <= 1e-12))
    Xx = np.where(proper, cix + np.nan_to_num(s) * uix, Pix)
    Xy = np.where(proper, ciy + np.nan_to_num(s) * uiy, Piy)
    best_r = np.where(crossed, 0.0, best_r)
    Pix, Piy = np.where(crossed, Xx, Pix), np.where(crossed, Xy, Piy)
    Pjx, Pjy = np.where(crossed, Xx, Pjx), np.where(crossed, Xy, Pjy)
    return best_r, np.stack([Pix, Piy], -1), np.stack([Pjx, Pjy], -1), crossed


def contacts(conf, chunk=256):
    """All touching pairs of a configuration (dict with L, gamma, x, y, theta, R, A).

    Returns a dict of arrays over the pairs: i, j (i < j), r, d, n (unit vector from j to i),
    Pi, Pj (closest spine points; Pj in the frame of i's nearest image of j), force (on i),
    shift (the image shift r_j(image) - r_j), and `crossed` (pairs whose spines cross: r = 0, an
    unphysical configuration; they are reported, never given a force).
    """
    x, y = np.asarray(conf["x"], float), np.asarray(conf["y"], float)
    th = np.asarray(conf["theta"], float)
    R, A = np.asarray(conf["R"], float), np.asarray(conf["A"], float)
    L, gamma = float(conf["L"]), float(conf["gamma"])
    N = x.size
    ux, uy = np.cos(th), np.sin(th)
    reach = A + R
    out = {k: [] for k in ("i", "j", "dx", "dy")}
    for start in range(0, N, chunk):
        ii = np.arange(start, min(N, start + chunk))
        dx, dy = nearest_image(x[ii, None] - x[None, :], y[ii, None] - y[None, :], L, gamma)
        near = np.hypot(dx, dy) < reach[ii, None] + reach[None, :]
        near &= ii[:, None] < np.arange(N)[None, :]
        a, b = np.nonzero(near)
        out["i"].append(ii[a]), out["j"].append(b)
        out["dx"].append(dx[a, b]), out["dy"].append(dy[a, b])
    i, j = np.concatenate(out["i"]).astype(int), np.concatenate(out["j"]).astype(int)
    dx, dy = np.concatenate(out["dx"]), np.concatenate(out["dy"])
    ci = np.stack([x[i], y[i]], -1)
    cj = ci - np.stack([dx, dy], -1)  # the nearest image of j
    r, Pi, Pj, crossed = spine_distance(ci, np.stack([ux[i], uy[i]], -1), A[i],
                                        cj, np.stack([ux[j], uy[j]], -1), A[j])
    d = R[i] + R[j]
    touch = (r < d) | crossed
    with np.errstate(invalid="ignore", divide="ignore"):
        n = (Pi - Pj) / r[:, None]
    mag = (1.0 / d) * (1.0 - r / d)
    force = np.where(crossed[:, None], np.nan, n * mag[:, None])
    shift = cj - np.stack([x[j], y[j]], -1)
    sel = touch
    return {"i": i[sel], "j": j[sel], "r": r[sel], "d": d[sel], "n": n[sel], "Pi": Pi[sel],
            "Pj": Pj[sel], "force": force[sel], "magnitude": np.where(crossed, np.nan, mag)[sel],
            "shift": shift[sel], "crossed": crossed[sel]}


def contact_numbers(conf, pairs=None):
    """Touching neighbours per particle (each touching pair counts once for each particle)."""
    pairs = contacts(conf) if pairs is None else pairs
    N = len(conf["x"])
    return np.bincount(pairs["i"], minlength=N) + np.bincount(pairs["j"], minlength=N)


def outline(cx, cy, theta, R, A, points_per_cap=25):
    """Polygon of the spherocylinder outline (stadium): [n, 2] counter-clockwise (an odd
    number of points per cap puts one exactly on each tip)."""
    u = np.array([np.cos(theta), np.sin(theta)])
    e = np.array([-np.sin(theta), np.cos(theta)])
    a = np.linspace(-np.pi / 2, np.pi / 2, points_per_cap)
    right = (A + R * np.cos(a))[:, None] * u + (R * np.sin(a))[:, None] * e
    left = (-A - R * np.cos(a))[:, None] * u + (-R * np.sin(a))[:, None] * e
    return np.vstack([right, left]) + np.array([cx, cy])


def image_shifts(L, gamma):
    """The 9 image offsets (row k in {-1, 0, 1} shifted by k gamma L, columns m L)."""
    return [(m * L + k * gamma * L, k * L) for k in (-1, 0, 1) for m in (-1, 0, 1)]
