#!/usr/bin/python3
"""Error metrics of the speed-accuracy chart (scripts/speed_accuracy.py), each computed from a
finished run's own outputs (series.csv, params.ini, the snapshots) against the reference data
in tests/data/, with the logic of the validation that checks the same case:

    dambreak   tests/validate_dambreak.c    surge front and residual column (Martin & Moyce),
                                            and the downstream wall's pressure at the impact
    poiseuille tests/validate_poiseuille.c  L2 of the velocity profile (Morris et al. 1997)
    hydrostatic tests/validate_hydrostatic.c interior pressure and spurious speed
    channel    tests/validate_channel.c     depth-averaged velocity against the log law
    sag        tests/validate_sag.c         captured flow against HEC-22's sag laws

Each metric function takes the run folder and returns a dict of named values (floats); the
key "error" is the case's primary error, the one the chart's main panel draws.
"""
import csv
import glob
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from inletsph_series import read_params, read_series  # noqa: E402

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data")


def read_ref(name, series=None):
    """Rows of a reference CSV in tests/data as a list of dicts ('#' lines are comments),
    only those of the named series if the file has a series column."""
    with open(os.path.join(DATA, name)) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    if series is not None:
        rows = [r for r in rows if r.get("series", r.get("case")) == series]
    return rows


def vec(cp, sec, key):
    """A vector key of a params.ini section as floats (its SI unit word dropped)."""
    return [float(x.split()[0]) for x in cp[sec][key].split(",")]


def snapshot_fields(run, fields):
    """(time, fields, attributes) of every snapshot of a run in time order, each file opened
    once: the named /particles fields of the fluid particles and the root attributes."""
    import h5py

    out = []
    for p in glob.glob(os.path.join(run, "snap_*.h5")):
        with h5py.File(p, "r") as f:
            fluid = f["particles/type"][...] == 0
            out.append((float(f.attrs["time"]), {k: f["particles/" + k][...][fluid] for k in fields},
                        {k: f.attrs[k] for k in f.attrs}))
    return sorted(out, key=lambda o: o[0])


def cubic_spline_w(r, h, dim):
    """The solver's cubic spline kernel W(r, h) (include/kernel.h), support 2h."""
    q = r / h
    sigma = (10.0 / (7.0 * math.pi) if dim == 2 else 1.0 / math.pi) / h**dim
    w = np.where(q < 1.0, 1.0 - 1.5 * q * q + 0.75 * q**3, 0.25 * np.clip(2.0 - q, 0.0, None) ** 3)
    return sigma * w


def wendland_w(r, h, dim):
    """The Wendland C2 kernel (support 2h) of DualSPHysics 5.4 and of the solver's
    physics.kernel = wendland: alpha (1 - q/2)^4 (2q + 1), alpha = 7 / (4 pi h^2) in 2-D,
    21 / (16 pi h^3) in 3-D."""
    q = r / h
    alpha = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)
    return alpha * np.clip(1.0 - 0.5 * q, 0.0, None) ** 4 * (2.0 * q + 1.0)


def run_kernel(cp):
    """The kernel function a run used (its params.ini's physics.kernel), for the
    interpolations of its snapshots."""
    kind = cp.get("physics", "kernel", fallback="cubic").split(";")[0].strip()
    return wendland_w if kind == "wendland" else cubic_spline_w


# ---- dam break (Martin & Moyce 1952, n^2 = 2) -------------------------------------------


