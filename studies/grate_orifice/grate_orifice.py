#!/usr/bin/python3
"""Discharge of a draining pond through a bar grate against the head (HEC-22 sag).

Usage: /usr/bin/python3 studies/grate_orifice/grate_orifice.py OUT.png RUNDIR [RUNDIR ...]

For each run of studies/grate_orifice/grate_orifice_2d.ini (2-D) or studies/hec22_sag/hec22_sag.ini (3-D):
  - the head d(t): the mean depth of the pond away from the opening, from the snapshots
    (2-D: particles above the floor with |x - 2| > 0.8 m; 3-D: the grate's ponding map,
    cells outside the opening, i.e. series.csv's pond_around_<grate>);
  - the captured flow q(t): the rate of the grate-plane gauge's volume over +-0.1 s;
  - the effective orifice coefficient Co_eff = q / (a sqrt(2 g d)), a = clear opening.
Prints a table (t, d, q, Co_eff) per run and plots Co_eff against d.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from inletsph_series import rate, read_series, snapshots  # noqa: E402

G = 9.81
A_2D = 0.45 - 5 * 0.025  # clear opening per metre of grate (m), grate_orifice_2d.ini


def head_2d(path):
    import h5py

    with h5py.File(path, "r") as f:
        x = f["particles/pos"][:, :2]
        dx = float(f.attrs["dx"])
    far = (x[:, 1] > 0) & (np.abs(x[:, 0] - 2.0) > 0.8)
    return far.sum() * dx * dx / (4.0 - 1.6)


def analyse(run, half=0.1):
    s = read_series(os.path.join(run, "series.csv"))
    t = s["time"]
    if "V_grate" in s:  # 2-D study: the gauge counts downward flow as negative
        vol = -s["V_grate"]
        rows = [(tt, head_2d(p)) for tt, p in snapshots(run)]
        a = A_2D
    else:  # 3-D sag: captured volume and the ring around the opening
        g = [k[len("V_"):-len("_captured")] for k in s if k.startswith("V_") and k.endswith("_captured")][0]
        vol = -s["V_%s_captured" % g]
        rows = list(zip(t, s["pond_around_%s" % g]))[::5]
        a = None
    out = []
    for tt, d in rows:
        if tt < 0.2 or tt > t[-1] - half or d <= 0:  # skip the release transient
            continue
        q = rate(t, vol, tt, half)
        out.append((tt, d, q))
    return np.array(out), a


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--area", type=float, default=0.0, help="clear opening (m2) of a 3-D run")
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for run in a.runs:
        r, area = analyse(run)
        area = area or a.area
        co = r[:, 2] / (area * np.sqrt(2 * G * r[:, 1]))
        print("%s: clear opening %.4g" % (run, area))
        print("   t (s)   d (m)   q      Co_eff")
        for (tt, d, q), c in zip(r, co):
            print("  %6.2f  %6.3f  %7.4f  %5.3f" % (tt, d, q, c))
        ax.plot(r[:, 1], co, "o-", ms=3, label=os.path.basename(run.rstrip("/")))
    ax.axhline(0.67, color="k", ls="--", label="HEC-22 Co = 0.67")
    ax.set_xlabel("head d (m)")
    ax.set_ylabel("q / (a sqrt(2 g d))")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
