"""Reading archives and task results, and the messages for files that are not ours."""
import h5py
import numpy as np
import pytest

from sphero_analysis import archive, synthetic
from sphero_analysis.errors import MixedModelError, NotAnArchiveError


def small_archive(path, **kw):
    tasks = synthetic.grid_tasks([1.0], [0.85, 0.86], [1e-4, 1e-5], [1, 2])
    tasks["status"][-1] = 4
    tasks["message"] = [""] * (len(tasks["alpha"]) - 1) + ["crossed spines 3 and 7 at step 12"]
    truth = {"p": 0.01 + tasks["phi"] * tasks["gdot"], "sigma": 0.002 * np.ones(8)}
    synthetic.simple_archive(path, tasks, truth, rel_noise=0.01, **kw)
    return tasks


def test_reads_tasks_and_averages(tmp_path):
    p = str(tmp_path / "a.h5")
    tasks = small_archive(p)
    ds = archive.load([p])
    assert len(ds) == 8
    assert list(ds.names) == ["p", "sigma"]
    assert ds.key[0] == "a1_p0.85_g1e-04_s1"  # the C++ key format
    np.testing.assert_array_equal(ds.alpha, tasks["alpha"])
    assert ds.finished.sum() == 7
    # A failed task carries no values, whatever the file holds; its message is kept.
    assert np.isnan(ds.value("p")[-1]) and not ds.converged("p")[-1]
    assert ds.message[-1] == "crossed spines 3 and 7 at step 12"
    assert np.all(np.isfinite(ds.value("p")[:-1]))
    assert np.all(np.isnan(ds.value("not/there")))
    assert "failed" in ds.describe_task(7)


def test_not_hdf5(tmp_path):
    p = tmp_path / "notes.txt"
    p.write_text("hello")
    with pytest.raises(NotAnArchiveError, match="not an HDF5 file"):
        archive.load([str(p)])


def test_missing_file(tmp_path):
    with pytest.raises(NotAnArchiveError, match="no such file"):
        archive.load([str(tmp_path / "nope.h5")])


def test_foreign_hdf5(tmp_path):
    p = str(tmp_path / "other.h5")
    with h5py.File(p, "w") as f:
        f["x"] = [1, 2, 3]
    with pytest.raises(NotAnArchiveError, match="not one of ours: it has no 'format'"):
        archive.load([p])
    with h5py.File(p, "a") as f:
        f.attrs["format"] = "netcdf"
    with pytest.raises(NotAnArchiveError, match="format attribute 'netcdf'"):
        archive.load([p])


def test_wrong_version(tmp_path):
    p = str(tmp_path / "a.h5")
    small_archive(p)
    with h5py.File(p, "a") as f:
        f.attrs["format_version"] = 3
    with pytest.raises(NotAnArchiveError, match="format_version 3.0 is not supported"):
        archive.load([p])


def test_extra_averages_read_when_present_nan_from_version_1(tmp_path):
    """format_version 2 adds tau_int, tau_int_error, n_eff, strain_needed [T,Q] to /averages;
    a version-1 archive reads them as NaN."""
    p = str(tmp_path / "a.h5")
    small_archive(p)
    ds = archive.load([p])
    q = ds.names[0]
    assert np.all(np.isnan(ds.extra("n_eff", q)))
    with h5py.File(p, "a") as f:
        f.attrs["format_version"] = np.float64(2)
        T, Q = f["averages/value"].shape
        for k, c in enumerate(archive.EXTRA_AVERAGES):
            f["averages/" + c] = np.arange(T * Q, dtype=float).reshape(T, Q) + 1000 * k
        status = f["tasks/status"][()]
    ds = archive.load([p])
    assert len(ds) == T and list(ds.row) == list(range(T))
    fin = status == archive.FINISHED
    for k, c in enumerate(archive.EXTRA_AVERAGES):
        want = np.arange(T * Q, dtype=float).reshape(T, Q)[:, 0] + 1000 * k
        got = ds.extra(c, q)
        np.testing.assert_array_equal(got[fin], want[fin])
        assert np.all(np.isnan(got[~fin]))  # unfinished: no values
    with pytest.raises(KeyError):
        ds.extra("tau", q)


