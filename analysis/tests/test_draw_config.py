"""draw_config.py: from an archive task, a text configuration and a task result."""
import os

import numpy as np
import pytest

import draw_config
from sphero_analysis import archive, drawing, geometry, synthetic
from sphero_analysis.config_text import write_configuration
from test_archive import write_task_result


def test_archive_task_with_contacts_and_forces(demo_path, tmp_path, capsys):
    ds = archive.load([demo_path])
    key = ds.key[ds.alpha == 4.0][5]
    out = str(tmp_path / "snap.png")
    assert draw_config.main([demo_path, "--task", key, "-o", out, "--color", "contacts",
                             "--forces"]) == 0
    assert os.path.getsize(out) > 5000
    conf = ds.final_configuration(ds.find(key))
    n = geometry.contacts(conf)["i"].size
    assert f"{n} touching pairs" in capsys.readouterr().out


def test_text_configuration_pdf(tmp_path):
    conf = synthetic.lattice_configuration(36, 1.0, 0.5, rng=np.random.default_rng(2), gamma=0.3)
    conf["x"][0], conf["y"][0] = 0.1, conf["L"] / 2 - 0.1  # a corner particle: images drawn
    p = str(tmp_path / "c.txt")
    write_configuration(p, conf)
    out = str(tmp_path / "c.pdf")
    assert draw_config.main([p, "-o", out]) == 0
    with open(out, "rb") as f:
        assert f.read(5) == b"%PDF-"


def test_images_cover_a_particle_crossing_the_boundary():
    L = 10.0
    conf = {"L": L, "gamma": 0.3, "x": np.array([0.2, 5.0]), "y": np.array([4.8, 0.0]),
            "theta": np.array([0.0, 0.0]), "R": np.array([0.5, 0.5]), "A": np.array([1.0, 0.0])}
    im = drawing._images(conf)
    shifts = {(sx, sy) for i, sx, sy in im if i == 0}
    # Crosses the left edge (image +L) and the top (image one box down, x - gamma L, and that
    # shifted by +L).
    assert (0.0, 0.0) in shifts and (L, 0.0) in shifts
    assert (-0.3 * L + L, -L) in shifts
    assert {(sx, sy) for i, sx, sy in im if i == 1} == {(0.0, 0.0)}


def test_task_result_uses_its_final_text(tmp_path):
    r = str(tmp_path / "r.h5")
    write_task_result(r)
    conf = synthetic.lattice_configuration(16, 0.5, 0.4, rng=np.random.default_rng(3))
    write_configuration(r + ".final.txt", conf)
    out = str(tmp_path / "r.png")
    assert draw_config.main([r, "-o", out]) == 0 and os.path.getsize(out) > 1000


def test_unknown_task_and_ambiguous_archive(demo_path, capsys):
    assert draw_config.main([demo_path, "--task", "a4_p0.9066_g1e-06_s9"]) == 1
    err = capsys.readouterr().err
    assert "no task 'a4_p0.9066_g1e-06_s9'" in err and "a4_p0.9066_g1e-06_s1" in err
    assert draw_config.main([demo_path]) == 1
    assert "name one with --task KEY" in capsys.readouterr().err


def test_bad_colour_choice():
    conf = synthetic.lattice_configuration(4, 0.0, 0.3)
    with pytest.raises(ValueError, match="color_by must be"):
        drawing.draw(conf, color_by="spin")


def test_demo_archive_command(tmp_path, capsys):
    import demo_archive

    out = str(tmp_path / "d.h5")
    assert demo_archive.main([out, "--alphas", "1", "--seeds", "1", "--N", "16"]) == 0
    assert "alpha 1: 0.8915" in capsys.readouterr().out
    assert len(archive.load([out])) == 50


def test_dpi_sets_the_png_size(demo_path, tmp_path):
    import matplotlib.image as mpimg

    ds = archive.load([demo_path])
    key = ds.key[ds.finished][0]
    small, big = str(tmp_path / "s.png"), str(tmp_path / "b.png")
    assert draw_config.main([demo_path, "--task", key, "-o", small, "--dpi", "40"]) == 0
    assert draw_config.main([demo_path, "--task", key, "-o", big, "--dpi", "80"]) == 0
    hs, hb = mpimg.imread(small).shape[0], mpimg.imread(big).shape[0]
    assert abs(hb - 2 * hs) <= 2
