#!/usr/bin/python3
"""Where the water over the grate of runs/hec22_on_grade.ini is held up (issue 4 diagnosis).

Usage: /usr/bin/python3 scripts/hec22_gap_layer.py SNAP.h5 [SNAP.h5 ...]

For the fluid over the opening (x 2.65-3.15 m, top of the bars z = 0 to 2 dx above it) it
splits the particles into those above a bar and those above a gap (gaps and bars as
src/inlet.c places them: 9 bars of 2 cm, 10 gaps of 4.2 cm from y = 0.9 m), and into those in
the wall-law layer (0 < wall distance < hb = dx, where eq. 10 sets the wall-normal velocity)
and the rest, and prints their counts and mean v_z. Then, for the first layer (z < dx) over
the gaps, by distance from the nearest bar edge: the share "on the lid", i.e. whose wall
distance equals their height above the bar tops. The wall distance is the projection on the
normal of the nearest boundary point (src/boundary.c), so a particle whose nearest point is
a bar-top point at the edge is treated as standing on a floor over the gap: the wall guard
(dx/4) and, with the wall law, eq. 10 (v_n from continuity) hold it up.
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
    # the lid: first-layer particles over a gap whose wall distance (the projection on the
    # normal of the nearest boundary point, src/boundary.c) equals their height above the
    # bar tops, i.e. whose nearest point is a bar-top point: treated as standing on a floor
    f = (ty == 0) & (p[:, 0] > 2.65) & (p[:, 0] < 3.15) & (p[:, 1] > Y0) & (p[:, 1] < 1.48) & \
        (p[:, 2] > -0.25 * DX) & (p[:, 2] < DX)
    ylf = (p[:, 1] - Y0) % (GAP + BAR)
    g = f & (ylf < GAP)
    e = np.minimum(ylf, GAP - ylf)
    lid = np.abs(wd - p[:, 2]) < 1e-3
    print("  first layer (z < dx) over the gaps: %d, on the lid (wall distance = z to 1 mm): %.0f %%" %
          (g.sum(), 100.0 * (g & lid).sum() / max(g.sum(), 1)))
    for e0, e1 in ((0, 0.005), (0.005, 0.01), (0.01, 0.015), (0.015, GAP / 2 + 1e-9)):
        m = g & (e >= e0) & (e < e1)
        print("    %.1f-%.1f cm from the nearest bar edge: %4d, on the lid %3.0f %%, mean v_z %+.3f m/s, mean z %.4f m" %
              (100 * e0, 100 * e1, m.sum(), 100.0 * (m & lid).sum() / max(m.sum(), 1),
               v[m, 2].mean() if m.any() else float("nan"), p[m, 2].mean() if m.any() else float("nan")))