def test_incomplete_archive_names_the_dataset(tmp_path):
    p = str(tmp_path / "a.h5")
    small_archive(p)
    with h5py.File(p, "a") as f:
        del f["tasks/phi"]
    with pytest.raises(NotAnArchiveError, match="lacks /tasks/phi"):
        archive.load([p])


def test_shape_mismatch(tmp_path):
    p = str(tmp_path / "a.h5")
    small_archive(p)
    with h5py.File(p, "a") as f:
        v = f["averages/value"][()]
        del f["averages/value"]
        f["averages/value"] = v[:, :1]
    with pytest.raises(NotAnArchiveError, match=r"/averages/value has shape \(8, 1\)"):
        archive.load([p])


def test_same_archive_twice_is_one_trajectory(tmp_path):
    p = str(tmp_path / "a.h5")
    small_archive(p)
    ds = archive.load([p, p])
    assert len(ds) == 8
    assert len(ds.notes) == 8 and "repeats the trajectory" in ds.notes[0]


def test_two_archives_extend_each_other(tmp_path):
    p1, p2 = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    small_archive(p1)
    tasks = synthetic.grid_tasks([1.0], [0.85], [1e-4], [3])
    synthetic.simple_archive(p2, tasks, {"p": [0.02], "mu": [0.1]})
    ds = archive.load([p1, p2])
    assert len(ds) == 9 and ds.names == ["p", "sigma", "mu"]
    assert np.isnan(ds.value("mu")[0]) and ds.value("mu")[8] == pytest.approx(0.1)
    assert ds.source[8] == 1 and ds.row[8] == 0


def test_mixed_models_refused(tmp_path):
    p1, p2 = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    small_archive(p1)
    small_archive(p2)
    with h5py.File(p2, "a") as f:
        f["parameters"].attrs["dt"] = 0.01
    with pytest.raises(MixedModelError, match="dt = 0.02 in .*a.h5; dt = 0.01 in .*b.h5"):
        archive.load([p1, p2])


def write_task_result(path, alpha=1.0, phi=0.85, gdot=1e-4, seed=5, p=0.0123, conv=1.0):
    """A task result in the layout of src/io/result_file.cpp (variable-length names, doubles)."""
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "sphero-task-result"
        f.attrs["format_version"] = 1.0
        f.attrs["code_version"] = "test"
        g = f.create_group("parameters")
        for k, v in dict(alpha=alpha, phi=phi, gdot=gdot, seed=seed, N=64, strain=100,
                         transient=20, dt=0.02, size_ratio=1.4).items():
            g.attrs[k] = float(v)
        r = f.create_group("run")
        for k, v in dict(steps=1000, strain=100, samples=800, list_builds=3, wall_seconds=1.5,
                         series_every=1).items():
            r.attrs[k] = float(v)
        r.attrs["status"] = "finished"
        a = f.create_group("averages")
        a.create_dataset("name", data=["p", "mu"], dtype=h5py.string_dtype())
        a["value"] = [p, 0.1]
        a["error"] = [0.0001, 0.001]
        a["converged"] = [conv, 1.0]
        a["samples"] = [800.0, 800.0]
        a["block_size"] = [8.0, 8.0]
        f["measurements/contacts/P_side_all"] = [0.3, 0.01]
        f["series/strain"] = np.arange(5.0)


def test_task_result_input(tmp_path):
    p1, p2 = str(tmp_path / "a.h5"), str(tmp_path / "r.h5")
    small_archive(p1)
    write_task_result(p2, conv=0.0)
    ds = archive.load([p1, p2])
    i = ds.find("a1_p0.85_g1e-04_s5")
    assert ds.value("p")[i] == pytest.approx(0.0123) and not ds.converged("p")[i]
    assert ds.N[i] == 64
    np.testing.assert_allclose(ds.measurement("P_side_all", i), [0.3, 0.01])
    np.testing.assert_allclose(ds.series("strain", i), np.arange(5.0))
    with pytest.raises(NotAnArchiveError, match="no final configuration beside it"):
        ds.final_configuration(i)


