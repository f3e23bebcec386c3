"""Synthetic sweep archives in the real layout (format_version 1), with data from known laws.

Used by the tests (the fits must recover the laws' parameters within their errors) and to try
the figure command without a sweep.  Nothing here is a simulation result: the laws are chosen
to look like the paper's curves, so that every figure has something to draw.

Laws (all stresses in k_e/(2R_s)^2, rates in 1/t0):
  herschel_bulkley_law  p = c0 (phi - phi_J)^y + c gdot^n above phi_J (the HB form, exactly)
  scaling_law           p = gdot^q exp(sum_k c_k x^k), x = (phi - phi_J)/gdot^(1/(beta+y)),
                        q = y/(beta+y)  (exactly the fitted form)
  crossover_law         p = gdot^q g(x), g = (sqrt(x^2+1) + x)^((y+beta)/2) (x^2+1)^((y-beta)/4):
                        g ~ x^y above and |x|^-beta below jamming (a realistic shape, used for
                        the demo archive)
"""
import datetime

import h5py
import numpy as np

from .archive import ARCHIVE_FORMAT, task_key

QUANTITIES = [
    "J", "N1", "eta", "eta_p", "mean/contacts", "mean/cos2", "mean/deep_contacts", "mean/energy",
    "mean/frac_side_side", "mean/frac_tip_side", "mean/frac_tip_tip", "mean/loc_cos2",
    "mean/loc_cos4", "mean/loc_cos6", "mean/loc_sin2", "mean/loc_sin4", "mean/loc_sin6",
    "mean/loc_weight", "mean/min_r_over_d", "mean/p_side", "mean/pxx_dis", "mean/pxx_el",
    "mean/pxy_dis", "mean/pxy_el", "mean/pyx_dis", "mean/pyx_el", "mean/pyy_dis", "mean/pyy_el",
    "mean/rattler_fraction", "mean/rattler_rounds", "mean/s2", "mean/sin2", "mean/spin",
    "mean/wide_side_side", "mean/z", "mean/z_no_rattlers", "mean/z_pairs", "mu", "p", "p_dis",
    "p_el", "sigma", "sigma_xy", "theta2", "theta_minus"]

SERIES = ["strain", "pxx_el", "pxy_el", "pyx_el", "pyy_el", "pxx_dis", "pxy_dis", "pyx_dis",
          "pyy_dis", "energy", "z_pairs", "spin", "cos2", "sin2", "deep_contacts", "min_r_over_d",
          "contacts", "z", "z_no_rattlers", "rattler_fraction", "rattler_rounds",
          "frac_side_side", "frac_tip_side", "frac_tip_tip", "wide_side_side", "p_side",
          "loc_weight", "loc_cos2", "loc_cos4", "loc_cos6", "loc_sin2", "loc_sin4", "loc_sin6",
          "s2", "theta2"]

PARAMETERS = dict(N=64.0, size_ratio=1.4, dt=0.02, transient=20.0, sample_every=0.1, skin=0.5,
                  relax_max_motion=0.01, relax_target=1e-3, relax_max_steps=1e5, side_weight=2.0,
                  cap_bins=45.0, flat_bins=30.0, theta_bins=90.0, block_samples=100.0,
                  series_points=16.0)


def herschel_bulkley_law(phi, gdot, phi_J, c0, y, c, n):
    phi, gdot = np.asarray(phi, float), np.asarray(gdot, float)
    return np.where(phi > phi_J, c0 * np.abs(phi - phi_J) ** y, 0.0) + c * gdot**n


def scaling_law(phi, gdot, phi_J, beta, y, coeffs):
    q, s = y / (beta + y), 1.0 / (beta + y)
    x = (np.asarray(phi, float) - phi_J) / np.asarray(gdot, float) ** s
    return np.asarray(gdot, float) ** q * np.exp(np.polyval(np.asarray(coeffs)[::-1], x))


def crossover_law(phi, gdot, phi_J, beta, y, scale=1.0):
    q, s = y / (beta + y), 1.0 / (beta + y)
    x = (np.asarray(phi, float) - phi_J) / np.asarray(gdot, float) ** s / scale
    g = (np.sqrt(x * x + 1) + x) ** ((y + beta) / 2) * (x * x + 1) ** ((y - beta) / 4)
    return np.asarray(gdot, float) ** q * g


