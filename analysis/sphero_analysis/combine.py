"""Seeds and repeated tasks at one state point (alpha, phi, gdot) combined into one estimate.

Rule (for each quantity, and each bin of a histogram):
  members    the finished tasks of the state point with a finite value
  value      weighted mean  x = sum w_i x_i / sum w_i,  w_i = 1 / e_i^2  (plain mean when some
             in-run error is missing or zero)
  error_in   the in-run error of that mean, 1 / sqrt(sum w_i)
  error_spread  the seed-to-seed spread of the members, error_in * sqrt(chi^2 / (n - 1)) with
             chi^2 = sum w_i (x_i - x)^2 (the Birge ratio; for equal errors this is the
             standard error of the mean, std / sqrt(n)); undefined for one member
  error      the larger of the two; `source` says which ("in-run" or "spread")
  converged  True only if every member's in-run error is converged

Why the larger: the in-run error (itself the larger of blocking and the Gamma method, see
include/sphero/run/summary.hpp) can be low when a run is too short to see its slowest
fluctuations, and a difference between seeds then shows it; the spread of two or three
seeds, on the other hand, is itself uncertain by ~1/sqrt(2 (n - 1)), so it does not replace the
in-run error when it is smaller.  Taking the maximum is conservative: for n = 2 members whose
in-run errors are right, one error bar covers the truth 73 % of the time instead of 68 %
(measured in tests/test_combine.py).

Angles (theta_minus, theta2 in degrees mod 180; vartheta_m in radians mod 2 pi / m) are unwrapped
to the first member before they are averaged, and the mean folded back into the usual range.

When one state point has tasks of several system sizes N, the largest N is used (smallest
finite-size effects) and the others are noted; tasks of one N are never mixed with another's.
"""
from dataclasses import dataclass

import numpy as np

from .archive import FINISHED

# Periods of quantities that are angles (averages in degrees).
PERIODS = {"theta_minus": 180.0, "theta2": 180.0}
# Ranges the folded angles are reported in: theta_minus in [0, 180), theta2 in [-90, 90).
FOLD_LOW = {"theta_minus": 0.0, "theta2": -90.0}
# The average whose convergence flag stands for a histogram's (see StatePoints.array).
HISTOGRAM_FLAG = "mean/z"


@dataclass
class Combined:
    """One combined estimate (arrays of equal shape when several are combined at once)."""
    value: np.ndarray
    error: np.ndarray
    error_in: np.ndarray
    error_spread: np.ndarray
    n: np.ndarray              # members with a finite value
    converged: np.ndarray      # every member converged
    spread_larger: np.ndarray  # error is the spread (True) or the in-run error (False)

    @property
    def source(self):
        """'spread' or 'in-run' per entry, for tables."""
        return np.where(self.spread_larger, "spread", "in-run")


