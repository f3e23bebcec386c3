"""The figure command: every figure written as non-empty PNG and PDF for a small synthetic
archive, tables written, and clear skip messages for what an archive lacks."""
import os

import numpy as np
import pytest

import figures
from sphero_analysis import archive, figure_set, synthetic
from sphero_analysis.analysis import Analysis
from sphero_analysis.tables import read_csv

DISK_CONTACT_FIGURES = {"Pvartheta_vs_gdot_a0", "Pvartheta_vs_phi_a0", "Cm_vs_phi_a0"}
DISK_ORIENTATION_FIGURES = {"S2_vs_phi_a0", "Ptheta_vs_phi_a0"}


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


def is_pdf(path):
    with open(path, "rb") as f:
        return f.read(5) == b"%PDF-"




def test_every_figure_and_table(demo_path, tmp_path, capsys):
    out = str(tmp_path / "figs")
    assert figures.main([demo_path, "-o", out, "-j", "2"]) == 0
    text = capsys.readouterr().out
    an = Analysis(archive.load([demo_path]))
    planned = [name for name, _, _ in figure_set.plan(an)]
    assert len(planned) == 2 * len(figure_set.PER_ALPHA) + 2 + len(figure_set.CROSS_ALPHA)
    for name in planned:
        png, pdf = os.path.join(out, name + ".png"), os.path.join(out, name + ".pdf")
        if name in DISK_CONTACT_FIGURES:
            assert not os.path.exists(png)
            assert f"{name}: skipped: alpha 0: contact locations are undefined for disks" in text
            continue
        if name in DISK_ORIENTATION_FIGURES:
            assert not os.path.exists(png)
            assert f"{name}: skipped: alpha 0: disks have no orientation" in text
            continue
        assert os.path.getsize(png) > 1000 and is_png(png), name
        assert os.path.getsize(pdf) > 1000 and is_pdf(pdf), name
    assert f"figures: {len(planned) - 5} written, 5 skipped" in text
    assert f"[1/{len(planned)}] p_etap_vs_phi_a0: wrote" in text  # progress
    # The unfinished task is named.
    assert "1 unfinished task(s) left out: a4_p0.9466_g1e-06_s2 (running, demo.h5)" in text
    # Tables: written, and the summary printed with phi_J per alpha.
    for t in ("summary", "statepoints", "hb_p", "hb_sigma", "at_jamming", "scaling_scan_a4"):
        assert os.path.getsize(os.path.join(out, t + ".csv")) > 100
    rows = {float(r["alpha"]): r for r in read_csv(os.path.join(out, "summary.csv"))}
    assert set(rows) == {0.0, 4.0}
    for a, pj in rows.items():  # the demo law's phi_J(alpha) = 0.843 + 0.063 a / (a + 0.3)
        true = 0.843 + 0.063 * a / (a + 0.3)
        assert abs(float(pj["phi_J_p"]) - true) < 0.005  # HB is an approximation of the law
    assert abs(float(rows[4.0]["scaling_phi_J"]) - (0.843 + 0.063 * 4 / 4.3)) < \
        4 * float(rows[4.0]["scaling_phi_J_err"])
    assert "alpha 4: phi_J(p0)" in text and "scaling (gdot_max 4e-05)" in text
    assert "flagged:" in text  # the demo has unconverged tasks
    sp_rows = read_csv(os.path.join(out, "statepoints.csv"))
    assert {r["p_err_used"] for r in sp_rows} >= {"in-run", "spread"}
    assert {r["p_converged"] for r in sp_rows} == {"0", "1"}


