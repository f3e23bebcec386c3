"""Every figure of the paper that a dataset has data for (and a few companions).

Each builder takes the Analysis (and, for per-alpha figures, one alpha) and returns a matplotlib
figure, or raises MissingDataError with a message that names what is missing.  `build_all`
runs them, saving NAME.png and NAME.pdf and reporting progress.  Paper figure numbers refer to
the LaTeX source's order (Fig. 4 = p and eta_p vs phi, ...).
"""
import numpy as np

from . import plotting as pl
from .errors import MissingDataError
from .rheology_fits import OnsetFit, hb_curve, onset_curve
from .scaling import scaling_variable

# vartheta_m is meaningful modulo 2 pi / m (m = 2, 4, 6); reported in (0, 2 pi / m] as in C++.
VARTHETA_PERIODS = np.array([np.pi, np.pi / 2, np.pi / 3])

# ---------------------------------------------------------------------------------------------
# helpers


def _need(an, *names):
    missing = [n for n in names if not an.ds.has(n)]
    if missing:
        raise MissingDataError(f"needs the average(s) {', '.join(missing)}, which no input has")


def _need_measurement(an, *names):
    missing = [n for n in names if not an.ds.has_measurement(n)]
    if missing:
        raise MissingDataError("needs /measurements/contacts/" + ", ".join(missing)
                               + ", which no input has")


def _phij_line(an, ax, alpha, rel=False):
    pj = an.phi_J(alpha)
    if pj is not None:
        pl.vline(ax, 1.0 if rel else pj[0], label=r"$\phi_J$" if not rel else None)


def _vs_phi_by_rate(an, ax, alpha, name, scale=None, marker_fill=None):
    """`name` vs phi at each rate of `alpha`; scale(value, gdot) -> plotted value."""
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    drawn = False
    for k, g in enumerate(rates):
        phi, est, _ = an.along_phi(alpha, g, name)
        v, e = est.value, est.error
        if scale is not None:
            f = scale(g)
            v, e = v * f, e * f
        fill = True if marker_fill is None else marker_fill(phi)
        if np.ndim(fill) == 0:
            drawn |= pl.errorbar(ax, phi, v, e, est.converged, label=pl.fmt_gdot(g),
                                 color=cols[k], marker=pl.MARKERS[k % len(pl.MARKERS)],
                                 filled=bool(fill)) is not None
        else:
            for sel, filled in ((fill, True), (~fill, False)):
                drawn |= pl.errorbar(ax, phi[sel], v[sel], e[sel], est.converged[sel],
                                     label=pl.fmt_gdot(g) if filled else None, color=cols[k],
                                     marker=pl.MARKERS[k % len(pl.MARKERS)],
                                     filled=filled) is not None
    if not drawn:
        raise MissingDataError(f"alpha {alpha:g}: no finite values of {name}")


def _note(fig, text):
    if text:
        fig.text(0.01, 0.005, text, fontsize=5, color="gray", ha="left", va="bottom")


# ---------------------------------------------------------------------------------------------
# per-alpha figures


def p_etap_vs_phi(an, alpha):
    """Paper Fig. 4: p and eta_p = p/gdot vs phi at each rate; dashed: phi_J."""
    _need(an, "p")
    fig, ax = pl.figure(1, 2)
    _vs_phi_by_rate(an, ax[0, 0], alpha, "p")
    _vs_phi_by_rate(an, ax[0, 1], alpha, "p", scale=lambda g: 1.0 / g)
    for a, lab in ((ax[0, 0], r"pressure $p$ " + pl.STRESS_UNIT),
                   (ax[0, 1], r"$\eta_p=p/\dot\gamma$ " + pl.VISC_UNIT)):
        a.set_yscale("log"), a.set_xlabel(pl.PHI_LABEL), a.set_ylabel(lab)
        _phij_line(an, a, alpha)
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    pl.legend(ax[0, 1], ncol=2)
    _note(fig, an.unfinished_note(alpha))
    return fig


def sigma_eta_vs_phi(an, alpha):
    """Paper Fig. 5: sigma and eta = sigma/gdot vs phi at each rate."""
    _need(an, "sigma")
    fig, ax = pl.figure(1, 2)
    _vs_phi_by_rate(an, ax[0, 0], alpha, "sigma")
    _vs_phi_by_rate(an, ax[0, 1], alpha, "sigma", scale=lambda g: 1.0 / g)
    for a, lab in ((ax[0, 0], r"deviatoric stress $\sigma$ " + pl.STRESS_UNIT),
                   (ax[0, 1], r"$\eta=\sigma/\dot\gamma$ " + pl.VISC_UNIT)):
        a.set_yscale("log"), a.set_xlabel(pl.PHI_LABEL), a.set_ylabel(lab)
        _phij_line(an, a, alpha)
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    pl.legend(ax[0, 1], ncol=2)
    return fig


