#!/usr/bin/python3
"""Measure the approach flow that actually reaches the grate of an on-grade inlet run
(studies/hec22_on_grade/hec22_on_grade.ini, runs/street.ini), and the simulated capture efficiency, and set
them against HEC-22.

Usage: /usr/bin/python3 scripts/hec22_approach.py RUN_DIR [--sl SL] [--x0 2.2 --x1 2.55]
                          [--t0 T0] [--t1 T1] [--n N] [--spread T] [--json OUT.json]

The street's Sx and curb face (street.main) and the grate's L, W and position (grate.inlet)
come from RUN_DIR/params.ini; Manning's n and the nominal spread T are not scene keys and
default to studies/hec22_on_grade/hec22_on_grade.ini's (0.013, 1.2 m): runs/street.ini needs --n 0.016
--spread 2.0.

From every snapshot in RUN_DIR with T0 <= t <= T1 (default T0 = the grate's
steady_from in RUN_DIR/params.ini, T1 = the last) it takes the fluid on the pavement (z > -dx/2) in the window
X0 <= x <= X1 upstream of the opening (default 0.4-0.05 m before it) and computes, in the
street frame of src/inlet.c (y toward the curb face y = Yc, z normal to the pavement):
  - the depth profile d(y) = particle volume (m/rho, m = rho0 dx^3) per column of width dx
    across the street, per length of window; d_curb = d of the column next to the curb;
  - the flow area A = volume / window length, the flow Q = sum(V_i u_x,i) / window length,
    the mean velocity V = Q / A;
  - the spread T two ways: T_edge = distance from the curb face to the outer edge of the last
    column deeper than dx/4; T_tri = 2 A / d_curb (the triangle of that area and depth);
  - Eo_flux = the share of Q within W of the curb (HEC-22's definition of Eo, measured),
    and Eo(T_edge), Eo(T_tri) from eq. 4-16.
Snapshot values are averaged; +- is the std over the snapshots.

Simulated E: (a) inlet_summary.csv (captured / prescribed inflow over the window, 4 batch
means); (b) captured / (captured + carry-over) from the gauges G_captured and G_carryover in
series.csv over the same window, 4 batch means (the denominator is what reached the grate,
not what was injected 2.4 m upstream).

HEC-22 E (scripts/hec22.py, P-50 grate, the scene's L and W): nominal (eq. 4-2 at the scene's n,
Sx, SL, T) and for the measured approach (V measured, Eo measured as above, Sx of the scene).

Frontal and side capture measured apart (HEC-22's E = Rf Eo + Rs (1 - Eo)): every particle
captured in [T0, T1] (seen over the opening, x in [a, b] and within W of the curb, and at the
next snapshot below the bars, z < -bar_depth, or gone: the shaft's sink) is traced back
through the earlier snapshots to the last one where it was outside the opening's footprint:
there, farther than W from the curb means it came in over the side (side flow), else over the
upstream edge (frontal flow). Rf_sim = frontal captured / (Eo_flux Q), Rs_sim = side
captured / ((1 - Eo_flux) Q), Q and Eo_flux of the measured approach (HEC-22's definitions);
a particle's volume is taken as dx^3 (the count agrees with the captured gauge within 6 % in
the street and the on-grade runs). The snapshots' interval bounds what it resolves: a particle that enters and
falls between two snapshots is classed by where it was at the earlier one.
"""
import argparse
import csv
import glob
import json
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hec22  # noqa: E402
from inletsph_series import read_params  # noqa: E402

N_MANNING, T_NOM = 0.013, 1.2  # studies/hec22_on_grade/hec22_on_grade.ini's n and spread (not scene keys)


def measure_snapshot(path, x0, x1, yc, dx, rho0, W):
    with h5py.File(path, "r") as f:
        g = f["particles"]
        p, v, rho, typ = g["pos"][:], g["vel"][:], g["rho"][:], g["type"][:]
        t = float(f.attrs["time"])
    sel = (typ == 0) & (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 2] > -0.5 * dx)
    p, v, rho = p[sel], v[sel], rho[sel]
    vol = rho0 * dx ** 3 / rho
    lx = x1 - x0
    dist = yc - p[:, 1]  # distance from the curb face
    nb = int(np.ceil(max(dist.max() if len(dist) else dx, dx) / dx)) + 1
    k = np.clip((dist / dx).astype(int), 0, nb - 1)
    d = np.bincount(k, weights=vol, minlength=nb) / (lx * dx)
    A = vol.sum() / lx
    Q = (vol * v[:, 0]).sum() / lx
    Qf = (vol * v[:, 0])[dist <= W].sum() / lx
    deep = np.nonzero(d > 0.25 * dx)[0]
    T_edge = (deep.max() + 1) * dx if len(deep) else 0.0
    d_curb = d[0]
    zmax = np.percentile(p[dist < dx, 2], 95) + 0.5 * dx if np.any(dist < dx) else 0.0
    return dict(t=t, A=A, Q=Q, V=Q / A if A > 0 else 0.0, d_curb=d_curb, z95_curb=zmax,
                T_edge=T_edge, T_tri=2 * A / d_curb if d_curb > 0 else 0.0,
                Eo_flux=Qf / Q if Q > 0 else 0.0, profile=d.tolist(), n=int(sel.sum()))


