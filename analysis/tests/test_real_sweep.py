"""A real sweep end to end: sphero-sweep writes a small archive, then an extension of it that
is stopped early (finished, stopped and pending slots side by side), and every analysis
command runs on them.  The other tests use synthetic archives written in the documented
layout; this one checks that the reader and the C++ writer agree, and that what the analysis
prints is what `sphero-archive show` prints.

The executables come from the environment, set by analysis/CMakeLists.txt for ctest:
SPHERO_SWEEP_EXE, SPHERO_ARCHIVE_EXE and MPIEXEC.  Without them the test fails (it must not
pass by testing nothing).  About 5 s of simulation on 2 cores (N = 64, strain 1).
"""
import os
import re
import shutil
import subprocess

import h5py
import numpy as np
import pytest

import draw_config
import figures
import show_result
from sphero_analysis import archive, figure_set
from sphero_analysis.analysis import Analysis
from sphero_analysis.config_text import read_configuration
from sphero_analysis.tables import read_csv

TOOLS = {"SPHERO_SWEEP_EXE": "sphero-sweep", "SPHERO_ARCHIVE_EXE": "sphero-archive",
         "MPIEXEC": "the MPI launcher (mpiexec)"}

# Two alphas (disks and spherocylinders), two packings, two rates near 1e-2; short runs.
SWEEP = dict(N="64", alpha="0,1", phi="0.82,0.86", gdot="2e-2,1e-2", seed="1", strain="1",
             transient="0.2", sample_every="0.02", block_samples="8", progress_every="600")
# The extension adds a rate whose tasks are far too long to finish (strain 500: 5e6 steps)
# and stops after 0.72 s of wall time, leaving them stopped or pending.
EXTENSION = dict(SWEEP, gdot="2e-2,1e-2,5e-3", strain_for_gdot="5e-3:500", max_hours="0.0002")
EXIT_STOPPED = 75  # sphero-sweep: stopped by -max_hours, checkpoints written


def tool(name):
    path = os.environ.get(name, "")
    if not path:
        pytest.fail(f"{name} is not set: this test needs the built {TOOLS[name]}. Run it through "
                    f"ctest (ctest --test-dir build -R analysis_test_real_sweep), which sets "
                    f"SPHERO_SWEEP_EXE, SPHERO_ARCHIVE_EXE and MPIEXEC, or set them by hand",
                    pytrace=False)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        pytest.fail(f"{name} = '{path}' is not an executable file (build the project first: "
                    f"cmake --build build)", pytrace=False)
    return path


