#!/usr/bin/python3
"""The particles' spacing and pressure noise in every snapshot of a run: the pairing check.

    scripts/pairing.py RUN_DIR [--depth-of H]

For each snapshot (in time order) of the fluid: the distance from each particle to its
nearest neighbour in units of dx (least, 5th percentile, median, share below dx/2), and with
--depth-of H (the free surface's height at rest, m, the vertical axis the last one) the
standard deviation of p - rho0 g (H - z) over the fluid, the pressure's scatter about the
hydrostatic line. A lattice at rest keeps its nearest distances near dx; particles that
clump in pairs (the pairing instability of the cubic spline kernel at large h/dx; Dehnen &
Aly 2012, MNRAS 425, 1068) show nearest distances falling toward 0. Brute force in blocks:
meant for test scenes of up to some 10^4 particles.
"""
import argparse
import glob
import os

import h5py
import numpy as np


def nearest(x, block=512):
    """Distance from each point of x (n x d) to its nearest other point."""
    out = np.empty(len(x))
    for i in range(0, len(x), block):
        d2 = ((x[i:i + block, None, :] - x[None, :, :]) ** 2).sum(axis=2)
        d2[np.arange(d2.shape[0]), np.arange(i, i + d2.shape[0])] = np.inf
        out[i:i + block] = np.sqrt(d2.min(axis=1))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--depth-of", type=float, default=None, metavar="H")
    ap.add_argument("--rho0", type=float, default=1000.0)
    ap.add_argument("--g", type=float, default=9.81)
    a = ap.parse_args()
    snaps = sorted(glob.glob(os.path.join(a.run, "snap_[0-9]*.h5")))
    if not snaps:
        raise SystemExit(f"{a.run}: no snapshots")
    print("t_s nn_min_dx nn_p5_dx nn_median_dx share_below_half_dx p_scatter_Pa")
    for f in snaps:
        with h5py.File(f, "r") as h:
            fluid = h["particles/type"][...] == 0
            dim, dx = int(h.attrs["dim"]), float(h.attrs["dx"])
            x = h["particles/pos"][...][fluid][:, :dim]
            p = h["particles/pres"][...][fluid]
            t = float(h.attrs["time"])
        nn = nearest(x) / dx
        scatter = np.nan
        if a.depth_of is not None:
            scatter = float(np.std(p - a.rho0 * a.g * (a.depth_of - x[:, dim - 1])))
        print(f"{t:.3f} {nn.min():.3f} {np.percentile(nn, 5):.3f} {np.median(nn):.3f} "
              f"{(nn < 0.5).mean():.3f} {scatter:.1f}")


if __name__ == "__main__":
    main()