def _vs_gdot_with_hb(an, alpha, quantity, ylabel):
    _need(an, quantity)
    fits, _ = an.hb[(quantity, alpha)]
    byphi = {f.phi: f for f in fits}
    idx = an.sp.where(alpha=alpha)
    phis = np.unique(an.sp.phi[idx])
    fig, ax = pl.figure(1, 1, width=4.2, height=3.2)
    a = ax[0, 0]
    cols = pl.colors(len(phis), "plasma")
    for k, phi in enumerate(phis):
        pts = an.sp.where(alpha=alpha, phi=phi)
        est = an.sp.scalar(quantity, pts)
        pl.errorbar(a, an.sp.gdot[pts], est.value, est.error, est.converged, color=cols[k],
                    marker=pl.MARKERS[k % len(pl.MARKERS)], line=False,
                    label=pl.fmt_phi(phi) if k % max(1, len(phis) // 10) == 0 else None)
        f = byphi.get(phi)
        if f is not None and f.fit.success:
            g = np.geomspace(f.gdot.min(), f.gdot.max(), 50)
            a.plot(g, hb_curve(f.fit, g), color=cols[k], lw=0.8,
                   ls="-" if f.physical else ":")
    a.set_xscale("log"), a.set_yscale("log")
    a.set_xlabel(pl.GDOT_LABEL), a.set_ylabel(ylabel)
    a.set_title(pl.fmt_alpha(alpha) + ": Herschel-Bulkley fits (dotted: unphysical, "
                + quantity + r"$_0<0$)", fontsize=7)
    pl.legend(a, outside=True)
    return fig


def p_vs_gdot(an, alpha):
    """Paper Fig. 7: p vs gdot at each phi with the Herschel-Bulkley fits."""
    return _vs_gdot_with_hb(an, alpha, "p", r"pressure $p$ " + pl.STRESS_UNIT)


def sigma_vs_gdot(an, alpha):
    """Companion of Fig. 7 for sigma (the fits behind Fig. 10)."""
    return _vs_gdot_with_hb(an, alpha, "sigma", r"$\sigma$ " + pl.STRESS_UNIT)


def mu_vs_phi(an, alpha):
    """Paper Fig. 11: mu = sigma/p vs phi at each rate."""
    _need(an, "mu")
    fig, ax = pl.figure()
    _vs_phi_by_rate(an, ax[0, 0], alpha, "mu")
    ax[0, 0].set_xlabel(pl.PHI_LABEL), ax[0, 0].set_ylabel(r"$\mu=\sigma/p$")
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    _phij_line(an, ax[0, 0], alpha)
    pl.legend(ax[0, 0], ncol=2)
    return fig


def mu_vs_J(an, alpha):
    """Paper Fig. 12: mu vs the viscous number J = gdot/p at each rate."""
    _need(an, "mu", "J")
    fig, ax = pl.figure()
    a = ax[0, 0]
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    for k, g in enumerate(rates):
        phi, mu, _ = an.along_phi(alpha, g, "mu")
        _, J, _ = an.along_phi(alpha, g, "J")
        a.errorbar(J.value, mu.value, xerr=np.nan_to_num(J.error), yerr=np.nan_to_num(mu.error),
                   marker=pl.MARKERS[k % len(pl.MARKERS)], color=cols[k], ls="-", lw=0.8,
                   label=pl.fmt_gdot(g))
        bad = ~(mu.converged & J.converged)
        if bad.any():
            a.plot(J.value[bad], mu.value[bad], "o", ms=8, mfc="none", mec="red", mew=0.8,
                   label=pl.UNCONVERGED_LABEL if not pl._has_flag(a) else None)
    a.set_xscale("log"), a.set_xlabel(r"$J=\dot\gamma/p$ ($\eta_\mathrm{host}=1$)")
    a.set_ylabel(r"$\mu=\sigma/p$"), a.set_title(pl.fmt_alpha(alpha))
    pl.legend(a, ncol=2)
    return fig


def n1_over_sigma_xy(theta_deg, err_deg):
    """N1/sigma_xy = cot(theta_-) - tan(theta_-) (paper eq. N1) with its error from theta_-.

    d/dtheta (cot - tan) = -(1/sin^2 + 1/cos^2) = -4 / sin^2(2 theta), times dtheta in radians.
    """
    t = np.radians(theta_deg)
    v = 1.0 / np.tan(t) - np.tan(t)
    e = 4.0 / np.sin(2 * t) ** 2 * np.radians(err_deg)
    return v, e


def theta_minus_vs_phi(an, alpha):
    """Paper Fig. 13 (+ eq. N1): theta_- and N1/sigma_xy vs phi at each rate."""
    _need(an, "theta_minus")
    fig, ax = pl.figure(1, 2)
    _vs_phi_by_rate(an, ax[0, 0], alpha, "theta_minus")
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    for k, g in enumerate(rates):
        phi, est, _ = an.along_phi(alpha, g, "theta_minus")
        v, e = n1_over_sigma_xy(est.value, est.error)
        pl.errorbar(ax[0, 1], phi, v, e, est.converged, color=cols[k],
                    marker=pl.MARKERS[k % len(pl.MARKERS)], label=pl.fmt_gdot(g))
    ax[0, 0].set_ylabel(r"$\theta_-$ [deg]"), ax[0, 1].set_ylabel(r"$N_1/\sigma_{xy}$")
    for a in ax[0]:
        a.set_xlabel(pl.PHI_LABEL)
        _phij_line(an, a, alpha)
    pl.hline(ax[0, 0], 45.0), pl.hline(ax[0, 1], 0.0)
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    pl.legend(ax[0, 1], ncol=2)
    return fig


def z_vs_phi(an, alpha):
    """Paper Fig. 19: Z vs phi, (a) at each rate with rattlers below phi_J (open) and without
    above (solid), (b) at the lowest rate with (open) and without (solid) rattlers."""
    _need(an, "mean/z", "mean/z_no_rattlers")
    pj = an.phi_J(alpha)
    fig, ax = pl.figure(1, 2)
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    for k, g in enumerate(rates):
        phi, z, _ = an.along_phi(alpha, g, "mean/z")
        _, zn, _ = an.along_phi(alpha, g, "mean/z_no_rattlers")
        below = phi < pj[0] if pj is not None else np.ones(phi.size, bool)
        m = pl.MARKERS[k % len(pl.MARKERS)]
        pl.errorbar(ax[0, 0], phi[below], z.value[below], z.error[below], z.converged[below],
                    color=cols[k], marker=m, filled=False, label=pl.fmt_gdot(g))
        pl.errorbar(ax[0, 0], phi[~below], zn.value[~below], zn.error[~below],
                    zn.converged[~below], color=cols[k], marker=m)
    g = an.lowest_rate(alpha)
    phi, z, _ = an.along_phi(alpha, g, "mean/z")
    _, zn, _ = an.along_phi(alpha, g, "mean/z_no_rattlers")
    pl.errorbar(ax[0, 1], phi, z.value, z.error, z.converged, marker="o", filled=False,
                color="C0", label="with rattlers")
    pl.errorbar(ax[0, 1], phi, zn.value, zn.error, zn.converged, marker="s", color="C1",
                label="without rattlers")
    ax[0, 1].set_title(pl.fmt_alpha(alpha) + ", " + pl.fmt_gdot(g), fontsize=8)
    ax[0, 0].set_title(pl.fmt_alpha(alpha) + r": open $\phi<\phi_J$ with, solid without rattlers",
                       fontsize=7)
    for a in ax[0]:
        a.set_xlabel(pl.PHI_LABEL), a.set_ylabel(r"contacts per particle $Z$")
        _phij_line(an, a, alpha)
    pl.legend(ax[0, 0], ncol=2), pl.legend(ax[0, 1])
    return fig


def _location_axis(an, i):
    e = an.ds.measurement("vartheta_edges", i)
    return np.degrees(0.5 * (e[1:] + e[:-1]))


def _plot_P(an, ax, points, labels, name="P_all"):
    cols = pl.colors(len(points))
    drawn = []
    for k, (p, lab) in enumerate(zip(points, labels)):
        est = an.sp.array(name, p)
        if est is None or not np.any(np.isfinite(est.value)):
            continue
        x = _location_axis(an, an.sp.members[p][0])
        ax.errorbar(x, est.value, yerr=np.nan_to_num(est.error), color=cols[k], lw=0.8,
                    marker=".", ms=2, label=lab + ("" if est.converged.all() else " (error not "
                                                                                  "converged)"))
        drawn.append(est.value)
    if not drawn:
        raise MissingDataError(f"no finite {name} at the chosen state points")
    allv = np.concatenate(drawn)
    allv = allv[np.isfinite(allv) & (allv > 0)]
    if allv.size and allv.max() / allv.min() > 20:
        ax.set_yscale("log")
    pl.hline(ax, 1.0)
    ax.set_xlabel(r"contact angle $\vartheta$ [deg]"), ax.set_xlim(0, 180)


def _nonzero_alpha(alpha):
    if alpha == 0:
        raise MissingDataError("alpha 0: contact locations are undefined for disks")


def _oriented(alpha):
    """Orientations mean nothing for disks: contact forces exert no torque on a disk, so every
    disk turns rigidly with the host flow's vorticity (mean/spin = -1/2 exactly), S2 keeps the
    value of the random start and theta2 only rotates (a real sweep's S2 at alpha 0 is the same
    number in every task, with an error of 1e-16)."""
    if alpha == 0:
        raise MissingDataError("alpha 0: disks have no orientation that interactions change "
                               "(they all turn with the flow's vorticity; S2 stays at its "
                               "random initial value)")


def _near_jamming_phi(an, alpha, gdot=None):
    pj = an.phi_J(alpha)
    if pj is None:
        raise MissingDataError(f"no phi_J: {an.phi_J_reason(alpha)}")
    from .jamming import nearest_phi

    return nearest_phi(an.sp, alpha, pj[0], gdot)


def pvartheta_vs_gdot(an, alpha):
    """Paper Fig. 22: P(vartheta) at phi ~ phi_J for each rate."""
    _nonzero_alpha(alpha)
    _need_measurement(an, "P_all", "vartheta_edges")
    phi = _near_jamming_phi(an, alpha)
    pts = an.sp.where(alpha=alpha, phi=phi)
    pts = pts[np.argsort(an.sp.gdot[pts])]
    fig, ax = pl.figure(1, 1, width=4.2, height=3.0)
    _plot_P(an, ax[0, 0], pts, [pl.fmt_gdot(g) for g in an.sp.gdot[pts]])
    ax[0, 0].set_ylabel(r"$\mathcal{P}(\vartheta)$ (1 = uniform per length)")
    ax[0, 0].set_title(pl.fmt_alpha(alpha) + ", " + pl.fmt_phi(phi))
    pl.legend(ax[0, 0])
    return fig


def pvartheta_vs_phi(an, alpha):
    """Paper Fig. 23: P(vartheta) at the lowest rate for each phi."""
    _nonzero_alpha(alpha)
    _need_measurement(an, "P_all", "vartheta_edges")
    g = an.lowest_rate(alpha)
    pts = an.sp.where(alpha=alpha, gdot=g)
    pts = pts[np.argsort(an.sp.phi[pts])]
    fig, ax = pl.figure(1, 1, width=4.2, height=3.0)
    _plot_P(an, ax[0, 0], pts, [pl.fmt_phi(p) for p in an.sp.phi[pts]])
    ax[0, 0].set_ylabel(r"$\mathcal{P}(\vartheta)$")
    ax[0, 0].set_title(pl.fmt_alpha(alpha) + ", " + pl.fmt_gdot(g))
    pl.legend(ax[0, 0], ncol=2, fontsize=6)
    return fig


def cm_vs_phi(an, alpha):
    """Paper Fig. 25: C_m and vartheta_m (m = 2, 4, 6) vs phi at each rate."""
    _nonzero_alpha(alpha)
    _need_measurement(an, "C_all", "vartheta_m_all")
    fig, ax = pl.figure(3, 2, width=3.0, height=2.0)
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    any_data = False
    for k, g in enumerate(rates):
        _, _, pts = an.along_phi(alpha, g, "p")
        rows = [(an.sp.phi[p], an.sp.array("C_all", p),
                 an.sp.array("vartheta_m_all", p, period=VARTHETA_PERIODS,
                             low=0.0, closed_top=True)) for p in pts]
        rows = [r for r in rows if r[1] is not None and r[2] is not None]
        if not rows:
            continue
        any_data = True
        phi = np.array([r[0] for r in rows])
        for q in range(3):
            C = np.array([r[1].value[q] for r in rows])
            Ce = np.array([r[1].error[q] for r in rows])
            conv = np.array([r[1].converged[q] for r in rows])
            th = np.degrees(np.array([r[2].value[q] for r in rows]))
            the = np.degrees(np.array([r[2].error[q] for r in rows]))
            m = pl.MARKERS[k % len(pl.MARKERS)]
            pl.errorbar(ax[q, 0], phi, C, Ce, conv, color=cols[k], marker=m,
                        label=pl.fmt_gdot(g) if q == 0 else None)
            pl.errorbar(ax[q, 1], phi, th, the, conv, color=cols[k], marker=m)
    if not any_data:
        raise MissingDataError(f"alpha {alpha:g}: no C_m measurements")
    for q, m in enumerate((2, 4, 6)):
        ax[q, 0].set_ylabel(rf"$C_{m}$"), ax[q, 1].set_ylabel(rf"$\vartheta_{m}$ [deg]")
        pl.hline(ax[q, 1], 90.0)
        for a in ax[q]:
            _phij_line(an, a, alpha)
    for a in ax[2]:
        a.set_xlabel(pl.PHI_LABEL)
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    pl.legend(ax[0, 0], fontsize=6)
    return fig


def s2_vs_phi(an, alpha):
    """Nematic order (companion paper): S2 and theta2 vs phi at each rate."""
    _oriented(alpha)
    _need_measurement(an, "S2", "theta2")
    fig, ax = pl.figure(1, 2)
    rates = an.rates(alpha)
    cols = pl.colors(len(rates))
    for k, g in enumerate(rates):
        _, _, pts = an.along_phi(alpha, g, "p")
        rows = [(an.sp.phi[p], an.sp.array("S2", p),
                 an.sp.array("theta2", p, period=np.pi, low=-np.pi / 2)) for p in pts]
        rows = [r for r in rows if r[1] is not None]
        if not rows:
            continue
        phi = np.array([r[0] for r in rows])
        m = pl.MARKERS[k % len(pl.MARKERS)]
        conv = np.array([bool(r[1].converged[0]) for r in rows])
        pl.errorbar(ax[0, 0], phi, [r[1].value[0] for r in rows], [r[1].error[0] for r in rows],
                    conv, color=cols[k], marker=m, label=pl.fmt_gdot(g))
        pl.errorbar(ax[0, 1], phi, np.degrees([r[2].value[0] for r in rows]),
                    np.degrees([r[2].error[0] for r in rows]), conv, color=cols[k], marker=m)
    ax[0, 0].set_ylabel(r"nematic order $S_2$"), ax[0, 1].set_ylabel(r"director $\theta_2$ [deg]")
    for a in ax[0]:
        a.set_xlabel(pl.PHI_LABEL)
        _phij_line(an, a, alpha)
    ax[0, 0].set_title(pl.fmt_alpha(alpha))
    pl.legend(ax[0, 0], ncol=2)
    return fig


def ptheta_vs_phi(an, alpha):
    """Orientation distribution P(theta) of the spines at the lowest rate for each phi."""
    _oriented(alpha)
    _need_measurement(an, "P_theta", "theta_edges")
    g = an.lowest_rate(alpha)
    pts = an.sp.where(alpha=alpha, gdot=g)
    pts = pts[np.argsort(an.sp.phi[pts])]
    fig, ax = pl.figure(1, 1, width=4.2, height=3.0)
    cols = pl.colors(len(pts))
    drawn = False
    for k, p in enumerate(pts):
        est = an.sp.array("P_theta", p)
        if est is None:
            continue
        e = an.ds.measurement("theta_edges", an.sp.members[p][0])
        x = np.degrees(0.5 * (e[1:] + e[:-1]))
        flag = "" if est.converged.all() else " (error not converged)"
        ax[0, 0].errorbar(x, est.value, yerr=np.nan_to_num(est.error), color=cols[k], lw=0.8,
                          label=pl.fmt_phi(an.sp.phi[p]) + flag)
        drawn = True
    if not drawn:
        raise MissingDataError(f"alpha {alpha:g}: no P_theta at gdot {g:g}")
    ax[0, 0].set_xlabel(r"spine angle $\theta$ [deg]")
    ax[0, 0].set_ylabel(r"$P(\theta)$ [rad$^{-1}$]"), ax[0, 0].set_xlim(-90, 90)
    ax[0, 0].set_title(pl.fmt_alpha(alpha) + ", " + pl.fmt_gdot(g))
    pl.legend(ax[0, 0], ncol=2, fontsize=6)
    return fig


def scaling_scan_fig(an, alpha):
    """Paper Fig. 6(a): phi_J, beta, y and chi^2/dof of the scaling fit vs gdot_max."""
    sc = an.scans.get(alpha)
    if sc is None:
        raise MissingDataError(f"alpha {alpha:g} is not in the scaling alphas "
                               f"({', '.join(f'{a:g}' for a in an.opt.scaling_alphas)})")
    if isinstance(sc, str):
        raise MissingDataError(sc)
    ok = [k for k, f in enumerate(sc.fits) if f is not None]
    if not ok:
        raise MissingDataError(f"alpha {alpha:g}: no scaling fit possible: {sc.reasons[0]}")
    fig, ax = pl.figure(4, 1, width=3.4, height=1.5, sharex=True)
    g = sc.gdot_max[ok]
    for r, name in enumerate(("phi_J", "beta", "y")):
        v = [sc.fits[k][name] for k in ok]
        e = [sc.fits[k].error(name) for k in ok]
        conv = [sc.n_unconverged[k] == 0 for k in ok]
        pl.errorbar(ax[r, 0], g, v, e, conv, marker="o", color="C0")
        ax[r, 0].set_ylabel({"phi_J": r"$\phi_J$", "beta": r"$\beta$", "y": r"$y$"}[name])
    ax[3, 0].plot(g, [sc.fits[k].chi2_dof for k in ok], "o-", color="C3")
    ax[3, 0].set_ylabel(r"$\chi^2/\mathrm{dof}$"), pl.hline(ax[3, 0], 1.0)
    ax[3, 0].set_xscale("log"), ax[3, 0].set_xlabel(r"$\dot\gamma_\mathrm{max}$ [$t_0^{-1}$]")
    ax[0, 0].set_title(pl.fmt_alpha(alpha) + rf", ${sc.window[0]:g}\leq\phi\leq{sc.window[1]:g}$",
                       fontsize=8)
    return fig


def scaling_collapse_fig(an, alpha):
    """Paper Fig. 6(b): p/gdot^q vs x = (phi - phi_J)/gdot^(1/z nu) with the quoted fit."""
    sc = an.scans.get(alpha)
    if sc is None or isinstance(sc, str) or sc.quote < 0:
        raise MissingDataError(sc if isinstance(sc, str) else
                               f"alpha {alpha:g}: no usable scaling fit")
    f = sc.fits[sc.quote]
    q = f.extra["q"]
    used = set(int(i) for i in f.extra["points"])
    idx = an.sp.where(alpha=alpha)
    est = an.sp.scalar("p", idx)
    fig, ax = pl.figure(1, 1, width=4.2, height=3.2)
    a = ax[0, 0]
    rates = np.unique(an.sp.gdot[idx])
    cols = pl.colors(len(rates))
    for k, g in enumerate(rates):
        sel = np.isclose(an.sp.gdot[idx], g) & (est.value > 0)
        x = scaling_variable(an.sp.phi[idx][sel], g, f["phi_J"], f["beta"], f["y"])
        y = est.value[sel] / g**q
        ye = est.error[sel] / g**q
        inside = np.array([int(i) in used for i in idx[sel]])
        for part, filled in ((inside, True), (~inside, False)):
            pl.errorbar(a, x[part], y[part], ye[part], est.converged[sel][part], color=cols[k],
                        marker=pl.MARKERS[k % len(pl.MARKERS)], line=False, filled=filled,
                        label=pl.fmt_gdot(g) if filled or not inside.any() else None)
    xs = np.linspace(f.extra["x_min"], f.extra["x_max"], 100)
    a.plot(xs, np.exp(np.polyval(f.values[3:][::-1], xs)), "k-", lw=1,
           label=r"$g(x)$, fit range")
    a.set_yscale("log")
    a.set_xlabel(r"$x=(\phi-\phi_J)/\dot\gamma^{1/z\nu}$")
    a.set_ylabel(r"$p/\dot\gamma^{q}$")
    a.set_title(pl.fmt_alpha(alpha) + rf": $\dot\gamma_\mathrm{{max}}={sc.gdot_max[sc.quote]:.0e}$,"
                rf" $\phi_J={f['phi_J']:.4f}$, $\beta={f['beta']:.2f}$, $y={f['y']:.2f}$"
                " (open: not fitted)", fontsize=6)
    pl.legend(a, fontsize=6)
    return fig


PER_ALPHA = [
    ("p_etap_vs_phi", p_etap_vs_phi), ("sigma_eta_vs_phi", sigma_eta_vs_phi),
    ("p_vs_gdot", p_vs_gdot), ("sigma_vs_gdot", sigma_vs_gdot),
    ("mu_vs_phi", mu_vs_phi), ("mu_vs_J", mu_vs_J), ("theta_minus_vs_phi", theta_minus_vs_phi),
    ("Z_vs_phi", z_vs_phi), ("Pvartheta_vs_gdot", pvartheta_vs_gdot),
    ("Pvartheta_vs_phi", pvartheta_vs_phi), ("Cm_vs_phi", cm_vs_phi),
    ("S2_vs_phi", s2_vs_phi), ("Ptheta_vs_phi", ptheta_vs_phi),
]
SCALING = [("scaling_scan", scaling_scan_fig), ("scaling_collapse", scaling_collapse_fig)]

# ---------------------------------------------------------------------------------------------
# cross-alpha figures


def _alpha_axis(ax, alphas):
    """Log axis in alpha; with alpha = 0 present, symlog with 0 and the decades as ticks."""
    alphas = np.asarray(alphas, dtype=float)
    pos = alphas[alphas > 0]
    if pos.size and (alphas == 0).any():
        ax.set_xscale("symlog", linthresh=pos.min(), linscale=0.5)
        lo, hi = int(np.floor(np.log10(pos.min()))), int(np.ceil(np.log10(pos.max())))
        ax.set_xticks([0.0] + [10.0**k for k in range(lo, hi + 1)])
    elif pos.size:
        ax.set_xscale("log")
    ax.set_xlabel(r"asphericity $\alpha$")


def _yield_vs_phi(an, quantity, sym):
    fig, ax = pl.figure(1, 2)
    alphas = an.sp.alphas()
    cols = pl.colors(len(alphas), "turbo")
    drawn = False
    for k, a in enumerate(alphas):
        fits = [f for f in an.hb.get((quantity, a), ([], []))[0] if f.physical]
        if not fits:
            continue
        drawn = True
        phi = np.array([f.phi for f in fits])
        conv = np.array([f.n_unconverged == 0 for f in fits])
        m = pl.MARKERS[k % len(pl.MARKERS)]
        pl.errorbar(ax[0, 0], phi, [f.fit["y0"] for f in fits], [f.fit.error("y0") for f in fits],
                    conv, color=cols[k], marker=m, label=pl.fmt_alpha(a))
        pl.errorbar(ax[0, 1], phi, [f.fit["n"] for f in fits], [f.fit.error("n") for f in fits],
                    conv, color=cols[k], marker=m)
        o = an.onset.get((quantity, a))
        if not isinstance(o, str) and o is not None and o.fit.success:
            xs = np.linspace(o.fit["phi_J"], phi.max(), 60)
            ax[0, 0].plot(xs, onset_curve(o.fit, xs), color=cols[k], lw=0.6, ls="--")
    if not drawn:
        why = [r for a in alphas for _, r in an.hb.get((quantity, a), ([], []))[1]]
        raise MissingDataError(f"no alpha has a physical Herschel-Bulkley fit of {quantity} "
                               f"(needs >= 4 rates <= {an.opt.hb_gdot_max:g} at one phi, the "
                               f"limit of --hb-gdot-max, and {quantity}0 >= 0)"
                               + (": " + "; ".join(why[:3]) if why else "")
                               + (f"; and {len(why) - 3} more packings" if len(why) > 3 else ""))
    ax[0, 0].set_ylabel(rf"yield stress ${sym}_0$ " + pl.STRESS_UNIT)
    ax[0, 1].set_ylabel(r"HB exponent $n$" if quantity == "p" else r"HB exponent $n'$")
    for a in ax[0]:
        a.set_xlabel(pl.PHI_LABEL)
    ax[0, 0].set_title(rf"physical fits (${sym}_0\geq0$); dashed: ${sym}_0=c(\phi-\phi_J)^y$",
                       fontsize=7)
    pl.legend(ax[0, 0], fontsize=6)
    return fig


def p0_n_vs_phi(an):
    """Paper Fig. 8: p0 and n vs phi for each alpha (physical fits only)."""
    _need(an, "p")
    return _yield_vs_phi(an, "p", "p")


def sigma0_n_vs_phi(an):
    """Paper Fig. 10: sigma0 and n' vs phi for each alpha."""
    _need(an, "sigma")
    return _yield_vs_phi(an, "sigma", r"\sigma")


def phij_vs_alpha(an):
    """Paper Fig. 9: phi_J vs alpha from p0 and from sigma0 (and the scaling fit where done)."""
    fig, ax = pl.figure(1, 1, width=4.0, height=3.0)
    a = ax[0, 0]
    drawn = False
    alphas = an.sp.alphas()
    for q, m, lab in (("p", "o", r"from $p_0$"), ("sigma", "s", r"from $\sigma_0$")):
        rows = [(al, an.onset[(q, al)]) for al in alphas
                if isinstance(an.onset.get((q, al)), OnsetFit) and an.onset[(q, al)].fit.success]
        if rows:
            drawn = True
            pl.errorbar(a, [r[0] for r in rows], [r[1].fit["phi_J"] for r in rows],
                        [r[1].fit.error("phi_J") for r in rows],
                        [r[1].n_unconverged == 0 for r in rows], marker=m, label=lab,
                        filled=q == "p")
    for al, sc in an.scans.items():
        if not isinstance(sc, str) and sc.quote >= 0:
            f = sc.fits[sc.quote]
            a.errorbar([al], [f["phi_J"]], [f.error("phi_J")], marker="*", ms=8, color="C3",
                       ls="none", label="scaling fit")
            drawn = True
    if not drawn:
        raise MissingDataError("no alpha has a phi_J: " + "; ".join(
            an.phi_J_reason(al) for al in alphas))
    _alpha_axis(a, alphas)
    a.set_ylabel(r"jamming packing $\phi_J$")
    pl.legend(a)
    return fig


def _rate_title(gdot, used):
    """Title of a figure at the fixed rate `gdot` that says which other rates it shows: a sweep
    that did not simulate gdot at all (every point at a larger rate) must not look as if it
    had."""
    used = np.asarray(used, dtype=float)
    other = ~np.isclose(used, gdot, rtol=1e-9)
    larger = np.unique(used[other])
    if larger.size == 0:
        return pl.fmt_gdot(gdot)
    rates = ", ".join(f"{g:g}" for g in larger)
    head = pl.fmt_gdot(gdot) + (" not simulated" if other.all() else "")
    return f"{head}\nopen: the smallest larger rate at that phi ({rates})"


def _cross_alpha(an, name, gdot, ylabel, scale=None, logy=False, rel_too=True):
    _need(an, name)
    fig, ax = pl.figure(1, 2 if rel_too else 1)
    alphas = an.sp.alphas()
    cols = pl.colors(len(alphas), "turbo")
    drawn = False
    missing_pj = []
    all_used = []
    for k, a in enumerate(alphas):
        phi, est, used = an.at_fixed_rate(a, gdot, name)
        if phi.size == 0:
            continue
        all_used += list(used)
        v, e = est.value, est.error
        if scale is not None:
            v, e = v * scale(used), e * scale(used)
        exact = np.isclose(used, gdot, rtol=1e-9)
        pj = an.phi_J(a)
        targets = [(ax[0, 0], phi)]
        if rel_too:
            if pj is not None:
                targets.append((ax[0, 1], phi / pj[0]))
            else:
                missing_pj.append(a)
        for axis, xv in targets:
            labelled = axis is not ax[0, 0]  # the legend is on the first panel
            for sel, filled in ((exact, True), (~exact, False)):
                h = pl.errorbar(axis, xv[sel], v[sel], e[sel], est.converged[sel], color=cols[k],
                                marker=pl.MARKERS[k % len(pl.MARKERS)], filled=filled,
                                label=None if labelled else pl.fmt_alpha(a))
                labelled |= h is not None
                drawn |= h is not None
    if not drawn:
        raise MissingDataError(f"no alpha has {name} at gdot >= {gdot:g}")
    for axis in ax[0]:
        axis.set_ylabel(ylabel)
        if logy:
            axis.set_yscale("log")
    ax[0, 0].set_xlabel(pl.PHI_LABEL)
    ax[0, 0].set_title(_rate_title(gdot, all_used), fontsize=6)
    if rel_too:
        ax[0, 1].set_xlabel(pl.PHI_REL_LABEL)
        pl.vline(ax[0, 1], 1.0)
        if missing_pj:
            ax[0, 1].set_title("no phi_J for alpha " + ", ".join(f"{a:g}" for a in missing_pj),
                               fontsize=6)
    pl.legend(ax[0, 0], fontsize=6, ncol=2)
    return fig


def etap_vs_phi_all(an):
    """Paper Fig. 14: eta_p vs phi and phi/phi_J for each alpha at fixed gdot."""
    return _cross_alpha(an, "eta_p", an.opt.gdot_compare, r"$\eta_p=p/\dot\gamma$ " + pl.VISC_UNIT,
                        logy=True)


def eta_vs_phi_all(an):
    """Paper Fig. 15: eta vs phi and phi/phi_J for each alpha at fixed gdot."""
    return _cross_alpha(an, "eta", an.opt.gdot_compare, r"$\eta=\sigma/\dot\gamma$ " + pl.VISC_UNIT,
                        logy=True)


def mu_vs_phi_all(an):
    """Paper Fig. 16: mu vs phi and phi/phi_J for each alpha at fixed gdot."""
    return _cross_alpha(an, "mu", an.opt.gdot_compare, r"$\mu=\sigma/p$")


def theta_minus_all(an):
    """Paper Fig. 18: theta_- vs phi for each alpha at gdot = 1e-5."""
    return _cross_alpha(an, "theta_minus", an.opt.gdot_theta, r"$\theta_-$ [deg]", rel_too=False)


def mu_vs_J_all(an):
    """Paper Fig. 17: mu vs J for each alpha at fixed gdot."""
    _need(an, "mu", "J")
    fig, ax = pl.figure(1, 1, width=4.0, height=3.0)
    a = ax[0, 0]
    alphas = an.sp.alphas()
    cols = pl.colors(len(alphas), "turbo")
    drawn = False
    all_used = []
    for k, al in enumerate(alphas):
        _, mu, used = an.at_fixed_rate(al, an.opt.gdot_compare, "mu")
        _, J, _ = an.at_fixed_rate(al, an.opt.gdot_compare, "J")
        if mu.value.size == 0:
            continue
        drawn = True
        all_used += list(used)
        order = np.argsort(J.value)
        m = pl.MARKERS[k % len(pl.MARKERS)]
        a.errorbar(J.value[order], mu.value[order], xerr=np.nan_to_num(J.error[order]),
                   yerr=np.nan_to_num(mu.error[order]), color=cols[k], marker=m, lw=0.8,
                   label=pl.fmt_alpha(al))
        larger = ~np.isclose(used, an.opt.gdot_compare, rtol=1e-9)
        if larger.any():  # open: a larger rate than the figure's (as in _cross_alpha)
            a.plot(J.value[larger], mu.value[larger], ls="none", marker=m, mfc="white",
                   mec=cols[k], zorder=2.2)  # above the errorbar's own markers (2.1)
        bad = ~(mu.converged & J.converged)
        if bad.any():
            a.plot(J.value[bad], mu.value[bad], "o", ms=8, mfc="none", mec="red", mew=0.8,
                   label=pl.UNCONVERGED_LABEL if not pl._has_flag(a) else None)
    if not drawn:
        raise MissingDataError(f"no alpha has mu at gdot >= {an.opt.gdot_compare:g}")
    a.set_xscale("log"), a.set_xlabel(r"$J=\dot\gamma/p$"), a.set_ylabel(r"$\mu=\sigma/p$")
    a.set_title(_rate_title(an.opt.gdot_compare, all_used), fontsize=6)
    pl.legend(a, fontsize=6, ncol=2)
    return fig


def _at_jamming_rows(an, name, skip_lowest=0):
    rows, reasons = [], []
    for a in an.sp.alphas():
        try:
            rows.append((a, an.at_jamming(a, name, skip_lowest)))
        except MissingDataError as e:
            reasons.append(str(e))
    return rows, reasons


def zj_vs_alpha(an):
    """Paper Fig. 20: Z_J (without rattlers, side-to-side twice) vs alpha."""
    _need(an, "mean/z_no_rattlers")
    rows, reasons = _at_jamming_rows(an, "mean/z_no_rattlers")
    if not rows:
        raise MissingDataError("no Z_J for any alpha: " + "; ".join(reasons))
    fig, ax = pl.figure(1, 1, width=4.0, height=3.0)
    a = ax[0, 0]
    pl.errorbar(a, [r[0] for r in rows], [r[1].value for r in rows], [r[1].error for r in rows],
                [r[1].converged for r in rows], marker="o", label=r"$Z_J$ (shear)")
    pl.hline(a, 6.0), pl.hline(a, 4.0)
    _alpha_axis(a, np.array([r[0] for r in rows]))
    a.set_ylabel(r"$Z_J$ (no rattlers)")
    a.set_title("dashed: isostatic 4 (disks) and 6", fontsize=7)
    _note(fig, "; ".join(reasons))
    return fig


def contact_fractions_vs_alpha(an):
    """Paper Fig. 21: side-to-side (double weight), tip-to-side, tip-to-tip fractions at phi_J;
    solid: lowest rate, open: next lowest."""
    names = [("mean/frac_side_side", "side-to-side"), ("mean/frac_tip_side", "tip-to-side"),
             ("mean/frac_tip_tip", "tip-to-tip")]
    _need(an, *(n for n, _ in names))
    fig, ax = pl.figure(1, 1, width=4.0, height=3.0)
    a = ax[0, 0]
    drawn = False
    reasons = []
    for k, (n, lab) in enumerate(names):
        for skip, filled in ((0, True), (1, False)):
            rows, why = _at_jamming_rows(an, n, skip)
            rows = [r for r in rows if r[0] > 0]
            reasons += why
            if rows:
                drawn = True
                pl.errorbar(a, [r[0] for r in rows], [r[1].value for r in rows],
                            [r[1].error for r in rows], [r[1].converged for r in rows],
                            color=f"C{k}", marker=pl.MARKERS[k], filled=filled,
                            label=lab if filled else None)
    if not drawn:
        raise MissingDataError("no contact fractions at phi_J: " + "; ".join(sorted(set(reasons))))
    _alpha_axis(a, an.sp.alphas()[an.sp.alphas() > 0])
    a.set_ylabel(r"fraction of contacts at $\phi_J$")
    a.set_title("solid: lowest rate, open: next lowest", fontsize=7)
    pl.legend(a)
    return fig


def _need_positive_alpha(an):
    """Figures across alpha > 0: say first when no alpha > 0 has data at all (a sweep stopped
    before any spherocylinder task finished), before what else they would lack."""
    if not any(a > 0 for a in an.sp.alphas()):
        raise MissingDataError(_no_positive_alpha(an, []))


def _no_positive_alpha(an, reasons):
    """Why no alpha > 0 can be drawn: the phi_J reasons, or that no alpha > 0 has data."""
    if reasons:
        return "no alpha > 0 with phi_J: " + "; ".join(reasons)
    with_data = ", ".join(f"{a:g}" for a in an.sp.alphas()) or "none"
    waiting = np.flatnonzero(~an.ds.finished & (an.ds.alpha > 0))
    shown = ", ".join(an.ds.describe_task(i) for i in waiting[:4])
    more = f" and {waiting.size - 4} more" if waiting.size > 4 else ""
    return (f"no alpha > 0 has finished tasks (alphas with data: {with_data})"
            + (f"; not finished: {shown}{more}" if waiting.size else ""))


def _lowest_near_jamming(an, alpha):
    g = an.lowest_rate(alpha)
    phi = _near_jamming_phi(an, alpha, g)
    pts = an.sp.where(alpha=alpha, phi=phi, gdot=g)
    return pts[0], phi, g


def pvartheta_pside(an):
    """Paper Fig. 24: (a) P(vartheta) for each alpha at phi ~ phi_J and the lowest rate,
    (b) P_side vs phi/phi_J at the lowest rate."""
    _need_positive_alpha(an)
    _need_measurement(an, "P_all", "P_side_all", "vartheta_edges")
    fig, ax = pl.figure(1, 2)
    pts, labels, reasons = [], [], []
    alphas = [a for a in an.sp.alphas() if a > 0]
    for a in alphas:
        try:
            p, phi, g = _lowest_near_jamming(an, a)
            pts.append(p), labels.append(pl.fmt_alpha(a) + f", phi {phi:g}")
        except MissingDataError as e:
            reasons.append(str(e))
    if not pts:
        raise MissingDataError(_no_positive_alpha(an, reasons))
    _plot_P(an, ax[0, 0], pts, labels)
    ax[0, 0].set_ylabel(r"$\mathcal{P}(\vartheta)$ at $\phi\approx\phi_J$")
    pl.legend(ax[0, 0], fontsize=5)
    cols = pl.colors(len(alphas), "turbo")
    for k, a in enumerate(alphas):
        pj = an.phi_J(a)
        if pj is None:
            continue
        g = an.lowest_rate(a)
        _, _, pp = an.along_phi(a, g, "p")
        rows = [(an.sp.phi[p], an.sp.array("P_side_all", p)) for p in pp]
        rows = [r for r in rows if r[1] is not None]
        if rows:
            pl.errorbar(ax[0, 1], np.array([r[0] for r in rows]) / pj[0],
                        [r[1].value[0] for r in rows], [r[1].error[0] for r in rows],
                        [bool(r[1].converged[0]) for r in rows], color=cols[k],
                        marker=pl.MARKERS[k % len(pl.MARKERS)], label=pl.fmt_alpha(a))
    ax[0, 1].set_xlabel(pl.PHI_REL_LABEL), ax[0, 1].set_ylabel(r"$\mathcal{P}_\mathrm{side}$")
    pl.vline(ax[0, 1], 1.0)
    pl.legend(ax[0, 1], fontsize=6)
    _note(fig, "; ".join(reasons))
    return fig


def c2_vs_phi_all(an):
    """Paper Fig. 26: C2 and vartheta2 vs phi/phi_J for each alpha at its lowest rate."""
    _need_positive_alpha(an)
    _need_measurement(an, "C_all", "vartheta_m_all")
    fig, ax = pl.figure(1, 2)
    alphas = [a for a in an.sp.alphas() if a > 0 and an.phi_J(a) is not None]
    if not alphas:
        raise MissingDataError(_no_positive_alpha(
            an, [f"no phi_J: {an.phi_J_reason(a)}" for a in an.sp.alphas() if a > 0]))
    cols = pl.colors(len(alphas), "turbo")
    for k, a in enumerate(alphas):
        pj = an.phi_J(a)[0]
        _, _, pp = an.along_phi(a, an.lowest_rate(a), "p")
        rows = [(an.sp.phi[p], an.sp.array("C_all", p),
                 an.sp.array("vartheta_m_all", p, period=VARTHETA_PERIODS,
                             low=0.0, closed_top=True)) for p in pp]
        rows = [r for r in rows if r[1] is not None and r[2] is not None]
        if not rows:
            continue
        x = np.array([r[0] for r in rows]) / pj
        conv = [bool(r[1].converged[0]) for r in rows]
        m = pl.MARKERS[k % len(pl.MARKERS)]
        pl.errorbar(ax[0, 0], x, [r[1].value[0] for r in rows], [r[1].error[0] for r in rows],
                    conv, color=cols[k], marker=m, label=pl.fmt_alpha(a))
        pl.errorbar(ax[0, 1], x, np.degrees([r[2].value[0] for r in rows]),
                    np.degrees([r[2].error[0] for r in rows]), conv, color=cols[k], marker=m)
    ax[0, 0].set_ylabel(r"$C_2$"), ax[0, 1].set_ylabel(r"$\vartheta_2$ [deg]")
    for axis in ax[0]:
        axis.set_xlabel(pl.PHI_REL_LABEL)
        pl.vline(axis, 1.0)
    pl.hline(ax[0, 1], 90.0)
    pl.legend(ax[0, 0], fontsize=6)
    return fig


def r_at_half_pi(an, point):
    """R(pi/2): the force ratio of the two flat bins next to vartheta = pi/2, weighted by their
    contact weight (P times bin arc); errors combined as if independent."""
    i = an.sp.members[point][0]
    R = an.sp.array("R_all", point)
    P = an.sp.array("P_all", point)
    if R is None or P is None:
        return np.nan, np.nan, False
    edges = an.ds.measurement("vartheta_edges", i)
    arc = np.diff(an.ds.measurement("arc_edges", i))
    k = int(np.clip(np.searchsorted(edges, np.pi / 2) - 1, 0, edges.size - 2))
    lo, hi = (k, k + 1) if np.isclose(edges[k + 1], np.pi / 2) else (k, k)
    idx = np.unique([lo, hi])
    w = P.value[idx] * arc[idx]
    if not np.all(np.isfinite(w)) or w.sum() <= 0:
        return np.nan, np.nan, False
    v = np.sum(w * R.value[idx]) / w.sum()
    e = np.sqrt(np.sum((w * R.error[idx]) ** 2)) / w.sum()
    return v, e, bool(R.converged[idx].all())


def r_vartheta(an):
    """Paper Fig. 27: (a) R(vartheta) for each alpha at phi ~ phi_J and the lowest rate,
    (b) R(pi/2) vs phi/phi_J."""
    _need_positive_alpha(an)
    _need_measurement(an, "R_all", "P_all", "vartheta_edges", "arc_edges")
    fig, ax = pl.figure(1, 2)
    alphas = [a for a in an.sp.alphas() if a > 0]
    pts, labels, reasons = [], [], []
    for a in alphas:
        try:
            p, phi, g = _lowest_near_jamming(an, a)
            pts.append(p), labels.append(pl.fmt_alpha(a))
        except MissingDataError as e:
            reasons.append(str(e))
    if not pts:
        raise MissingDataError(_no_positive_alpha(an, reasons))
    _plot_P(an, ax[0, 0], pts, labels, name="R_all")
    ax[0, 0].set_yscale("linear")
    ax[0, 0].set_ylabel(r"force ratio $\mathcal{R}(\vartheta)$")
    pl.legend(ax[0, 0], fontsize=6)
    cols = pl.colors(len(alphas), "turbo")
    for k, a in enumerate(alphas):
        pj = an.phi_J(a)
        if pj is None:
            continue
        _, _, pp = an.along_phi(a, an.lowest_rate(a), "p")
        vals = np.array([r_at_half_pi(an, p) for p in pp], dtype=object)
        if vals.size == 0:
            continue
        pl.errorbar(ax[0, 1], an.sp.phi[pp] / pj[0], vals[:, 0].astype(float),
                    vals[:, 1].astype(float), vals[:, 2].astype(bool), color=cols[k],
                    marker=pl.MARKERS[k % len(pl.MARKERS)], label=pl.fmt_alpha(a))
    ax[0, 1].set_xlabel(pl.PHI_REL_LABEL), ax[0, 1].set_ylabel(r"$\mathcal{R}(\pi/2)$")
    pl.vline(ax[0, 1], 1.0), pl.hline(ax[0, 1], 1.0)
    pl.legend(ax[0, 1], fontsize=6)
    _note(fig, "; ".join(reasons))
    return fig


CROSS_ALPHA = [
    ("p0_n_vs_phi", p0_n_vs_phi), ("sigma0_nprime_vs_phi", sigma0_n_vs_phi),
    ("phiJ_vs_alpha", phij_vs_alpha), ("etap_vs_phi_all", etap_vs_phi_all),
    ("eta_vs_phi_all", eta_vs_phi_all), ("mu_vs_phi_all", mu_vs_phi_all),
    ("mu_vs_J_all", mu_vs_J_all), ("theta_minus_all", theta_minus_all),
    ("ZJ_vs_alpha", zj_vs_alpha), ("contact_fractions_vs_alpha", contact_fractions_vs_alpha),
    ("Pvartheta_Pside_vs_alpha", pvartheta_pside), ("C2_vs_phi_all", c2_vs_phi_all),
    ("R_vartheta", r_vartheta),
]


def plan(an):
    """(file name, builder, alpha or None) for every figure to attempt, in order."""
    out = []
    for a in an.alphas():
        for name, fn in PER_ALPHA:
            out.append((f"{name}_a{a:g}", fn, a))
    for a in an.opt.scaling_alphas:
        for name, fn in SCALING:
            out.append((f"{name}_a{a:g}", fn, a))
    for name, fn in CROSS_ALPHA:
        out.append((name, fn, None))
    return out


_SHARED = {}


def _build_one(k):
    """Build and save figure k of the plan (runs in a worker when jobs > 1)."""
    import matplotlib.pyplot as plt

    an, outdir, todo = _SHARED["an"], _SHARED["outdir"], _SHARED["todo"]
    name, fn, alpha = todo[k]
    # (The scaling figures give the scan's own reason, which names --scaling-alphas.)
    if alpha is not None and fn not in dict(SCALING).values() and an.no_data_reason(alpha):
        return name, None, an.no_data_reason(alpha)
    try:
        fig = fn(an) if alpha is None else fn(an, alpha)
    except MissingDataError as e:
        plt.close("all")
        return name, None, str(e)
    return name, pl.save(fig, outdir, name), None


def build_all(an, outdir, log=print, jobs=1):
    """Build and save every figure; returns (written {name: [png, pdf]}, skipped {name: why}).

    jobs > 1 builds figures in that many forked worker processes (figures are independent;
    the analysis is shared by fork, not copied through pickles).
    """
    todo = plan(an)
    _SHARED.update(an=an, outdir=outdir, todo=todo)
    written, skipped = {}, {}
    if jobs > 1 and len(todo) > 1:
        import multiprocessing

        pool = multiprocessing.get_context("fork").Pool(jobs)
        results = pool.imap(_build_one, range(len(todo)))
    else:
        pool = None
        results = map(_build_one, range(len(todo)))
    try:
        for k, (name, paths, why) in enumerate(results, start=1):
            head = f"[{k}/{len(todo)}] {name}"
            if paths is None:
                skipped[name] = why
                log(f"{head}: skipped: {why}")
            else:
                written[name] = paths
                log(f"{head}: wrote {paths[0]} and .pdf")
    finally:
        if pool is not None:
            pool.close()
            pool.join()
        _SHARED.clear()
    return written, skipped
