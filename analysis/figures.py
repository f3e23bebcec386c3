#!/usr/bin/python3
"""Every figure of the paper that the input has data for, and the tables of fits.

Usage: figures.py INPUT [INPUT ...] -o OUTDIR [options]

INPUT: sweep archives (sphero-sweep) and/or task results (sphero-run), analysed together.
Writes OUTDIR/<figure>.png and .pdf, OUTDIR/<table>.csv (summary, statepoints, hb_p, hb_sigma,
at_jamming, scaling_scan_a<alpha>), prints progress, skips figures that lack data with the
reason, and prints the summary of phi_J, exponents and fit quality per alpha.
See analysis/README.md for what each figure and fit is.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from sphero_analysis import archive, figure_set, plotting, reports  # noqa: E402
from sphero_analysis.analysis import Analysis, Options  # noqa: E402
from sphero_analysis.errors import AnalysisError  # noqa: E402


def floats(text):
    return tuple(float(v) for v in text.split(",") if v.strip())


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", help="sweep archives and/or task-result files")
    p.add_argument("-o", "--outdir", required=True, help="output folder (created)")
    p.add_argument("--alphas", type=floats, default=(),
                   help="per-alpha figures only for these (comma list; default: all)")
    p.add_argument("--hb-gdot-max", type=float, default=1e-4,
                   help="largest rate in the Herschel-Bulkley fits (paper: 1e-4)")
    p.add_argument("--gdot-compare", type=float, default=1e-6,
                   help="rate of the cross-alpha figures (paper: 1e-6)")
    p.add_argument("--gdot-theta", type=float, default=1e-5,
                   help="rate of the cross-alpha theta_minus figure (paper: 1e-5)")
    p.add_argument("--scaling-alphas", type=floats, default=(4.0,),
                   help="alphas of the critical-scaling fit (paper: 4)")
    p.add_argument("--scaling-window", type=floats, default=(0.88, 0.911),
                   help="phi window of the scaling fit, 'lo,hi' (paper: 0.88,0.911)")
    p.add_argument("--scaling-gdot-range", type=floats, default=(1e-5, 1e-4),
                   help="range of gdot_max scanned, 'lo,hi' (paper: 1e-5,1e-4)")
    p.add_argument("--scaling-quote", type=float, default=4e-5,
                   help="gdot_max whose fit is quoted and collapsed (paper: 4e-5)")
    p.add_argument("-j", "--jobs", type=int, default=1,
                   help="build figures in this many processes (default 1)")
    p.add_argument("--dpi", type=float, default=150, help="PNG resolution (default 150)")
    p.add_argument("--tables-only", action="store_true", help="write the tables, no figures")
    a = p.parse_args(argv)
    for name in ("scaling_window", "scaling_gdot_range"):
        if len(getattr(a, name)) != 2:
            p.error(f"--{name.replace('_', '-')} needs two comma-separated numbers")
    return a


def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    plotting.plt.rcParams["savefig.dpi"] = a.dpi
    try:
        ds = archive.load(a.inputs)
    except AnalysisError as e:
        print(f"figures: {e}", file=sys.stderr)
        return 1
    fin = int(ds.finished.sum())
    print(f"read {len(ds)} tasks ({fin} finished) from {len(ds.sources)} input(s)")
    if fin < len(ds):
        for line in archive.status_counts(ds):
            print(f"  {line}")
    for n in ds.notes:
        print(f"note: {n}")
    opt = Options(hb_gdot_max=a.hb_gdot_max, gdot_compare=a.gdot_compare,
                  gdot_theta=a.gdot_theta, scaling_alphas=a.scaling_alphas,
                  scaling_window=a.scaling_window, scaling_gdot_range=a.scaling_gdot_range,
                  scaling_quote=a.scaling_quote, alphas=a.alphas)
    print("fitting (Herschel-Bulkley, phi_J, scaling) ...")
    an = Analysis(ds, opt)
    for n in an.sp.notes[len(ds.notes):]:
        print(f"note: {n}")
    note = an.unfinished_note()
    if note:
        print(f"note: {note}")
    for t in reports.all_tables(an):
        path = t.write_csv(a.outdir)
        print(f"table {t.name}: {len(t)} rows -> {path}")
    if not a.tables_only:
        written, skipped = figure_set.build_all(an, a.outdir, jobs=a.jobs)
        print(f"figures: {len(written)} written, {len(skipped)} skipped")
    reports.print_summary(reports.summary_table(an))
    return 0


if __name__ == "__main__":
    sys.exit(main())
