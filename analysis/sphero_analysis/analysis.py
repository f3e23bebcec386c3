"""The whole analysis of a dataset: state points, Herschel-Bulkley fits, phi_J(alpha), scaling
scans and the quantities at jamming, computed once and shared by all figures and tables.

Choices (also in analysis/README.md):
- phi_J(alpha) used for dashed lines, phi/phi_J axes and "at phi_J" quantities is the one from
  the pressure's yield stress p0 (the paper's Sec. III A 3), for every alpha alike.
- Cross-alpha figures at a fixed rate (the paper: gdot = 1e-6; theta_minus at 1e-5) use, at each
  phi, that rate if simulated, else the smallest larger rate there (the paper's footnote: at low
  phi larger rates, where the stress no longer depends on gdot); such points are drawn open.
- "At phi ~ phi_J": the simulated packing nearest phi_J; "lowest rate": the smallest simulated
  gdot of that alpha.
"""
from dataclasses import dataclass, field

import numpy as np

from . import jamming, rheology_fits, scaling
from .combine import StatePoints
from .errors import MissingDataError


@dataclass
class Options:
    hb_gdot_max: float = 1e-4
    gdot_compare: float = 1e-6
    gdot_theta: float = 1e-5
    scaling_alphas: tuple = (4.0,)
    scaling_window: tuple = (0.88, 0.911)
    scaling_gdot_range: tuple = (1e-5, 1e-4)
    scaling_quote: float = 4e-5
    alphas: tuple = ()   # per-alpha figures for these (empty: all)
    extra: dict = field(default_factory=dict)


class Analysis:
    def __init__(self, ds, options=None, log=print):
        self.ds = ds
        self.opt = options or Options()
        self.sp = StatePoints(ds)
        self.log = log
        self.hb = {}        # (quantity, alpha) -> (fits, skipped)
        self.onset = {}     # (quantity, alpha) -> OnsetFit or str (why not)
        self.scans = {}     # alpha -> ScalingScan or str
        for q in ("p", "sigma"):
            if not ds.has(q):
                continue
            for a in self.all_alphas():
                fits, skipped = rheology_fits.hb_fits(self.sp, a, q, self.opt.hb_gdot_max)
                self.hb[(q, a)] = (fits, skipped)
                try:
                    self.onset[(q, a)] = rheology_fits.onset_fit(a, fits, q)
                except MissingDataError as e:
                    self.onset[(q, a)] = str(e)
        for a in self.opt.scaling_alphas:
            if self.no_data_reason(a):
                self.scans[a] = (self.no_data_reason(a) + "; --scaling-alphas chooses the "
                                 "alphas of the scaling fit")
                continue
            try:
                self.scans[a] = scaling.scan(self.sp, a, self.opt.scaling_window,
                                             self.opt.scaling_gdot_range, self.opt.scaling_quote)
            except MissingDataError as e:
                self.scans[a] = str(e)

    # --- selections -------------------------------------------------------------------------
    def all_alphas(self):
        """Every asphericity in the task table, finished or not."""
        return np.unique(self.sp.alpha)

    def no_data_reason(self, alpha):
        """'' if alpha has finished tasks, else a sentence naming what is pending there."""
        if self.sp.where(alpha=alpha).size:
            return ""
        with_data = ", ".join(f"{x:g}" for x in self.sp.alphas()) or "none"
        if not np.any(np.isclose(self.sp.alpha, alpha, rtol=1e-9, atol=0)):
            there = ", ".join(f"{x:g}" for x in self.all_alphas())
            return (f"alpha {alpha:g}: no tasks in the inputs (alphas there: {there}; with "
                    f"data: {with_data})")
        return (f"alpha {alpha:g}: no finished tasks (alphas with data: {with_data})"
                + self.sp.describe_unfinished(alpha=alpha))

    def alphas(self):
        """Asphericities of the per-alpha figures: all in the table (or those asked for)."""
        al = self.all_alphas()
        if self.opt.alphas:
            al = np.array([a for a in al if np.any(np.isclose(a, self.opt.alphas))])
        return al

    def phi_J(self, alpha, quantity="p"):
        """(phi_J, error) from the yield stress of `quantity`, or None if that fit is missing."""
        o = self.onset.get((quantity, alpha))
        if isinstance(o, rheology_fits.OnsetFit) and o.fit.success:
            return o.fit["phi_J"], o.fit.error("phi_J")
        return None

    def phi_J_reason(self, alpha, quantity="p"):
        """Why alpha has no phi_J, as a sentence that starts with 'alpha <value>:'."""
        o = self.onset.get((quantity, alpha))
        if o is None:
            return f"alpha {alpha:g}: no {quantity} data"
        if isinstance(o, str):
            return o
        return f"alpha {alpha:g}: the phi_J fit did not succeed ({o.fit.message})"

    def rates(self, alpha):
        return np.unique(self.sp.gdot[self.sp.where(alpha=alpha)])

    def lowest_rate(self, alpha):
        r = self.rates(alpha)
        if r.size == 0:
            raise MissingDataError(f"alpha {alpha:g}: no finished tasks")
        return float(r[0])

    def along_phi(self, alpha, gdot, name):
        """(phi, Combined) of `name` at fixed (alpha, gdot), sorted by phi."""
        pts = self.sp.where(alpha=alpha, gdot=gdot)
        pts = pts[np.argsort(self.sp.phi[pts])]
        return self.sp.phi[pts], self.sp.scalar(name, pts), pts

    def at_fixed_rate(self, alpha, gdot, name):
        """(phi, Combined, used_gdot) at gdot, or the smallest larger rate where gdot is absent."""
        idx = self.sp.where(alpha=alpha)
        pts = []
        for phi in np.unique(self.sp.phi[idx]):
            here = self.sp.where(alpha=alpha, phi=phi)
            g = self.sp.gdot[here]
            exact = here[np.isclose(g, gdot, rtol=1e-9)]
            if exact.size:
                pts.append(exact[0])
            elif np.any(g > gdot):
                pts.append(here[g > gdot][np.argmin(g[g > gdot])])
        pts = np.array(pts, dtype=int)
        return self.sp.phi[pts], self.sp.scalar(name, pts), self.sp.gdot[pts]

    def unfinished_note(self, alpha=None):
        """'N unfinished tasks left out: key (status), ...' for the given alpha, or ''."""
        idx = np.flatnonzero(~self.ds.finished)
        if alpha is not None:
            idx = idx[np.isclose(self.ds.alpha[idx], alpha)]
        if idx.size == 0:
            return ""
        shown = ", ".join(self.ds.describe_task(i) for i in idx[:4])
        more = f" and {idx.size - 4} more" if idx.size > 4 else ""
        return f"{idx.size} unfinished task(s) left out: {shown}{more}"

    def at_jamming(self, alpha, name, skip_lowest=0):
        pj = self.phi_J(alpha)
        if pj is None:
            raise MissingDataError(f"no phi_J: {self.phi_J_reason(alpha)}")
        return jamming.at_jamming(self.sp, alpha, name, pj[0], pj[1], skip_lowest)