def location_edges(alpha, cap_bins=45, flat_bins=30):
    """(vartheta_edges, arc_edges) of the P(vartheta) bins, as src/measure/contact_location.cpp."""
    n = 2 * cap_bins + flat_bins
    arc = np.zeros(n + 1)
    ang = np.zeros(n + 1)
    fb, fe, H = np.pi / 2, np.pi / 2 + 2 * alpha, np.pi + 2 * alpha
    vf = np.arctan2(1.0, alpha)
    for k in range(cap_bins):
        ph = np.pi / 2 * k / cap_bins
        arc[k] = ph
        ang[k] = np.arctan2(np.sin(ph), alpha + np.cos(ph))
    for k in range(flat_bins):
        xx = 2 * alpha * k / flat_bins
        arc[cap_bins + k] = fb + xx
        ang[cap_bins + k] = vf if k == 0 else np.arctan2(1.0, alpha - xx)
    for k in range(cap_bins):
        arc[cap_bins + flat_bins + k] = fe + np.pi / 2 * k / cap_bins
        ang[cap_bins + flat_bins + k] = np.pi - ang[cap_bins - k]
    ang[cap_bins], ang[cap_bins + flat_bins] = vf, np.pi - vf
    arc[n], ang[n] = H, np.pi
    return ang, arc


