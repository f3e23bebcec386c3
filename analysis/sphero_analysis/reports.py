"""The tables of an Analysis: state points (with the error used and why), Herschel-Bulkley fits,
scaling scans, quantities at jamming, and the per-alpha summary of phi_J, exponents and fit
quality.  Every table says where its inputs had unconverged errors."""
import numpy as np

from .errors import MissingDataError
from .rheology_fits import OnsetFit
from .tables import Table

STATEPOINT_QUANTITIES = ["p", "sigma", "mu", "theta_minus", "mean/z", "mean/z_no_rattlers"]


def statepoints_table(an, quantities=STATEPOINT_QUANTITIES):
    cols = ["alpha", "phi", "gdot", "N", "tasks", "unfinished"]
    qs = [q for q in quantities if an.ds.has(q)]
    for q in qs:
        s = q.replace("mean/", "")
        cols += [s, f"{s}_err", f"{s}_err_in_run", f"{s}_err_spread", f"{s}_err_used",
                 f"{s}_converged"]
    t = Table("statepoints", cols, note=(
        "one row per (alpha, phi, gdot): seeds combined by weighted mean; *_err is the larger of "
        "the in-run error and the seed-to-seed spread, *_err_used says which; *_converged = 0 "
        "flags a member task whose error estimate did not converge"))
    est = {q: an.sp.scalar(q) for q in qs}
    for p in range(len(an.sp)):
        row = dict(alpha=an.sp.alpha[p], phi=an.sp.phi[p], gdot=an.sp.gdot[p], N=an.sp.N[p],
                   tasks=int(an.sp.members[p].size), unfinished=int(an.sp.unfinished[p].size))
        for q in qs:
            s, e = q.replace("mean/", ""), est[q]
            row.update({s: e.value[p], f"{s}_err": e.error[p], f"{s}_err_in_run": e.error_in[p],
                        f"{s}_err_spread": e.error_spread[p],
                        f"{s}_err_used": "none" if e.n[p] == 0 else e.source[p],
                        f"{s}_converged": bool(e.converged[p])})
        t.add(**row)
    return t


def hb_table(an, quantity):
    sym = "p" if quantity == "p" else "sigma"
    t = Table(f"hb_{sym}", ["alpha", "phi", f"{sym}0", f"{sym}0_err", "c", "c_err", "n", "n_err",
                            "chi2_dof", "dof", "rates", "gdot_min", "gdot_max", "physical",
                            "unconverged_inputs", "status"],
              note=f"Herschel-Bulkley fits {sym} = {sym}0 + c gdot^n per (alpha, phi); physical: "
                   f"{sym}0 >= 0 and the fit converged (only those enter phi_J); "
                   "unconverged_inputs: rates whose combined error is not converged")
    for (q, a), (fits, skipped) in sorted(an.hb.items()):
        if q != quantity:
            continue
        for f in fits:
            t.add(alpha=a, phi=f.phi, **{f"{sym}0": f.fit["y0"], f"{sym}0_err": f.fit.error("y0")},
                  c=f.fit["c"], c_err=f.fit.error("c"), n=f.fit["n"], n_err=f.fit.error("n"),
                  chi2_dof=f.fit.chi2_dof, dof=f.fit.dof, rates=f.gdot.size,
                  gdot_min=f.gdot.min(), gdot_max=f.gdot.max(), physical=f.physical,
                  unconverged_inputs=f.n_unconverged,
                  status="ok" if f.fit.success else f"failed: {f.fit.message}")
        for phi, why in skipped:
            t.add(alpha=a, phi=phi, status=f"not fitted: {why}")
    return t