def combine(values, errors, converged=None, period=None, low=None, closed_top=False):
    """Combine members along axis 0: values [n, ...], errors [n, ...] -> Combined of shape [...].

    `period`: the values are angles with this period (scalar or array over the trailing axes);
    `low`: the folded result lies in [low, low + period) (default [0, period)), or in
    (low, low + period] with closed_top (the C++ convention for vartheta_m: (0, 2 pi / m]).
    """
    v = np.array(values, dtype=float, ndmin=1)
    e = np.array(errors, dtype=float, ndmin=1)
    if e.shape != v.shape:
        raise ValueError(f"values {v.shape} and errors {e.shape} differ in shape")
    c = np.ones(v.shape, dtype=bool) if converged is None else np.array(converged, dtype=bool,
                                                                          ndmin=1)
    ok = np.isfinite(v)
    if v.shape[0] == 0:
        # A state point whose tasks are all unfinished (a sweep stopped early): nothing to
        # combine, and the unwrapping below has no first member to refer to.
        nan = np.full(v.shape[1:], np.nan)
        no = np.zeros(v.shape[1:], dtype=bool)
        return Combined(nan, nan.copy(), nan.copy(), nan.copy(),
                        np.zeros(v.shape[1:], dtype=int), no, no.copy())
    if period is not None:
        per = np.broadcast_to(np.asarray(period, dtype=float), v.shape[1:])
        ref = np.where(ok, v, np.nan)
        first = np.argmax(ok, axis=0)
        ref0 = np.take_along_axis(ref, first[None, ...], axis=0)
        v = np.where(ok, ref0 + _remainder(v - ref0, per), np.nan)
    n = ok.sum(axis=0)
    weighted = np.all(~ok | (np.isfinite(e) & (e > 0)), axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(ok, 1.0 / np.where(e > 0, e, np.nan) ** 2, 0.0)
        w = np.where(weighted, np.nan_to_num(w), np.where(ok, 1.0, 0.0))
        sw = w.sum(axis=0)
        mean = np.where(n > 0, (w * np.where(ok, v, 0.0)).sum(axis=0) / sw, np.nan)
        # In-run error: 1/sqrt(sum w) when weighted, else the plain mean's propagated error.
        e2 = np.where(ok, e, 0.0) ** 2
        plain_in = np.sqrt(e2.sum(axis=0)) / n
        err_in = np.where(weighted, 1.0 / np.sqrt(sw), plain_in)
        dev2 = (w * np.where(ok, v - mean, 0.0) ** 2).sum(axis=0)
        spread = np.where(weighted, err_in * np.sqrt(dev2 / (n - 1)),
                          np.sqrt(dev2 / (n * (n - 1))))
    spread = np.where(n >= 2, spread, np.nan)
    err_in = np.where(n > 0, err_in, np.nan)
    larger = np.isfinite(spread) & ~(spread <= err_in)
    error = np.where(larger, spread, err_in)
    conv = np.all(c | ~ok, axis=0) & (n > 0)
    if period is not None:
        lo = 0.0 if low is None else low
        mean = lo + np.mod(mean - lo, per)
        if closed_top:
            mean = np.where(mean <= lo, mean + per, mean)
    return Combined(mean, error, err_in, spread, n, conv, larger)


def _remainder(a, period):
    """IEEE remainder: a - period * round(a / period), in [-period/2, period/2]."""
    return a - period * np.round(a / period)


def _key(a, p, g):
    return (round(float(a), 12), round(float(p), 12), float(f"{float(g):.12g}"))


class StatePoints:
    """The state points (alpha, phi, gdot) of a Dataset, each with its member tasks.

    Arrays alpha, phi, gdot, N [P] and `members` (list of task-index arrays: finished tasks),
    `unfinished` (list of task-index arrays).  Notes on dropped system sizes are in `notes`.
    """

    def __init__(self, ds):
        self.ds = ds
        groups = {}
        for i in range(len(ds)):
            groups.setdefault(_key(ds.alpha[i], ds.phi[i], ds.gdot[i]), []).append(i)
        self.notes = list(ds.notes)
        keys = sorted(groups)
        self.alpha = np.array([k[0] for k in keys])
        self.phi = np.array([k[1] for k in keys])
        self.gdot = np.array([k[2] for k in keys])
        self.N = np.full(len(keys), np.nan)
        self.members, self.unfinished = [], []
        for p, k in enumerate(keys):
            idx = np.array(groups[k])
            fin = idx[ds.status[idx] == FINISHED]
            if fin.size:
                sizes = np.unique(np.nan_to_num(ds.N[fin], nan=-1.0))
                big = sizes.max()
                if sizes.size > 1:
                    self.notes.append(
                        f"alpha {k[0]:g}, phi {k[1]:g}, gdot {k[2]:g}: tasks with N = "
                        f"{', '.join(f'{s:g}' for s in sizes)}; used N = {big:g} only")
                fin = fin[np.nan_to_num(ds.N[fin], nan=-1.0) == big]
                self.N[p] = big if big > 0 else np.nan
            self.members.append(fin)
            self.unfinished.append(idx[ds.status[idx] != FINISHED])

    def __len__(self):
        return len(self.alpha)

    @property
    def has_data(self):
        return np.array([m.size > 0 for m in self.members])

    def alphas(self):
        """The asphericities that have at least one finished task."""
        return np.unique(self.alpha[self.has_data])

    def where(self, alpha=None, phi=None, gdot=None):
        """Indices of the state points with data that match the given coordinates."""
        m = self.has_data.copy()
        for arr, v in ((self.alpha, alpha), (self.phi, phi), (self.gdot, gdot)):
            if v is not None:
                m &= np.isclose(arr, v, rtol=1e-9, atol=0)
        return np.flatnonzero(m)

    def scalar(self, name, points=None):
        """Combined estimates of the average `name` at `points` (default: all)."""
        points = np.arange(len(self)) if points is None else np.asarray(points, dtype=int)
        out = []
        for p in points:
            m = self.members[p]
            out.append(combine(self.ds.value(name)[m], self.ds.error(name)[m],
                               self.ds.converged(name)[m], period=PERIODS.get(name),
                               low=FOLD_LOW.get(name)))
        return _stack(out)

    def array(self, name, point, error_name=None, period=None, low=None, closed_top=False):
        """Combined histogram-type measurement `name` at one state point.

        Errors come from `error_name` (default name + '_error'); a two-element measurement
        stored as (value, error) is recognised when no '_error' companion exists.  A member
        whose array is absent or of another length (other binning) raises ValueError.
        """
        m = self.members[point]
        vals, errs, used = [], [], []
        for i in m:
            v = self.ds.measurement(name, i)
            if v is None:
                continue
            used.append(i)
            e = self.ds.measurement(error_name or name + "_error", i)
            if e is None:
                if v.size == 2 and error_name is None:
                    v, e = v[:1], v[1:]
                else:
                    e = np.full_like(v, np.nan)
            vals.append(v), errs.append(e)
        if not vals:
            return None
        if len({v.size for v in vals}) > 1:
            raise ValueError(f"{name}: tasks at one state point have different binnings")
        # Histograms carry no convergence flag of their own.  Their errors are block jackknife
        # errors over the same run as the contact number, whose correlation time governs both,
        # so a member counts as converged here when its mean/z error is.
        conv = np.array([[self.ds.converged(HISTOGRAM_FLAG)[i]] * vals[0].size
                         for i in used])
        return combine(np.array(vals), np.array(errs), conv, period=period, low=low,
                       closed_top=closed_top)

    def unfinished_at(self, alpha=None, phi=None, gdot=None):
        """Task indices of the unfinished tasks at the matching state points (with or without
        finished members), for messages that say what a figure or fit is waiting for."""
        m = np.ones(len(self), dtype=bool)
        for arr, v in ((self.alpha, alpha), (self.phi, phi), (self.gdot, gdot)):
            if v is not None:
                m &= np.isclose(arr, v, rtol=1e-9, atol=0)
        idx = [self.unfinished[p] for p in np.flatnonzero(m)]
        return np.concatenate(idx).astype(int) if idx else np.zeros(0, dtype=int)

    def describe_unfinished(self, alpha=None, phi=None, gdot=None, limit=4):
        """'; not finished: key (status, file), ...' or '' when nothing there is pending."""
        idx = self.unfinished_at(alpha, phi, gdot)
        if idx.size == 0:
            return ""
        shown = ", ".join(self.ds.describe_task(i) for i in idx[:limit])
        more = f" and {idx.size - limit} more" if idx.size > limit else ""
        return f"; not finished: {shown}{more}"

    def task_list(self, point):
        return ", ".join(self.ds.key[i] for i in self.members[point])


def _stack(items):
    fields = ("value", "error", "error_in", "error_spread", "n", "converged", "spread_larger")
    return Combined(*[np.array([getattr(c, f) for c in items]) for f in fields])
