"""Herschel-Bulkley fits p = p0 + c gdot^n (and sigma = sigma0 + c' gdot^n') per (alpha, phi),
and the jamming packing phi_J(alpha) from the yield stresses, p0 = c (phi - phi_J)^y.

Herschel-Bulkley.  Internally y = y0 + a (gdot / g_ref)^n with g_ref the geometric mean of the
fitted rates, which keeps a of the order of the data and a and n only weakly correlated; the
paper's c = a g_ref^-n is reported with its error from the covariance (the Jacobian of the change
of variables).  For fixed n the model is linear, so a grid over n solves for (y0, a) exactly and
finds the global minimum to within the grid step before Levenberg-Marquardt refines all three.
Three parameters need at least four rates (dof >= 1).  Like the paper, only fits with y0 >= 0
("physical") are used for phi_J; a fit that failed is never physical.

Yield-stress onset.  p0 = c (phi - phi_J)^y, internally c = b (phi_ref - phi_J)^-y with phi_ref
the largest packing, over the physical fits of one alpha, with phi_J bounded below the smallest
packing used (the power is undefined beyond it).  A grid over phi_J (log-linear fits) gives the
start.  The paper's check, the quadratic p0 = c1 (phi - phi_J) + c2 (phi - phi_J)^2, is fitted
too and reported beside it.
"""
from dataclasses import dataclass

import numpy as np

from .errors import MissingDataError
from .fitting import FitResult, least_squares_fit, two_parameter_grid


def _transform(fit, values, T):
    """The fit with its parameters replaced by `values` and the covariance by T C T^T."""
    with np.errstate(invalid="ignore"):  # an unidentified fit has an infinite covariance
        cov = T @ fit.covariance @ T.T
    return FitResult(fit.names, np.asarray(values), np.sqrt(np.diag(cov)), cov, fit.chi2,
                     fit.dof, fit.n_points, fit.success, fit.message, fit.extra)


def herschel_bulkley(gdot, y, sigma, n_grid=np.linspace(0.02, 2.0, 100)):
    """Fit y = y0 + c gdot^n; FitResult with names (y0, c, n) in the paper's form."""
    g = np.asarray(gdot, dtype=float)
    y = np.asarray(y, dtype=float)
    s = np.asarray(sigma, dtype=float)
    if g.size < 4:
        raise MissingDataError(f"a Herschel-Bulkley fit needs at least 4 strain rates, got "
                               f"{g.size}")
    gref = float(np.exp(np.mean(np.log(g))))
    u = g / gref
    n_grid = np.asarray(n_grid, dtype=float)
    y0s, As, chi2 = two_parameter_grid(np.ones((1, u.size)), u[None, :] ** n_grid[:, None], y, s)
    k = int(np.argmin(chi2))
    y0, a, n = y0s[k], As[k], n_grid[k]

    def resid(p):
        return (p[0] + p[1] * u ** p[2] - y) / s

    def jac(p):
        un = u ** p[2]
        return np.column_stack([np.ones_like(u), un, p[1] * un * np.log(u)]) / s[:, None]

    fit = least_squares_fit(resid, [y0, a, n], ["y0", "a", "n"], jac=jac)
    y0, a, n = fit.values
    c = a * gref ** (-n)
    T = np.array([[1, 0, 0], [0, gref ** (-n), -c * np.log(gref)], [0, 0, 1]])
    out = _transform(fit, [y0, c, n], T)
    out.names = ["y0", "c", "n"]
    out.extra = {"gdot_ref": gref, "a": a}
    return out


def hb_curve(fit, gdot):
    """The fitted Herschel-Bulkley law at `gdot`."""
    return fit["y0"] + fit["c"] * np.asarray(gdot, dtype=float) ** fit["n"]