def scaling_table(an, alpha):
    sc = an.scans.get(alpha)
    t = Table(f"scaling_scan_a{alpha:g}",
              ["alpha", "gdot_max", "points", "phi_J", "phi_J_err", "beta", "beta_err", "y",
               "y_err", "q", "q_err", "inv_znu", "inv_znu_err", "chi2_dof", "dof", "quoted",
               "unconverged_inputs", "status"],
              note="scaling fit p = gdot^q g((phi - phi_J)/gdot^(1/z nu)), ln g 4th order, "
                   "z nu = beta + y, q = y/(beta + y), 1/(z nu) = 1/(beta + y)")
    if sc is None or isinstance(sc, str):
        return t
    for k, (g, f) in enumerate(zip(sc.gdot_max, sc.fits)):
        if f is None:
            t.add(alpha=alpha, gdot_max=g, status=f"not fitted: {sc.reasons[k]}")
            continue
        t.add(alpha=alpha, gdot_max=g, points=f.n_points, phi_J=f["phi_J"],
              phi_J_err=f.error("phi_J"), beta=f["beta"], beta_err=f.error("beta"), y=f["y"],
              y_err=f.error("y"), q=f.extra["q"], q_err=f.extra["q_err"],
              inv_znu=f.extra["inv_znu"], inv_znu_err=f.extra["inv_znu_err"],
              chi2_dof=f.chi2_dof, dof=f.dof, quoted=k == sc.quote,
              unconverged_inputs=sc.n_unconverged[k],
              status="ok" if f.success else f"failed: {f.message}")
    return t


def jamming_table(an):
    names = [("mean/z_no_rattlers", "Z_J"), ("mean/z", "Z_J_with_rattlers"),
             ("mean/frac_side_side", "frac_side_side"), ("mean/frac_tip_side", "frac_tip_side"),
             ("mean/frac_tip_tip", "frac_tip_tip")]
    t = Table("at_jamming", ["alpha", "quantity", "value", "error", "gdot", "phi_below",
                             "phi_above", "converged", "status"],
              note="linear interpolation at phi_J (from p0) between the packings bracketing it, "
                   "at the lowest rate that brackets phi_J; the error includes phi_J's")
    for a in an.sp.alphas():
        for q, label in names:
            if not an.ds.has(q):
                continue
            try:
                r = an.at_jamming(a, q)
                t.add(alpha=a, quantity=label, value=r.value, error=r.error, gdot=r.gdot,
                      phi_below=r.phi_a, phi_above=r.phi_b, converged=r.converged, status="ok")
            except MissingDataError as e:
                t.add(alpha=a, quantity=label, status=str(e))
    return t


def summary_table(an):
    t = Table("summary", [
        "alpha", "phi_J_p", "phi_J_p_err", "ybar_p", "ybar_p_err", "chi2_dof_p", "packings_p",
        "phi_J_p_quadratic", "chi2_dof_p_quadratic", "phi_J_sigma", "phi_J_sigma_err",
        "ybar_sigma", "ybar_sigma_err", "chi2_dof_sigma", "packings_sigma", "n_range_p",
        "n_range_sigma", "scaling_gdot_max", "scaling_phi_J", "scaling_phi_J_err",
        "scaling_beta", "scaling_beta_err", "scaling_y", "scaling_y_err", "scaling_q",
        "scaling_q_err", "scaling_inv_znu", "scaling_inv_znu_err", "scaling_chi2_dof", "Z_J",
        "Z_J_err", "unconverged_inputs", "notes"],
        note="phi_J from p0 = c (phi - phi_J)^ybar over the physical Herschel-Bulkley fits (and "
             "from sigma0); quadratic: p0 = c1 (phi - phi_J) + c2 (phi - phi_J)^2; scaling: the "
             "critical-scaling fit at the quoted gdot_max; unconverged_inputs counts HB fits "
             "(and scaling points) that used an unconverged error")
    for a in an.all_alphas():
        row, notes, unc = {"alpha": a}, [], 0
        if an.no_data_reason(a):
            notes.append(an.no_data_reason(a))
        for q, sfx in (("p", "p"), ("sigma", "sigma")):
            o = an.onset.get((q, a))
            fits = an.hb.get((q, a), ([], []))[0]
            phys = [f for f in fits if f.physical]
            if phys:
                ns = [f.fit["n"] for f in phys]
                row[f"n_range_{sfx}"] = f"{min(ns):.3g}..{max(ns):.3g}"
            if isinstance(o, OnsetFit):
                row.update({f"phi_J_{sfx}": o.fit["phi_J"],
                            f"phi_J_{sfx}_err": o.fit.error("phi_J"),
                            f"ybar_{sfx}": o.fit["y"], f"ybar_{sfx}_err": o.fit.error("y"),
                            f"chi2_dof_{sfx}": o.fit.chi2_dof, f"packings_{sfx}": o.phi.size})
                if q == "p":
                    row["phi_J_p_quadratic"] = o.quadratic["phi_J"]
                    row["chi2_dof_p_quadratic"] = o.quadratic.chi2_dof
                unc += o.n_unconverged
                if not o.fit.success:
                    notes.append(f"{q}: phi_J fit {o.fit.message}")
            elif o is not None:
                notes.append(f"{q}: {o}")
        sc = an.scans.get(a)
        if sc is not None and not isinstance(sc, str) and sc.quote >= 0:
            f = sc.fits[sc.quote]
            row.update(scaling_gdot_max=sc.gdot_max[sc.quote], scaling_phi_J=f["phi_J"],
                       scaling_phi_J_err=f.error("phi_J"), scaling_beta=f["beta"],
                       scaling_beta_err=f.error("beta"), scaling_y=f["y"],
                       scaling_y_err=f.error("y"), scaling_q=f.extra["q"],
                       scaling_q_err=f.extra["q_err"], scaling_inv_znu=f.extra["inv_znu"],
                       scaling_inv_znu_err=f.extra["inv_znu_err"], scaling_chi2_dof=f.chi2_dof)
            unc += sc.n_unconverged[sc.quote]
        elif isinstance(sc, str):
            notes.append(f"scaling: {sc}")
        if an.ds.has("mean/z_no_rattlers"):
            try:
                z = an.at_jamming(a, "mean/z_no_rattlers")
                row.update(Z_J=z.value, Z_J_err=z.error)
                if not z.converged:
                    unc += 1
                    notes.append("Z_J uses an unconverged error")
            except MissingDataError as e:
                notes.append(f"Z_J: {e}")
        row["unconverged_inputs"] = unc
        row["notes"] = "; ".join(notes)
        t.add(**row)
    return t


