"""Herschel-Bulkley fits and phi_J from the yield stress, on data from known laws.

Coverage: over repeated noisy draws (each a fresh synthetic archive) the fraction of true
parameters within one reported error must be 0.683 within three binomial standard deviations
of the number of draws (conftest.binomial_ok).  The measured fractions are printed
(pytest -s shows them)."""
import numpy as np
import pytest
from conftest import binomial_ok

from sphero_analysis import archive, reports, rheology_fits as rf, synthetic
from sphero_analysis.analysis import Analysis
from sphero_analysis.combine import StatePoints
from sphero_analysis.errors import MissingDataError

TRUE = dict(phi_J=0.9, c0=0.5, y=1.1, c=0.8, n=0.4)
RATES = [1e-4, 4e-5, 1e-5, 4e-6, 1e-6]
PHIS = list(np.round(np.linspace(0.91, 0.95, 8), 5))


def hb_archive(path, rng, rel_noise=0.01, alpha=2.0, phis=PHIS, rates=RATES, converged=None):
    tasks = synthetic.grid_tasks([alpha], phis, rates, [1])
    p = synthetic.herschel_bulkley_law(tasks["phi"], tasks["gdot"], **TRUE)
    synthetic.simple_archive(path, tasks, {"p": p}, rel_noise=rel_noise, rng=rng,
                             converged=converged)
    return tasks


def true_hb(phi):
    return np.array([TRUE["c0"] * (phi - TRUE["phi_J"]) ** TRUE["y"], TRUE["c"], TRUE["n"]])


def test_hb_recovers_the_law_within_errors(tmp_path):
    path = str(tmp_path / "hb.h5")
    hb_archive(path, np.random.default_rng(11))
    fits, skipped = rf.hb_fits(StatePoints(archive.load([path])), 2.0, "p")
    assert len(fits) == len(PHIS) and not skipped
    for f in fits:
        assert f.physical and f.fit.dof == 2
        z = (f.fit.values - true_hb(f.phi)) / f.fit.errors
        assert np.all(np.abs(z) < 4), (f.phi, f.fit.values, f.fit.errors)


def test_hb_exact_data_exactly():
    g = np.array(RATES)
    y = 0.02 + 0.5 * g**0.35
    f = rf.herschel_bulkley(g, y, 1e-4 * y)
    np.testing.assert_allclose(f.values, [0.02, 0.5, 0.35], rtol=1e-6)
    assert f.chi2 < 1e-12
    np.testing.assert_allclose(rf.hb_curve(f, g), y, rtol=1e-9)


def test_hb_and_phij_errors_are_honest(tmp_path):
    rng = np.random.default_rng(2024)
    draws = 40
    hits, n = np.zeros(3), 0
    pj_hits = y_hits = 0
    for d in range(draws):
        path = str(tmp_path / f"d{d}.h5")
        hb_archive(path, rng)
        sp = StatePoints(archive.load([path]))
        fits, _ = rf.hb_fits(sp, 2.0, "p")
        for f in fits:
            assert f.fit.success
            hits += np.abs(f.fit.values - true_hb(f.phi)) < f.fit.errors
            n += 1
        o = rf.onset_fit(2.0, fits)
        pj_hits += abs(o.fit["phi_J"] - TRUE["phi_J"]) < o.fit.error("phi_J")
        y_hits += abs(o.fit["y"] - TRUE["y"]) < o.fit.error("y")
    frac = hits / n
    print(f"\ncoverage HB ({n} fits): p0 {frac[0]:.3f}, c {frac[1]:.3f}, n {frac[2]:.3f}; "
          f"phi_J from p0 ({draws} draws): phi_J {pj_hits / draws:.3f}, y {y_hits / draws:.3f}")
    for h in hits:
        assert binomial_ok(h, n)
    assert binomial_ok(pj_hits, draws) and binomial_ok(y_hits, draws)