def power_onset(phi, y0, sigma, grid=200):
    """Fit y0 = c (phi - phi_J)^y; FitResult with names (phi_J, c, y)."""
    x = np.asarray(phi, dtype=float)
    v = np.asarray(y0, dtype=float)
    s = np.asarray(sigma, dtype=float)
    if x.size < 4:
        raise MissingDataError(f"phi_J from the yield stress needs at least 4 packings with a "
                               f"physical Herschel-Bulkley fit, got {x.size}")
    lo, ref = x.min(), x.max()
    span = ref - lo
    pos = v > 0
    # Candidates from far below the data to just below the smallest packing; for each a
    # log-linear fit ln y0 = ln b + y ln t over the positive values, then chi^2 in y0 itself.
    pjs = lo - span * np.geomspace(3.0, 1e-4, grid)
    t = (x[None, :] - pjs[:, None]) / (ref - pjs[:, None])
    if pos.sum() >= 2:
        lb, ys, _ = two_parameter_grid(np.ones((1, pos.sum())), np.log(t[:, pos]),
                                       np.log(v[pos]), s[pos] / v[pos])
        bs = np.exp(lb)
    else:
        bs, ys = np.full(grid, max(v.max(), 1e-300)), np.ones(grid)
    with np.errstate(over="ignore", invalid="ignore"):
        chi2 = np.sum(((bs[:, None] * t ** ys[:, None] - v) / s) ** 2, axis=1)
    chi2 = np.where(np.isfinite(chi2), chi2, np.inf)
    k = int(np.argmin(chi2))
    pj, b, yy = pjs[k], bs[k], ys[k]

    def model_parts(p):
        d = x - p[0]
        D = ref - p[0]
        t = d / D
        return d, D, t, p[1] * t ** p[2]

    def resid(p):
        return (model_parts(p)[3] - v) / s

    def jac(p):
        d, D, t, m = model_parts(p)
        dphij = m * p[2] * (1.0 / D - 1.0 / d)
        return np.column_stack([dphij, t ** p[2], m * np.log(t)]) / s[:, None]

    eps = 1e-9 * max(span, 1e-3)
    fit = least_squares_fit(resid, [pj, b, max(yy, 1e-3)], ["phi_J", "b", "y"], jac=jac,
                            bounds=([-np.inf, 0.0, 0.0], [lo - eps, np.inf, np.inf]))
    pj, b, yy = fit.values
    D = ref - pj
    c = b * D ** (-yy)
    T = np.array([[1, 0, 0], [b * yy * D ** (-yy - 1), D ** (-yy), -c * np.log(D)], [0, 0, 1]])
    out = _transform(fit, [pj, c, yy], T)
    out.names = ["phi_J", "c", "y"]
    out.extra = {"phi_ref": ref}
    return out


def onset_curve(fit, phi):
    d = np.asarray(phi, dtype=float) - fit["phi_J"]
    return np.where(d > 0, fit["c"] * np.abs(d) ** fit["y"], 0.0)


def quadratic_onset(phi, y0, sigma, start=None):
    """Fit y0 = c1 (phi - phi_J) + c2 (phi - phi_J)^2; FitResult with names (phi_J, c1, c2)."""
    x = np.asarray(phi, dtype=float)
    v = np.asarray(y0, dtype=float)
    s = np.asarray(sigma, dtype=float)
    if x.size < 4:
        raise MissingDataError(f"the quadratic phi_J fit needs at least 4 packings, got {x.size}")
    span = x.max() - x.min()
    cands = x.min() - span * np.geomspace(3.0, 1e-4, 200)
    if start is not None and np.isfinite(start):
        cands = np.append(cands, start)
    d = x[None, :] - cands[:, None]
    c1s, c2s, chi2 = two_parameter_grid(d, d * d, v, s)
    # A parabola through zero has two roots; phi_J is the one where y0 starts to rise (c1 > 0).
    k = int(np.argmin(np.where(c1s > 0, chi2, np.inf)))
    pj, c1, c2 = cands[k], c1s[k], c2s[k]

    def resid(p):
        d = x - p[0]
        return (p[1] * d + p[2] * d * d - v) / s

    def jac(p):
        d = x - p[0]
        return np.column_stack([-(p[1] + 2 * p[2] * d), d, d * d]) / s[:, None]

    fit = least_squares_fit(resid, [pj, c1, c2], ["phi_J", "c1", "c2"], jac=jac)
    if fit.success and fit["c1"] < 0 and fit["c2"] != 0:
        # The other root: y0 = c2 d'^2 - c1 d' with d' = phi - (phi_J - c1/c2).
        other = [fit["phi_J"] - fit["c1"] / fit["c2"], -fit["c1"], fit["c2"]]
        fit = least_squares_fit(resid, other, ["phi_J", "c1", "c2"], jac=jac)
    return fit


