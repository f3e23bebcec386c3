"""show_result.py keeps working on task results."""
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


def test_refuses_an_archive(demo_path, capsys):
    assert show_result.main(["show_result.py", demo_path]) == 1
    assert "is not a sphero task result" in capsys.readouterr().err
