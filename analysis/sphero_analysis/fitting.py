"""Weighted least squares with parameter errors from the covariance and chi^2/dof.

Every fit of the analysis minimises chi^2 = sum ((model_i - y_i) / sigma_i)^2 with the data's
one-standard-deviation errors sigma_i.  Parameter errors are the square roots of the diagonal of
the covariance (J^T J)^-1, J the Jacobian of the weighted residuals at the minimum: the errors
follow from the input errors as given, and are NOT rescaled by chi^2/dof (a bad chi^2/dof is
reported, so a reader sees when the model or the input errors are off).  This is the usual
asymptotic (linearised) error; tests/test_*fits*.py measure how often it covers the truth.
"""
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize


@dataclass
class FitResult:
    names: list
    values: np.ndarray
    errors: np.ndarray
    covariance: np.ndarray
    chi2: float
    dof: int
    n_points: int
    success: bool
    message: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def chi2_dof(self):
        return self.chi2 / self.dof if self.dof > 0 else np.nan

    def __getitem__(self, name):
        return self.values[self.names.index(name)]

    def error(self, name):
        return self.errors[self.names.index(name)]

    def as_dict(self):
        d = {n: v for n, v in zip(self.names, self.values)}
        d.update({n + "_err": e for n, e in zip(self.names, self.errors)})
        d.update(chi2=self.chi2, dof=self.dof, chi2_dof=self.chi2_dof, n_points=self.n_points)
        return d


def covariance_from_jacobian(J):
    """(J^T J)^-1 by SVD, dropping singular directions (as scipy's curve_fit does)."""
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    tol = np.finfo(float).eps * max(J.shape) * (s[0] if s.size else 0.0)
    keep = s > tol
    vt, s = vt[keep], s[keep]
    cov = (vt.T / s**2) @ vt
    if keep.sum() < J.shape[1]:
        cov = np.full((J.shape[1], J.shape[1]), np.inf)  # not identified: say so
    return cov


def least_squares_fit(residual, x0, names, jac=None, bounds=(-np.inf, np.inf), n_points=None,
                      x_scale="jac"):
    """Minimise sum(residual(p)^2) from x0; residual returns weighted residuals (model - y)/sigma.

    `jac`: the Jacobian of the residuals (analytic), else finite differences.  Bounds switch the
    method from Levenberg-Marquardt to a trust region; a fit that ends on a bound is marked
    unsuccessful, because its covariance does not describe a constrained minimum.
    """
    x0 = np.asarray(x0, dtype=float)
    lo, hi = (np.broadcast_to(np.asarray(b, dtype=float), x0.shape) for b in bounds)
    bounded = np.any(np.isfinite(lo)) or np.any(np.isfinite(hi))
    method = "trf" if bounded else "lm"
    if bounded:
        x0 = np.clip(x0, np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf))
    try:
        r = optimize.least_squares(residual, x0, jac=jac if jac is not None else "2-point",
                                   bounds=(lo, hi), method=method, x_scale=x_scale,
                                   max_nfev=20000 if method == "lm" else 5000,
                                   xtol=1e-12, ftol=1e-12, gtol=1e-12)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as e:
        k = len(x0)
        return FitResult(list(names), np.full(k, np.nan), np.full(k, np.nan),
                         np.full((k, k), np.nan), np.nan, 0, n_points or 0, False, str(e))
    res = r.fun
    n = res.size if n_points is None else n_points
    J = r.jac if jac is None else np.asarray(jac(r.x))
    cov = covariance_from_jacobian(np.atleast_2d(J))
    err = np.sqrt(np.diag(cov))
    success = bool(r.success) and np.all(np.isfinite(res)) and np.all(np.isfinite(err))
    msg = r.message
    if bounded:
        span = np.where(np.isfinite(hi - lo), hi - lo, np.abs(r.x) + 1.0)
        on = (np.abs(r.x - lo) < 1e-9 * span) | (np.abs(hi - r.x) < 1e-9 * span)
        if np.any(on):
            success = False
            msg = "ended on a bound of " + ", ".join(np.asarray(names)[on])
    return FitResult(list(names), r.x, err, cov, float(res @ res), n - len(x0), n, success, msg)


def linear_fit(A, y, sigma):
    """Weighted linear least squares y ~ A @ c; returns (c, covariance, chi^2).

    Used directly for models linear in their parameters and inside grid searches (where the
    non-linear parameters are fixed and the linear ones solved for exactly).
    """
    w = 1.0 / np.asarray(sigma, dtype=float)
    Aw = A * w[:, None]
    yw = y * w
    c, *_ = np.linalg.lstsq(Aw, yw, rcond=None)
    r = Aw @ c - yw
    cov = covariance_from_jacobian(Aw)
    return c, cov, float(r @ r)


def two_parameter_grid(f1, f2, y, sigma):
    """Weighted least squares y ~ b1 f1 + b2 f2 for many candidate basis pairs at once.

    f1, f2: [K, n] (or broadcastable) basis functions of K candidates of a non-linear
    parameter; returns (b1, b2, chi2), each [K].  Closed form of the 2x2 normal equations, so
    that grid searches over the non-linear parameter cost one vector operation.
    """
    w = 1.0 / np.asarray(sigma, dtype=float) ** 2
    f1, f2 = np.broadcast_arrays(np.atleast_2d(f1), np.atleast_2d(f2))
    S11, S12, S22 = (w * f1 * f1).sum(1), (w * f1 * f2).sum(1), (w * f2 * f2).sum(1)
    S1y, S2y = (w * f1 * y).sum(1), (w * f2 * y).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        det = S11 * S22 - S12 * S12
        b1 = (S22 * S1y - S12 * S2y) / det
        b2 = (S11 * S2y - S12 * S1y) / det
        chi2 = (w * (y - b1[:, None] * f1 - b2[:, None] * f2) ** 2).sum(1)
    return b1, b2, np.where(np.isfinite(chi2), chi2, np.inf)


def coverage_bound(n, p=0.6827, z=3.0):
    """Allowed |fraction - p| for n independent draws: z binomial standard deviations."""
    return z * np.sqrt(p * (1 - p) / n)