def entry_split(snap_paths, a, b, yf, yc, zcap, t0, t1):
    """Captured particles in [t0, t1] by the face they entered the footprint through:
    returns (n_front, n_side, n_unknown, seconds covered)."""
    hist = []  # (t, {id: (x, y, z)}) in time order
    for path in snap_paths:
        with h5py.File(path, "r") as f:
            g = f["particles"]
            typ = g["type"][:]
            sel = typ == 0
            ids, p = g["id"][:][sel], g["pos"][:][sel]
            t = float(f.attrs["time"])
        if hist and abs(t - hist[-1][0]) < 1e-9:
            continue  # the final snapshot may repeat the one at t_end
        hist.append((t, dict(zip(ids.tolist(), map(tuple, p.tolist())))))
    inside = lambda q: a <= q[0] <= b and yf <= q[1] <= yc  # noqa: E731
    nf = ns = nu = 0
    covered = 0.0
    for k in range(len(hist) - 1):
        (ta, A), (tb, B) = hist[k], hist[k + 1]
        if ta < t0 - 1e-9 or tb > t1 + 1e-9:
            continue
        covered += tb - ta
        for i, q in A.items():
            if q[2] < zcap or not inside(q):
                continue
            r = B.get(i)
            if r is not None and r[2] >= zcap:
                continue  # not captured in this interval
            kind = None
            for j in range(k, -1, -1):  # back to where it was outside the footprint
                o = hist[j][1].get(i)
                if o is None:
                    break
                if not inside(o):
                    kind = "side" if o[1] < yf else "front"
                    break
            if kind == "front":
                nf += 1
            elif kind == "side":
                ns += 1
            else:
                nu += 1
    return nf, ns, nu, covered


def _num(cp, sec, key):
    return float(cp[sec][key].split(";")[0].split()[0])


def gutter_inflow(cp, sec):
    """A [gutter.*] section's Q (m3/s): its flow, or HEC-22 eq. 4-2 from its spread, n and the
    street's Sx and SL where its own are 0 (src/gutter.c; the scene's only street)."""
    q = _num(cp, sec, "flow")
    if q > 0.0:
        return q
    street = [s for s in cp.sections() if s.startswith("street.")][0]
    sx = _num(cp, sec, "sx") or _num(cp, street, "sx")
    sl = _num(cp, sec, "sl") or _num(cp, street, "sl")
    return hec22.gutter_flow(_num(cp, sec, "n"), sx, sl, _num(cp, sec, "spread"))


def prescribed_inflow(cp):
    """Sum of the [inflow.*] faces' velocity x face area and the [gutter.*] faces' Q (m3/s), as
    src/run.c's summary does."""
    q = 0.0
    for sec in cp.sections():
        if sec.startswith("gutter."):
            q += gutter_inflow(cp, sec)
        if not sec.startswith("inflow."):
            continue
        lo = [float(v) for v in cp[sec]["lo"].split(";")[0].rsplit(" ", 1)[0].split(",")]
        hi = [float(v) for v in cp[sec]["hi"].split(";")[0].rsplit(" ", 1)[0].split(",")]
        ext = [b - a for a, b in zip(lo, hi) if b - a > 0]
        q += float(cp[sec]["velocity"].split()[0]) * float(np.prod(ext))
    return q


