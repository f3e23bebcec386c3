"""Quantities at phi_J by interpolation, with phi_J's own error propagated."""
import numpy as np
import pytest

from sphero_analysis import archive, jamming, synthetic
from sphero_analysis.combine import StatePoints
from sphero_analysis.errors import MissingDataError


def test_linear_law_is_interpolated_exactly():
    phi = np.array([0.84, 0.85, 0.86, 0.87])
    z = 4 + 10 * (phi - 0.84)
    v, e, a, b, _ = jamming.interpolate_at(phi, z, np.zeros(4), 0.853, 0.0)
    assert v == pytest.approx(4.13) and e == 0 and (a, b) == (1, 2)


def test_error_propagation_matches_monte_carlo():
    phi = np.array([0.84, 0.85])
    val, err = np.array([4.0, 5.0]), np.array([0.05, 0.08])
    pj, dpj = 0.8470, 0.0012
    v, e, *_ = jamming.interpolate_at(phi, val, err, pj, dpj)
    rng = np.random.default_rng(0)
    n = 200000
    qa = val[0] + err[0] * rng.standard_normal(n)
    qb = val[1] + err[1] * rng.standard_normal(n)
    x = pj + dpj * rng.standard_normal(n)
    mc = qa + (qb - qa) * (x - phi[0]) / (phi[1] - phi[0])
    assert v == pytest.approx(mc.mean(), abs=3 * mc.std() / np.sqrt(n))
    # The linearised error neglects the product of the slope's and phi_J's fluctuations.
    assert e == pytest.approx(mc.std(), rel=0.01)


def test_outside_the_data_is_refused():
    with pytest.raises(MissingDataError, match="no packings on both sides of phi_J = 0.9000"):
        jamming.interpolate_at([0.8, 0.85], [1, 2], [0.1, 0.1], 0.9, 0.001)


def test_at_jamming_uses_lowest_bracketing_rate(tmp_path):
    path = str(tmp_path / "z.h5")
    tasks = synthetic.grid_tasks([1.0], [0.84, 0.85, 0.86], [1e-5, 1e-6], [1])
    # The lowest rate lacks phi = 0.86, so it cannot bracket 0.855.
    keep = ~((tasks["gdot"] == 1e-6) & (tasks["phi"] == 0.86))
    tasks = {k: v[keep] for k, v in tasks.items()}
    z = 4 + 100 * (tasks["phi"] - 0.84) + 1e4 * tasks["gdot"]
    synthetic.simple_archive(path, tasks, {"mean/z_no_rattlers": z}, rel_noise=0.001,
                             rng=np.random.default_rng(1))
    sp = StatePoints(archive.load([path]))
    r = jamming.at_jamming(sp, 1.0, "mean/z_no_rattlers", 0.845, 0.0)
    assert r.gdot == 1e-6 and (r.phi_a, r.phi_b) == (0.84, 0.85)
    assert r.value == pytest.approx(4.5 + 0.01, abs=4 * r.error)
    r = jamming.at_jamming(sp, 1.0, "mean/z_no_rattlers", 0.855, 0.0)
    assert r.gdot == 1e-5 and r.value == pytest.approx(5.5 + 0.1, abs=4 * r.error)
    assert jamming.nearest_phi(sp, 1.0, 0.8561) == 0.86
