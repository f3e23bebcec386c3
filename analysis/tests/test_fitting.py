"""The least-squares core against closed forms."""
import numpy as np
import pytest

from sphero_analysis.fitting import (coverage_bound, least_squares_fit, linear_fit,
                                     two_parameter_grid)


def straight_line_closed_form(x, y, s):
    """Weighted straight line y = a + b x (textbook sums), with its covariance."""
    w = 1 / s**2
    S, Sx, Sy = w.sum(), (w * x).sum(), (w * y).sum()
    Sxx, Sxy = (w * x * x).sum(), (w * x * y).sum()
    D = S * Sxx - Sx**2
    a, b = (Sxx * Sy - Sx * Sxy) / D, (S * Sxy - Sx * Sy) / D
    return a, b, np.array([[Sxx / D, -Sx / D], [-Sx / D, S / D]])


def test_linear_fit_matches_textbook_line():
    rng = np.random.default_rng(1)
    x = np.linspace(0, 3, 12)
    s = 0.1 + 0.05 * x
    y = 1.5 - 0.7 * x + s * rng.standard_normal(x.size)
    c, cov, chi2 = linear_fit(np.column_stack([np.ones_like(x), x]), y, s)
    a, b, C = straight_line_closed_form(x, y, s)
    np.testing.assert_allclose(c, [a, b], rtol=1e-10)
    np.testing.assert_allclose(cov, C, rtol=1e-8)
    assert chi2 == pytest.approx(np.sum(((a + b * x - y) / s) ** 2))


def test_nonlinear_fit_of_a_line_gives_the_same_covariance():
    rng = np.random.default_rng(2)
    x = np.linspace(-1, 1, 9)
    s = np.full(x.size, 0.2)
    y = 0.3 + 2.0 * x + s * rng.standard_normal(x.size)
    f = least_squares_fit(lambda p: (p[0] + p[1] * x - y) / s, [0.0, 0.0], ["a", "b"])
    a, b, C = straight_line_closed_form(x, y, s)
    np.testing.assert_allclose(f.values, [a, b], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(f.errors, np.sqrt(np.diag(C)), rtol=1e-6)
    assert f.dof == 7 and f.success and f["b"] == pytest.approx(b)


def test_bound_hit_is_not_a_success():
    x = np.linspace(0, 1, 5)
    y = 2 * x
    f = least_squares_fit(lambda p: (p[0] * x - y) / 0.1, [0.5], ["k"], bounds=([0.0], [1.0]))
    assert not f.success and "bound" in f.message


def test_two_parameter_grid_matches_lstsq():
    rng = np.random.default_rng(3)
    x = np.linspace(0.1, 2, 10)
    y = rng.standard_normal(10)
    s = rng.uniform(0.5, 1.5, 10)
    ns = np.array([0.3, 0.7, 1.4])
    b1, b2, chi2 = two_parameter_grid(np.ones((1, 10)), x[None, :] ** ns[:, None], y, s)
    for k, n in enumerate(ns):
        c, _, ch = linear_fit(np.column_stack([np.ones(10), x**n]), y, s)
        np.testing.assert_allclose([b1[k], b2[k], chi2[k]], [c[0], c[1], ch], rtol=1e-9)


def test_coverage_bound_is_three_binomial_sigmas():
    assert coverage_bound(100) == pytest.approx(3 * np.sqrt(0.6827 * 0.3173 / 100))