def test_onset_fit_errors_are_honest():
    rng = np.random.default_rng(5)
    phi = np.linspace(0.85, 0.9, 7)
    truth = 0.3 * (phi - 0.843) ** 1.2
    draws, hits = 200, np.zeros(3)
    for _ in range(draws):
        e = 0.03 * truth
        f = rf.power_onset(phi, truth + e * rng.standard_normal(phi.size), e)
        assert f.success
        hits += np.abs(f.values - [0.843, 0.3, 1.2]) < f.errors
    print(f"\ncoverage p0 = c (phi - phi_J)^y ({draws} draws): phi_J {hits[0] / draws:.3f}, "
          f"c {hits[1] / draws:.3f}, y {hits[2] / draws:.3f}")
    for h in hits:
        assert binomial_ok(h, draws)


def test_quadratic_onset_exact():
    phi = np.linspace(0.85, 0.9, 6)
    d = phi - 0.84
    v = 0.2 * d + 3.0 * d * d
    f = rf.quadratic_onset(phi, v, 1e-3 * v)
    np.testing.assert_allclose(f.values, [0.84, 0.2, 3.0], rtol=1e-6)
    np.testing.assert_allclose(rf.onset_curve(rf.power_onset(phi, v, 1e-3 * v), phi), v,
                               rtol=0.05)


def test_below_jamming_fits_are_unphysical_and_left_out(tmp_path):
    path = str(tmp_path / "newton.h5")
    # Below jamming: Newtonian at small rates, shear thinning above (p0 -> negative in a fit).
    phis = [0.86, 0.87, 0.88]
    tasks = synthetic.grid_tasks([2.0], phis, RATES, [1])
    eta = 50 / (0.9 - tasks["phi"]) ** 2
    p = eta * tasks["gdot"] / (1 + (eta * tasks["gdot"] / 1e-3) ** 0.6)
    synthetic.simple_archive(path, tasks, {"p": p}, rel_noise=0.001,
                             rng=np.random.default_rng(1))
    fits, _ = rf.hb_fits(StatePoints(archive.load([path])), 2.0)
    assert fits and not any(f.physical for f in fits)
    assert all(f.fit["y0"] < 0 for f in fits)
    with pytest.raises(MissingDataError, match="found 0"):
        rf.onset_fit(2.0, fits)


def test_too_few_rates_named(tmp_path):
    path = str(tmp_path / "few.h5")
    tasks = synthetic.grid_tasks([1.0], [0.9, 0.91], RATES[:3], [1])
    synthetic.simple_archive(path, tasks, {"p": 0.01 + tasks["gdot"]}, rel_noise=0.01)
    fits, skipped = rf.hb_fits(StatePoints(archive.load([path])), 1.0)
    assert not fits and len(skipped) == 2
    assert "alpha 1, phi 0.9: 3 finished strain rates <= 0.0001, 3 of them with a value and " \
        "an error > 0 (need 4)" == skipped[0][1]
    with pytest.raises(MissingDataError, match="at least 4 strain rates, got 3"):
        rf.herschel_bulkley(RATES[:3], [1, 2, 3], [1, 1, 1])


def test_unconverged_inputs_are_counted_in_the_table(tmp_path):
    path = str(tmp_path / "hb.h5")
    conv = np.ones((len(PHIS) * len(RATES), 1), bool)
    conv[0, 0] = False  # first phi, fastest rate
    hb_archive(path, np.random.default_rng(3), converged=conv)
    an = Analysis(archive.load([path]))
    fits, _ = an.hb[("p", 2.0)]
    assert fits[0].n_unconverged == 1 and all(f.n_unconverged == 0 for f in fits[1:])
    t = reports.hb_table(an, "p")
    assert t.rows[0]["unconverged_inputs"] == 1
    s = reports.summary_table(an)
    assert s.rows[0]["unconverged_inputs"] == 1
    assert s.rows[0]["phi_J_p"] == pytest.approx(0.9, abs=4 * s.rows[0]["phi_J_p_err"])
