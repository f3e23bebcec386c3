"""Drawing a configuration: spherocylinders to scale in the sheared cell.

The square central cell (0 <= x < L, -L/2 <= y < L/2, where positions are kept) is drawn with
every particle and those of its Lees-Edwards images (row k shifted by k gamma L in x) that reach
into it, clipped to the cell, so a particle crossing the boundary shows its pieces on both sides.
The sheared unit cell spanned by (L, 0) and (gamma L, L) is outlined dashed.  Particles are
coloured by size (small/big) or by the number of touching neighbours (computed from the
geometry, geometry.contacts); the optional force network draws a line between the centres of
touching particles (to the nearest image), its width proportional to |F| = (1/d)(1 - r/d).
"""
import numpy as np
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.patches import Polygon, Rectangle

from . import geometry
from . import plotting as pl


def _images(conf):
    """(particle index, dx, dy) of every image that reaches into the central cell.

    Row k of images is shifted by (k gamma L + m L, k L); with |gamma| <= 1/2, m in -2..2
    covers every image that can touch the cell.
    """
    L, gamma = conf["L"], conf["gamma"]
    x, y = np.asarray(conf["x"]), np.asarray(conf["y"])
    ext = np.asarray(conf["A"]) + np.asarray(conf["R"])
    out = []
    for k in (-1, 0, 1):
        for m in (-2, -1, 0, 1, 2):
            sx, sy = k * gamma * L + m * L, k * L
            cx, cy = x + sx, y + sy
            hit = (cx + ext > 0) & (cx - ext < L) & (cy + ext > -L / 2) & (cy - ext < L / 2)
            out += [(int(i), sx, sy) for i in np.flatnonzero(hit)]
    return out


def draw(conf, ax=None, color_by="size", forces=False, title=None, pairs=None):
    """Draw `conf` (dict L, gamma, x, y, theta, R, A) into ax; returns (fig, ax, pairs)."""
    if ax is None:
        fig, axes = pl.figure(1, 1, width=6.0, height=5.6)
        ax = axes[0, 0]
    fig = ax.figure
    L, gamma = conf["L"], conf["gamma"]
    R, A, th = (np.asarray(conf[k]) for k in ("R", "A", "theta"))
    pairs = geometry.contacts(conf) if pairs is None else pairs
    clip = Rectangle((0, -L / 2), L, L, transform=ax.transData)
    polys, idx = [], []
    for i, sx, sy in _images(conf):
        polys.append(geometry.outline(conf["x"][i] + sx, conf["y"][i] + sy, th[i], R[i], A[i]))
        idx.append(i)
    idx = np.array(idx, dtype=int)
    if color_by == "contacts":
        z = geometry.contact_numbers(conf, pairs)
        top = max(int(z.max()), 1)
        import matplotlib.pyplot as plt

        cmap = plt.get_cmap("viridis", top + 1)
        coll = PolyCollection(polys, array=z[idx], cmap=cmap, clim=(-0.5, top + 0.5),
                              edgecolors="k", linewidths=0.3)
        cb = fig.colorbar(coll, ax=ax, ticks=range(0, top + 1), fraction=0.046, pad=0.02)
        cb.set_label("touching neighbours")
    elif color_by == "size":
        big = R[idx] > R.min() * (1 + 1e-9)
        face = np.where(big[:, None], np.array([[0.95, 0.6, 0.3, 1.0]]),
                        np.array([[0.4, 0.6, 0.9, 1.0]]))
        coll = PolyCollection(polys, facecolors=face, edgecolors="k", linewidths=0.3)
    else:
        raise ValueError(f"color_by must be 'size' or 'contacts', not '{color_by}'")
    ax.add_collection(coll)
    coll.set_clip_path(clip)  # after add_collection, which would set the axes patch
    if forces and len(pairs["i"]):
        ok = ~pairs["crossed"]
        pos = np.stack([conf["x"], conf["y"]], -1)
        ri, rj = pos[pairs["i"][ok]], pos[pairs["j"][ok]]
        shift = pairs["shift"][ok]
        mag = pairs["magnitude"][ok]
        w = 3.0 * mag / mag.max() if mag.size and mag.max() > 0 else mag
        # The bond from i to the nearest image of j, and the same bond from j's side (they
        # differ when it crosses the boundary; clipping shows each part once).
        segs = list(zip(ri, rj + shift)) + list(zip(rj, ri - shift))
        w = np.concatenate([w, w])
        lc = LineCollection(segs, linewidths=w, colors="crimson")
        ax.add_collection(lc)
        lc.set_clip_path(clip)
    ax.add_patch(Rectangle((0, -L / 2), L, L, fill=False, lw=1.0, ec="k"))
    shear = np.array([[0, -L / 2], [L, -L / 2], [L + gamma * L, L / 2], [gamma * L, L / 2]])
    shear[:, 0] -= gamma * L / 2
    ax.add_patch(Polygon(shear, closed=True, fill=False, ls="--", lw=0.7, ec="gray"))
    pad = 0.05 * L + abs(gamma) * L / 2
    ax.set_xlim(-pad, L + pad), ax.set_ylim(-L / 2 - 0.05 * L, L / 2 + 0.05 * L)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x$ [$2R_s$]"), ax.set_ylabel(r"$y$ [$2R_s$]")
    nc = int((~pairs["crossed"]).sum())
    ax.set_title(title or f"N = {len(conf['x'])}, L = {L:.4g}, gamma = {gamma:.3f}, "
                          f"{nc} contacts", fontsize=8)
    return fig, ax, pairs
