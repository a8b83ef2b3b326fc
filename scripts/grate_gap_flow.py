#!/usr/bin/python3
"""How the water goes through a grate's gaps: weir-like (a nappe falling along one side of
each gap, the gap mostly air) or orifice-like (the gaps running full under the ponded
water). The paper's Case 2 (20 % blocked) is said to pond deeper and to pass its
flow "orifice-like" through the open gaps.

Usage: /usr/bin/python3 scripts/grate_gap_flow.py RUNDIR [RUNDIR ...] [--t0 T0] [--t1 T1]
       [--above 0.05]

From every snapshot with T0 <= t <= T1 (default: the grate's steady_from to the last) of
the first grate (RUNDIR/inlet_geometry.csv, bar_depth from RUNDIR/params.ini), on a grid
of dx x dx cells over the opening (aligned with its corner, so that at the paper's
geometry every cell is all gap, all bar or all frame):
  - fill: the water volume in the cell's gap layer (grate top - bar_depth < z < grate top)
    over the layer's volume (a particle stands for dx^3, as in scripts/hec22_approach.py);
  - q: the downward flux through the cell, sum(-w_i dx^3) / (bar_depth dx^2) (m/s);
  - d: the water standing over the cell, particle volume with grate top < z < grate top +
    ABOVE, per cell area (m; ABOVE keeps the falling rain out);
  - up: of the water in the entrance zone (the gap layer and the BELOW m under it, over the
    whole opening), the share moving up faster than 0.05 m/s (the paper's "reversed flow
    just below the entrance", Figure 5).
Time means per cell. "Flowing" cells are those carrying the top 90 % of the flow. Printed
per run: Q through the cells (against the captured gauge over the same window), the
flowing cells' area against the open area, their flow-weighted fill and depth, and
Cd = Q_flowing / (A_flowing sqrt(2 g d)), the orifice coefficient the flowing cells work at
(HEC-22's orifice law takes Co = 0.67 with d the depth over the grate; a full gap under a
head d gives Cd of that order, a nappe a much smaller fill). Assumption: the grate top is
the plane z = z_top (no taper correction; case 3's grate top is z_top = -taper_drop).
"""
import argparse
import csv
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from inletsph_series import read_params, read_series, snapshots  # noqa: E402

G = 9.81


def geometry(run):
    with open(os.path.join(run, "inlet_geometry.csv")) as f:
        g = next(csv.DictReader(f))
    _, num = read_params(run)
    sec = "grate." + g["grate"]
    return g, num(sec, "bar_depth"), num(sec, "steady_from")


def measure(run, t0, t1, above, below):
    g, depth, steady = geometry(run)
    dx = float(g["dx_m"])
    x0, x1, y0, y1, zt = (float(g[k]) for k in ("x0_m", "x1_m", "y0_m", "y1_m", "z_top_m"))
    nx, ny = int(round((x1 - x0) / dx)), int(round((y1 - y0) / dx))
    t0 = steady if t0 is None else t0
    fill = np.zeros((nx, ny))
    q = np.zeros((nx, ny))
    d = np.zeros((nx, ny))
    up, zone = 0, 0
    used = []
    for t, p in snapshots(run):
        if t < t0 - 1e-9 or (t1 is not None and t > t1 + 1e-9):
            continue
        with h5py.File(p, "r") as f:
            fl = f["particles/type"][:] == 0
            x = f["particles/pos"][:][fl]
            w = f["particles/vel"][:][fl, 2]
        i = np.floor((x[:, 0] - x0) / dx).astype(int)
        j = np.floor((x[:, 1] - y0) / dx).astype(int)
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        z = x[:, 2] - zt
        gap = inside & (z < 0) & (z > -depth)
        top = inside & (z >= 0) & (z < above)
        np.add.at(fill, (i[gap], j[gap]), dx ** 3 / (dx * dx * depth))
        np.add.at(q, (i[gap], j[gap]), -w[gap] * dx ** 3 / (depth * dx * dx))
        np.add.at(d, (i[top], j[top]), dx ** 3 / (dx * dx))
        ent = inside & (z < 0) & (z > -depth - below)
        zone += ent.sum()
        up += (ent & (w > 0.05)).sum()
        used.append(t)
    if not used:
        sys.exit("%s: no snapshot in [%g, %s]" % (run, t0, t1))
    n = len(used)
    fill, q, d = fill / n, q / n, d / n
    a = dx * dx
    flow = np.clip(q, 0, None) * a
    order = np.argsort(flow.ravel())[::-1]
    cum = np.cumsum(flow.ravel()[order])
    k = int(np.searchsorted(cum, 0.9 * cum[-1])) + 1
    sel = np.zeros(flow.size, bool)
    sel[order[:k]] = True
    sel = sel.reshape(flow.shape)
    qf, af = flow[sel].sum(), sel.sum() * a
    wt = flow[sel] / qf
    fill_f, d_f = float((fill[sel] * wt).sum()), float((d[sel] * wt).sum())
    s = read_series(os.path.join(run, "series.csv"))
    ta, tb = used[0], used[-1]
    vc = s["V_%s_captured" % g["grate"]]
    gauge = -(np.interp(tb, s["time"], vc) - np.interp(ta, s["time"], vc)) / (tb - ta) if tb > ta else float("nan")
    return dict(run=run, t0=ta, t1=tb, n=n, Q=flow.sum(), gauge=gauge, Qf=qf, Af=af,
                open=float(g["open_area_m2"]) - float(g["blocked_area_m2"]), fill=fill_f, d=d_f,
                Cd=qf / (af * np.sqrt(2 * G * d_f)) if d_f > 0 else float("nan"),
                front=flow[:, : ny // 2].sum() / flow.sum(), up=up / max(zone, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--t0", type=float)
    ap.add_argument("--t1", type=float)
    ap.add_argument("--above", type=float, default=0.05, help="m above the grate top counted as standing water")
    ap.add_argument("--below", type=float, default=0.03, help="m under the bars counted as the entrance zone")
    a = ap.parse_args()
    print("| run | window (s, snapshots) | Q through the cells / captured gauge (cm3/s) | flowing area / open area (cm2) "
          "| fill of the flowing gaps | depth over them (mm) | Cd = Q / (A sqrt(2 g d)) | front-half share | moving up in the entrance zone |")
    print("|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        r = measure(run, a.t0, a.t1, a.above, a.below)
        print("| %s | %g-%g (%d) | %.0f / %.0f | %.0f / %.0f | %.2f | %.1f | %.2f | %.2f | %.3f |"
              % (os.path.basename(os.path.normpath(r["run"])), r["t0"], r["t1"], r["n"], 1e6 * r["Q"],
                 1e6 * r["gauge"], 1e4 * r["Af"], 1e4 * r["open"], r["fill"], 1e3 * r["d"], r["Cd"], r["front"], r["up"]))


if __name__ == "__main__":
    main()