def all_tables(an):
    out = [summary_table(an), statepoints_table(an), hb_table(an, "p"), hb_table(an, "sigma"),
           jamming_table(an)]
    for a in an.scans:
        out.append(scaling_table(an, a))
    return out


def print_summary(t, log=print):
    """The summary's main columns, readable in a terminal."""
    def pm(r, k, digits=4):
        v, e = r.get(k), r.get(k + "_err")
        if v is None or (isinstance(v, float) and np.isnan(v)):
            return "-"
        return f"{v:.{digits}f}" + (f" +- {e:.{digits}f}" if e is not None and np.isfinite(e)
                                    else "")

    log("summary per alpha (phi_J from p0 and sigma0; scaling fit where done):")
    for r in t.rows:
        chi = r.get("chi2_dof_p")
        log(f"  alpha {r['alpha']:g}: phi_J(p0) {pm(r, 'phi_J_p')}  ybar {pm(r, 'ybar_p', 2)}"
            f"  chi2/dof {chi:.2f}" if chi is not None and np.isfinite(chi)
            else f"  alpha {r['alpha']:g}: phi_J(p0) -")
        if r.get("phi_J_sigma") is not None:
            log(f"      phi_J(sigma0) {pm(r, 'phi_J_sigma')}  ybar' {pm(r, 'ybar_sigma', 2)}"
                f"  chi2/dof {r.get('chi2_dof_sigma', np.nan):.2f}")
        if r.get("scaling_phi_J") is not None:
            log(f"      scaling (gdot_max {r['scaling_gdot_max']:g}): phi_J "
                f"{pm(r, 'scaling_phi_J')}  beta {pm(r, 'scaling_beta', 3)}  y "
                f"{pm(r, 'scaling_y', 3)}  q {pm(r, 'scaling_q', 3)}  1/znu "
                f"{pm(r, 'scaling_inv_znu', 3)}  chi2/dof {r['scaling_chi2_dof']:.2f}")
        if r.get("Z_J") is not None:
            log(f"      Z_J {pm(r, 'Z_J', 3)}")
        if r.get("unconverged_inputs"):
            log(f"      flagged: {r['unconverged_inputs']} input(s) with unconverged errors")
        if r.get("notes"):
            log(f"      notes: {r['notes']}")
