"""Quantities at the jamming packing: Z_J(alpha), the contact-type fractions at phi_J, and the
choice of data "at phi ~ phi_J".

Interpolation at phi_J: between the two simulated packings that bracket phi_J (at one strain
rate), linearly,  Q_J = (1 - t) Q_a + t Q_b,  t = (phi_J - phi_a) / (phi_b - phi_a), with error
  dQ_J^2 = (1 - t)^2 dQ_a^2 + t^2 dQ_b^2 + (slope * dphi_J)^2,
the last term carrying the uncertainty of phi_J itself.  The paper takes Z at its lowest rate
(the gdot -> 0 limit); here: the lowest rate whose packings bracket phi_J.
"""
from dataclasses import dataclass

import numpy as np

from .errors import MissingDataError


@dataclass
class AtJamming:
    value: float
    error: float
    gdot: float
    phi_a: float
    phi_b: float
    converged: bool


def interpolate_at(phi, value, error, phi_J, dphi_J):
    """Linear interpolation of (phi, value +- error) at phi_J +- dphi_J: (value, error, a, b)."""
    phi = np.asarray(phi, dtype=float)
    order = np.argsort(phi)
    phi, value, error = phi[order], np.asarray(value)[order], np.asarray(error)[order]
    ok = np.isfinite(value)
    phi, value, error = phi[ok], value[ok], error[ok]
    if phi.size < 2 or not (phi[0] <= phi_J <= phi[-1]):
        raise MissingDataError(f"no packings on both sides of phi_J = {phi_J:.4f} "
                               f"(have {', '.join(f'{p:g}' for p in phi) or 'none'})")
    b = int(np.clip(np.searchsorted(phi, phi_J, side="right"), 1, phi.size - 1))
    a = b - 1
    t = (phi_J - phi[a]) / (phi[b] - phi[a])
    slope = (value[b] - value[a]) / (phi[b] - phi[a])
    v = (1 - t) * value[a] + t * value[b]
    e = np.sqrt(((1 - t) * error[a]) ** 2 + (t * error[b]) ** 2
                + (slope * (dphi_J if np.isfinite(dphi_J) else 0.0)) ** 2)
    return v, e, a, b, phi


def at_jamming(sp, alpha, name, phi_J, dphi_J, skip_lowest=0):
    """`name` at phi_J for `alpha`, from the lowest strain rate that brackets phi_J.

    skip_lowest=1 uses the next such rate (the paper's open symbols: the trend with gdot).
    """
    idx = sp.where(alpha=alpha)
    found = []
    reasons = []
    for g in np.unique(sp.gdot[idx]):
        pts = sp.where(alpha=alpha, gdot=g)
        est = sp.scalar(name, pts)
        try:
            v, e, a, b, phis = interpolate_at(sp.phi[pts], est.value, est.error, phi_J, dphi_J)
        except MissingDataError as err:
            reasons.append(f"gdot {g:g}: {err}")
            continue
        order = np.argsort(sp.phi[pts])
        ok = np.isfinite(est.value[order])
        conv = bool(np.all(est.converged[order][ok][[a, b]]))
        found.append(AtJamming(float(v), float(e), float(g), float(phis[a]), float(phis[b]), conv))
        if len(found) > skip_lowest:
            return found[skip_lowest]
    raise MissingDataError(f"alpha {alpha:g}: {name} at phi_J: "
                           + ("; ".join(reasons) if reasons else "no strain rate left"))


def nearest_phi(sp, alpha, phi_target, gdot=None):
    """The simulated packing of `alpha` (at `gdot`, if given) nearest phi_target."""
    idx = sp.where(alpha=alpha, gdot=gdot)
    if idx.size == 0:
        raise MissingDataError(f"alpha {alpha:g}: no finished tasks"
                               + (f" at gdot {gdot:g}" if gdot is not None else ""))
    phis = np.unique(sp.phi[idx])
    return float(phis[np.argmin(np.abs(phis - phi_target))])