def series_E(run, t0, t1=None, nb=4, q_in=None):
    """E from the cumulative gauge volumes V_* of series.csv (not the per-row Q_* columns,
    whose first row after a --restart is not the flow of a whole row's interval)."""
    with open(os.path.join(run, "series.csv")) as f:
        rows = list(csv.DictReader(ln for ln in f if not ln.startswith("#")))
    t = np.array([float(r["time"]) for r in rows])
    Vc = np.array([float(r["V_inlet_captured"]) for r in rows])  # cumulative, negative = down
    Vk = np.array([float(r["V_inlet_carryover"]) for r in rows])  # cumulative, + = downstream
    t1 = t[-1] if t1 is None else min(t1, t[-1])
    edges = np.linspace(t0, t1, nb + 1)
    cap = -np.interp(edges, t, Vc)
    car = np.interp(edges, t, Vk)
    dc, dk = np.diff(cap), np.diff(car)
    eb = dc / (dc + dk)
    E = (cap[-1] - cap[0]) / ((cap[-1] - cap[0]) + (car[-1] - car[0]))
    r = dict(E=float(E), err=float(eb.std(ddof=1) / np.sqrt(nb)), batches=eb.tolist(),
                Q_captured=float((cap[-1] - cap[0]) / (t1 - t0)),
                Q_carryover=float((car[-1] - car[0]) / (t1 - t0)), t0=t0, t1=float(t1))
    if q_in:
        ep = dc / (q_in * np.diff(edges))
        r.update(E_presc=float((cap[-1] - cap[0]) / (q_in * (t1 - t0))), E_presc_err=float(ep.std(ddof=1) / np.sqrt(nb)),
                 E_presc_batches=ep.tolist(), Q_prescribed=q_in)
    return r