@dataclass
class HBFit:
    """One Herschel-Bulkley fit at (alpha, phi) of `quantity` ('p' or 'sigma')."""
    alpha: float
    phi: float
    quantity: str
    fit: FitResult
    gdot: np.ndarray
    value: np.ndarray
    error: np.ndarray
    converged: np.ndarray

    @property
    def physical(self):
        return bool(self.fit.success and self.fit["y0"] >= 0)

    @property
    def n_unconverged(self):
        return int((~self.converged).sum())


def hb_fits(sp, alpha, quantity="p", gdot_max=1e-4, min_rates=4):
    """Herschel-Bulkley fits of `quantity` at every phi of `alpha` with >= min_rates rates.

    Uses the combined estimates of the state points with gdot <= gdot_max; returns (fits,
    skipped) where skipped lists (phi, reason) for the packings that could not be fitted.
    """
    fits, skipped = [], []
    everywhere = np.isclose(sp.alpha, alpha, rtol=1e-9, atol=0)  # with and without data
    for phi in np.unique(sp.phi[everywhere]):
        p = sp.where(alpha=alpha, phi=phi)
        p = p[sp.gdot[p] <= gdot_max * (1 + 1e-9)]
        est = sp.scalar(quantity, p)
        ok = np.isfinite(est.value) & np.isfinite(est.error) & (est.error > 0)
        if ok.sum() < min_rates:
            skipped.append((phi, f"alpha {alpha:g}, phi {phi:g}: {p.size} finished strain rates"
                                 f" <= {gdot_max:g}, {ok.sum()} of them with a value and an "
                                 f"error > 0 (need {min_rates})"
                                 + _rates_above(sp, alpha, phi, gdot_max)
                                 + sp.describe_unfinished(alpha=alpha, phi=phi)))
            continue
        order = np.argsort(sp.gdot[p][ok])
        g = sp.gdot[p][ok][order]
        v, e, c = est.value[ok][order], est.error[ok][order], est.converged[ok][order]
        fits.append(HBFit(alpha, phi, quantity, herschel_bulkley(g, v, e), g, v, e, c))
    return fits, skipped


def _rates_above(sp, alpha, phi, gdot_max):
    """'; finished above that limit: 0.0004, 0.001' or '' -- a sweep of fast rates only has
    data here that the limit leaves out, and the message should say so."""
    p = sp.where(alpha=alpha, phi=phi)
    above = np.unique(sp.gdot[p][sp.gdot[p] > gdot_max * (1 + 1e-9)])
    if above.size == 0:
        return ""
    return "; finished above that limit: " + ", ".join(f"{g:g}" for g in above)


@dataclass
class OnsetFit:
    """phi_J of one alpha from the yield stresses y0(phi) of the physical HB fits."""
    alpha: float
    quantity: str
    fit: FitResult
    quadratic: FitResult
    phi: np.ndarray
    y0: np.ndarray
    y0_err: np.ndarray
    n_unconverged: int


def onset_fit(alpha, fits, quantity=None):
    """phi_J from the physical fits among `fits` (all of one alpha and quantity).

    `quantity` names the stress in the message when there are no fits to take it from (a sweep
    without low rates has none for sigma either, and "phi_J from p0" would then be wrong)."""
    phys = [f for f in fits if f.physical]
    q = quantity or (fits[0].quantity if fits else "p")
    if len(phys) < 4:
        raise MissingDataError(
            f"alpha {alpha:g}: phi_J from {q}0 needs >= 4 packings with a physical "
            f"Herschel-Bulkley fit ({q}0 >= 0), found {len(phys)}"
            + (f" (at phi = {', '.join(f'{f.phi:g}' for f in phys)})" if phys else ""))
    phi = np.array([f.phi for f in phys])
    y0 = np.array([f.fit["y0"] for f in phys])
    err = np.array([f.fit.error("y0") for f in phys])
    fit = power_onset(phi, y0, err)
    quad = quadratic_onset(phi, y0, err, start=fit["phi_J"])
    nunc = sum(f.n_unconverged > 0 for f in phys)
    return OnsetFit(alpha, q, fit, quad, phi, y0, err, nunc)
