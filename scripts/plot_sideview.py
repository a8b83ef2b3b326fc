#!/usr/bin/python3
"""Side view of the particle velocity vectors through an inlet (the paper's Figure 5).

Usage: /usr/bin/python3 scripts/plot_sideview.py SNAP.h5 OUT.png [--x0 X0 --x1 X1]
                                                 [--ylim Y0 Y1 --zlim Z0 Z1]

Projects the fluid particles with X0 <= x <= X1 (default: all) onto the y-z plane (y across
the street toward the curb, z up, as in src/inlet.c) and draws their velocity (v_y, v_z) as
arrows, coloured by speed. A 2-D snapshot (root attribute dim = 2, a side view already, as
studies/case1_entrance/case1_gap_2d.ini) is drawn in its own x-y plane (--x0/--x1 do not apply).
Reads the snapshot layout of src/snapshot.c (/particles/pos, vel, type; type 0 = fluid). Needs h5py, numpy and matplotlib (Debian: python3-h5py,
python3-matplotlib).
"""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snap")
    ap.add_argument("out")
    ap.add_argument("--x0", type=float, default=-np.inf)
    ap.add_argument("--x1", type=float, default=np.inf)
    ap.add_argument("--ylim", type=float, nargs=2)
    ap.add_argument("--zlim", type=float, nargs=2)
    a = ap.parse_args()
    with h5py.File(a.snap, "r") as f:
        g = f["particles"]
        p, v, t = g["pos"][:], g["vel"][:], g["type"][:]
        dim, time = int(f.attrs["dim"]), float(f.attrs["time"])
    if dim == 2:  # the slice's x is the 3-D y, its y the 3-D z
        sel = t == 0
        p, v = p[sel][:, [2, 0, 1]], v[sel][:, [2, 0, 1]]
    else:
        sel = (t == 0) & (p[:, 0] >= a.x0) & (p[:, 0] <= a.x1)
        p, v = p[sel], v[sel]
    sp = np.hypot(v[:, 1], v[:, 2])
    fig, ax = plt.subplots(figsize=(7, 6))
    q = ax.quiver(p[:, 1], p[:, 2], v[:, 1], v[:, 2], sp, cmap="viridis", angles="xy", scale_units="xy",
                  scale=10, width=0.003)
    fig.colorbar(q, ax=ax, label="speed in the plane (m/s)")
    ax.set_xlabel("across, toward the curb (m)")
    ax.set_ylabel("up (m)")
    if a.ylim:
        ax.set_xlim(*a.ylim)
    if a.zlim:
        ax.set_ylim(*a.zlim)
    ax.set_aspect("equal")
    where = "2-D" if dim == 2 else f"x in [{a.x0:g}, {a.x1:g}] m"
    ax.set_title(f"t = {time:g} s, {sel.sum()} particles, {where}; arrow 0.1 m per m/s", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