def test_missing_measurements_and_rates_are_named(tmp_path, capsys):
    path = str(tmp_path / "thin.h5")
    tasks = synthetic.grid_tasks([1.0], [0.85, 0.9], [1e-4, 1e-5], [1])
    synthetic.simple_archive(path, tasks, {"p": 0.01 + tasks["gdot"], "mu": np.full(4, 0.1)},
                             rel_noise=0.01)
    out = str(tmp_path / "figs")
    assert figures.main([path, "-o", out]) == 0
    text = capsys.readouterr().out
    assert "sigma_eta_vs_phi_a1: skipped: needs the average(s) sigma, which no input has" in text
    assert "Pvartheta_vs_gdot_a1: skipped: needs /measurements/contacts/P_all, vartheta_edges"\
        in text
    assert "phiJ_vs_alpha: skipped: no alpha has a phi_J: alpha 1: phi_J from p0 needs >= 4 " \
        "packings with a physical Herschel-Bulkley fit (p0 >= 0), found 0" in text
    assert "Cm_vs_phi_a1: skipped: needs /measurements/contacts/C_all, vartheta_m_all" in text
    assert "p0_n_vs_phi: skipped: no alpha has a physical Herschel-Bulkley fit of p (needs >= 4 "\
        "rates" in text
    assert "scaling_scan_a4: skipped: alpha 4: no tasks in the inputs (alphas there: 1; with " \
        "data: 1); --scaling-alphas chooses the alphas of the scaling fit" in text
    assert os.path.getsize(os.path.join(out, "p_etap_vs_phi_a1.png")) > 1000
    hb = read_csv(os.path.join(out, "hb_p.csv"))
    assert all("2 finished strain rates <= 0.0001" in r["status"] for r in hb)


def test_unfinished_tasks_are_named_where_they_are_missed(tmp_path, capsys):
    path = str(tmp_path / "pending.h5")
    tasks = synthetic.grid_tasks([1.0, 4.0], [0.9], [1e-4, 4e-5, 1e-5, 4e-6], [1])
    tasks["status"][3] = 1  # alpha 1, phi 0.9, gdot 4e-6: running
    tasks["status"][4:] = 0  # alpha 4: pending
    synthetic.simple_archive(path, tasks, {"p": 0.01 + tasks["gdot"] ** 0.5}, rel_noise=0.01)
    assert figures.main([path, "-o", str(tmp_path / "f"), "--tables-only"]) == 0
    hb = read_csv(os.path.join(str(tmp_path / "f"), "hb_p.csv"))
    assert "not finished: a1_p0.9_g4e-06_s1 (running, pending.h5)" in hb[0]["status"]
    assert "not finished: a4_p0.9_g4e-06_s1 (pending, pending.h5)" in hb[1]["status"]
    text = capsys.readouterr().out
    assert "5 unfinished task(s) left out: a1_p0.9_g4e-06_s1 (running, pending.h5)" in text
    assert "alpha 4: no finished tasks (alphas with data: 1); not finished: " \
        "a4_p0.9_g4e-06_s1 (pending" in text
    assert figures.main([path, "-o", str(tmp_path / "g"), "--alphas", "4"]) == 0
    text = capsys.readouterr().out
    assert "p_etap_vs_phi_a4: skipped: alpha 4: no finished tasks (alphas with data: 1); not " \
        "finished: a4_p0.9_g4e-06_s1 (pending, pending.h5)" in text


def test_not_an_archive_exits_with_message(tmp_path, capsys):
    p = tmp_path / "x.h5"
    p.write_bytes(b"not hdf5")
    assert figures.main([str(p), "-o", str(tmp_path / "o")]) == 1
    assert "is not an HDF5 file" in capsys.readouterr().err


def test_n1_over_sigma_xy_from_theta_minus_matches_the_tensor():
    rng = np.random.default_rng(8)
    for _ in range(20):
        pxx, pyy, pxy = rng.uniform(-1, 1, 3)
        N1, sxy = pyy - pxx, -pxy
        theta = np.degrees(0.5 * np.arctan2(2 * sxy, N1)) % 180  # the C++ definition
        v, e = figure_set.n1_over_sigma_xy(theta, 0.1)
        assert v == pytest.approx(N1 / sxy)
        h = 1e-5
        d = (figure_set.n1_over_sigma_xy(theta + h, 0)[0]
             - figure_set.n1_over_sigma_xy(theta - h, 0)[0]) / (2 * h)
        assert e == pytest.approx(abs(d) * 0.1, rel=1e-5)


