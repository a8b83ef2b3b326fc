#!/usr/bin/python3
"""Side view of the particles' velocity vectors from an inletsph snapshot (the paper's Figure 5).

Usage: fig5_vectors.py SNAP.h5 [-o OUT.png] [--window x0,x1,z0,z1] [--slab y0,y1]
                       [--max-arrows N] [--vmax V]
Each water particle is drawn as an arrow of its velocity projected on the side plane: in 3-D
the x-z plane (looking along y, z up; --slab keeps only particles with y0 <= y <= y1), in 2-D
the x-y plane. Arrows are coloured by the projected speed (m/s) on a fixed scale (--vmax,
default the largest speed), so figures of several times compare. --window crops to a region
(m); --max-arrows thins a dense cloud by taking every k-th particle in id order (deterministic).
Writes OUT.png (default: SNAP with _fig5.png). Needs h5py and matplotlib (Debian:
python3-h5py, python3-matplotlib, hence /usr/bin/python3). Exit status 0, 1 on bad input.
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def floats(text, n, name):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != n:
        sys.exit(f"fig5_vectors: --{name}: expected {n} comma-separated numbers (got {text!r})")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snapshot")
    ap.add_argument("-o", "--out")
    ap.add_argument("--window")
    ap.add_argument("--slab")
    ap.add_argument("--max-arrows", type=int, default=4000)
    ap.add_argument("--vmax", type=float)
    a = ap.parse_args()
    try:
        f = h5py.File(a.snapshot, "r")
    except OSError as e:
        sys.exit(f"fig5_vectors: {a.snapshot}: cannot open: {e}")
    with f:
        dim = int(f.attrs["dim"])
        t = float(f.attrs["time"])
        pos = f["particles/pos"][...]
        vel = f["particles/vel"][...]
        ids = f["particles/id"][...]
    order = np.argsort(ids, kind="stable")
    pos, vel = pos[order], vel[order]
    h, v = (0, 2) if dim == 3 else (0, 1)  # horizontal and vertical axes of the side view
    keep = np.ones(len(pos), bool)
    if a.slab and dim == 3:
        y0, y1 = floats(a.slab, 2, "slab")
        keep &= (pos[:, 1] >= y0) & (pos[:, 1] <= y1)
    if a.window:
        x0, x1, z0, z1 = floats(a.window, 4, "window")
        keep &= (pos[:, h] >= x0) & (pos[:, h] <= x1) & (pos[:, v] >= z0) & (pos[:, v] <= z1)
    pos, vel = pos[keep], vel[keep]
    if len(pos) == 0:
        sys.exit("fig5_vectors: no particles in the window/slab")
    step = max(1, int(np.ceil(len(pos) / a.max_arrows)))
    pos, vel = pos[::step], vel[::step]
    u, w = vel[:, h], vel[:, v]
    speed = np.hypot(u, w)
    vmax = a.vmax if a.vmax else max(float(speed.max()), 1e-12)
    span = np.ptp(pos[:, h]) or 1.0
    fig, ax = plt.subplots(figsize=(8, 8 * max(0.25, min(1.0, (np.ptp(pos[:, v]) or 1) / span)) + 0.8), dpi=110)
    q = ax.quiver(pos[:, h], pos[:, v], u, w, speed, cmap="viridis", clim=(0, vmax), angles="xy",
                  scale_units="xy", scale=vmax / (0.04 * span), width=0.0025)
    ax.set_aspect("equal")
    names = "xyz"
    ax.set_xlabel(f"{names[h]} (m)")
    ax.set_ylabel(f"{names[v]} (m)")
    ax.set_title(f"{a.snapshot.split('/')[-1]}: velocity, side view, t = {t:.3f} s"
                 + (f" (every {step}th particle)" if step > 1 else ""), fontsize=9, pad=16)
    fig.colorbar(q, ax=ax, label="speed in the plane (m/s)", shrink=0.8)
    ax.quiverkey(q, 0.85, 1.02, vmax, f"{vmax:.2g} m/s", labelpos="E", coordinates="axes")
    out = a.out or a.snapshot.rsplit(".", 1)[0] + "_fig5.png"
    fig.savefig(out, bbox_inches="tight")
    print(f"fig5_vectors: {out} ({len(pos)} arrows, t = {t:.4f} s)")


if __name__ == "__main__":
    main()