def run_sweep(workdir, output, options, ranks=3):
    """mpiexec -n 3 sphero-sweep -<option> <value> ... in `workdir`, launched as the C++
    end-to-end tests launch it (Open MPI: allowed as root, more ranks than cores)."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    args = [a for k, v in options.items() for a in ("-" + k, v)]
    cmd = [tool("MPIEXEC"), "-n", str(ranks), "--oversubscribe", tool("SPHERO_SWEEP_EXE"),
           *args, "-output", output]
    return subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """The finished archive and its stopped extension (a copy grown by 4 tasks)."""
    for name in TOOLS:  # fail first, and clearly, when one is missing
        tool(name)
    d = tmp_path_factory.mktemp("sweep")
    r = run_sweep(d, "small.h5", SWEEP)
    if r.returncode != 0:
        pytest.fail(f"sphero-sweep failed (exit {r.returncode}):\n{r.stdout}\n{r.stderr}")
    shutil.copy(d / "small.h5", d / "ext.h5")
    r = run_sweep(d, "ext.h5", EXTENSION)
    if r.returncode not in (0, EXIT_STOPPED):
        pytest.fail(f"the extension of the sweep failed (exit {r.returncode}):\n{r.stdout}\n"
                    f"{r.stderr}")
    return {"dir": d, "archive": str(d / "small.h5"), "extension": str(d / "ext.h5"),
            "tasks": d / "small.h5.tasks"}


def archive_show(path):
    """`sphero-archive show` as {key: (status, {quantity: printed estimate})}."""
    out = subprocess.run([tool("SPHERO_ARCHIVE_EXE"), "show", path], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    rows = {}
    for line in out.splitlines()[2:-1]:
        key, status, rest = line.split(None, 2)
        est = re.findall(r"(\S+ \+- \S+?\*?)(?:\s|$)", rest) if status == "finished" else []
        rows[key] = (status, dict(zip(("p", "sigma", "mu", "mean/z"), est)))
    return rows


def printed(value, error, converged):
    """An estimate as sphero-archive prints it ("%.4g +- %.2g", * when not converged)."""
    return f"{value:.4g} +- {error:.2g}" + ("" if converged else "*")


def test_the_archive_reads_as_sphero_archive_shows_it(sweep):
    ds = archive.load([sweep["archive"]])
    assert len(ds) == 8 and ds.finished.all() and np.all(ds.N == 64)
    # The reader's keys of task results follow the C++ rule (this archive's keys are C++'s).
    for i in range(len(ds)):
        assert ds.key[i] == archive.task_key(ds.alpha[i], ds.phi[i], ds.gdot[i], ds.seed[i])
    shown = archive_show(sweep["archive"])
    assert set(shown) == set(ds.key)
    for i, key in enumerate(ds.key):
        status, est = shown[key]
        assert status == "finished"
        for q in ("p", "sigma", "mu", "mean/z"):
            assert printed(ds.value(q)[i], ds.error(q)[i], ds.converged(q)[i]) == est[q], (key, q)
    # A result file of the task directory holds the same task (one trajectory, kept once).
    one = str(sweep["tasks"] / f"{ds.key[-1]}.h5")
    both = archive.load([sweep["archive"], one])
    assert len(both) == 8 and len(both.notes) == 1 and ds.key[-1] in both.notes[0]
    assert archive.load([one]).key[0] == ds.key[-1]


def test_every_figure_and_table(sweep, tmp_path, capsys):
    out = str(tmp_path / "figs")
    assert figures.main([sweep["archive"], "-o", out, "-j", "2", "--dpi", "60"]) == 0
    text = capsys.readouterr().out
    an = Analysis(archive.load([sweep["archive"]]), log=lambda *a: None)
    planned = [name for name, _, _ in figure_set.plan(an)]
    written, skipped = [], {}
    for name in planned:
        png, pdf = os.path.join(out, name + ".png"), os.path.join(out, name + ".pdf")
        m = re.search(rf"\] {re.escape(name)}: skipped: (.+)", text)
        if m:
            assert not os.path.exists(png) and len(m.group(1)) > 20, name
            skipped[name] = m.group(1)
            continue
        with open(png, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name
        with open(pdf, "rb") as f:
            assert f.read(5) == b"%PDF-", name
        assert os.path.getsize(png) > 1000 and os.path.getsize(pdf) > 1000, name
        assert f"] {name}: wrote {png} and .pdf" in text
        written.append(name)
    assert f"figures: {len(written)} written, {len(skipped)} skipped" in text
    # What two rates and two packings are enough for, and why the rest is skipped.
    for a in ("0", "1"):
        for base in ("p_etap_vs_phi", "sigma_eta_vs_phi", "p_vs_gdot", "sigma_vs_gdot",
                     "mu_vs_phi", "mu_vs_J", "theta_minus_vs_phi", "Z_vs_phi"):
            assert f"{base}_a{a}" in written
    for name in ("Pvartheta_vs_phi_a1", "Cm_vs_phi_a1", "S2_vs_phi_a1", "Ptheta_vs_phi_a1",
                 "etap_vs_phi_all", "eta_vs_phi_all", "mu_vs_phi_all", "mu_vs_J_all",
                 "theta_minus_all"):
        assert name in written
    assert skipped["Cm_vs_phi_a0"] == "alpha 0: contact locations are undefined for disks"
    assert skipped["S2_vs_phi_a0"].startswith("alpha 0: disks have no orientation")
    assert "finished above that limit: 0.01, 0.02" in skipped["p0_n_vs_phi"]
    assert skipped["phiJ_vs_alpha"].startswith("no alpha has a phi_J: alpha 0: phi_J from p0 "
                                               "needs >= 4 packings")
    assert "no tasks in the inputs (alphas there: 0, 1" in skipped["scaling_scan_a4"]
    # Tables: written, one row per state point, the values those of the tasks (one seed).
    for t in ("summary", "hb_p", "hb_sigma", "at_jamming", "scaling_scan_a4"):
        assert os.path.getsize(os.path.join(out, t + ".csv")) > 50, t
    rows = read_csv(os.path.join(out, "statepoints.csv"))
    assert len(rows) == 8
    ds = an.ds
    for r in rows:
        i = ds.find(archive.task_key(float(r["alpha"]), float(r["phi"]), float(r["gdot"]), 1))
        for q, col in (("p", "p"), ("sigma", "sigma"), ("mu", "mu"), ("mean/z", "z")):
            assert float(r[col]) == pytest.approx(ds.value(q)[i], rel=1e-9)
            assert float(r[col + "_err"]) == pytest.approx(ds.error(q)[i], rel=1e-9)
    assert "summary per alpha" in text


def test_configurations_drawn_from_the_archive_and_a_result(sweep, tmp_path, capsys):
    ds = archive.load([sweep["archive"]])
    key = ds.key[(ds.alpha == 1.0)][0]
    png = str(tmp_path / "snap.png")
    assert draw_config.main([sweep["archive"], "--task", key, "-o", png, "--color", "contacts",
                             "--forces"]) == 0
    assert os.path.getsize(png) > 5000
    assert "64 particles" in capsys.readouterr().out
    # The archive's final configuration is the task's final text file, read back.
    conf = ds.final_configuration(ds.find(key))
    text = read_configuration(str(sweep["tasks"] / f"{key}.h5.final.txt"))
    for k in ("x", "y", "theta", "R", "A"):
        np.testing.assert_allclose(conf[k], text[k], rtol=1e-12, atol=1e-12)
    assert conf["L"] == pytest.approx(text["L"], rel=1e-12)
    pdf = str(tmp_path / "result.pdf")
    assert draw_config.main([str(sweep["tasks"] / f"{key}.h5"), "-o", pdf]) == 0
    assert os.path.getsize(pdf) > 5000


def test_a_stopped_extension(sweep, tmp_path, capsys):
    """8 finished slots, 4 of a new rate stopped or pending: tables, messages, refusals."""
    path = sweep["extension"]
    ds = archive.load([path])
    assert len(ds) == 12 and ds.finished.sum() == 8
    late = np.flatnonzero(np.isclose(ds.gdot, 5e-3))
    assert late.size == 4
    with h5py.File(path, "r") as f:  # the writer's fill values of unfinished slots
        for i in late[~ds.finished[late]]:
            assert f["series/stride"][ds.row[i]] == -1 and f["series/length"][ds.row[i]] == 0
            assert np.isnan(f["final/L"][ds.row[i]]) and np.all(np.isnan(f["final/x"][ds.row[i]]))
    shown = archive_show(path)
    for i in late:
        assert shown[ds.key[i]][0] == ds.status_name(i)
    waiting = late[~ds.finished[late]]
    assert waiting.size == 4
    out = str(tmp_path / "tables")
    assert figures.main([path, "-o", out, "--tables-only"]) == 0
    text = capsys.readouterr().out
    assert f"{waiting.size} unfinished task(s) left out: {ds.describe_task(waiting[0])}" in text
    counts = ", ".join(f"{np.sum(ds.status == c)} {n}" for c, n in
                       ((3, "finished"), (0, "pending"), (1, "running"), (2, "stopped"))
                       if np.any(ds.status == c))
    assert f"  ext.h5: 12 tasks: {counts}\n" in text and counts.startswith("8 finished, ")
    rows = read_csv(os.path.join(out, "statepoints.csv"))
    assert len(rows) == 12
    assert sum(r["tasks"] == "0" for r in rows) == waiting.size
    k = waiting[0]
    assert draw_config.main([path, "--task", ds.key[k], "-o", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert f"task {ds.key[k]} ({ds.status_name(k)}) has no final configuration" in err
    assert show_result.main(["show_result.py", path, "--task", ds.key[k]]) == 0
    assert f"{ds.status_name(k)}" in capsys.readouterr().out
