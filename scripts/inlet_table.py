#!/usr/bin/python3
"""One table row per inlet run: what the paper's cases are compared by.

Usage: /usr/bin/python3 scripts/inlet_table.py RUNDIR [RUNDIR ...] [--times 0.75,1.5,3]
       [--window 2,3]

From RUNDIR/series.csv (first grate): the volume down through the grate plane by each
time (cm3), the share of it through the front half of the opening (away from the curb,
G_front / (G_front + G_back)), the mass that reached the shaft's sink (g), the ponding
depth over the opening (mean of pond_mean over the window, and the largest pond_max in
it, mm), and the capture efficiency over the window from RUNDIR/inlet_summary.csv.
"""
import argparse
import csv
import os

import numpy as np

from inletsph_series import read_series


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--times", default="0.75,1.5,3")
    ap.add_argument("--window", default="2,3")
    a = ap.parse_args()
    times = [float(x) for x in a.times.split(",")]
    w0, w1 = (float(x) for x in a.window.split(","))
    print("| run | down through the grate by %s s (cm3) | front-half share by %g s | sunk by %g s (g) "
          "| ponding mean / max over %g-%g s (mm) | E (inlet_summary) |"
          % (" / ".join("%g" % t for t in times), times[-1], times[-1], w0, w1))
    print("|---|---|---|---|---|---|")
    for run in a.runs:
        s = read_series(os.path.join(run, "series.csv"))
        t = s["time"]
        g = [k[len("V_"):-len("_captured")] for k in s if k.startswith("V_") and k.endswith("_captured")][0]
        down = lambda k, tt: -np.interp(tt, t, s["V_%s_%s" % (g, k)])  # noqa: E731
        vols = ["%.0f" % (1e6 * down("captured", tt)) if tt <= t[-1] + 1e-9 else "-" for tt in times]
        tl = min(times[-1], t[-1])
        fr, bk = down("front", tl), down("back", tl)
        sink = [k for k in s if k.startswith("mass_sink_") and k.endswith("_shaft")]
        sunk = 1e3 * np.interp(tl, t, s[sink[0]]) if sink else float("nan")
        m = (t >= w0) & (t <= w1)
        pm = 1e3 * s["pond_mean_%s" % g][m].mean() if m.any() else float("nan")
        px = 1e3 * s["pond_max_%s" % g][m].max() if m.any() else float("nan")
        E = "-"
        p = os.path.join(run, "inlet_summary.csv")
        if os.path.exists(p):
            with open(p) as f:
                r = next(csv.DictReader(line for line in f if not line.startswith("#")))
            E = "%.2f +- %.2f over %.3g-%.3g s" % (float(r["E"]), float(r["E_err"]), float(r["t_from_s"]),
                                                  float(r["t_to_s"]))
        print("| %s | %s | %.2f | %.0f | %.1f / %.0f | %s |" % (os.path.basename(run.rstrip("/")), " / ".join(vols),
              fr / (fr + bk) if fr + bk > 0 else float("nan"), sunk, pm, px, E))


if __name__ == "__main__":
    main()