def dambreak_series(run, vert, probe_height):
    """One pass over the snapshots of a dam break: the dimensionless surge front Z = x/a and
    back-wall column H = h/2a as validate_dambreak.c measures them (the largest x of the fluid
    plus half a spacing; the highest particle within dx of the back wall plus half a spacing)
    against T = t sqrt(2g/a), and in 2-D the downstream wall's pressure (wall_pressure).
    In 2-D also the front by DualSPHysics' gauge rule 3 dx above the floor (gauge_front,
    geo["Z_gauge"]). Returns T, Z, H, (t, p) and the geometry (a, h0, x0, y0, g, Z_gauge)."""
    cp, num = read_params(run)
    kernel = run_kernel(cp)
    fluid = [s for s in cp.sections() if s.startswith("fluid.")][0]
    lo, hi = vec(cp, fluid, "lo"), vec(cp, fluid, "hi")
    g = abs(vec(cp, "physics", "gravity")[vert])
    a, h0 = hi[0] - lo[0], hi[vert] - lo[vert]
    probe = None
    if vert == 1:
        probe = np.array([vec(cp, "domain", "hi")[0], lo[1] + probe_height])
    T, Z, Zg, H, tp, pp = [], [], [], [], [], []
    x_end = vec(cp, "domain", "hi")[0]
    for t, s, at in snapshot_fields(run, ["pos", "pres", "rho"]):
        x, dx = s["pos"], float(at["dx"])
        back = x[:, 0] < lo[0] + dx
        T.append(t * math.sqrt(2.0 * g / a))
        Z.append((x[:, 0].max() + 0.5 * dx - lo[0]) / a)
        if vert == 1:
            xg = gauge_front(s, at, lo[1] + 3.0 * dx, lo[0], x_end, num("fluid", "rho0"), kernel=kernel)
            Zg.append((xg - lo[0]) / a)
        H.append((x[back, vert].max() + 0.5 * dx - lo[vert]) / h0 if back.any() else 0.0)
        if probe is not None:
            tp.append(t)
            pp.append(wall_pressure(s, at, probe, num("fluid", "rho0"), kernel))
    geo = dict(a=a, h0=h0, x0=lo[0], y0=lo[vert], g=g, Z_gauge=np.array(Zg))
    return np.array(T), np.array(Z), np.array(H), (np.array(tp), np.array(pp)), geo


def gauge_front(s, at, height, x0, x1, rho0, limit=0.4, kernel=cubic_spline_w):
    """The surge front as DualSPHysics 5.4's free-surface gauge (JGaugeSwl) reads it, on a
    2-D snapshot: along the line y = height from x0 to x1 in steps of dx/2, the colour
    function c = sum_b W_b m_b / rho_b (kernel with at's h: the run's own, cubic_spline_w or
    wendland_w, the latter also for DualSPHysics' particles; m_b = rho0 dx^2) is
    evaluated; the front is where c first falls below `limit` after having been above it,
    interpolated linearly between the two points (DualSPHysics' 2-D default mass limit is
    0.4 of a particle's mass, i.e. c = 0.4). x0 if the line is never wet."""
    h, dx = float(at["h"]), float(at["dx"])
    pos, vol = s["pos"][:, :2], rho0 * dx * dx / s["rho"]
    band = np.abs(pos[:, 1] - height) < 2.0 * h
    pos, vol = pos[band], vol[band]
    xs = np.arange(x0, x1 + 1e-12, 0.5 * dx)
    prev = 0.0
    for k, x in enumerate(xs):
        d = pos - np.array([x, height])
        r = np.sqrt((d * d).sum(axis=1))
        near = r < 2.0 * h
        c = float((kernel(r[near], h, 2) * vol[near]).sum())
        if c < limit and prev > limit:
            return float(xs[k - 1] + (limit - prev) / (c - prev) * 0.5 * dx)
        if c > limit:
            prev = c
    return float(xs[-1]) if prev > limit else x0


def front_errors(T, Z, t_max=3.0):
    """validate_dambreak.c's front errors: the worst relative error over the tabulated points
    with T <= t_max unshifted, and for the release delay dT in [0, 0.5] (steps of 0.01) that
    minimises it. The series is 1 (the column at rest) before T = 0. Returns (unshifted,
    delayed, dT)."""
    ref = read_ref("martin_moyce_1952_surge_front_n2eq2.csv", "MM_table_a2.25in")
    Tr = np.array([float(r["T"]) for r in ref])
    Zr = np.array([float(r["Z"]) for r in ref])
    keep = Tr <= t_max
    Tr, Zr = Tr[keep], Zr[keep]

    def worst(dT):
        Ts = Tr - dT
        z = np.where(Ts <= 0.0, 1.0, np.interp(Ts, T, Z))
        return float(np.max(np.abs(z - Zr) / Zr))

    errs = [worst(0.01 * j) for j in range(51)]
    j = int(np.argmin(errs))
    return errs[0], errs[j], 0.01 * j


