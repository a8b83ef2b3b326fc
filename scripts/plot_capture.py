#!/usr/bin/python3
"""Capture efficiency against time for one or more inlet runs, one chart.

Usage: /usr/bin/python3 scripts/plot_capture.py OUT.png RUNDIR [RUNDIR ...]

Reads RUNDIR/series.csv (written by every run with a [grate]) and plots, for each grate:
(the per-row column E_<grate> is not drawn: the inflow enters whole lattice layers at a
time, so single rows swing between 0 and several);
  - the running efficiency over a sliding window of `--window` seconds (default 0.2 s):
    captured volume over the window / (window x the running mean approach rate);
  - the cumulative captured fraction V_captured(t) / (V_inflow(t) + V_rain(t)).
The steady mean and its uncertainty are in RUNDIR/inlet_summary.csv (printed at the end of
the run). Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib).
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from inletsph_series import read_series  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--window", type=float, default=0.2, help="sliding window (s)")
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for run in a.runs:
        s = read_series(os.path.join(run, "series.csv"))
        t = s["time"]
        grates = [k[len("E_"):] for k in s if k.startswith("E_")]
        if not grates:
            raise SystemExit(f"{run}: no E_<grate> column (not an inlet run?)")
        dt = np.diff(t, prepend=t[0])
        vapp = np.cumsum((s["Q_inflow"] + s["Q_rain"]) * dt)
        label = os.path.basename(os.path.normpath(run))
        for g in grates:
            vcap = -s[f"V_{g}_captured"]
            # approach over a window: the running mean rate of the counted inflow and rain
            # (the lattice delivers the prescribed rate on average, one window is lumpy)
            win = np.full_like(t, np.nan)
            for i in range(len(t)):
                j = np.searchsorted(t, t[i] - a.window)
                rate = vapp[i] / t[i] if t[i] > 0 else 0.0
                if rate > 0 and t[i] - t[j] > 0:
                    win[i] = (vcap[i] - vcap[j]) / (rate * (t[i] - t[j]))
            ax.plot(t, win, lw=1.5, label=f"{label} {g}: window {a.window:g} s")
            with np.errstate(invalid="ignore", divide="ignore"):
                ax.plot(t, np.where(vapp > 0, vcap / vapp, np.nan), "--", lw=1, label=f"{label} {g}: cumulative")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("capture efficiency E = captured / (inflow + rain)")
    ax.set_ylim(-0.1, 1.5)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