def test_final_configuration_and_series(demo_path):
    ds = archive.load([demo_path])
    i = ds.find(ds.key[3])
    c = ds.final_configuration(i)
    assert c["x"].shape == (64,) and c["L"] > 0 and -0.5 <= c["gamma"] <= 0.5
    s = ds.series("strain", i)
    assert s.size == 14 and np.all(np.isfinite(s))  # NaN padding removed by /series/length
    with pytest.raises(KeyError, match="no task 'a9_p0.1_g1_s1'"):
        ds.find("a9_p0.1_g1_s1")


def test_task_keys_are_written_as_the_sweep_driver_writes_them():
    # std::to_chars' shortest text, fixed or scientific whichever is shorter (fixed on a tie),
    # as printed by a C++17 build for these values.
    cases = {4e-4: "4e-04", 1e-3: "0.001", 0.85: "0.85", 0.8454: "0.8454", 1e-5: "1e-05",
             1.0: "1", 0.0: "0", -0.0: "0", 150.0: "150", 1e6: "1e+06", 123456789.0: "123456789",
             2.5e-7: "2.5e-07", 0.1 + 0.2: "0.30000000000000004", 1e21: "1e+21",
             12345678901234567890.0: "12345678901234567168", 0.000123: "0.000123",
             1e100: "1e+100"}
    for v, text in cases.items():
        assert archive.number_text(v) == text, v
    assert archive.task_key(0.01, 0.8454, 1e-5, 3) == "a0.01_p0.8454_g1e-05_s3"
    assert archive.task_key(1, 0.85, 0.001, 1) == "a1_p0.85_g0.001_s1"


def test_real_layout_details(tmp_path):
    """What the C++ writer does that a first reader could trip on: fixed-length NUL-padded
    strings, a float64 format_version, /last_update as a dataset, one-number measurements of
    shape [T], and unfinished slots filled with NaN, length 0 and stride -1."""
    p = str(tmp_path / "a.h5")
    tasks = synthetic.grid_tasks([1.0], [0.85], [1e-4, 1e-5], [1])
    tasks["status"][1] = 2
    tasks["message"] = ["", "stop asked by rank 0: checkpoint written at step 12400"]
    meas = {"z_mean": np.array([4.5, 0.0]), "P_side_all": np.array([[0.3, 0.01], [0, 0]])}
    series = {"strain": np.array([[1.0, 2.0, np.nan], [0, 0, 0]]),
              "length": np.array([2, 0]), "stride": np.array([3, 0])}
    final = {k: np.ones((2, 4)) for k in ("x", "y", "theta", "R", "A")}
    final.update(L=np.array([10.0, 0.0]), gamma=np.array([0.1, 0.0]))
    synthetic.unfinished_fill(tasks["status"] != 3, meas, series, final)
    synthetic.write_archive(p, tasks, ["p"], [[0.01], [np.nan]], [[1e-4], [np.nan]], [[1], [0]],
                            measurements=meas, series=series, final=final)
    with h5py.File(p, "r") as f:
        assert f["tasks/key"].dtype == np.dtype("S64") and f["tasks/message"].dtype == "S256"
        assert f.attrs["format_version"].dtype == np.float64
        assert f["last_update"].shape == () and f["series/stride"][1] == -1
    ds = archive.load([p])
    assert ds.message[1].startswith("stop asked by rank 0") and ds.status_name(1) == "stopped"
    np.testing.assert_array_equal(ds.measurement("z_mean", 0), [4.5])
    np.testing.assert_array_equal(ds.series("strain", 0), [1.0, 2.0])
    assert ds.series("strain", 1).size == 0
    assert ds.final_configuration(0)["L"] == 10.0
    with pytest.raises(NotAnArchiveError, match=r"a1_p0.85_g1e-05_s1 \(stopped\) has no final "
                                                r"configuration in .*a.h5' yet"):
        ds.final_configuration(1)


def test_status_counts_per_input(tmp_path):
    p = str(tmp_path / "a.h5")
    small_archive(p)
    assert archive.status_counts(archive.load([p])) == ["a.h5: 8 tasks: 7 finished, 1 failed"]