def lattice_configuration(N, alpha, phi, size_ratio=1.4, rng=None, gamma=0.0):
    """A configuration of N spherocylinders without crossing spines: a square lattice with
    random angles, re-drawn for particles whose spines cross (overlaps are allowed)."""
    rng = np.random.default_rng(0) if rng is None else rng
    R = np.where(np.arange(N) % 2 == 0, 0.5, 0.5 * size_ratio)
    A = alpha * R
    area = np.sum(R**2 * (np.pi + 4 * alpha))
    L = np.sqrt(area / phi)
    m = int(np.ceil(np.sqrt(N)))
    k = np.arange(N)
    x = (k % m + 0.5) * L / m + rng.uniform(-0.05, 0.05, N)
    y = (k // m + 0.5) * L / m - L / 2 + rng.uniform(-0.05, 0.05, N)
    theta = rng.uniform(-np.pi / 2, np.pi / 2, N)
    conf = {"L": float(L), "gamma": float(gamma), "x": x, "y": y, "theta": theta, "R": R, "A": A}
    from .geometry import contacts  # re-draw the angles of particles whose spines cross

    for _ in range(200):
        c = contacts(conf)
        bad = np.unique(np.concatenate([c["i"][c["crossed"]], c["j"][c["crossed"]]]))
        if bad.size == 0:
            return conf
        conf["theta"][bad] = rng.uniform(-np.pi / 2, np.pi / 2, bad.size)
    raise RuntimeError(f"lattice_configuration: spines still cross at phi {phi:g}")


def write_archive(path, tasks, names, value, error, converged, parameters=None,
                  measurements=None, series=None, final=None):
    """Write an archive in the layout of sphero-sweep (format_version 1, as written by
    src/io/archive.cpp: fixed-length NUL-padded strings, a float64 format_version, the time of
    the last write as the scalar dataset /last_update).

    tasks: dict of [T] arrays alpha, phi, gdot, seed, status (optional: key, strain, steps,
    samples, message); value, error [T, Q]; converged [T, Q]; measurements: dict name -> [T, n]
    or [T]; series: dict column -> [T, M] (NaN padded, with 'length' and 'stride'); final: dict
    L, gamma [T] and x, y, theta, R, A [T, N].  The caller fills unfinished slots as the real
    writer does (NaN, 0 counts, stride -1).
    """
    T = len(tasks["alpha"])
    params = dict(PARAMETERS, **(parameters or {}))
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    keys = tasks.get("key")
    if keys is None:
        keys = [task_key(a, p, g, s) for a, p, g, s in
                zip(tasks["alpha"], tasks["phi"], tasks["gdot"], tasks["seed"])]
    with h5py.File(path, "w") as f:
        f.attrs["format"] = np.bytes_(ARCHIVE_FORMAT)
        f.attrs["format_version"] = np.float64(1)
        for k, v in dict(code_version="synthetic", version="0.0.0", compiler="none",
                         build_type="none", build_flags="none", isa="none",
                         units="length 2 R_small = 1, energy k_e = 1, time t0 = 1 (k_d = 1)",
                         created=now, description="synthetic archive").items():
            f.attrs[k] = np.bytes_(v)  # fixed-length strings, as the C++ writes them
        f["last_update"] = np.float64(datetime.datetime.now().timestamp())
        f["last_update"].attrs["units"] = np.bytes_("unix seconds")
        g = f.create_group("parameters")
        for k, v in params.items():
            g.attrs[k] = np.float64(v)
        t = f.create_group("tasks")
        t["key"] = np.array([k.encode() for k in keys], dtype="S64")
        for k in ("alpha", "phi", "gdot", "strain"):
            t[k] = np.asarray(tasks.get(k, np.full(T, 150.0)), dtype=np.float64)
        t["seed"] = np.asarray(tasks["seed"], dtype=np.int64)
        t["status"] = np.asarray(tasks["status"], dtype=np.int32)
        t["status"].attrs["meaning"] = "0 pending, 1 running, 2 stopped, 3 finished, 4 failed"
        for k in ("attempts", "steps", "total_steps", "samples"):
            t[k] = np.asarray(tasks.get(k, np.full(T, 1000)), dtype=np.int64)
        for k in ("wall_seconds", "ns_per_particle_step", "updated"):
            t[k] = np.asarray(tasks.get(k, np.ones(T)), dtype=np.float64)
        t["message"] = np.array([m.encode() for m in tasks.get("message", [""] * T)],
                                dtype="S256")
        a = f.create_group("averages")
        a["name"] = np.array([n.encode() for n in names], dtype="S64")
        a["value"] = np.asarray(value, dtype=np.float64)
        a["error"] = np.asarray(error, dtype=np.float64)
        a["converged"] = np.asarray(converged, dtype=np.int8)
        a["samples"] = np.full((T, len(names)), 1000, dtype=np.int64)
        a["block_size"] = np.full((T, len(names)), 8, dtype=np.int64)
        m = f.create_group("measurements/contacts")
        for k, v in (measurements or {}).items():
            m[k] = np.asarray(v, dtype=np.float64)
        s = f.create_group("series")
        for k, v in (series or {}).items():
            s[k] = np.asarray(v, dtype=np.int64 if k in ("length", "stride") else np.float64)
        fin = f.create_group("final")
        for k, v in (final or {}).items():
            fin[k] = np.asarray(v, dtype=np.float64)


def grid_tasks(alphas, phis, gdots, seeds, status=3):
    """Cartesian product as task arrays (phis may be a dict alpha -> list)."""
    rows = []
    for a in alphas:
        for p in (phis[a] if isinstance(phis, dict) else phis):
            for g in gdots:
                for s in seeds:
                    rows.append((a, p, g, s))
    arr = np.array(rows, dtype=float).reshape(-1, 4)
    return {"alpha": arr[:, 0], "phi": arr[:, 1], "gdot": arr[:, 2],
            "seed": arr[:, 3].astype(np.int64), "status": np.full(len(rows), status)}


def simple_archive(path, tasks, quantities, rel_noise=0.0, rng=None, converged=None,
                   abs_error=None):
    """An archive holding only the given quantities: dict name -> [T] true values.

    Each value is drawn as truth * (1 + rel_noise * N(0,1)) (or truth + abs_error * N(0,1)),
    with that noise's standard deviation as its error: the data of a known law with noise of a
    known size.  Returns the drawn values.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    names = list(quantities)
    truth = np.column_stack([np.asarray(quantities[n], float) for n in names])
    if abs_error is not None:
        err = np.broadcast_to(np.asarray(abs_error, float), truth.shape).copy()
    else:
        err = np.abs(truth) * rel_noise
    val = truth + err * rng.standard_normal(truth.shape)
    conv = np.ones_like(truth, dtype=bool) if converged is None else converged
    fin = np.asarray(tasks["status"]) == 3
    val[~fin] = np.nan
    err[~fin] = np.nan
    write_archive(path, tasks, names, val, err, conv)
    return val


def _stress_set(p, sigma, theta_deg, gdot):
    """Consistent rheology averages from p, sigma and theta_minus (degrees)."""
    t2 = np.radians(2 * theta_deg)
    N1 = 2 * sigma * np.cos(t2)
    sxy = sigma * np.sin(t2)
    pxx, pyy, pxy = p - N1 / 2, p + N1 / 2, -sxy
    return {"p": p, "sigma": sigma, "theta_minus": theta_deg, "N1": N1, "sigma_xy": sxy,
            "mu": sigma / p, "eta": sigma / gdot, "eta_p": p / gdot, "J": gdot / p,
            "pxx": pxx, "pyy": pyy, "pxy": pxy}


def demo_archive(path, alphas=(0.01, 4.0), seeds=(1, 2), gdots=(1e-4, 4e-5, 1e-5, 4e-6, 1e-6),
                 phis=None, N=64, rel_noise=0.01, rng=None, unconverged_every=17,
                 unfinished=1, series_points=16):
    """A complete archive with every quantity, histogram, series and final configuration.

    Stresses follow crossover_law with phi_J(alpha) = 0.843 + 0.063 alpha / (alpha + 0.3),
    beta = 3, y = 0.9; every `unconverged_every`-th task has unconverged errors and the last
    `unfinished` tasks are left running (so the flags and skip messages have something to show).
    """
    rng = np.random.default_rng(1) if rng is None else rng
    phi_J = {a: 0.843 + 0.063 * a / (a + 0.3) for a in alphas}
    if phis is None:
        phis = {a: list(np.round(phi_J[a] + np.linspace(-0.045, 0.045, 10), 4)) for a in alphas}
    tasks = grid_tasks(alphas, phis, gdots, seeds)
    T = len(tasks["alpha"])
    if unfinished:
        tasks["status"][-unfinished:] = 1
    A, P, G = tasks["alpha"], tasks["phi"], tasks["gdot"]
    pj = np.array([phi_J[a] for a in A])
    p = crossover_law(P, G, pj, 3.0, 0.9, scale=0.5) * 0.05
    x = (P - pj) / G ** (1 / 3.9)
    mu = 0.1 + 0.05 / (1 + np.exp(4 * x)) + 0.02 * np.log1p(A)
    sigma = mu * p
    theta = 45 - 20 * np.tanh(A) / (1 + np.exp(-8 * x)) - 3 / (1 + (4 * x) ** 2)
    st = _stress_set(p, sigma, theta, G)
    z = 4 + 1.5 * np.tanh(A) + 1.5 * np.tanh(3 * (x + 0.3))
    rf = 0.6 / (1 + np.exp(6 * (x + 0.2)))
    zn = z + 0.4 * rf
    fss = np.where(A > 0, 0.1 + 0.3 * np.tanh(A), np.nan)  # undefined for disks, as in C++
    fts = (1 - fss) * (0.7 + 0.2 * np.tanh(A))
    ftt = 1 - fss - fts
    s2 = 0.1 + 0.6 * np.tanh(A) + 0.1 / (1 + x * x)
    th2 = 5 + 10 * np.tanh(x)
    dis = 2e-3 * G * (1 + A)
    truth = dict(st)
    truth.update({
        "p_el": p - dis, "p_dis": np.full(T, dis), "mean/pxx_el": st["pxx"] - dis / 2,
        "mean/pyy_el": st["pyy"] - dis / 2, "mean/pxy_el": st["pxy"] + dis,
        "mean/pyx_el": st["pxy"] - dis, "mean/pxx_dis": np.full(T, dis / 2),
        "mean/pyy_dis": np.full(T, dis / 2), "mean/pxy_dis": np.full(T, -dis),
        "mean/pyx_dis": np.full(T, dis), "mean/energy": 1e-2 * p**2 / (p + 1e-4),
        "mean/z": z, "mean/z_no_rattlers": zn, "mean/rattler_fraction": rf,
        "mean/rattler_rounds": 1 + 2 * rf, "mean/frac_side_side": fss, "mean/frac_tip_side": fts,
        "mean/frac_tip_tip": ftt, "mean/s2": s2 + 0.02, "theta2": th2,
        "mean/contacts": z * N / 2, "mean/z_pairs": z, "mean/spin": -0.5 + 0.2 * np.tanh(A),
        "mean/cos2": s2 * np.cos(np.radians(2 * th2)),
        "mean/sin2": s2 * np.sin(np.radians(2 * th2)),
        "mean/deep_contacts": np.zeros(T), "mean/min_r_over_d": 0.9 - 0.01 * np.tanh(x),
        "mean/p_side": fss, "mean/wide_side_side": np.zeros(T), "mean/loc_weight": z * N,
        "mean/loc_cos2": 0.1 * z * N, "mean/loc_cos4": 0.05 * z * N, "mean/loc_cos6": 0.02 * z * N,
        "mean/loc_sin2": 0.01 * z * N, "mean/loc_sin4": 0.01 * z * N, "mean/loc_sin6": 0.01 * z * N,
    })
    names = list(QUANTITIES)
    tv = np.column_stack([np.asarray(truth[n], float) * np.ones(T) for n in names])
    err = np.abs(tv) * rel_noise + 1e-12
    val = tv + err * rng.standard_normal(tv.shape)
    for k, n in enumerate(names):  # angles get an absolute error
        if n in ("theta_minus", "theta2"):
            err[:, k] = 0.5
            val[:, k] = tv[:, k] + 0.5 * rng.standard_normal(T)
    conv = np.ones_like(tv, dtype=bool)
    if unconverged_every:
        conv[::unconverged_every] = False
    fin = tasks["status"] == 3
    val[~fin], err[~fin], conv[~fin] = np.nan, np.nan, False

    meas = _demo_measurements(tasks, x, s2, th2, fss, z, rf, rng)
    ser = _demo_series(tasks, st, z, series_points, rng)
    final = _demo_final(tasks, N, rng)
    unfinished_fill(~fin, meas, ser, final)
    write_archive(path, tasks, names, val, err, conv, parameters={"N": float(N),
                  "series_points": float(series_points)}, measurements=meas, series=ser,
                  final=final)
    return tasks, phi_J


def unfinished_fill(rows, measurements, series, final):
    """Give the slots `rows` (a mask) the fill values of a real archive's unfinished slots:
    NaN everywhere (bin edges too), series length 0 and stride -1, no final configuration."""
    for d in (measurements, series, final):
        for k, v in d.items():
            if k == "length":
                v[rows] = 0
            elif k == "stride":
                v[rows] = -1
            else:
                v[rows] = np.nan


def _demo_measurements(tasks, x, s2, th2, fss, z, rf, rng):
    T = len(tasks["alpha"])
    nb = 120
    out = {k: np.zeros((T, n)) for k, n in [
        ("vartheta_edges", nb + 1), ("arc_edges", nb + 1), ("theta_edges", 91),
        ("P_theta", 90), ("P_theta_error", 90), ("S2", 2), ("theta2", 2), ("type_fractions", 3),
        ("totals", 9), ("weight_all", 3), ("weight_nr", 3)]}
    for k in ("z_mean", "z_no_rattlers_mean", "rattler_fraction_mean"):
        out[k] = np.zeros(T)  # one number per task: [T], as in a real archive
    for tag in ("all", "nr"):
        for k, n in [("P_", nb), ("R_", nb)]:
            out[k + tag] = np.zeros((T, n))
            out[k + tag + "_error"] = np.zeros((T, n))
        out["P_side_" + tag] = np.zeros((T, 2))
        for k in ("C_", "vartheta_m_"):
            out[k + tag] = np.zeros((T, 3))
            out[k + tag + "_error"] = np.zeros((T, 3))
    th_edges = np.linspace(-np.pi / 2, np.pi / 2, 91)
    thc = 0.5 * (th_edges[1:] + th_edges[:-1])
    for i in range(T):
        a = tasks["alpha"][i]
        ang, arc = location_edges(a)
        out["vartheta_edges"][i], out["arc_edges"][i], out["theta_edges"][i] = ang, arc, th_edges
        c = 0.5 * (ang[1:] + ang[:-1])
        width = max(np.arctan(a), 1e-3)
        flat = np.abs(c - np.pi / 2) < width
        H = np.pi + 2 * a
        dl = np.diff(arc)
        shape = 1 + 0.3 * np.cos(2 * c) ** 2 + (3 / (1 + np.exp(-3 * x[i]))) * flat
        shape = shape / (np.sum(shape * dl) / H)  # sum P dl / H = 1
        for tag, bump in (("all", 0.0), ("nr", 0.05)):
            P = shape * (1 + bump * np.sin(4 * c))
            P = P / (np.sum(P * dl) / H)
            e = 0.02 * P
            Rr = 1 + 0.3 * flat - 0.2 * np.cos(c) ** 2
            if a == 0:
                P, e, Rr = np.full(nb, np.nan), np.full(nb, np.nan), np.full(nb, np.nan)
            out["P_" + tag][i], out["P_" + tag + "_error"][i] = P + e * rng.standard_normal(nb), e
            out["R_" + tag][i], out["R_" + tag + "_error"][i] = Rr, 0.02 * Rr
            side = np.sum((P * dl)[flat[:nb] & (np.abs(c - np.pi / 2) <= np.arctan(a))]) / H
            out["P_side_" + tag][i] = [side, 0.01 * side] if a > 0 else [np.nan, np.nan]
            w = P * dl / H
            for q, m in enumerate((2, 4, 6)):
                zc = np.sum(w * np.exp(1j * m * c)) if a > 0 else np.nan
                out["C_" + tag][i, q] = np.abs(zc)
                out["C_" + tag + "_error"][i, q] = 0.02 * np.abs(zc) + 1e-4
                ang_m = np.angle(zc) / m if a > 0 else np.nan
                out["vartheta_m_" + tag][i, q] = ang_m if ang_m > 0 else ang_m + 2 * np.pi / m
                out["vartheta_m_" + tag + "_error"][i, q] = 0.01
        t2 = np.radians(th2[i])
        e2 = min(s2[i], 0.95)
        Pt = (1 + 2 * e2 * np.cos(2 * (thc - t2))) / np.pi
        out["P_theta"][i], out["P_theta_error"][i] = Pt, 0.01 * Pt
        out["S2"][i] = [e2, 0.01]
        out["theta2"][i] = [t2, 0.01]
        out["type_fractions"][i] = [fss[i], (1 - fss[i]) * 0.8, (1 - fss[i]) * 0.2]
        out["z_mean"][i], out["z_no_rattlers_mean"][i] = z[i], z[i] + 0.4 * rf[i]
        out["rattler_fraction_mean"][i] = rf[i]
        out["weight_all"][i] = out["weight_nr"][i] = [z[i] * 1000, 1000, 10]
    return out


def _demo_series(tasks, st, z, M, rng):
    T = len(tasks["alpha"])
    ser = {c: np.full((T, M), np.nan) for c in SERIES}
    length = np.full(T, M - 2, dtype=np.int64)
    for i in range(T):
        n = length[i]
        noise = 1 + 0.05 * rng.standard_normal(n)
        ser["strain"][i, :n] = 20 + np.arange(n) * 5.0
        ser["pxx_el"][i, :n] = st["pxx"][i] * noise
        ser["pyy_el"][i, :n] = st["pyy"][i] * noise
        ser["pxy_el"][i, :n] = st["pxy"][i] * noise
        ser["pyx_el"][i, :n] = st["pxy"][i] * noise
        ser["z"][i, :n] = z[i] * noise
        for c in SERIES:
            if np.isnan(ser[c][i, 0]):
                ser[c][i, :n] = 0.0
    ser["length"] = length
    ser["stride"] = np.full(T, 10, dtype=np.int64)
    return ser


def _demo_final(tasks, N, rng):
    T = len(tasks["alpha"])
    fin = {k: np.zeros((T, N)) for k in ("x", "y", "theta", "R", "A")}
    fin["L"], fin["gamma"] = np.zeros(T), np.zeros(T)
    for i in range(T):
        c = lattice_configuration(N, tasks["alpha"][i], 0.3, rng=rng,
                                  gamma=float(rng.uniform(-0.5, 0.5)))
        for k in fin:
            fin[k][i] = c[k]
    return fin
