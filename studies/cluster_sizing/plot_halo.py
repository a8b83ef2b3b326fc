#!/usr/bin/python3
"""Halo over owned particles against the rank count (studies/cluster_sizing/run.sh).

Usage: plot_halo.py OUT.png DIR
DIR holds NAME_check.txt (./inletsph --check -n 2,4,8,16) and NAME_bench_P.txt
(BENCH_PHASES=1 mpirun -n P build/bench) for NAME street and street_50m. The model is
f = c 2r (P - 1) / L with c = 2.1, r = 2h = 0.104 m and the water's length L (docs/parallel.md).
Prints the numbers as a Markdown table."""
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RANKS = [2, 4, 8, 16]
SCENES = {"street": 19.6, "street_50m": 47.6}  # water length L (m)
C, R = 2.1, 0.104


def measured(d, name, p):
    """Sum of the ranks' halo entries over the sum of their particles, from the bench."""
    halo = owned = 0
    for line in open(os.path.join(d, "%s_bench_%d.txt" % (name, p))):
        m = re.match(r"rank \d+ owned (\d+) halo entries (\d+)", line)
        if m:
            owned += int(m.group(1))
            halo += int(m.group(2))
    return 100.0 * halo / owned


def computed(d, name):
    """{P: halo %} from the --check -n table."""
    out = {}
    for line in open(os.path.join(d, "%s_check.txt" % name)):
        w = line.split()
        if len(w) > 10 and w[0].isdigit() and w[2] in ("slabs", "columns"):
            out[int(w[0])] = float(w[10])  # ranks, map (2 words), min, mean, max, imbalance %, halo mean, max, halo %
    return out


def main():
    png, d = sys.argv[1], sys.argv[2]
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    print("| scene | ranks | measured (bench) | computed (--check -n) | model |")
    print("|---|---|---|---|---|")
    for (name, L), col in zip(SCENES.items(), ["C0", "C1"]):
        meas = [measured(d, name, p) for p in RANKS]
        comp = computed(d, name)
        model = [100.0 * C * 2 * R * (p - 1) / L for p in RANKS]
        for p, a, m in zip(RANKS, meas, model):
            print("| %s | %d | %.2f %% | %.2f %% | %.2f %% |" % (name, p, a, comp.get(p, float("nan")), m))
        ax.plot(RANKS, meas, "o", color=col, label="%s (L = %g m): bench" % (name, L))
        ax.plot(RANKS, [comp.get(p) for p in RANKS], "x", color=col, ms=9, label="--check -n")
        ax.plot(RANKS, model, "-", color=col, lw=1, label="model c 2r (P-1) / L")
    ax.axhline(20, color="0.5", ls=":", lw=1)
    ax.set_xscale("log", base=2)
    ax.set_xticks(RANKS, [str(p) for p in RANKS])
    ax.set_xlabel("ranks P")
    ax.set_ylabel("halo / owned particles (%)")
    ax.set_title("street at dx = 4 cm: halo against ranks", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    main()
