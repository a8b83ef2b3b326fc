#!/usr/bin/python3
"""Cross-section of the water over and in the grate of runs/hec22_on_grade.ini (issue 4):
particles with x over the opening projected on the y-z plane, coloured by v_z, one panel per
snapshot, with the bars drawn; shows whether the water over the gaps falls.

Usage: /usr/bin/python3 scripts/plot_hec22_gap_section.py OUT.png SNAP.h5[:LABEL] [SNAP.h5[:LABEL] ...]
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

Y0, GAP, BAR, NB, DEPTH = 0.9, 0.042, 0.02, 9, 0.05  # as src/inlet.c builds the grate


def main():
    out, items = sys.argv[1], sys.argv[2:]
    fig, axs = plt.subplots(len(items), 1, figsize=(6.8, 2.3 * len(items)), squeeze=False)
    for ax, it in zip(axs[:, 0], items):
        path, _, label = it.partition(":")
        with h5py.File(path, "r") as f:
            p, v, ty = f["particles/pos"][:], f["particles/vel"][:], f["particles/type"][:]
            t = float(f.attrs["time"])
        s = (ty == 0) & (p[:, 0] > 2.65) & (p[:, 0] < 3.15) & (p[:, 1] > 0.8)
        sc = ax.scatter(p[s, 1], p[s, 2], c=v[s, 2], s=3, cmap="coolwarm_r", vmin=-1.2, vmax=1.2)
        for k in range(NB):
            y = Y0 + GAP + k * (GAP + BAR)
            ax.add_patch(plt.Rectangle((y, -DEPTH), BAR, DEPTH, color="0.3"))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_xlim(0.8, 1.52)
        ax.set_ylim(-0.3, 0.1)
        ax.set_aspect("equal")
        ax.set_title("%s, t = %.2f s (x 2.65-3.15 m; colour v_z, m/s)" % (label, t), fontsize=8)
        ax.set_ylabel("z (m)")
        fig.colorbar(sc, ax=ax, fraction=0.02)
    axs[-1, 0].set_xlabel("y (m), curb face at 1.5")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main()
