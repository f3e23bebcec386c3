"""Reading sphero sweep archives (and sphero-run task results) into one Dataset.

The archive is the unit of input: several archives (and task-result files) are read together
into one table of tasks, so that a later sweep that extends an earlier one, or archives merged
from several machines, are analysed as one.  Only tasks with status 3 (finished) carry values;
the others are kept in the table so that messages can name them.

Layout read here (format "sphero-sweep-archive", format_version 1 or 2, as documented in
include/sphero/io/archive.hpp; T task slots, Q quantities, M series rows, N particles):
  / (attrs)             format, code_version, ... fixed-length strings; format_version float64
  /last_update          float64 scalar dataset (unix seconds of the last write)
  /parameters (attrs)   the options every task shares, float64 (and series_points)
  /tasks/key, message   [T] fixed-length strings (64, 256), NUL-padded
  /tasks/{alpha,phi,gdot,strain} [T] float64; /tasks/{seed,steps,samples,...} [T] int64;
  /tasks/status         [T] int32 (0 pending, 1 running, 2 stopped, 3 finished, 4 failed)
  /averages/name [Q] strings (64); value, error [T,Q] float64; converged [T,Q] int8;
                        version 2 also tau_int, tau_int_error (strain), n_eff, strain_needed
                        (sampled strain at which converged would be set) [T,Q] float64, read
                        as NaN from version 1 (whose converged flag meant the older rule)
  /measurements/contacts/<name> [T,n] float64, or [T] for the one-number ones (z_mean, ...)
  /series/<column> [T,M] float64, NaN after /series/length [T]; /series/stride [T] int64
  /final/{L,gamma} [T]; /final/{x,y,theta,R,A} [T,N]
A slot that is not finished holds the fill values: NaN (values, histograms, series, final
configuration), 0 (counts, series length), -1 (series stride).  A task result (format
"sphero-task-result") holds one task with the same content in 1-D arrays (its final
configuration lies beside it as <file>.final.txt).
"""
import os

import h5py
import numpy as np

from .errors import MixedModelError, NotAnArchiveError

ARCHIVE_FORMAT = "sphero-sweep-archive"
RESULT_FORMAT = "sphero-task-result"
SUPPORTED_VERSIONS = (1, 2)
# Per-quantity columns of /averages beyond value, error, converged (format_version 2).
EXTRA_AVERAGES = ("tau_int", "tau_int_error", "n_eff", "strain_needed")

STATUS_NAMES = {0: "pending", 1: "running", 2: "stopped", 3: "finished", 4: "failed"}
FINISHED = 3

# Options that define the model itself: inputs that differ in them are not the same physics and
# are refused together.  (N is kept per task and grouped on; strains, sampling and measurement
# options change only the statistics.)
MODEL_PARAMETERS = ("size_ratio", "dt")

_REQUIRED = ("tasks/key", "tasks/alpha", "tasks/phi", "tasks/gdot", "tasks/seed", "tasks/status",
             "averages/name", "averages/value", "averages/error", "averages/converged")


def _text(v):
    """An HDF5 string (bytes, numpy bytes or str) as a Python str without trailing NULs."""
    if isinstance(v, (bytes, np.bytes_)):
        v = v.decode("ascii", errors="replace")
    return str(v).rstrip("\x00").strip()


def number_text(v):
    """A double as the C++ code writes it in task keys: std::to_chars' shortest round-trip
    text, fixed or scientific (two exponent digits at least), whichever is shorter, fixed on a
    tie; -0 as 0.  So 0.001 -> '0.001', 4e-4 -> '4e-04', 1e-5 -> '1e-05', 150 -> '150'."""
    v = float(v) + 0.0
    if not np.isfinite(v):
        return "nan" if np.isnan(v) else ("inf" if v > 0 else "-inf")
    sci = np.format_float_scientific(v, unique=True, trim="-", exp_digits=2)
    # Fixed notation of an integral value has every digit of it (as printf's %f would).
    fixed = str(int(v)) if v.is_integer() else np.format_float_positional(v, unique=True,
                                                                          trim="-")
    return fixed if len(fixed) <= len(sci) else sci


