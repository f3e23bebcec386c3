"""Critical-scaling fit of the pressure (paper, Sec. III A 2):

    p(phi, gdot) = gdot^q g(x),   x = (phi - phi_J) / gdot^(1/(z nu)),
    ln g(x) = c0 + c1 x + c2 x^2 + c3 x^3 + c4 x^4,

with free phi_J, beta, y and c0..c4, and the exponents tied as in the paper's text:
z nu = beta + y, q = y / (beta + y), 1/(z nu) = 1 / (beta + y).  (These follow from
p0 ~ (phi - phi_J)^y = gdot^q x^y, i.e. y = q z nu, and eta_p ~ (phi_J - phi)^-beta, i.e.
beta = z nu - y; with the paper's beta = 2.98, y = 0.85 they give its quoted q = 0.222 and
1/(z nu) = 0.26.)

Data: the combined p at the state points of one alpha with phi in a window and gdot <= gdot_max.
chi^2 is taken in p with p's errors.  Start: for fixed (phi_J, beta, y), ln p - q ln gdot is
linear in the c_i, so a grid over the three (with weights p / dp) gives a start near the global
minimum; Levenberg-Marquardt then fits all eight parameters, with the analytic Jacobian.
"""
from dataclasses import dataclass

import numpy as np

from .errors import MissingDataError
from .fitting import least_squares_fit, linear_fit

NAMES = ["phi_J", "beta", "y", "c0", "c1", "c2", "c3", "c4"]
ORDER = 4


def exponents(beta, y):
    """(q, 1/(z nu)) from beta and y in the paper's parametrisation."""
    znu = beta + y
    return y / znu, 1.0 / znu


def scaling_variable(phi, gdot, phi_J, beta, y):
    _, s = exponents(beta, y)
    return (np.asarray(phi) - phi_J) / np.asarray(gdot) ** s


def model(params, phi, gdot):
    """p from the scaling form with params in NAMES order."""
    phi_J, beta, y = params[:3]
    q, _ = exponents(beta, y)
    x = scaling_variable(phi, gdot, phi_J, beta, y)
    return np.asarray(gdot) ** q * np.exp(np.polyval(params[3:][::-1], x))


def jacobian(params, phi, gdot):
    """d p / d params (analytic; tests compare it with finite differences)."""
    phi_J, beta, y = params[:3]
    c = np.asarray(params[3:])
    znu = beta + y
    q, s = y / znu, 1.0 / znu
    lg = np.log(gdot)
    x = (phi - phi_J) * np.exp(-s * lg)
    P1 = np.polyval((c[1:] * np.arange(1, ORDER + 1))[::-1], x)  # dP/dx
    m = np.exp(q * lg + np.polyval(c[::-1], x))
    dq_db, dq_dy = -y / znu**2, beta / znu**2
    ds_db = ds_dy = -1.0 / znu**2
    dx_ds = -x * lg
    cols = [m * P1 * (-np.exp(-s * lg)),
            m * (dq_db * lg + P1 * dx_ds * ds_db),
            m * (dq_dy * lg + P1 * dx_ds * ds_dy)]
    cols += [m * x**k for k in range(ORDER + 1)]
    return np.column_stack(cols)


def _grid_start(phi, gdot, p, dp, phi_grid, beta_grid, y_grid):
    lp = np.log(p)
    sl = dp / p
    lg = np.log(gdot)
    best = None
    for pj in phi_grid:
        for b in beta_grid:
            for yy in y_grid:
                q, s = exponents(b, yy)
                x = (phi - pj) * np.exp(-s * lg)
                A = np.vander(x, ORDER + 1, increasing=True)
                c, _, chi2 = linear_fit(A, lp - q * lg, sl)
                if np.isfinite(chi2) and (best is None or chi2 < best[0]):
                    best = (chi2, np.concatenate([[pj, b, yy], c]))
    return best[1]


