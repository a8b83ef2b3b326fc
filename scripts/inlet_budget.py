#!/usr/bin/python3
"""Water budget of an inlet run per time interval: is it steady, where does the water go
(the paper: "the flow then approaches steady state with all the inflow draining").

Usage: /usr/bin/python3 scripts/inlet_budget.py RUNDIR [RUNDIR ...] [--step 1] [--t1 T]

From RUNDIR/series.csv (first grate), per interval [a, a + STEP]:
  - E: volume down through the grate plane / (inflow + rain at their prescribed rates,
    Q_approach_m3s of RUNDIR/inlet_summary.csv, as the run's own E): E = 1 is "all of it
    drains" (the rates delivered per interval step by whole rows of the inflow's lattice,
    +-7 % per second in the paper's cases, so they are not the denominator);
  - front: share of it through the front half of the opening (away from the curb);
  - sink, left: mass reaching the shaft's sink and leaving over open faces (g);
  - store: change of the water on the model (g; 0 at a steady state).
The volume through the grate is converted at rho0 = 1000 kg/m^3.
"""
import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from inletsph_series import read_series  # noqa: E402


def budget(run, step, t1):
    s = read_series(os.path.join(run, "series.csv"))
    t = s["time"]
    g = [k[len("V_"):-len("_captured")] for k in s if k.startswith("V_") and k.endswith("_captured")][0]
    sink = [k for k in s if k.startswith("mass_sink_")]
    cols = dict(down=-s["V_%s_captured" % g], front=-s["V_%s_front" % g], back=-s["V_%s_back" % g],
                sink=sum(s[k] for k in sink) if sink else 0 * t, left=s["mass_left"], store=s["mass"])
    with open(os.path.join(run, "inlet_summary.csv")) as f:
        q = float(next(csv.DictReader(line for line in f if not line.startswith("#")))["Q_approach_m3s"])
    end = t[-1] if t1 is None else min(t1, t[-1])
    rows = []
    a = 0.0
    while a + step <= end + 1e-9:
        d = {k: float(np.diff(np.interp([a, a + step], t, v))[0]) for k, v in cols.items()}
        fb = d["front"] + d["back"]
        rows.append((a, a + step, d["down"] / (q * step),
                     d["front"] / fb if fb > 0 else float("nan"), 1e3 * d["sink"], 1e3 * d["left"],
                     1e3 * d["store"]))
        a += step
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--step", type=float, default=1.0, help="interval length (s)")
    ap.add_argument("--t1", type=float, help="last time (s); default the run's end")
    a = ap.parse_args()
    for run in a.runs:
        print("%s:" % run)
        print("| interval (s) | E | front-half share | to the sink (g) | over open faces (g) | storage change (g) |")
        print("|---|---|---|---|---|---|")
        for r in budget(run, a.step, a.t1):
            print("| %g-%g | %.2f | %.2f | %.0f | %.0f | %+.0f |" % r)


if __name__ == "__main__":
    main()