def task_key(alpha, phi, gdot, seed):
    """The sweep driver's key of a task (src/sweep/sweep_plan.cpp), e.g. a1_p0.85_g0.001_s1 or
    a0_p0.8_g4e-04_s1: task results carry no key, and theirs must match the archive's so that
    messages about one task name it the same way whichever file it came from."""
    return (f"a{number_text(alpha)}_p{number_text(phi)}_g{number_text(gdot)}"
            f"_s{int(seed)}")


class Source:
    """One input file: its kind, sweep-wide parameters, provenance and lazily read arrays."""

    def __init__(self, path, kind, parameters, attrs, ntasks):
        self.path = path
        self.kind = kind  # "archive" or "result"
        self.parameters = parameters
        self.attrs = attrs
        self.ntasks = ntasks
        self._cache = {}

    def read(self, dataset):
        """The whole dataset `dataset` (path inside the file) as an array, or None if absent.

        Archive arrays are [T, ...]; a task result's 1-D arrays are returned as [1, n] so that
        both kinds index the same way.
        """
        if dataset not in self._cache:
            with h5py.File(self.path, "r") as f:
                if dataset not in f or not isinstance(f[dataset], h5py.Dataset):
                    arr = None
                else:
                    arr = f[dataset][()]
                    if self.kind == "result":
                        arr = np.atleast_1d(arr)[None, ...]
            self._cache[dataset] = arr
        return self._cache[dataset]

    def names_under(self, group):
        """Dataset names directly under `group` (empty if the group is absent)."""
        key = ("names", group)
        if key not in self._cache:
            with h5py.File(self.path, "r") as f:
                names = [] if group not in f else sorted(
                    k for k, v in f[group].items() if isinstance(v, h5py.Dataset))
            self._cache[key] = names
        return self._cache[key]


def _open(path):
    if not os.path.exists(path):
        raise NotAnArchiveError(f"'{path}': no such file")
    try:
        return h5py.File(path, "r")
    except OSError as e:
        raise NotAnArchiveError(
            f"'{path}' is not an HDF5 file, so not a sphero sweep archive or task result ({e})"
        ) from None


def _check_format(path, f):
    fmt = _text(f.attrs["format"]) if "format" in f.attrs else None
    if fmt not in (ARCHIVE_FORMAT, RESULT_FORMAT):
        shown = "no 'format' attribute" if fmt is None else f"format attribute '{fmt}'"
        raise NotAnArchiveError(
            f"'{path}' is an HDF5 file but not one of ours: it has {shown}; expected "
            f"'{ARCHIVE_FORMAT}' (written by sphero-sweep) or '{RESULT_FORMAT}' (sphero-run)")
    version = f.attrs.get("format_version", None)
    try:
        version = float(np.asarray(version).ravel()[0])
    except (TypeError, ValueError, IndexError):
        version = None
    if version not in SUPPORTED_VERSIONS:
        known = " and ".join(f"{v:g}" for v in SUPPORTED_VERSIONS)
        raise NotAnArchiveError(
            f"'{path}': {fmt} format_version {version} is not supported (this reader knows "
            f"versions {known})")
    return fmt


def _attrs(obj):
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, (bytes, str, np.bytes_)):
            out[k] = _text(v)
        else:
            a = np.asarray(v)
            out[k] = a.item() if a.size == 1 else a
    return out


