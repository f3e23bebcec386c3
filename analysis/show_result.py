#!/usr/bin/python3
"""Print the parameters and averages (with errors) of one task: a sphero-run result file, or
one task of a sweep archive.  Each average shows its integrated autocorrelation time tau_int (in
units of strain) and effective number of independent samples n_eff where the file has them
(format_version 2); an error that is not converged says what run length would make it so.

Usage: show_result.py RESULT.h5 [QUANTITY ...]
       show_result.py ARCHIVE.h5 --task KEY [QUANTITY ...]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402
import numpy as np  # noqa: E402

from sphero_analysis import archive  # noqa: E402
from sphero_analysis.errors import AnalysisError  # noqa: E402

MAIN = ["p", "sigma_xy", "sigma", "theta_minus", "N1", "mu", "eta", "eta_p", "J",
        "mean/energy", "mean/z", "mean/z_no_rattlers", "mean/rattler_fraction",
        "mean/frac_side_side", "mean/s2", "theta2", "mean/spin"]


def _text(v):
    return v.decode() if isinstance(v, (bytes, np.bytes_)) else str(v)


def _print_averages(names, value, error, converged, want, extra=None, transient=np.nan):
    """extra: {column: [Q] values} of archive.EXTRA_AVERAGES (absent or NaN: not shown)."""
    extra = extra or {}
    col = lambda c, k: float(extra[c][k]) if c in extra else np.nan  # noqa: E731
    for q in want:
        if q not in names:
            print(f"  {q:>14s}: not in file")
            continue
        k = names.index(q)
        line = f"  {q:>14s} = {value[k]: .6g} +- {error[k]:.2g}"
        tau, dtau, neff = col("tau_int", k), col("tau_int_error", k), col("n_eff", k)
        if np.isfinite(tau):
            line += f"  tau_int {tau:.3g} +- {dtau:.1g}, n_eff {neff:.0f}"
        if not converged[k]:
            need = col("strain_needed", k)
            if np.isfinite(need):
                run = f", -strain {need + transient:.4g}" if np.isfinite(transient) else ""
                line += f"  (error not converged: needs a sampled strain of {need:.4g}{run})"
            else:
                line += "  (error not converged)"
        print(line)


def show_result_file(path, f, want):
    par = f["parameters"].attrs
    print(f"{path}: code {_text(f.attrs['code_version'])}")
    print("  " + ", ".join(f"{k} = {par[k]:g}" for k in
                          ("alpha", "phi", "gdot", "seed", "N", "strain", "transient")))
    run = f["run"].attrs
    print(f"  steps {int(run['steps'])}, samples {int(run['samples'])}, "
          f"list builds {int(run['list_builds'])}, wall {run['wall_seconds']:.1f} s")
    av = f["averages"]
    names = [_text(n) for n in av["name"][:]]
    extra = {c: av[c][:] for c in archive.EXTRA_AVERAGES if c in av}
    _print_averages(names, av["value"][:], av["error"][:], av["converged"][:], want, extra,
                    float(par["transient"]) if "transient" in par else np.nan)


def show_archive_task(path, key, want):
    """One slot of an archive, read through the analysis reader (so that an unfinished slot
    says what it is instead of printing its NaN fill values)."""
    ds = archive.load([path])
    try:
        i = ds.find(key)
    except KeyError as e:
        raise AnalysisError(str(e.args[0])) from None
    src = ds.sources[0]
    print(f"{path}: task {key}, code {src.attrs.get('code_version', '?')}")
    par = src.parameters
    print(f"  alpha = {ds.alpha[i]:g}, phi = {ds.phi[i]:g}, gdot = {ds.gdot[i]:g}, seed = "
          f"{int(ds.seed[i])}, N = {par.get('N', np.nan):g}, strain = {ds.strain[i]:g}, "
          f"transient = {par.get('transient', np.nan):g}")
    if not ds.finished[i]:
        why = f": {ds.message[i]}" if ds.message[i] else ""
        print(f"  {ds.status_name(i)}{why}; no averages until it is finished")
        return
    print(f"  samples {int(ds.samples[i])}")
    extra = {c: [ds.extra(c, q)[i] for q in ds.names] for c in archive.EXTRA_AVERAGES}
    _print_averages(ds.names, [ds.value(q)[i] for q in ds.names],
                    [ds.error(q)[i] for q in ds.names], [ds.converged(q)[i] for q in ds.names],
                    want, extra, float(par.get("transient", np.nan)))


def main(argv):
    args = list(argv[1:])
    key = None
    if "--task" in args:
        k = args.index("--task")
        if k + 1 >= len(args):
            print("show_result: --task needs a task key", file=sys.stderr)
            return 2
        key = args[k + 1]
        del args[k:k + 2]
    if not args:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path, want = args[0], args[1:] or MAIN
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        print(f"show_result: cannot open '{path}': {e}", file=sys.stderr)
        return 1
    with f:
        fmt = _text(f.attrs.get("format", b""))
        if fmt == archive.RESULT_FORMAT:
            show_result_file(path, f, want)
            return 0
    if fmt != archive.ARCHIVE_FORMAT:
        print(f"show_result: '{path}' is not a sphero task result", file=sys.stderr)
        return 1
    if key is None:
        print(f"show_result: '{path}' is a sweep archive, not a sphero task result: name one of "
              f"its tasks with --task KEY (sphero-archive show lists them)", file=sys.stderr)
        return 1
    try:
        show_archive_task(path, key, want)
    except AnalysisError as e:
        print(f"show_result: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
