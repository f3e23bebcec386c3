"""Seeds combined into one estimate: weighted mean, in-run error vs seed spread, flags."""
import numpy as np
import pytest
from scipy import integrate, stats

from sphero_analysis import archive, reports, synthetic
from sphero_analysis.analysis import Analysis
from sphero_analysis.combine import StatePoints, combine


def test_two_seeds_in_run_error_larger():
    # 1.0 +- 0.1 and 1.2 +- 0.2: weights 100 and 25.
    c = combine([1.0, 1.2], [0.1, 0.2])
    assert c.value == pytest.approx((100 * 1.0 + 25 * 1.2) / 125)
    assert c.error_in == pytest.approx(1 / np.sqrt(125))
    chi2 = 100 * (1.0 - 1.04) ** 2 + 25 * (1.2 - 1.04) ** 2
    assert c.error_spread == pytest.approx(np.sqrt(chi2 / 1) / np.sqrt(125))
    assert c.error == c.error_in and c.source == "in-run" and c.n == 2 and c.converged


def test_two_seeds_spread_larger():
    c = combine([1.0, 1.6], [0.1, 0.2])
    chi2 = 100 * (1.0 - 1.12) ** 2 + 25 * (1.6 - 1.12) ** 2
    assert c.value == pytest.approx(1.12)
    assert c.error == pytest.approx(np.sqrt(chi2 / 125)) and c.source == "spread"


def test_equal_errors_spread_is_standard_error():
    x = np.array([2.0, 2.5, 1.7, 2.2])
    c = combine(x, np.full(4, 0.01))
    assert c.value == pytest.approx(x.mean())
    assert c.error_spread == pytest.approx(np.std(x, ddof=1) / 2)


def test_missing_errors_use_plain_mean():
    c = combine([1.0, 3.0], [np.nan, 0.1])
    assert c.value == pytest.approx(2.0)
    assert np.isnan(c.error_in) and c.error_spread == pytest.approx(1.0)
    assert c.source == "spread"


def test_nan_member_ignored_and_one_member():
    c = combine([np.nan, 1.5], [0.1, 0.1])
    assert c.n == 1 and c.value == 1.5 and c.error == pytest.approx(0.1)
    assert np.isnan(c.error_spread) and c.source == "in-run"
    e = combine([np.nan], [np.nan])
    assert e.n == 0 and np.isnan(e.value) and not e.converged


def test_unconverged_member_flags_the_estimate():
    assert not combine([1.0, 1.1], [0.1, 0.1], [True, False]).converged
    assert combine([1.0, 1.1], [0.1, 0.1], [True, True]).converged
    # A member without a value does not count against the flag.
    assert combine([1.0, np.nan], [0.1, 0.1], [True, False]).converged


def test_angles_are_averaged_across_the_fold():
    c = combine([179.0, 1.0], [0.5, 0.5], period=180.0)
    assert c.value == pytest.approx(0.0) and c.error == pytest.approx(1.0, rel=0.5)
    c = combine([89.0, -89.0], [0.5, 0.5], period=180.0, low=-90.0)
    assert c.value == pytest.approx(-90.0)  # 90 folded into [-90, 90)
    v = combine([[np.pi - 0.01], [0.01]], [[0.01], [0.01]], period=np.pi, low=0.0,
                closed_top=True)
    assert v.value[0] == pytest.approx(np.pi)


def test_max_rule_coverage_for_two_seeds():
    """With two seeds whose in-run errors are right, error = max(in-run, spread) covers the truth
    with probability P(|u| < max(1, |v|)), u, v independent N(0,1) (the spread of two equal-error
    seeds is |v| times the in-run error): ~0.73, not 0.68.  Monte Carlo against the integral."""
    exact = integrate.quad(lambda v: 2 * stats.norm.pdf(v) * (2 * stats.norm.cdf(max(1, v)) - 1),
                           0, np.inf)[0]
    rng = np.random.default_rng(3)
    x = rng.standard_normal((20000, 2))
    c = combine(x.T, np.ones_like(x.T))
    mc = np.mean(np.abs(c.value) < c.error)
    assert exact == pytest.approx(0.733, abs=0.002)
    assert mc == pytest.approx(exact, abs=4 * np.sqrt(exact * (1 - exact) / 20000))


def test_state_points_combine_seeds_and_report(tmp_path):
    path = str(tmp_path / "a.h5")
    tasks = synthetic.grid_tasks([0.5], [0.8, 0.9], [1e-5], [1, 2])
    conv = np.ones((4, 1), bool)
    conv[3, 0] = False
    synthetic.write_archive(path, tasks, ["p"], np.array([[1.0], [1.2], [2.0], [2.6]]),
                            np.array([[0.1], [0.2], [0.1], [0.2]]), conv)
    sp = StatePoints(archive.load([path]))
    assert len(sp) == 2
    est = sp.scalar("p")
    np.testing.assert_allclose(est.value, [1.04, (200 + 2.6 * 25) / 125])
    assert list(est.source) == ["in-run", "spread"]
    assert list(est.converged) == [True, False]
    t = reports.statepoints_table(Analysis(archive.load([path])))
    rows = {r["phi"]: r for r in t.rows}
    assert rows[0.9]["p_err_used"] == "spread" and rows[0.9]["p_converged"] is False
    assert rows[0.8]["p_err_used"] == "in-run" and rows[0.8]["tasks"] == 2
    t.write_csv(str(tmp_path))
    text = (tmp_path / "statepoints.csv").read_text()
    assert "p_err_used" in text and "spread" in text


def test_largest_system_size_is_used(tmp_path):
    p1, p2 = str(tmp_path / "n64.h5"), str(tmp_path / "n128.h5")
    t = synthetic.grid_tasks([4.0], [0.9], [4e-7], [1])
    synthetic.write_archive(p1, t, ["p"], [[1.0]], [[0.1]], [[1]], parameters={"N": 64})
    synthetic.write_archive(p2, t, ["p"], [[2.0]], [[0.1]], [[1]], parameters={"N": 128})
    sp = StatePoints(archive.load([p1, p2]))
    assert sp.scalar("p").value[0] == 2.0 and sp.N[0] == 128
    assert any("used N = 128 only" in n for n in sp.notes)


def test_no_members_gives_nan_also_for_angles():
    """A state point whose tasks are all unfinished has nothing to combine (an angle's
    unwrapping must not fail on it)."""
    for period in (None, 180.0):
        c = combine(np.zeros((0,)), np.zeros((0,)), period=period)
        assert np.isnan(c.value) and np.isnan(c.error) and c.n == 0 and not c.converged
    c = combine(np.zeros((0, 3)), np.zeros((0, 3)), period=np.array([1.0, 2.0, 3.0]))
    assert c.value.shape == (3,) and np.all(np.isnan(c.value))