def summary_E(run):
    with open(os.path.join(run, "inlet_summary.csv")) as f:
        r = next(csv.DictReader(ln for ln in f if not ln.startswith("#")))
    return {k: (float(v) if k != "grate" else v) for k, v in r.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--sl", type=float, help="SL of the run (default: street.main.sl of params.ini)")
    ap.add_argument("--x0", type=float)
    ap.add_argument("--x1", type=float)
    ap.add_argument("--t0", type=float)
    ap.add_argument("--t1", type=float, help="end of the window (default: the last row and snapshot)")
    ap.add_argument("--n", type=float, default=N_MANNING, help="Manning's n of the nominal approach")
    ap.add_argument("--spread", type=float, default=T_NOM, help="nominal spread T (m)")
    ap.add_argument("--json")
    a = ap.parse_args()
    cp, num = read_params(a.run)
    dx, rho0, sx = num("particles", "dx"), num("fluid", "rho0"), num("street.main", "sx")
    sl = a.sl if a.sl is not None else num("street.main", "sl")
    yc = float(cp["street.main"]["hi"].split(";")[0].split(",")[1])  # the curb face
    pos, L, W = num("grate.inlet", "position"), num("grate.inlet", "length"), num("grate.inlet", "width")
    t0 = a.t0 if a.t0 is not None else num("grate.inlet", "steady_from")
    x0 = a.x0 if a.x0 is not None else pos - 0.4
    x1 = a.x1 if a.x1 is not None else pos - 0.05
    snaps = []
    for s in sorted(glob.glob(os.path.join(a.run, "snap_*.h5"))):
        if "unstable" in s:
            continue
        m = measure_snapshot(s, x0, x1, yc, dx, rho0, W)
        # the final snapshot may repeat the one that landed on t_end: keep one per time
        if m["t"] >= t0 - 1e-9 and (a.t1 is None or m["t"] <= a.t1 + 1e-9) and all(abs(m["t"] - o["t"]) > 1e-6 for o in snaps):
            snaps.append(m)
    if not snaps:
        sys.exit("no snapshot at t >= %g in %s" % (t0, a.run))
    keys = ["A", "Q", "V", "d_curb", "z95_curb", "T_edge", "T_tri", "Eo_flux"]
    meas = {k: float(np.mean([m[k] for m in snaps])) for k in keys}
    meas_sd = {k: float(np.std([m[k] for m in snaps], ddof=1)) if len(snaps) > 1 else 0.0 for k in keys}
    nom = hec22.on_grade(a.n, sx, sl, a.spread, L, W, "P-50")
    hm = {}
    for lab, eo in (("Eo_flux", meas["Eo_flux"]), ("T_edge", float(hec22.frontal_ratio(W, meas["T_edge"]))),
                    ("T_tri", float(hec22.frontal_ratio(W, meas["T_tri"])))):
        hm[lab] = hec22.on_grade(a.n, sx, sl, a.spread, L, W, "P-50", V=meas["V"], Eo=eo)
    # the P-30 curve as the narrower-bar sensitivity
    hm30 = hec22.on_grade(a.n, sx, sl, a.spread, L, W, "P-30", V=meas["V"], Eo=meas["Eo_flux"])
    se = series_E(a.run, t0, a.t1, q_in=prescribed_inflow(cp))
    try:
        su = summary_E(a.run)
        if abs(su["t_from_s"] - t0) > 1e-6 or abs(su["t_to_s"] - se["t1"]) > 1e-6:
            su = None  # inlet_summary.csv is of another window (e.g. of a restart)
    except (OSError, StopIteration):
        su = None
    print("run %s: SL = %g, window x = %.3f..%.3f m, %d snapshots at t = %s s" %
          (a.run, sl, x0, x1, len(snaps), ", ".join("%.3g" % m["t"] for m in snaps)))
    print("nominal approach (eq. 4-2): Q %.4f m3/s, T %.3f m, d %.4f m, A %.4f m2, V %.3f m/s, Eo %.4f" %
          (nom["Q"], nom["T"], nom["d"], nom["A"], nom["V"], nom["Eo"]))
    print("measured approach: Q %.4f +- %.4f m3/s, A %.4f +- %.4f m2, V %.3f +- %.3f m/s, d_curb %.4f +- %.4f m "
          "(95th pct surface at the curb %.4f), T_edge %.3f +- %.3f m, T_tri %.3f +- %.3f m, Eo_flux %.4f +- %.4f" %
          (meas["Q"], meas_sd["Q"], meas["A"], meas_sd["A"], meas["V"], meas_sd["V"], meas["d_curb"],
           meas_sd["d_curb"], meas["z95_curb"], meas["T_edge"], meas_sd["T_edge"], meas["T_tri"],
           meas_sd["T_tri"], meas["Eo_flux"], meas_sd["Eo_flux"]))
    print("Vo (P-50, L %g m) %.3f m/s; (P-30) %.3f m/s" % (L, nom["Vo"], hm30["Vo"]))
    print("HEC-22 E nominal: %.4f (Rf %.4f, Rs %.4f, Eo %.4f)" % (nom["E"], nom["Rf"], nom["Rs"], nom["Eo"]))
    for lab, r in hm.items():
        print("HEC-22 E measured approach, Eo from %-7s: %.4f (Rf %.4f, Rs %.4f, Eo %.4f)" %
              (lab, r["E"], r["Rf"], r["Rs"], r["Eo"]))
    print("HEC-22 E measured approach, P-30 curve, Eo_flux: %.4f (Rf %.4f)" % (hm30["E"], hm30["Rf"]))
    if su:
        print("simulated E (inlet_summary.csv, captured / prescribed inflow, t %.3g..%.3g s): %.4f +- %.4f" %
              (su["t_from_s"], su["t_to_s"], su["E"], su["E_err"]))
    print("simulated E (captured / prescribed inflow %.4f m3/s, from the cumulative gauge, t %.3g..%.3g s): %.4f +- %.4f "
          "(batches %s)" % (se["Q_prescribed"], se["t0"], se["t1"], se["E_presc"], se["E_presc_err"],
                            " ".join("%.3f" % b for b in se["E_presc_batches"])))
    print("simulated E (captured / (captured + carry-over), t %.3g..%.3g s): %.4f +- %.4f (batches %s); "
          "Q captured %.4f, carry-over %.4f m3/s" %
          (se["t0"], se["t1"], se["E"], se["err"], " ".join("%.3f" % b for b in se["batches"]),
           se["Q_captured"], se["Q_carryover"]))
    paths = [s for s in sorted(glob.glob(os.path.join(a.run, "snap_*.h5"))) if "unstable" not in s]
    nf, ns, nu, cov = entry_split(paths, pos, pos + L, yc - W, yc, -num("grate.inlet", "bar_depth"), t0,
                                  a.t1 if a.t1 is not None else 1e30)
    split = None
    if cov > 0:
        vp = dx ** 3
        qf, qs, qu = nf * vp / cov, ns * vp / cov, nu * vp / cov
        # HEC-22's definitions: Q and Eo of the approach (measured upstream). Normalised by
        # what reached the grate instead (captured + carry-over, smaller while the water over
        # and around the grate still deepens) Rf comes out above 1 (1.03-1.13 in the street)
        eo, q = meas["Eo_flux"], meas["Q"]
        rf, rs = qf / (eo * q), qs / ((1 - eo) * q)
        h = hm["Eo_flux"]
        split = dict(Q_front=qf, Q_side=qs, Q_unknown=qu, Rf=rf, Rs=rs, seconds=cov)
        print("captured by entry face (%d particles over %.3g s): frontal %.4f m3/s, side %.4f m3/s, unclassed %.4f m3/s; "
              "Rf_sim %.3f (HEC-22 %.3f), Rs_sim %.3f (HEC-22 %.3f)" % (nf + ns + nu, cov, qf, qs, qu, rf, h["Rf"], rs, h["Rs"]))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dict(run=a.run, sl=sl, window=[x0, x1], snaps=snaps, measured=meas, measured_sd=meas_sd,
                           nominal=nom, hec22_measured=hm, hec22_measured_p30=hm30, series=se, summary=su,
                           entry_split=split), f, indent=1)


if __name__ == "__main__":
    main()
