#!/usr/bin/python3
"""Ponding-depth maps of a grate: the /grids/pond_<grate> map of the snapshots.

Usage: /usr/bin/python3 scripts/plot_ponding_map.py OUT.png RUNDIR [--times 0.75,1.5]
       [--grate NAME]

One panel per requested time (the snapshot nearest to it), in the street's plan (x along
the curb, y toward the curb; the curb face is the top edge of the opening's outline). The
depth of a cell is the water volume in its column above the grate top divided by the cell
area (src/inlet.c, inlet_pond_map); the opening is outlined. Colour scale shared by the
panels (mm).
"""
import argparse
import csv
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from inletsph_series import snapshots  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("run")
    ap.add_argument("--times", default="0.75,1.5")
    ap.add_argument("--grate", default=None)
    a = ap.parse_args()
    with open(os.path.join(a.run, "inlet_geometry.csv")) as f:
        rows = list(csv.DictReader(f))
    g = rows[0] if a.grate is None else [r for r in rows if r["grate"] == a.grate][0]
    snaps = snapshots(a.run)
    if not snaps:
        raise SystemExit("%s: no snapshots" % a.run)
    times = [float(x) for x in a.times.split(",")]
    maps = []
    for t in times:
        ts, path = min(snaps, key=lambda s: abs(s[0] - t))
        with h5py.File(path, "r") as f:
            d = f["grids/pond_%s" % g["grate"]]
            maps.append((ts, 1e3 * d[:], [float(d.attrs[k]) for k in ("x0", "y0", "cx", "cy")]))
    vmax = max(m[1].max() for m in maps) or 1.0
    fig, axs = plt.subplots(1, len(maps), figsize=(4.0 * len(maps) + 1, 3.2), squeeze=False, constrained_layout=True)
    for k, (ax, (ts, d, (x0, y0, cx, cy))) in enumerate(zip(axs[0], maps)):
        ny, nx = d.shape
        im = ax.imshow(d, origin="lower", extent=(x0, x0 + nx * cx, y0, y0 + ny * cy), vmin=0, vmax=vmax,
                       cmap="Blues", aspect="equal")
        X0, X1, Y0, Y1 = (float(g[k]) for k in ("x0_m", "x1_m", "y0_m", "y1_m"))
        ax.plot([X0, X1, X1, X0, X0], [Y0, Y0, Y1, Y1, Y0], "r-", lw=1)
        ax.set_title("t = %.2f s: map mean %.1f, max %.0f mm" % (ts, d.mean(), d.max()), fontsize=9)
        ax.set_xlabel("x along the curb (m)")
        if k == 0:
            ax.set_ylabel("y toward the curb (m)")
    fig.colorbar(im, ax=axs[0].tolist(), label="ponding depth (mm)", shrink=0.85)
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
