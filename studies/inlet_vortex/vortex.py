#!/usr/bin/python3
"""Circulation about a sag grate's vertical axis and its orifice coefficient, against depth.

Usage: /usr/bin/python3 studies/inlet_vortex/vortex.py OUT.png RUNDIR [RUNDIR ...] [--csv OUT.csv]
       [--t1 T] [--margin M]

Each RUNDIR is a run of studies/hec22_sag/hec22_sag.ini (a pond draining through the open
600 x 450 mm grate: one run sweeps the depth from 0.45 m down) or of
studies/hec22_sag/sag_steady.ini (a level held by an inflow from upstream), with snapshots.

Per snapshot (the release, t < 0.25 s, left out, and with --t1 those after T):
  - d, the head: the pond's mean level (initial volume - captured volume) / street area for a
    draining run (plot_hec22_sag.py's static head), the ponding map's ring depth
    pond_around_<grate> for a fed run (its mean level is not a head: water keeps arriving);
  - Q, the captured flow: the rate of V_<grate>_captured over +-0.1 s;
  - Co = Q / (A sqrt(2 g d)), HEC-22's orifice coefficient (0.67; eq. 4-27);
  - the circulation G about the opening's vertical axis: the line integral of the
    horizontal velocity along a rectangle around the opening at MARGIN (counter-clockwise
    seen from above: along y = y0 - m in +x, x = x1 + m in +y, the curb face y = y1 in -x,
    x = x0 - m in -y), each side's tangential velocity the mean over the particles above
    the pavement within one dx of that side (a mean over the water column's particles,
    i.e. the depth-averaged velocity where the depth is even along the side);
  - the inflow through the same rectangle Qc = sum over the sides of L * (mean inward
    normal velocity) * (mean depth of the side's particles), and the swirl number
    N = G / (sum of L * mean inward normal velocity): the tangent of the mean angle between
    the flow and the inward normal. Water spirals in (a vortex about the opening) where |N|
    approaches 1 (45 degrees) and keeps its sign; N near 0 is a radial, potential inflow.
    N is the classic circulation number G d / Q of intake studies written with the contour's
    own flux, so that it is 0 for any radial inflow whatever d and Q are.
Writes the figure (Co and N against d) and, with --csv, the table.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import hec22  # noqa: E402
from inletsph_series import rate, read_series, snapshots  # noqa: E402

MARGIN = 0.15  # m, 5 dx at 3 cm: outside the opening's drawdown edge, inside the pond's walls
HALF = 0.1  # s, the half-window of the flow rate


def geometry(run):
    with open(os.path.join(run, "inlet_geometry.csv")) as f:
        g = next(csv.DictReader(f))
    return {k: (g[k] if k == "grate" else float(g[k])) for k in g}


def contour_sides(g, m):
    """(p0, p1, tangent axis, tangent sign, inward normal axis, inward sign) of the four sides."""
    x0, x1, y0, y1 = g["x0_m"] - m, g["x1_m"] + m, g["y0_m"] - m, g["y1_m"]
    return [((x0, y0), (x1, y0), 0, +1, 1, +1),   # street side, +x; inward is +y
            ((x1, y0), (x1, y1), 1, +1, 0, -1),   # downstream side, +y; inward is -x
            ((x1, y1), (x0, y1), 0, -1, 1, -1),   # along the curb face, -x (no inflow)
            ((x0, y1), (x0, y0), 1, -1, 0, +1)]   # upstream side, -y; inward is +x


def circulation(x, u, g, dx):
    """(G, sum L * inward normal velocity) on the contour for one snapshot's fluid."""
    above = x[:, 2] >= g["z_top_m"]
    G = flux = 0.0
    for p0, p1, ta, ts, na, ns in contour_sides(g, MARGIN):
        lo, hi = min(p0[ta], p1[ta]), max(p0[ta], p1[ta])
        line = p0[na]
        # the curb side's band lies inside the fluid: within one dx of the curb face
        band = (x[:, na] > line - dx) & (x[:, na] <= line) if na == 1 and line == g["y1_m"] else \
            np.abs(x[:, na] - line) < dx
        sel = above & band & (x[:, ta] >= lo) & (x[:, ta] <= hi)
        if not sel.any():
            continue
        L = hi - lo
        G += L * ts * u[sel, ta].mean()
        flux += L * ns * u[sel, na].mean()
    return G, flux