def test_r_at_half_pi_weights_the_two_middle_flat_bins(demo_path):
    an = Analysis(archive.load([demo_path]))
    p = an.sp.where(alpha=4.0)[0]
    i = an.sp.members[p][0]
    R, P = an.sp.array("R_all", p), an.sp.array("P_all", p)
    edges = an.ds.measurement("vartheta_edges", i)
    arc = np.diff(an.ds.measurement("arc_edges", i))
    k = 45 + 15  # cap_bins + flat_bins / 2: the first flat bin above pi/2
    assert edges[k] == pytest.approx(np.pi / 2)
    w = P.value[[k - 1, k]] * arc[[k - 1, k]]
    v, e, conv = figure_set.r_at_half_pi(an, p)
    assert v == pytest.approx(np.sum(w * R.value[[k - 1, k]]) / w.sum())


def test_a_sweep_stopped_early(tmp_path, capsys):
    """Fast rates only, one alpha not started and a state point with no finished task (a real
    sweep stopped with -max_hours): tables and figures are written, and every skip says what
    is missing."""
    path = str(tmp_path / "early.h5")
    tasks = synthetic.grid_tasks([0.0, 1.0], [0.82, 0.86], [1e-2, 2e-2], [1])
    tasks["status"][tasks["alpha"] == 1.0] = 0
    tasks["status"][:2] = 2  # alpha 0, phi 0.82: both rates stopped
    g, phi = tasks["gdot"], tasks["phi"]
    p = 0.02 * (1 + 10 * (phi - 0.8)) * (g / 1e-2) ** 0.5
    truth = {"p": p, "sigma": 0.3 * p, "mu": np.full(8, 0.3), "J": g / p, "eta": 0.3 * p / g,
             "eta_p": p / g, "theta_minus": np.full(8, 40.0)}
    synthetic.simple_archive(path, tasks, truth, rel_noise=0.01)
    out = str(tmp_path / "figs")
    assert figures.main([path, "-o", out]) == 0
    text = capsys.readouterr().out
    rows = read_csv(os.path.join(out, "statepoints.csv"))
    assert len(rows) == 8 and sum(r["tasks"] == "0" for r in rows) == 6
    hb = {(r["alpha"], r["phi"]): r["status"] for r in read_csv(os.path.join(out, "hb_p.csv"))}
    assert "0 finished strain rates <= 0.0001, 0 of them with a value and an error > 0 (need " \
        "4); finished above that limit: 0.01, 0.02" in hb[("0", "0.86")]
    assert "not finished: a0_p0.82_g0.01_s1 (stopped, early.h5)" in hb[("0", "0.82")]
    assert "alpha 0: phi_J from sigma0 needs >= 4 packings" in text
    assert "p0_n_vs_phi: skipped: no alpha has a physical Herschel-Bulkley fit of p (needs >= 4 " \
        "rates <= 0.0001 at one phi, the limit of --hb-gdot-max" in text
    assert "R_vartheta: skipped: no alpha > 0 has finished tasks (alphas with data: 0); not " \
        "finished: a1_p0.82_g0.01_s1 (pending, early.h5)" in text
    assert "C2_vs_phi_all: skipped: no alpha > 0 has finished tasks" in text
    for name in ("p_etap_vs_phi_a0", "theta_minus_vs_phi_a0", "etap_vs_phi_all",
                 "theta_minus_all", "mu_vs_J_all"):
        assert os.path.getsize(os.path.join(out, name + ".png")) > 1000, name


def test_cross_alpha_figures_name_the_rates_they_show(tmp_path):
    """Without the figure's rate in the sweep every point is at a larger one: each alpha still
    gets its legend entry and the title says that the rate was not simulated."""
    path = str(tmp_path / "fast.h5")
    tasks = synthetic.grid_tasks([0.0, 1.0], [0.82, 0.86], [1e-2, 2e-2], [1])
    p = 0.02 + tasks["gdot"]
    synthetic.simple_archive(path, tasks, {"p": p, "eta_p": p / tasks["gdot"]}, rel_noise=0.01)
    an = Analysis(archive.load([path]), log=lambda *a: None)
    fig = figure_set.etap_vs_phi_all(an)
    ax = fig.axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert r"$\alpha=0$" in labels and r"$\alpha=1$" in labels
    assert "not simulated\nopen: the smallest larger rate at that phi (0.01)" in ax.get_title()
    figure_set.pl.plt.close(fig)