def scaling_fit(phi, gdot, p, dp, beta_grid=np.linspace(1.0, 5.0, 9),
                y_grid=np.linspace(0.4, 1.8, 8), phi_grid_points=13):
    """Fit the scaling form to (phi, gdot, p +- dp); FitResult with NAMES and q, 1/(z nu)."""
    phi, gdot, p, dp = (np.asarray(a, dtype=float) for a in (phi, gdot, p, dp))
    n = phi.size
    if n < len(NAMES) + 2:
        raise MissingDataError(f"the scaling fit has {len(NAMES)} parameters and needs at "
                               f"least {len(NAMES) + 2} data points, got {n}")
    if np.unique(gdot).size < 3:
        raise MissingDataError(f"the scaling fit needs at least 3 strain rates, got "
                               f"{np.unique(gdot).size}")
    if np.any(p <= 0):
        raise MissingDataError("the scaling fit needs p > 0 at every point used")
    phi_grid = np.linspace(phi.min(), phi.max(), phi_grid_points)
    start = _grid_start(phi, gdot, p, dp, phi_grid, beta_grid, y_grid)

    def resid(params):
        return (model(params, phi, gdot) - p) / dp

    def jac(params):
        return jacobian(params, phi, gdot) / dp[:, None]

    fit = least_squares_fit(resid, start, NAMES, jac=jac)
    if fit.success and (fit["beta"] + fit["y"] <= 0):
        fit.success, fit.message = False, "beta + y <= 0"
    q, s = exponents(fit["beta"], fit["y"])
    # Errors of q and 1/(z nu) from the (beta, y) block of the covariance.
    znu = fit["beta"] + fit["y"]
    C = fit.covariance[1:3, 1:3]
    gq = np.array([-fit["y"], fit["beta"]]) / znu**2
    gs = np.array([-1.0, -1.0]) / znu**2
    fit.extra = {"q": q, "q_err": float(np.sqrt(gq @ C @ gq)),
                 "inv_znu": s, "inv_znu_err": float(np.sqrt(gs @ C @ gs)),
                 "x_min": float(np.min(scaling_variable(phi, gdot, fit["phi_J"], fit["beta"],
                                                        fit["y"]))),
                 "x_max": float(np.max(scaling_variable(phi, gdot, fit["phi_J"], fit["beta"],
                                                        fit["y"])))}
    return fit


@dataclass
class ScalingScan:
    """Scaling fits of one alpha for each gdot_max of a scan."""
    alpha: float
    window: tuple
    gdot_max: np.ndarray
    fits: list           # FitResult or None (too few points) per gdot_max
    reasons: list        # why a fit is None
    n_unconverged: list  # unconverged input points per fit
    quote: int           # index of the quoted gdot_max (nearest to the requested one), or -1


def select_points(sp, alpha, window, gdot_max):
    """State points of `alpha` with window[0] <= phi <= window[1] and gdot <= gdot_max."""
    idx = sp.where(alpha=alpha)
    tol = 1e-9
    m = (sp.phi[idx] >= window[0] - tol) & (sp.phi[idx] <= window[1] + tol)
    m &= sp.gdot[idx] <= gdot_max * (1 + 1e-9)
    return idx[m]


def fit_points(sp, points):
    est = sp.scalar("p", points)
    ok = np.isfinite(est.value) & (est.value > 0) & np.isfinite(est.error) & (est.error > 0)
    return points[ok], est, ok


def scan(sp, alpha, window=(0.88, 0.911), gdot_range=(1e-5, 1e-4), quote=4e-5):
    """Scaling fits for every simulated rate gdot_max in gdot_range (the paper's stability test)."""
    idx = sp.where(alpha=alpha)
    rates = np.unique(sp.gdot[idx])
    gmax = rates[(rates >= gdot_range[0] * (1 - 1e-9)) & (rates <= gdot_range[1] * (1 + 1e-9))]
    if gmax.size == 0:
        raise MissingDataError(f"alpha {alpha:g}: no simulated strain rate in "
                               f"[{gdot_range[0]:g}, {gdot_range[1]:g}] to use as gdot_max "
                               f"(rates: {', '.join(f'{g:g}' for g in rates) or 'none'})")
    fits, reasons, nunc = [], [], []
    for g in gmax:
        pts, est, ok = fit_points(sp, select_points(sp, alpha, window, g))
        try:
            f = scaling_fit(sp.phi[pts], sp.gdot[pts], est.value[ok], est.error[ok])
            f.extra["points"] = pts
            fits.append(f), reasons.append(""), nunc.append(int((~est.converged[ok]).sum()))
        except MissingDataError as e:
            fits.append(None), reasons.append(str(e)), nunc.append(0)
    usable = [k for k, f in enumerate(fits) if f is not None]
    q = min(usable, key=lambda k: abs(np.log(gmax[k] / quote))) if usable else -1
    return ScalingScan(alpha, tuple(window), gmax, fits, reasons, nunc, q)
