"""Tables of results: rows of named values, written as CSV and printed aligned.

Every table that holds estimates built from simulation averages has a column saying whether
their errors are converged (and, for combined state points, which error was used), so a
flagged value never loses its flag on the way into a table.
"""
import csv
import math
import os


def _fmt(v, digits=6):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return f"{v:.{digits}g}"
    try:
        import numpy as np

        if isinstance(v, np.bool_):
            return "1" if v else "0"
        if isinstance(v, np.integer):
            return str(int(v))
        if isinstance(v, np.floating):
            return _fmt(float(v), digits)
    except ImportError:  # pragma: no cover
        pass
    return str(v)


class Table:
    def __init__(self, name, columns, note=""):
        self.name = name
        self.columns = list(columns)
        self.rows = []
        self.note = note

    def add(self, **row):
        unknown = set(row) - set(self.columns)
        if unknown:
            raise KeyError(f"table {self.name}: unknown columns {sorted(unknown)}")
        self.rows.append(row)

    def __len__(self):
        return len(self.rows)

    def write_csv(self, outdir):
        os.makedirs(outdir, exist_ok=True)
        path = os.path.join(outdir, f"{self.name}.csv")
        with open(path, "w", newline="") as f:
            if self.note:
                for line in self.note.splitlines():
                    f.write(f"# {line}\n")
            w = csv.writer(f)
            w.writerow(self.columns)
            for r in self.rows:
                w.writerow([_fmt(r.get(c, ""), 10) for c in self.columns])
        return path

    def format(self, digits=4):
        cells = [[_fmt(r.get(c, ""), digits) for c in self.columns] for r in self.rows]
        widths = [max([len(c)] + [len(row[k]) for row in cells]) for k, c in
                  enumerate(self.columns)]
        lines = ["  ".join(c.rjust(w) for c, w in zip(self.columns, widths))]
        lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
        if self.note:
            lines += [self.note]
        return "\n".join(lines)


def read_csv(path):
    """Rows of a table written by Table.write_csv, as dicts of strings (comments skipped)."""
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))
