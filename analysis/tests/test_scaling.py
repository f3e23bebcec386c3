"""The critical-scaling fit on data from a known g(x) with known phi_J, beta, y."""
import numpy as np
import pytest
from conftest import binomial_ok

from sphero_analysis import archive, scaling, synthetic
from sphero_analysis.combine import StatePoints
from sphero_analysis.errors import MissingDataError

TRUE = dict(phi_J=0.9058, beta=2.98, y=0.85)
COEFFS = [-0.0134, 3.8885, -1.4721, -2.6821, -0.9309]  # ln g(x), c0..c4
RATES = [1e-4, 4e-5, 1e-5, 4e-6, 1e-6, 4e-7]
PHIS = list(np.round(np.arange(0.88, 0.9111, 0.0025), 4)) + [0.87, 0.92]


def scaling_archive(path, rng, rel_noise=0.01):
    tasks = synthetic.grid_tasks([4.0], PHIS, RATES, [1])
    p = synthetic.scaling_law(tasks["phi"], tasks["gdot"], TRUE["phi_J"], TRUE["beta"],
                              TRUE["y"], COEFFS)
    synthetic.simple_archive(path, tasks, {"p": p}, rel_noise=rel_noise, rng=rng)


def test_paper_parametrisation():
    # The paper's quoted fit: beta = 2.98, y = 0.85 give q = 0.222 and 1/(z nu) = 0.26.
    q, s = scaling.exponents(2.98, 0.85)
    assert q == pytest.approx(0.222, abs=5e-4) and s == pytest.approx(0.26, abs=5e-3)
    # p0 ~ gdot^q x^y is gdot-independent: y = q z nu; eta_p ~ gdot^(q-1) |x|^-beta is too.
    assert q * (2.98 + 0.85) == pytest.approx(0.85)
    assert (1 - q) / s == pytest.approx(2.98)


def test_model_and_jacobian():
    rng = np.random.default_rng(0)
    phi = rng.uniform(0.88, 0.91, 20)
    g = 10 ** rng.uniform(-6, -4, 20)
    params = np.array([TRUE["phi_J"], TRUE["beta"], TRUE["y"]] + COEFFS)
    p = scaling.model(params, phi, g)
    np.testing.assert_allclose(p, synthetic.scaling_law(phi, g, TRUE["phi_J"], TRUE["beta"],
                                                        TRUE["y"], COEFFS), rtol=1e-12)
    J = scaling.jacobian(params, phi, g)
    for k in range(params.size):
        h = 1e-6 * max(1.0, abs(params[k]))
        up, dn = params.copy(), params.copy()
        up[k] += h
        dn[k] -= h
        fd = (scaling.model(up, phi, g) - scaling.model(dn, phi, g)) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())


def test_recovers_known_law(tmp_path):
    path = str(tmp_path / "s.h5")
    scaling_archive(path, np.random.default_rng(1))
    sc = scaling.scan(StatePoints(archive.load([path])), 4.0)
    np.testing.assert_allclose(sc.gdot_max, [1e-5, 4e-5, 1e-4])
    assert sc.gdot_max[sc.quote] == pytest.approx(4e-5)
    for f in sc.fits:
        assert f.success
        z = (f.values[:3] - [TRUE["phi_J"], TRUE["beta"], TRUE["y"]]) / f.errors[:3]
        assert np.all(np.abs(z) < 4), (f.values[:3], f.errors[:3])
        assert 0.5 < f.chi2_dof < 1.6
    f = sc.fits[sc.quote]
    # Window and rate cut: 13 packings (0.87 and 0.92 are outside) at the 5 rates <= 4e-5.
    assert f.n_points == 13 * 5 and f.dof == 13 * 5 - 8
    q, s = scaling.exponents(TRUE["beta"], TRUE["y"])
    assert f.extra["q"] == pytest.approx(q, abs=4 * f.extra["q_err"])
    assert f.extra["inv_znu"] == pytest.approx(s, abs=4 * f.extra["inv_znu_err"])


def test_errors_are_honest(tmp_path):
    rng = np.random.default_rng(77)
    draws, hits = 40, np.zeros(3)
    for d in range(draws):
        path = str(tmp_path / f"s{d}.h5")
        scaling_archive(path, rng)
        sp = StatePoints(archive.load([path]))
        pts, est, ok = scaling.fit_points(sp, scaling.select_points(sp, 4.0, (0.88, 0.911), 4e-5))
        f = scaling.scaling_fit(sp.phi[pts], sp.gdot[pts], est.value[ok], est.error[ok])
        assert f.success
        hits += np.abs(f.values[:3] - [TRUE["phi_J"], TRUE["beta"], TRUE["y"]]) < f.errors[:3]
    frac = hits / draws
    print(f"\ncoverage scaling fit ({draws} draws, gdot_max 4e-5): phi_J {frac[0]:.3f}, "
          f"beta {frac[1]:.3f}, y {frac[2]:.3f}")
    for h in hits:
        assert binomial_ok(h, draws)


def test_too_little_data(tmp_path):
    with pytest.raises(MissingDataError, match="needs at least 10 data points, got 6"):
        scaling.scaling_fit(np.linspace(0.88, 0.9, 6), np.full(6, 1e-5), np.ones(6), np.ones(6))
    path = str(tmp_path / "s.h5")
    scaling_archive(path, np.random.default_rng(1))
    with pytest.raises(MissingDataError, match=r"no simulated strain rate in \[0.001, 0.01\]"):
        scaling.scan(StatePoints(archive.load([path])), 4.0, gdot_range=(1e-3, 1e-2))
