#!/usr/bin/python3
"""Where the water enters a grate's opening, and whether it flows back under the entrance
(the paper's section 4, Figure 5: in Case 1 "the region directly below the
entrance there are less number of particles and some are flowing backwards").

Usage: /usr/bin/python3 scripts/entrance_flow.py RUNDIR [RUNDIR ...] [--t0 T0] [--t1 T1]
       [--opening Y0 Y1] [--top Z] [--depth D] [--below B] [--along X0 X1]

Works on 2-D and 3-D runs. "Across" is the axis from the street toward the curb (3-D: y,
2-D: x), "up" the pavement normal (3-D: z, 2-D: y). The opening is Y0 < across < Y1 (the
frame's inner faces), its grate top at Z, its bars D deep; ALONG (3-D only) limits x. A run
with a grate (RUNDIR/inlet_geometry.csv) takes its opening from there (inside the frame,
bar_depth from params.ini); a box-built study scene (studies/case1_entrance/*.ini) gives them
as options. From every snapshot with T0 <= t <= T1:
  - front share: of the downward flux through the gap layer (Z - D < up < Z), the part in
    the opening's street-side half, sum(-w dx^dim) by half (as scripts/grate_gap_flow.py);
  - where: the flux-weighted mean distance from the opening's street-side edge (m);
  - zone: the entrance zone is Z - D - B < up < Z over the opening; its particle count in the
    front half against the back half;
  - backward: of the water in the zone's front half, the share moving back toward the
    street faster than 0.05 m/s (the paper's "flowing backwards"); up: of the whole zone,
    the share moving up faster than 0.05 m/s.
The 0.05 m/s threshold keeps the SPH noise of water at rest out (it is 5-10 % of the speeds
in the zone, 0.5-1 m/s after a fall of 1-5 cm).
"""
import argparse
import csv
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from inletsph_series import read_params, snapshots  # noqa: E402

THRESH = 0.05  # m/s


def geometry(run, a):
    _, num = read_params(run)
    dim = int(num("scene", "dim"))
    dx = num("particles", "dx")
    g = dict(dim=dim, dx=dx, along=a.along)
    path = os.path.join(run, "inlet_geometry.csv")
    if os.path.exists(path) and a.opening is None:
        with open(path) as f:
            r = next(csv.DictReader(f))
        sec = "grate." + r["grate"]
        fr = num(sec, "frame")
        g.update(y0=float(r["y0_m"]) + fr, y1=float(r["y1_m"]) - fr, top=float(r["z_top_m"]),
                 depth=num(sec, "bar_depth"))
        if g["along"] is None:
            g["along"] = (float(r["x0_m"]) + fr, float(r["x1_m"]) - fr)
    else:
        if a.opening is None or a.top is None or a.depth is None:
            sys.exit("%s: no inlet_geometry.csv; give --opening, --top and --depth" % run)
        g.update(y0=a.opening[0], y1=a.opening[1], top=a.top, depth=a.depth)
    return g


def measure(run, a):
    g = geometry(run, a)
    dim, dx = g["dim"], g["dx"]
    ax, up = (1, 2) if dim == 3 else (0, 1)
    ym = 0.5 * (g["y0"] + g["y1"])
    flux, fwhere, zf, zb, back, upn = np.zeros(2), 0.0, 0, 0, 0, 0
    used = []
    for t, p in snapshots(run):
        if t < a.t0 - 1e-9 or (a.t1 is not None and t > a.t1 + 1e-9):
            continue
        with h5py.File(p, "r") as f:
            fl = f["particles/type"][:] == 0
            x = f["particles/pos"][:][fl]
            v = f["particles/vel"][:][fl]
        ins = (x[:, ax] > g["y0"]) & (x[:, ax] < g["y1"])
        if dim == 3 and g["along"] is not None:
            ins &= (x[:, 0] > g["along"][0]) & (x[:, 0] < g["along"][1])
        h = x[:, up] - g["top"]
        gap = ins & (h < 0) & (h > -g["depth"])
        front = x[:, ax] < ym
        q = -v[:, up] * dx ** dim / g["depth"]
        flux += [q[gap & front].sum(), q[gap & ~front].sum()]
        fwhere += (q[gap] * (x[gap, ax] - g["y0"])).sum()
        zone = ins & (h < 0) & (h > -g["depth"] - a.below)
        zf += (zone & front).sum()
        zb += (zone & ~front).sum()
        back += (zone & front & (v[:, ax] < -THRESH)).sum()
        upn += (zone & (v[:, up] > THRESH)).sum()
        used.append(t)
    if not used:
        sys.exit("%s: no snapshot in [%g, %s]" % (run, a.t0, a.t1))
    n = len(used)
    return dict(run=run, dim=dim, dx=dx, t0=used[0], t1=used[-1], n=n, Q=flux.sum() / n,
                front=flux[0] / flux.sum(), where=fwhere / flux.sum(), zf=zf / n, zb=zb / n,
                back=back / max(zf, 1), up=upn / max(zf + zb, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--t0", type=float, default=1.0, help="s (default 1)")
    ap.add_argument("--t1", type=float)
    ap.add_argument("--opening", type=float, nargs=2, help="m: the opening across, street side first")
    ap.add_argument("--top", type=float, help="m: the grate top")
    ap.add_argument("--depth", type=float, help="m: the bar depth")
    ap.add_argument("--along", type=float, nargs=2, help="m: 3-D only, the opening along the curb")
    ap.add_argument("--below", type=float, default=0.03, help="m under the bars in the entrance zone (default 0.03)")
    a = ap.parse_args()
    print("| run | dim, dx | window (s, snapshots) | flux through the gaps | front-half share | mean entry from the "
          "front edge (cm) | zone particles front / back | backward in the front half | up in the zone |")
    print("|---|---|---|---|---|---|---|---|---|")
    for run in a.runs:
        r = measure(run, a)
        unit = "cm3/s" if r["dim"] == 3 else "cm2/s"
        print("| %s | %d-D, %g mm | %g-%g (%d) | %.1f %s | %.2f | %.1f | %.1f / %.1f | %.3f | %.3f |"
              % (os.path.basename(os.path.normpath(r["run"])), r["dim"], 1e3 * r["dx"], r["t0"], r["t1"], r["n"],
                 (1e4 if r["dim"] == 2 else 1e6) * r["Q"], unit, r["front"],
                 1e2 * r["where"], r["zf"], r["zb"], r["back"], r["up"]))


if __name__ == "__main__":
    main()
