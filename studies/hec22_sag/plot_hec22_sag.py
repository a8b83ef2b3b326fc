#!/usr/bin/python3
"""Captured flow against ponded depth for a grate in a sag, against HEC-22.

Usage: /usr/bin/python3 studies/hec22_sag/plot_hec22_sag.py OUT.png RUNDIR [RUNDIR ...]

Each RUNDIR is a run of studies/hec22_sag/hec22_sag.ini (a pond draining through the grate, so one run
sweeps the head d from deep to shallow). From RUNDIR/series.csv:
  - d(t), the head: the pond's mean level, (initial volume - volume captured so far) / the
    street's plan area. Exact (the grate plane is the pond's only way out, and its gauge
    counts every crossing), and the static head the laws mean: the local depth beside the
    opening (pond_around_<grate>, the ponding map's ring) is lower by the drawdown toward
    the opening and swings with the pond's sloshing; it is printed too;
  - Q(t): the rate of the grate-plane gauge's captured volume V_<grate>_captured, as a
    centred difference over +-0.1 s (particles cross in whole volumes dx^3: over 0.2 s
    the count noise is a few per cent at these flows).
  - from every snapshot: the energy head beside the opening, E = d_ring + mean(|u|^2) / 2g
    over the particles in the map's ring (the weir and orifice laws are Bernoulli laws in
    the head of still water; in a pond of this size no water is still, and the depth near
    the opening is lower than the head by the velocity head, ~0.02-0.05 m here).
The release transient (t < 0.25 s: the pond starts at rest over the open grate) is left out.
HEC-22 (eq. 4-26 and 4-27; P, A and the blockage from the run's
inlet_geometry.csv):
  weir    Qw = Cw P d^1.5, Cw = 1.66, P = L + 2 W (against the curb),
  orifice Qo = Co A sqrt(2 g d), Co = 0.67, A = clear opening,
and the design rule for a sag takes the lesser of the two (drawn shaded with a
+-15 % band). A clogged run (blockage b) is compared with HEC-22's clogging assumption: the
same laws with P and A times (1 - b) (TxDOT: "a multiplier of about 0.5" on perimeter and
area for 50 %).
Prints, per run, a table of t, d, Q, Q/Qw, Q/Qo, Q/min(Qw, Qo), and the mean ratios in
the weir range (d < 0.8 d_t) and the orifice range (d > 1.0 d_t), d_t = 1.79 A / P.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hec22  # noqa: E402
from inletsph_series import rate, read_series, snapshots  # noqa: E402

G = hec22.G


def grate_geometry(run):
    """(name, L, W, A_clear, blockage) of the run's first grate, from RUNDIR/inlet_geometry.csv
    (written by every run with a grate: the bar count, gaps and areas as inlet.c built them)."""
    with open(os.path.join(run, "inlet_geometry.csv")) as f:
        g = next(csv.DictReader(f))
    A, B = float(g["open_area_m2"]), float(g["blocked_area_m2"])
    return (g["grate"], float(g["length_m"]), float(g["width_m"]), A, (B / A if A > 0 else 0.0),
            float(g["street_area_m2"]), float(g["dx_m"]))


def energy_heads(run, name, t, vol, half):
    """(t, E_ring, Q) at every snapshot: ring depth from /grids/pond_<name> (cells outside the
    opening) plus the mean kinetic head of the particles above the pavement in those cells."""
    import h5py

    with open(os.path.join(run, "inlet_geometry.csv")) as f:
        g = next(csv.DictReader(f))
    X0, X1, Y0, Y1 = (float(g[k]) for k in ("x0_m", "x1_m", "y0_m", "y1_m"))
    out = []
    for ts, path in snapshots(run):
        if ts < 0.25 or ts > t[-1] - half:
            continue
        with h5py.File(path, "r") as f:
            x, u = f["particles/pos"][:], f["particles/vel"][:]
            grid = f["grids/pond_%s" % name]
            d = grid[:]
            x0, y0, cx, cy = (float(grid.attrs[k]) for k in ("x0", "y0", "cx", "cy"))
        ny, nx = d.shape
        xc = x0 + (np.arange(nx) + 0.5) * cx
        yc = y0 + (np.arange(ny) + 0.5) * cy
        ring_cell = ~((xc[None, :] > X0) & (xc[None, :] < X1) & (yc[:, None] > Y0) & (yc[:, None] < Y1))
        i = np.floor((x[:, 0] - x0) / cx).astype(int)
        j = np.floor((x[:, 1] - y0) / cy).astype(int)
        ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny) & (x[:, 2] >= float(g["z_top_m"]))
        sel = np.zeros(len(x), bool)
        sel[ok] = ring_cell[j[ok], i[ok]]
        ke = (u[sel] ** 2).sum(axis=1).mean() / (2 * G) if sel.any() else 0.0
        out.append((ts, d[ring_cell].mean() + ke, rate(t, vol, ts, half)))
    return np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--half", type=float, default=0.1, help="half-window of the flow rate (s)")
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(7.5, 5))
    dmax = 0.0
    for run in a.runs:
        name, L, W, A, blk, area, dx = grate_geometry(run)
        P = hec22.sag_perimeter(L, W, curb=True)
        Pe, Ae = P * (1 - blk), A * (1 - blk)  # HEC-22's clogging assumption
        dt_ = hec22.sag_transition_depth(Ae, Pe)
        s = read_series(os.path.join(run, "series.csv"))
        t, vol, ring = s["time"], -s["V_%s_captured" % name], s["pond_around_%s" % name]
        v0 = s["n_fluid"][0] * dx**3  # the pond at t = 0 (all of the scene's water)
        level = (v0 - vol) / area
        rows = []
        for tt, d, dr in zip(t, level, ring):
            if tt < 0.25 or tt > t[-1] - a.half or d <= 0:
                continue
            q = rate(t, vol, tt, a.half)
            qw, qo = hec22.sag_weir(d, Pe), hec22.sag_orifice(d, Ae)
            rows.append((tt, d, q, q / qw, q / qo, q / min(qw, qo), dr))
        r = np.array(rows)
        print("%s: grate %s %.3g x %.3g m, P = %.3g m, clear A = %.4g m2, blockage %.2f -> P, A x %.2f; "
              "d_t = %.3f m" % (run, name, L, W, P, A, blk, 1 - blk, dt_))
        print("   t (s)   d (m)  Q (m3/s)  Q/Qw   Q/Qo   Q/min  (ring depth, m)")
        for row in r[::5]:
            print("  %6.2f  %6.3f  %7.4f  %5.2f  %5.2f  %5.2f  (%.3f)" % tuple(row))
        weir, orif = r[:, 1] < 0.8 * dt_, r[:, 1] > dt_
        for lab, m, col in (("weir (d < 0.8 d_t)", weir, 3), ("orifice (d > d_t)", orif, 4)):
            if m.any():
                print("  %s: %d rows, d %.3f-%.3f m, Q / HEC-22 = %.3f (min %.3f, max %.3f)"
                      % (lab, m.sum(), r[m, 1].min(), r[m, 1].max(), r[m, col].mean(), r[m, col].min(),
                         r[m, col].max()))
        e = energy_heads(run, name, t, vol, a.half)
        if len(e):
            print("  energy head beside the opening (snapshots): t, E, Q, Q / HEC-22 at E (regime)")
            for ts, E, q in e:
                qw, qo = hec22.sag_weir(E, Pe), hec22.sag_orifice(E, Ae)
                print("    %5.2f  %6.3f  %7.4f  %5.2f (%s)" % (ts, E, q, q / min(qw, qo), "orifice" if qo < qw else "weir"))
        lab = os.path.basename(run.rstrip("/")) + (" (blockage %.0f %%)" % (100 * blk) if blk else "")
        ax.plot(r[:, 1], r[:, 2], "o", ms=3, label=lab + ": against the mean level d")
        if len(e):
            ax.plot(e[:, 1], e[:, 2], "s", mfc="none", ms=6, label=lab + ": against the energy head E")
        dd_ = np.linspace(0.005, max(r[:, 1].max(), 0.05) * 1.05, 200)
        qw_, qo_ = hec22.sag_weir(dd_, Pe), hec22.sag_orifice(dd_, Ae)
        qmin = np.minimum(qw_, qo_)
        ax.fill_between(dd_, 0.85 * qmin, 1.15 * qmin, color="0.88", lw=0,
                        label="HEC-22's design flow min(weir, orifice) +-15 %" + (" x (1-b)" if blk else ""))
        ax.plot(dd_, qw_, "--", lw=1, label="weir Cw P d^1.5" + (" x (1-b)" if blk else ""))
        ax.plot(dd_, qo_, ":", lw=1.5, label="orifice Co A sqrt(2gd)" + (" x (1-b)" if blk else ""))
        dmax = max(dmax, r[:, 1].max())
    ax.set_xlim(0, dmax * 1.05)
    ax.set_xlabel("head: pond mean level d, or energy head E beside the opening (m)")
    ax.set_ylabel("captured flow Q (m3/s)")
    ax.legend(fontsize=8)
    ax.set_title("Grate in a sag: inletsph against HEC-22 (eq. 4-26, 4-27)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
