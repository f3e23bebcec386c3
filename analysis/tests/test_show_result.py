"""show_result.py keeps working on task results."""
import numpy as np

import show_result
from test_archive import write_task_result


def test_prints_averages_and_flags(tmp_path, capsys):
    r = str(tmp_path / "r.h5")
    write_task_result(r, conv=0.0)
    assert show_result.main(["show_result.py", r]) == 0
    out = capsys.readouterr().out
    assert "alpha = 1, phi = 0.85, gdot = 0.0001, seed = 5" in out
    assert "p =  0.0123 +- 0.0001  (error not converged)" in out
    assert "mu =  0.1 +- 0.001" in out and "sigma: not in file" in out


def test_an_archive_needs_a_task(demo_path, capsys):
    assert show_result.main(["show_result.py", demo_path]) == 1
    assert "is a sweep archive, not a sphero task result: name one of its tasks with --task " \
        "KEY" in capsys.readouterr().err


def test_one_task_of_an_archive(demo_path, capsys):
    from sphero_analysis import archive

    ds = archive.load([demo_path])
    i = int(np.flatnonzero(ds.finished)[0])
    assert show_result.main(["show_result.py", demo_path, "--task", ds.key[i], "p"]) == 0
    out = capsys.readouterr().out
    assert f"task {ds.key[i]}" in out and f"p = {ds.value('p')[i]: .6g}" in out
    j = int(np.flatnonzero(~ds.finished)[0])
    assert show_result.main(["show_result.py", demo_path, "--task", ds.key[j]]) == 0
    assert "running; no averages until it is finished" in capsys.readouterr().out
    assert show_result.main(["show_result.py", demo_path, "--task", "a7_p1_g1_s1"]) == 1
    assert "no task 'a7_p1_g1_s1'" in capsys.readouterr().err


def test_tau_int_n_eff_and_how_much_longer(tmp_path, capsys):
    """A format-2 result: tau_int and n_eff per average, and for an unconverged error the
    sampled strain it needs and the -strain (with the transient, 20 here) that gives it."""
    import h5py

    r = str(tmp_path / "r.h5")
    write_task_result(r, conv=0.0)
    with h5py.File(r, "a") as f:
        f.attrs["format_version"] = 2.0
        a = f["averages"]
        a["tau_int"] = [0.5, 0.25]
        a["tau_int_error"] = [0.01, 0.02]
        a["n_eff"] = [40.0, 160.0]
        a["strain_needed"] = [300.0, 50.0]
    assert show_result.main(["show_result.py", r]) == 0
    out = capsys.readouterr().out
    assert "p =  0.0123 +- 0.0001  tau_int 0.5 +- 0.01, n_eff 40  (error not converged: needs " \
        "a sampled strain of 300, -strain 320)" in out
    assert "mu =  0.1 +- 0.001  tau_int 0.25 +- 0.02, n_eff 160\n" in out