class Dataset:
    """All tasks of one or more inputs, with their averages aligned by quantity name.

    Per-task arrays (length T): key, alpha, phi, gdot, seed, N, status, strain, samples, message,
    source (index into `sources`) and row (the task's row in its source).
    Averages: `value(name)`, `error(name)`, `converged(name)` give [T] arrays (NaN / False where
    a task lacks the quantity or is not finished); `extra(column, name)` the columns of
    EXTRA_AVERAGES (tau_int, n_eff, ...), NaN where an input (format_version 1) has none.  Histograms, series and final configurations
    are read from the files when first asked for.
    """

    def __init__(self, sources, tasks, names, value, error, converged, notes, extra=None):
        self.sources = sources
        self._extra = extra or {}
        for k, v in tasks.items():
            setattr(self, k, v)
        self.names = names
        self._index = {n: k for k, n in enumerate(names)}
        self._value, self._error, self._converged = value, error, converged
        self.notes = notes

    def __len__(self):
        return len(self.key)

    @property
    def finished(self):
        return self.status == FINISHED

    def has(self, name):
        return name in self._index

    def _column(self, arr, name, fill):
        if name not in self._index:
            return np.full(len(self), fill)
        return arr[:, self._index[name]]

    def value(self, name):
        return self._column(self._value, name, np.nan)

    def error(self, name):
        return self._column(self._error, name, np.nan)

    def converged(self, name):
        return self._column(self._converged, name, False)

    def extra(self, column, name):
        """[T] array of one of EXTRA_AVERAGES (tau_int, tau_int_error, n_eff, strain_needed)."""
        if column not in EXTRA_AVERAGES:
            raise KeyError(f"no averages column '{column}' (known: {', '.join(EXTRA_AVERAGES)})")
        if column not in self._extra:
            return np.full(len(self), np.nan)
        return self._column(self._extra[column], name, np.nan)

    def status_name(self, i):
        return STATUS_NAMES.get(int(self.status[i]), f"status {int(self.status[i])}")

    def describe_task(self, i):
        """'key (status, file)' for messages."""
        name = os.path.basename(self.sources[self.source[i]].path)
        return f"{self.key[i]} ({self.status_name(i)}, {name})"

    def has_measurement(self, name):
        """True if some input has /measurements/contacts/<name>."""
        return any(name in s.names_under("measurements/contacts") for s in self.sources)

    def measurement(self, name, i):
        """The 1-D histogram array /measurements/contacts/<name> of task i (None if absent)."""
        arr = self.sources[self.source[i]].read("measurements/contacts/" + name)
        # One-number measurements (z_mean, ...) are [T] in an archive: one element here too.
        return None if arr is None else np.atleast_1d(np.asarray(arr[self.row[i]], dtype=float))

    def series(self, column, i):
        """The down-sampled series `column` of task i without its NaN padding (None if absent)."""
        src = self.sources[self.source[i]]
        arr = src.read("series/" + column)
        if arr is None:
            return None
        row = np.asarray(arr[self.row[i]], dtype=float)
        if src.kind == "archive":
            length = src.read("series/length")
            if length is not None:
                row = row[: int(length[self.row[i]])]
        return row

    def final_configuration(self, i):
        """The final configuration of task i as a dict (L, gamma, x, y, theta, R, A)."""
        from .config_text import read_configuration  # local: only drawing needs it

        src = self.sources[self.source[i]]
        if src.kind == "result":
            path = src.path + ".final.txt"
            if not os.path.exists(path):
                raise NotAnArchiveError(
                    f"task {self.key[i]}: result '{src.path}' has no final configuration beside "
                    f"it ({path})")
            return read_configuration(path)
        out = {}
        for k in ("L", "gamma", "x", "y", "theta", "R", "A"):
            arr = src.read("final/" + k)
            if arr is None:
                raise NotAnArchiveError(f"archive '{src.path}' lacks /final/{k}: no final "
                                        f"configuration of task {self.key[i]}")
            out[k] = np.asarray(arr[self.row[i]], dtype=float)
        out["L"], out["gamma"] = float(out["L"]), float(out["gamma"])
        if not np.isfinite(out["L"]) or not np.all(np.isfinite(out["x"])):
            raise NotAnArchiveError(f"task {self.key[i]} ({self.status_name(i)}) has no final "
                                    f"configuration in '{src.path}' yet")
        return out

    def find(self, key):
        """Index of the task with this key (the first input that has it)."""
        hits = np.flatnonzero(self.key == key)
        if hits.size == 0:
            close = [k for k in self.key if key.split("_s")[0] in k][:5]
            hint = f"; tasks at that state point: {', '.join(close)}" if close else ""
            raise KeyError(f"no task '{key}' in {', '.join(s.path for s in self.sources)}{hint}")
        return int(hits[0])


def status_counts(ds):
    """One line per input, 'part.h5: 24 tasks: 2 finished, 2 stopped, 20 pending', for a sweep
    that is still running or was stopped (tasks dropped as repeats are not counted)."""
    lines = []
    for s, src in enumerate(ds.sources):
        st = ds.status[ds.source == s]
        parts = [f"{int(np.sum(st == code))} {name}" for code, name in
                 sorted(STATUS_NAMES.items(), key=lambda kv: (kv[0] != FINISHED, kv[0]))
                 if np.any(st == code)]
        lines.append(f"{os.path.basename(src.path)}: {st.size} tasks: {', '.join(parts)}")
    return lines


