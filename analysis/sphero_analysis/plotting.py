"""Common figure helpers: the Agg backend, one look for all figures, error bars that flag points
whose error estimate is not converged, and saving as PNG and PDF.

Flag: a point whose combined error is not converged (some member task's blocking analysis did
not converge) is drawn with its usual marker plus a red ring, and the legend gains an entry
"error not converged"; figures say the same in their tables.
"""
import os

import matplotlib

matplotlib.use("Agg")
import functools  # noqa: E402

import matplotlib.mathtext  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

UNCONVERGED_LABEL = "error not converged"
MARKERS = "osD^v<>phH*"

# Speed: matplotlib (3.6) caches parsed math strings ($10^{-4}$ tick labels, axis labels) per
# renderer, and every saved file has a new renderer, so a figure set re-parses the same strings
# thousands of times (most of its run time).  One cache shared by all renderers of an output
# type returns the same parse results (they depend only on the string, dpi, font and type).
_Parser = matplotlib.mathtext.MathTextParser
if hasattr(_Parser, "_parse_cached") and hasattr(_Parser._parse_cached, "__wrapped__"):
    _parse_uncached = _Parser._parse_cached.__wrapped__
    _by_type = {}

    @functools.lru_cache(4096)
    def _parse_shared(output_type, s, dpi, prop):
        parser = _by_type.setdefault(output_type, _Parser(
            {"vector": "path", "raster": "agg"}[output_type]))
        return _parse_uncached(parser, s, dpi, prop)

    def _parse_cached(self, s, dpi, prop):
        return _parse_shared(self._output_type, s, dpi, prop)

    _Parser._parse_cached = _parse_cached

plt.rcParams.update({
    "figure.dpi": 100, "savefig.dpi": 150, "font.size": 9, "axes.labelsize": 10,
    "legend.fontsize": 7, "legend.frameon": False, "lines.markersize": 4,
    "errorbar.capsize": 1.5,
})

GDOT_LABEL = r"$\dot\gamma$ [$t_0^{-1}$]"
PHI_LABEL = r"packing fraction $\phi$"
PHI_REL_LABEL = r"$\phi/\phi_J$"
STRESS_UNIT = r"[$k_e/(2R_s)^2$]"
VISC_UNIT = r"[$k_e t_0/(2R_s)^2$]"


def colors(n, cmap="viridis"):
    cm = plt.get_cmap(cmap)
    return [cm(x) for x in (np.linspace(0.0, 0.9, n) if n > 1 else [0.3])]


def figure(nrows=1, ncols=1, width=3.4, height=2.6, **kw):
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), squeeze=False,
                             **kw)
    return fig, axes


def errorbar(ax, x, y, yerr=None, converged=None, label=None, color=None, marker="o",
             filled=True, line=True, **kw):
    """Error bars with unconverged points ringed in red; NaNs are left out."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    yerr = None if yerr is None else np.asarray(yerr, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return None
    order = np.argsort(x[ok])
    xs, ys = x[ok][order], y[ok][order]
    es = None if yerr is None else np.nan_to_num(yerr[ok][order])
    h = ax.errorbar(xs, ys, yerr=es, marker=marker, color=color, label=label,
                    ls="-" if line else "none", lw=0.8,
                    mfc=None if filled else "white", **kw)
    if converged is not None:
        bad = ~np.asarray(converged, bool)[ok][order]
        if bad.any():
            ax.plot(xs[bad], ys[bad], ls="none", marker="o", ms=8, mfc="none", mec="red",
                    mew=0.8, label=UNCONVERGED_LABEL if not _has_flag(ax) else None)
    return h


def _has_flag(ax):
    return any(line.get_label() == UNCONVERGED_LABEL for line in ax.get_lines())


def vline(ax, x, label=None, **kw):
    if x is not None and np.isfinite(x):
        ax.axvline(x, ls="--", color="gray", lw=0.8, label=label, **kw)


def hline(ax, y, **kw):
    ax.axhline(y, ls="--", color="gray", lw=0.8, **kw)


def legend(ax, outside=None, **kw):
    """A legend if anything is labelled, right of the axes when it has more than four entries
    (or outside=True), so that it never hides data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        if outside is None:
            outside = len(handles) > 4
        if outside:
            kw.pop("ncol", None)
            kw = dict(dict(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=6), **kw)
        ax.legend(**kw)


def save(fig, outdir, name):
    """Write name.png and name.pdf into outdir; returns the two paths."""
    os.makedirs(outdir, exist_ok=True)
    fig.tight_layout()
    paths = []
    for ext in ("png", "pdf"):
        p = os.path.join(outdir, f"{name}.{ext}")
        fig.savefig(p)
        paths.append(p)
    plt.close(fig)
    return paths


def fmt_alpha(a):
    return rf"$\alpha={a:g}$"


def fmt_gdot(g):
    m, e = f"{g:.0e}".split("e")
    e = int(e)
    return rf"$\dot\gamma={m}\times10^{{{e}}}$" if m != "1" else rf"$\dot\gamma=10^{{{e}}}$"


def fmt_phi(p):
    return rf"$\phi={p:g}$"


def panel_label(ax, text):
    ax.text(0.02, 0.97, text, transform=ax.transAxes, va="top", ha="left", fontsize=9)