def column_error(T, H, t_max=3.48):
    """validate_dambreak.c's column check: the worst |H - H_measured| over the readings within
    the front's comparison window (tau = T / sqrt 2 up to the series' end there), unshifted."""
    ref = read_ref("martin_moyce_1952_column_height_n2eq2.csv")
    worst = 0.0
    for r in ref:
        Tr = math.sqrt(2.0) * float(r["tau"])
        if Tr > min(t_max, T[-1]):
            continue
        worst = max(worst, abs(float(np.interp(Tr, T, H)) - float(r["H"])))
    return worst


def wall_pressure(s, at, probe, rho0, kernel=cubic_spline_w):
    """Pressure at a point of a 2-D snapshot (fields s, attributes at): the Shepard
    (kernel-normalised) interpolation sum_b p_b W_b V_b / sum_b W_b V_b over the fluid,
    V_b = m_b / rho_b, with the run's kernel and h; 0 where sum_b W_b V_b is below a
    quarter (a full kernel sums to about 1, one cut by a wall to about a half): the point is
    dry or only hit by spray."""
    h, dx = float(at["h"]), float(at["dx"])
    d = s["pos"][:, :2] - probe
    r = np.sqrt((d * d).sum(axis=1))
    near = r < 2.0 * h
    w = kernel(r[near], h, 2) * rho0 * dx * dx / s["rho"][near]
    wsum = float(w.sum())
    return float((w * s["pres"][near]).sum() / wsum) if wsum > 0.25 else 0.0