def analyse(run, t1):
    import h5py

    g = geometry(run)
    name, dx = g["grate"], g["dx_m"]
    s = read_series(os.path.join(run, "series.csv"))
    t, vol = s["time"], -s["V_%s_captured" % name]
    fed = s["Q_inflow"].max() > 0.0
    v0 = s["n_fluid"][0] * dx**3
    rows = []
    for ts, path in snapshots(run):
        if ts < 0.25 or ts > min(t[-1] - HALF, t1):
            continue
        with h5py.File(path, "r") as f:
            typ = f["particles/type"][:]
            x, u = f["particles/pos"][:][typ == 0], f["particles/vel"][:][typ == 0]
        d = np.interp(ts, t, s["pond_around_%s" % name]) if fed else (v0 - np.interp(ts, t, vol)) / g["street_area_m2"]
        q = rate(t, vol, ts, HALF)
        G, fl = circulation(x, u, g, dx)
        co = q / (g["open_area_m2"] * np.sqrt(2 * hec22.G * d)) if d > 0 else float("nan")
        rows.append((ts, d, q, co, G, G / fl if fl > 0 else float("nan")))
    return g, np.array(rows)


def main():
    global MARGIN
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--margin", type=float, default=MARGIN, help="contour distance outside the opening (m)")
    ap.add_argument("--t1", type=float, default=float("inf"), help="last snapshot time analysed (s)")
    a = ap.parse_args()
    MARGIN = a.margin
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 7), sharex=True, constrained_layout=True)
    table = []
    for run in a.runs:
        g, r = analyse(run, a.t1)
        lab = os.path.basename(run.rstrip("/"))
        print("%s: grate %s, clear A = %.4g m2, contour margin %.2f m" % (run, g["grate"], g["open_area_m2"], MARGIN))
        print("   t (s)   d (m)  Q (m3/s)    Co    G (m2/s)     N")
        for row in r:
            print("  %6.2f  %6.3f  %7.4f  %5.3f  %+8.4f  %+6.3f" % tuple(row))
            table.append((lab,) + tuple(row))
        print("  |N|: median %.3f, max %.3f; Co median %.3f over d %.3f-%.3f m"
              % (np.median(np.abs(r[:, 5])), np.abs(r[:, 5]).max(), np.median(r[:, 3]), r[:, 1].min(), r[:, 1].max()))
        ax1.plot(r[:, 1], r[:, 3], "o", ms=4, label=lab)
        ax2.plot(r[:, 1], r[:, 5], "o", ms=4, label=lab)
    ax1.axhline(0.67, color="k", lw=0.8, ls="--", label="HEC-22 orifice Co = 0.67")
    dt_ = hec22.sag_transition_depth(g["open_area_m2"], hec22.sag_perimeter(g["length_m"], g["width_m"], curb=True))
    for ax in (ax1, ax2):
        ax.axvline(dt_, color="0.5", lw=0.8, ls="-.")
    ax1.text(dt_, 0.03, " orifice regime\n (d > d_t = %.2f m)" % dt_, fontsize=8, transform=ax1.get_xaxis_transform())
    ax1.set_ylabel("orifice coefficient Q / (A sqrt(2 g d))")
    ax1.legend(fontsize=8)
    for y in (-1, 1):
        ax2.axhline(y, color="r", lw=0.8, ls=":")
    ax2.axhline(0, color="k", lw=0.5)
    ax2.set_ylabel("swirl number N = G / inflow (tan of the inflow angle)")
    ax2.set_xlabel("head d (m)")
    ax2.set_ylim(-1.5, 1.5)
    fig.savefig(a.out, dpi=110)
    if a.csv:
        with open(a.csv, "w") as f:
            f.write("run,t_s,d_m,Q_m3s,Co,G_m2s,N\n")
            for row in table:
                f.write("%s,%.3f,%.4f,%.5f,%.4f,%.5f,%.4f\n" % row)


if __name__ == "__main__":
    main()