def _read_archive(path, f):
    for d in _REQUIRED:
        if d not in f:
            raise NotAnArchiveError(
                f"'{path}' says it is a {ARCHIVE_FORMAT} but lacks /{d}; the file is incomplete "
                f"or was written by another program")
    T = f["tasks/key"].shape[0]
    names = [_text(n) for n in f["averages/name"][()]]
    Q = len(names)
    shapes = {d: f[d].shape for d in ("averages/value", "averages/error", "averages/converged")}
    for d, s in shapes.items():
        if s != (T, Q):
            raise NotAnArchiveError(f"'{path}': /{d} has shape {s}, expected ({T}, {Q}) for "
                                    f"{T} tasks and {Q} quantities")
    params = _attrs(f["parameters"]) if "parameters" in f else {}
    N = float(params.get("N", np.nan))

    def col(name, dtype, fill):
        d = "tasks/" + name
        if d in f:
            a = f[d][()]
            if a.shape[0] != T:
                raise NotAnArchiveError(f"'{path}': /{d} has {a.shape[0]} rows, /tasks/key {T}")
            return a.astype(dtype) if dtype is not object else np.array([_text(x) for x in a],
                                                                          dtype=object)
        return np.full(T, fill, dtype=dtype)

    tasks = {
        "key": col("key", object, ""),
        "alpha": col("alpha", float, np.nan),
        "phi": col("phi", float, np.nan),
        "gdot": col("gdot", float, np.nan),
        "seed": col("seed", np.int64, -1),
        "status": col("status", np.int64, -1),
        "strain": col("strain", float, np.nan),
        "samples": col("samples", np.int64, 0),
        "message": col("message", object, ""),
        "N": np.full(T, N),
    }
    value = f["averages/value"][()].astype(float)
    error = f["averages/error"][()].astype(float)
    conv = f["averages/converged"][()].astype(bool)
    extra = _read_extra(path, f, (T, Q), lambda a: a.astype(float))
    return params, _attrs(f), tasks, names, value, error, conv, extra


def _read_extra(path, f, shape, convert):
    """The EXTRA_AVERAGES columns present in /averages (all NaN where missing)."""
    extra = {}
    for c in EXTRA_AVERAGES:
        d = "averages/" + c
        if d not in f:
            extra[c] = np.full(shape, np.nan)
            continue
        a = convert(f[d][()])
        if a.shape != shape:
            raise NotAnArchiveError(f"'{path}': /{d} has shape {a.shape}, expected {shape}")
        extra[c] = a
    return extra


def _read_result(path, f):
    for d in ("parameters", "averages/name", "averages/value", "averages/error",
              "averages/converged"):
        if d not in f:
            raise NotAnArchiveError(f"'{path}' says it is a {RESULT_FORMAT} but lacks /{d}")
    params = _attrs(f["parameters"])
    for k in ("alpha", "phi", "gdot", "seed"):
        if k not in params:
            raise NotAnArchiveError(f"'{path}': /parameters lacks the attribute '{k}'")
    run = _attrs(f["run"]) if "run" in f else {}
    status = run.get("status", "finished")
    names = [_text(n) for n in f["averages/name"][()]]
    one = lambda a: np.asarray(a, dtype=float)[None, :]
    tasks = {
        "key": np.array([task_key(params["alpha"], params["phi"], params["gdot"],
                                  params["seed"])], dtype=object),
        "alpha": np.array([float(params["alpha"])]),
        "phi": np.array([float(params["phi"])]),
        "gdot": np.array([float(params["gdot"])]),
        "seed": np.array([int(params["seed"])], dtype=np.int64),
        "status": np.array([FINISHED if status == "finished" else 2], dtype=np.int64),
        "strain": np.array([float(run.get("strain", params.get("strain", np.nan)))]),
        "samples": np.array([int(run.get("samples", 0))], dtype=np.int64),
        "message": np.array(["" if status == "finished" else status], dtype=object),
        "N": np.array([float(params.get("N", np.nan))]),
    }
    value = one(f["averages/value"][()])
    error = one(f["averages/error"][()])
    conv = one(f["averages/converged"][()]).astype(bool)
    extra = _read_extra(path, f, (1, len(names)), one)
    return params, _attrs(f), tasks, names, value, error, conv, extra


