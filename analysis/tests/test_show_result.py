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
