"""sphero text configurations: read, write, wrap, refuse."""
import numpy as np
import pytest

from sphero_analysis.config_text import read_configuration, wrap_into_cell, write_configuration
from sphero_analysis.errors import NotAnArchiveError


def test_round_trip_bit_for_bit(tmp_path):
    rng = np.random.default_rng(0)
    conf = {"L": 12.5, "gamma": 0.125, "x": rng.uniform(0, 12.5, 5),
            "y": rng.uniform(-6.25, 6.25, 5), "theta": rng.uniform(-3, 3, 5),
            "R": np.array([0.5, 0.7, 0.5, 0.7, 0.5]), "A": np.array([0.5, 0.7, 0.5, 0.7, 0.5])}
    p = str(tmp_path / "c.txt")
    write_configuration(p, conf)
    back = read_configuration(p)
    for k in ("x", "y", "theta", "R", "A"):
        np.testing.assert_array_equal(back[k], conf[k])
    assert back["L"] == 12.5 and back["gamma"] == 0.125


def test_comments_blanks_and_wrapping(tmp_path):
    p = tmp_path / "c.txt"
    p.write_text("# sphero configuration v1\n\n  # another\nL 10 gamma 0.5 N 2\r\n"
                 "# x y theta R A\n11 0 0 0.5 0\n2 5.5 1 0.7 0.7\n")
    c = read_configuration(str(p))
    np.testing.assert_allclose(c["x"], [1.0, 2 - 5.0 + 10])  # through the top: x -= gamma L
    np.testing.assert_allclose(c["y"], [0.0, -4.5])


def test_wrap_matches_lees_edwards_rule():
    x, y = wrap_into_cell([1.0], [-5.5], 10.0, 0.3)  # through the bottom: x += gamma L
    np.testing.assert_allclose([x[0], y[0]], [4.0, 4.5])


@pytest.mark.parametrize("text,msg", [
    ("L 10 gamma 0 N 2\n1 1 0 0.5 0\n", "header says N 2, found 1"),
    ("L 10 gamma 0.7 N 1\n1 1 0 0.5 0\n", "line 1: header out of range"),
    ("size 10\n", "line 1: expected the header"),
    ("L 10 gamma 0 N 1\n1 1 0 0.5\n", "line 2: expected 5 numbers"),
    ("L 10 gamma 0 N 1\n1 1 0 -0.5 0\n", "line 2: non-finite value, R <= 0"),
])
def test_bad_files_name_the_line(tmp_path, text, msg):
    p = tmp_path / "bad.txt"
    p.write_text(text)
    with pytest.raises(NotAnArchiveError, match=msg):
        read_configuration(str(p))
