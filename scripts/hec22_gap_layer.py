#!/usr/bin/python3
"""Where the water over the grate of runs/hec22_on_grade.ini is held up (issue 4 diagnosis).

Usage: /usr/bin/python3 scripts/hec22_gap_layer.py SNAP.h5 [SNAP.h5 ...]

For the fluid over the opening (x 2.65-3.15 m, top of the bars z = 0 to 2 dx above it) it
splits the particles into those above a bar and those above a gap (gaps and bars as
src/inlet.c places them: 9 bars of 2 cm, 10 gaps of 4.2 cm from y = 0.9 m), and into those in
the wall-law layer (0 < wall distance < hb = dx, where eq. 10 sets the wall-normal velocity)
and the rest, and prints their counts and mean v_z. Particles above a gap at z > 0 that are
within dx of a wall are within dx of a bar's top edge: eq. 10 then applies with the edge's
normal, and water in the gap cannot fall freely there.
"""
import sys

import h5py
import numpy as np

DX, Y0, GAP, BAR, NB = 0.02, 0.9, 0.042, 0.02, 9
for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        g = f["particles"]
        p, v, wd, ty = g["pos"][:], g["vel"][:], g["wdist"][:], g["type"][:]
        t = float(f.attrs["time"])
    s = (ty == 0) & (p[:, 0] > 2.65) & (p[:, 0] < 3.15) & (p[:, 1] > Y0) & (p[:, 1] < 1.5) & (p[:, 2] > 0) & (p[:, 2] < 2 * DX)
    yl = (p[s, 1] - Y0) % (GAP + BAR)
    over_gap = yl < GAP
    near = (wd[s] > 0) & (wd[s] < DX)
    vz = v[s, 2]
    print("%s t = %.3f: %d particles 0 < z < 2 dx over the opening" % (path, t, s.sum()))
    for lab, m in (("over a gap, wall-law layer", over_gap & near), ("over a gap, free", over_gap & ~near),
                   ("over a bar, wall-law layer", ~over_gap & near), ("over a bar, free", ~over_gap & ~near)):
        print("  %-28s %5d  mean v_z %+.3f m/s" % (lab, m.sum(), vz[m].mean() if m.any() else float("nan")))
    # the free band of a gap: wall distance to the edge corners > dx at z = dx/2
    print("  gap width %.1f mm; at z = dx/2 the band farther than dx from both top edges is %.1f mm (%.0f %%)" %
          (1e3 * GAP, 1e3 * max(0.0, GAP - 2 * np.sqrt(DX ** 2 - (DX / 2) ** 2)),
           100 * max(0.0, GAP - 2 * np.sqrt(DX ** 2 - (DX / 2) ** 2)) / GAP))
