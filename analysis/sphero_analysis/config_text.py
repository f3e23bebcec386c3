"""sphero text configurations (format of include/sphero/io/config_text.hpp, version 1).

  # comments and blank lines anywhere
  L <box length> gamma <Lees-Edwards strain> N <particles>
  x y theta R A            (N lines; y from the box centre, theta in radians)

Positions are wrapped into the central cell (0 <= x < L, -L/2 <= y < L/2) with the Lees-Edwards
rule, as the C++ reader does, so that drawings and contact counts see the same cell.
"""
import numpy as np

from .errors import NotAnArchiveError


def _fail(path, line, what):
    raise NotAnArchiveError(f"configuration '{path}', line {line}: {what}")


def wrap_into_cell(x, y, L, gamma):
    """Positions wrapped into 0 <= x < L, -L/2 <= y < L/2 (image one box up: x + gamma L)."""
    x = np.asarray(x, dtype=float).copy()
    y = np.asarray(y, dtype=float).copy()
    k = np.floor((y + 0.5 * L) / L)
    y -= k * L
    x -= k * gamma * L
    x -= L * np.floor(x / L)
    x[x >= L] -= L  # rounding of x = -tiny
    return x, y


def read_configuration(path):
    """The configuration in `path` as a dict: L, gamma (floats), x, y, theta, R, A (arrays)."""
    header = None
    rows = []
    with open(path, "r", encoding="ascii", errors="replace") as f:
        for n, raw in enumerate(f, start=1):
            line = raw.rstrip("\r\n").rstrip("\r").strip()
            if not line or line.startswith("#"):
                continue
            tok = line.split()
            if header is None:
                if len(tok) != 6 or tok[0] != "L" or tok[2] != "gamma" or tok[4] != "N":
                    _fail(path, n, "expected the header 'L <length> gamma <strain> N <count>'")
                try:
                    L, gamma, N = float(tok[1]), float(tok[3]), int(tok[5])
                except ValueError:
                    _fail(path, n, "header values are not numbers")
                if not (L > 0 and np.isfinite(L)) or not (-0.5 <= gamma <= 0.5) or N < 1:
                    _fail(path, n, f"header out of range (L {L} > 0, -1/2 <= gamma {gamma} <= 1/2,"
                                   f" N {N} >= 1)")
                header = (L, gamma, N)
                continue
            if len(tok) != 5:
                _fail(path, n, f"expected 5 numbers 'x y theta R A', found {len(tok)} fields")
            try:
                vals = [float.fromhex(t) if "0x" in t.lower() else float(t) for t in tok]
            except ValueError:
                _fail(path, n, "a particle field is not a number")
            if not all(np.isfinite(vals)) or vals[3] <= 0 or vals[4] < 0:
                _fail(path, n, "non-finite value, R <= 0 or A < 0")
            rows.append(vals)
    if header is None:
        raise NotAnArchiveError(f"configuration '{path}': no header line")
    L, gamma, N = header
    if len(rows) != N:
        raise NotAnArchiveError(f"configuration '{path}': header says N {N}, found {len(rows)} "
                                f"particle lines")
    a = np.array(rows, dtype=float)
    if gamma == -0.5:
        gamma = 0.5
    x, y = wrap_into_cell(a[:, 0], a[:, 1], L, gamma)
    return {"L": L, "gamma": gamma, "x": x, "y": y, "theta": a[:, 2], "R": a[:, 3], "A": a[:, 4]}


def write_configuration(path, conf):
    """Write `conf` (dict as read) in the same format (%.17g, so it reads back bit for bit)."""
    with open(path, "w", encoding="ascii") as f:
        f.write("# sphero configuration v1\n")
        f.write(f"L {conf['L']:.17g} gamma {conf['gamma']:.17g} N {len(conf['x'])}\n")
        f.write("# x y theta R A\n")
        for row in zip(conf["x"], conf["y"], conf["theta"], conf["R"], conf["A"]):
            f.write(" ".join(f"{v:.17g}" for v in row) + "\n")