def read_source(path, with_extra=False):
    """One input file as (Source, tasks dict, names, value, error, converged), and the dict of
    EXTRA_AVERAGES columns after them when with_extra."""
    with _open(path) as f:
        fmt = _check_format(path, f)
        reader = _read_archive if fmt == ARCHIVE_FORMAT else _read_result
        params, attrs, tasks, names, value, error, conv, extra = reader(path, f)
    kind = "archive" if fmt == ARCHIVE_FORMAT else "result"
    # Values of unfinished tasks are meaningless whatever the file holds.
    unfinished = tasks["status"] != FINISHED
    value[unfinished] = np.nan
    error[unfinished] = np.nan
    conv[unfinished] = False
    for a in extra.values():
        a[unfinished] = np.nan
    src = Source(path, kind, params, attrs, len(tasks["key"]))
    if with_extra:
        return src, tasks, names, value, error, conv, extra
    return src, tasks, names, value, error, conv


def _check_same_model(sources):
    for p in MODEL_PARAMETERS:
        seen = {}
        for s in sources:
            if p in s.parameters:
                seen.setdefault(float(s.parameters[p]), []).append(s.path)
        if len(seen) > 1:
            shown = "; ".join(f"{p} = {v:g} in {', '.join(paths)}" for v, paths in seen.items())
            raise MixedModelError(
                f"the inputs simulate different models and cannot be analysed together: {shown}")


def load(paths):
    """Read archives and/or task results into one Dataset.

    The same task (alpha, phi, gdot, seed, N) given twice (an archive passed twice, overlapping
    merged archives, a task result that is also in an archive) is one trajectory, not two
    independent ones: the copy with the larger strain (then more samples) is kept, the other is
    dropped and noted in `Dataset.notes`.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    if not paths:
        raise NotAnArchiveError("no input files given")
    parts = [read_source(os.fspath(p), with_extra=True) for p in paths]
    sources = [p[0] for p in parts]
    _check_same_model(sources)

    names = []
    for _, _, n, _, _, _, _ in parts:
        names += [q for q in n if q not in names]
    idx = {n: k for k, n in enumerate(names)}
    cols = {}
    values, errors, convs = [], [], []
    extras = {c: [] for c in EXTRA_AVERAGES}
    for s, (src, tasks, n, v, e, c, x) in enumerate(parts):
        T = len(tasks["key"])
        tasks = dict(tasks, source=np.full(T, s, dtype=np.int64), row=np.arange(T, dtype=np.int64))
        for k, a in tasks.items():
            cols.setdefault(k, []).append(a)
        V = np.full((T, len(names)), np.nan)
        E = np.full((T, len(names)), np.nan)
        C = np.zeros((T, len(names)), dtype=bool)
        where = [idx[q] for q in n]
        V[:, where], E[:, where], C[:, where] = v, e, c
        values.append(V), errors.append(E), convs.append(C)
        for col, a in x.items():
            X = np.full((T, len(names)), np.nan)
            X[:, where] = a
            extras[col].append(X)
    tasks = {k: np.concatenate(a) for k, a in cols.items()}
    value, error, conv = np.vstack(values), np.vstack(errors), np.vstack(convs)
    extra = {col: np.vstack(a) for col, a in extras.items()}

    # Duplicates of one trajectory.
    notes = []
    keep = np.ones(len(tasks["key"]), dtype=bool)
    ident = {}
    order = np.lexsort((-tasks["samples"], -np.nan_to_num(tasks["strain"], nan=-1.0),
                        tasks["status"] != FINISHED))
    for i in order:
        k = (round(tasks["alpha"][i], 12), round(tasks["phi"][i], 12),
             float(f"{tasks['gdot'][i]:.12g}"), int(tasks["seed"][i]),
             float(np.nan_to_num(tasks["N"][i], nan=-1.0)))
        if k in ident:
            keep[i] = False
            j = ident[k]
            here, there = sources[tasks["source"][i]].path, sources[tasks["source"][j]].path
            notes.append(f"task {tasks['key'][i]} in {here} repeats the trajectory of "
                         f"{tasks['key'][j]} in {there} (same alpha, phi, gdot, seed, N): kept "
                         f"the longer run only")
        else:
            ident[k] = i
    tasks = {k: a[keep] for k, a in tasks.items()}
    return Dataset(sources, tasks, names, value[keep], error[keep], conv[keep], notes,
                   {col: a[keep] for col, a in extra.items()})