def pressure_swing(t, p, scale, window=0.10, skip=0.01, smooth=0.01):
    """The short-time swing of a wall-pressure trace over the impact: from `skip` after the
    wall first gets wet to `window` later, the RMS and the largest |p - its centred moving
    mean over `smooth` seconds| and the largest change between consecutive snapshots, all over
    `scale` (rho0 g H0); also the window's mean and the peak of the whole trace. NaN if the
    wall never gets wet."""
    wet = np.nonzero(p > 0.0)[0]
    nan = dict(p_wall_swing=math.nan, p_wall_swing_max=math.nan, p_wall_jump_max=math.nan,
               p_wall_mean=math.nan, p_wall_peak=math.nan, t_impact=math.nan)
    if len(wet) == 0:
        return nan
    t_imp = float(t[wet[0]])
    sel = (t >= t_imp + skip) & (t <= t_imp + skip + window)
    if sel.sum() < 5:
        return dict(nan, t_impact=t_imp)
    dt = float(np.median(np.diff(t)))
    k = max(1, int(round(smooth / dt)))
    ker = np.ones(2 * (k // 2) + 1) / (2 * (k // 2) + 1)
    mean = np.convolve(p, ker, mode="same")
    dev = (p - mean)[sel]
    jumps = np.abs(np.diff(p[sel]))
    return dict(p_wall_swing=float(np.sqrt(np.mean(dev**2))) / scale,
                p_wall_swing_max=float(np.max(np.abs(dev))) / scale,
                p_wall_jump_max=float(jumps.max()) / scale,
                p_wall_mean=float(p[sel].mean()) / scale,
                p_wall_peak=float(p.max()) / scale, t_impact=t_imp)


def dambreak(run, probe_height=0.03):
    """Front (unshifted, with the fitted delay), column and, in 2-D, the downstream wall's
    pressure swing at probe_height above the floor (its trace under "_trace", in rho0 g H0).
    Primary error: the front's worst relative error with the fitted delay."""
    cp, num = read_params(run)
    vert = int(num("scene", "dim")) - 1
    T, Z, H, (t, p), geo = dambreak_series(run, vert, probe_height)
    e0, ed, dT = front_errors(T, Z)
    out = dict(error=ed, front_err=e0, front_err_delayed=ed, front_delay_T=dT,
               column_err=column_error(T, H))
    if len(geo["Z_gauge"]):  # the front by DualSPHysics' gauge rule, 3 dx above the floor
        g0, gd, gT = front_errors(T, geo["Z_gauge"])
        out.update(front_gauge_err=g0, front_gauge_err_delayed=gd, front_gauge_delay_T=gT)
    if len(t):
        scale = num("fluid", "rho0") * geo["g"] * geo["h0"]
        out.update(pressure_swing(t, p, scale))
        out["_trace"] = dict(t=t.tolist(), p=(p / scale).tolist())
    return out


# ---- start-up Poiseuille (Morris, Fox & Zhu 1997) -------------------------------------


def poiseuille_u(y, t, F, nu, L, terms=400):
    """The series solution of the reference file's header (tests/data/
    morris1997_poiseuille_couette_startup.csv); t = inf is the steady profile."""
    u = F / (2 * nu) * y * (L - y)
    if math.isinf(t):
        return u
    for n in range(terms):
        k = 2 * n + 1
        u = u - 4 * F * L * L / (nu * math.pi**3 * k**3) * np.sin(k * math.pi * y / L) * math.exp(
            -(k * k) * math.pi**2 * nu * t / (L * L))
    return u


def poiseuille(run, times=(0.0225, 0.045, 0.1125, 0.225, math.inf), t_steady=1.0):
    """L2 error of u_x over the particles relative to the reference peak at the five times of
    validate_poiseuille.c (steady: the snapshot at t_steady), the reference evaluated from its
    series (checked against the tabulated values to 1e-4 of the peak). Primary: the worst."""
    cp, num = read_params(run)
    F = vec(cp, "physics", "gravity")[0]
    nu = num("fluid", "nu")
    L = vec(cp, "domain", "hi")[1]
    ref = read_ref("morris1997_poiseuille_couette_startup.csv", "poiseuille")
    for r in ref:  # the series here is the table's
        tr = float(r["t_s"])
        dev = abs(poiseuille_u(float(r["y_m"]), tr, F, nu, L) - float(r["u_m_s"]))
        if dev > 1e-4 * F * L * L / (8 * nu):
            raise RuntimeError(f"poiseuille reference: series and table differ at {r}")
    snaps = snapshot_fields(run, ["pos", "vel"])
    out, worst = {}, 0.0
    for tk in times:
        want = t_steady if math.isinf(tk) else tk
        t, s, _ = min(snaps, key=lambda o: abs(o[0] - want))
        if abs(t - want) > 1e-6:
            out[f"l2_t{tk:g}"] = math.nan
            worst = math.nan
            continue
        u = poiseuille_u(s["pos"][:, 1], tk, F, nu, L)
        peak = float(poiseuille_u(np.array([L / 2]), tk, F, nu, L)[0])
        l2 = float(np.sqrt(np.mean((s["vel"][:, 0] - u) ** 2)) / peak)
        out["l2_steady" if math.isinf(tk) else f"l2_t{tk:g}"] = l2
        worst = max(worst, l2)
    out["error"] = worst
    return out


# ---- hydrostatic tank -----------------------------------------------------------------


def hydrostatic(run):
    """validate_hydrostatic.c at the last snapshot: the pressure error against rho g (H - z)
    in the interior (farther than 2h from every wall and from the surface; H the fluid
    block's top), RMS and worst, relative; the spurious speed (the series' vmax at the end)
    over sqrt(g H). Primary: the RMS pressure error."""
    cp, num = read_params(run)
    dim = int(num("scene", "dim"))
    vert = dim - 1
    fluid = [s for s in cp.sections() if s.startswith("fluid.")][0]
    H = vec(cp, fluid, "hi")[vert]
    g = abs(vec(cp, "physics", "gravity")[vert])
    rho0 = num("fluid", "rho0")
    t, s, at = snapshot_fields(run, ["pos", "pres", "wdist"])[-1]
    h = float(at["h"])
    depth = H - s["pos"][:, vert]
    inner = (s["wdist"] >= 2 * h) & (depth >= 2 * h)
    rel = np.abs(s["pres"][inner] - rho0 * g * depth[inner]) / (rho0 * g * depth[inner])
    ser = read_series(os.path.join(run, "series.csv"))
    return dict(error=float(np.sqrt(np.mean(rel**2))), p_err_max=float(rel.max()),
                v_spurious=float(ser["vmax"][-1]) / math.sqrt(g * H), interior=int(inner.sum()))


# ---- open channel (log law) -----------------------------------------------------------


def channel(run, t_end=8.0):
    """validate_channel.c: the mean of u_x over the particles at t_end against the log law's
    depth-averaged U = u_tau (ln(H u_tau/nu) + kappa B - 1)/kappa, u_tau = sqrt(g H S) (smooth
    bed, the wall law's kappa and B), and its drift (U(t_end) - U(t_end - 0.5))/0.5/U.
    Primary: |U - U_log| / U_log."""
    cp, num = read_params(run)
    gx, gy = vec(cp, "physics", "gravity")[:2]
    fluid = [s for s in cp.sections() if s.startswith("fluid.")][0]
    lo = vec(cp, fluid, "lo")
    hi = vec(cp, fluid, "hi")
    H, g, S = hi[1] - lo[1], math.hypot(gx, gy), gx / -gy
    nu, kappa, B = num("fluid", "nu"), num("wall", "kappa"), num("wall", "log_b")
    ut = math.sqrt(g * H * S)
    Ulog = ut * (math.log(H * ut / nu) + kappa * B - 1.0) / kappa
    U = {}
    for t, s, _ in snapshot_fields(run, ["vel"]):
        for tk in (t_end - 0.5, t_end):
            if abs(t - tk) < 1e-6:
                U[tk] = float(s["vel"][:, 0].mean())
    if len(U) < 2:
        return dict(error=math.nan, U=math.nan, U_log=Ulog, U_drift=math.nan)
    u1, u0 = U[t_end], U[t_end - 0.5]
    return dict(error=abs(u1 - Ulog) / Ulog, U=u1, U_log=Ulog, U_drift=(u1 - u0) / 0.5 / u1)


# ---- grate in a sag (HEC-22) ----------------------------------------------------------


def sag(run, t0s=(0.25, 0.30, 0.35, 0.40, 0.45, 0.50), half=0.1):
    """validate_sag.c from the series: the head d(t) = (initial volume - captured volume) /
    street area (exact: the grate plane is the pond's only way out), the captured flow Q the
    centred difference of the grate gauge's volume over +-half, against HEC-22's
    min(Cw P d^1.5, Co A sqrt(2 g d)), Cw = 1.66, Co = 0.67, P = L + 2W, A = L W.
    Primary: the worst |Q / HEC-22 - 1| over t0s."""
    cp, num = read_params(run)
    ser = read_series(os.path.join(run, "series.csv"))
    street = [s for s in cp.sections() if s.startswith("street.")][0]
    lo = vec(cp, street, "lo")
    hi = vec(cp, street, "hi")
    grate = [s for s in cp.sections() if s.startswith("grate.")][0]
    name = grate.split(".", 1)[1]
    Lg, Wg = num(grate, "length"), num(grate, "width")
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])
    dx = num("particles", "dx")
    v0 = ser["n_fluid"][0] * dx**3
    t, vc = ser["time"], np.abs(ser[f"V_{name}_captured"])
    P, A = Lg + 2 * Wg, Lg * Wg
    out, worst = {}, 0.0
    ratios = []
    for t0 in t0s:
        if t0 + half > t[-1] + 1e-9:
            return dict(error=math.nan)
        Q = (np.interp(t0 + half, t, vc) - np.interp(t0 - half, t, vc)) / (2 * half)
        d = (v0 - np.interp(t0, t, vc)) / area
        r = Q / min(1.66 * P * d**1.5, 0.67 * A * math.sqrt(2 * 9.81 * d))
        ratios.append(r)
        worst = max(worst, abs(r - 1))
    out.update(error=worst, Q_ratio_min=min(ratios), Q_ratio_max=max(ratios))
    return out


METRICS = dict(dambreak=dambreak, poiseuille=poiseuille, hydrostatic=hydrostatic, channel=channel,
               sag=sag)
