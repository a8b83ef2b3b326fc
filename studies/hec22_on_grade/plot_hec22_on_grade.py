#!/usr/bin/python3
"""Capture efficiency of the grate on grade against the approach flow: simulated points with
their batch-mean error bars against HEC-22's E = Rf Eo + Rs (1 - Eo).

Usage: /usr/bin/python3 studies/hec22_on_grade/plot_hec22_on_grade.py OUT.png RUN.json [RUN.json ...]

Each RUN.json is written by `scripts/hec22_approach.py RUN_DIR --json RUN.json`. Drawn:
  - line: HEC-22 for the scene's nominal gutter (n 0.013, Sx 0.05, T 1.2 m, P-50 grate
    0.6 x 0.6 m) with SL varied, against Q of eq. 4-2; shaded: +-10 % of it; dotted: the same
    with the P-30 splash-over curve; the vertical tick marks where V = Vo (P-50);
  - filled circles: simulated E = captured / (captured + carry-over) at the measured approach
    flow (error bar: 4 batch means);
  - open squares: simulated captured / prescribed inflow (inlet_summary.csv's definition,
    here from the cumulative gauge volumes, which a restart does not disturb) at the
    prescribed flow;
  - crosses: HEC-22 for the measured approach (measured V, Eo = measured frontal flow share).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hec22  # noqa: E402

N, SX, T, L, W = 0.013, 0.05, 1.2, 0.6, 0.6


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, runs = sys.argv[1], [json.load(open(p)) for p in sys.argv[2:]]
    sl = np.linspace(0.003, 0.2, 400)
    cur = [hec22.on_grade(N, SX, s, T, L, W, "P-50") for s in sl]
    cur30 = [hec22.on_grade(N, SX, s, T, L, W, "P-30") for s in sl]
    q = np.array([c["Q"] for c in cur]) * 1e3
    e = np.array([c["E"] for c in cur])
    e30 = np.array([c["E"] for c in cur30])
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.fill_between(q, 0.9 * e, 1.1 * e, color="0.85", label="HEC-22 ±10 %")
    ax.plot(q, e, "k-", label="HEC-22 eq. 4-21, nominal gutter (P-50 Vo)")
    ax.plot(q, e30, "k:", label="same with the P-30 Vo curve")
    vo = cur[0]["Vo"]
    k = np.argmin(abs(np.array([c["V"] for c in cur]) - vo))
    ax.axvline(q[k], color="0.5", lw=0.8, ls="--")
    ax.text(q[k], 0.02, " V = Vo = %.2f m/s" % vo, color="0.4", fontsize=8)
    for i, r in enumerate(runs):
        se, m = r["series"], r["measured"]
        lab = (lambda s: s if i == 0 else None)
        ax.errorbar(m["Q"] * 1e3, se["E"], yerr=se["err"], xerr=r["measured_sd"]["Q"] * 1e3, fmt="o", color="C0",
                    capsize=3, label=lab("simulated, captured / (captured + carry-over), at measured Q"))
        ax.errorbar(se["Q_prescribed"] * 1e3, se["E_presc"], yerr=se["E_presc_err"], fmt="s", mfc="none", color="C1",
                    capsize=3, label=lab("simulated, captured / prescribed inflow (inlet_summary.csv's E), at prescribed Q"))
        hm = r["hec22_measured"]["Eo_flux"]
        ax.plot(m["Q"] * 1e3, hm["E"], "x", color="C3", ms=8, mew=2,
                label=lab("HEC-22 for the measured approach (V, frontal share)"))
        ax.annotate("SL %.2g, t %.2g-%.2g s\nV %.2f m/s" % (r["sl"], se["t0"], se["t1"], m["V"]), (m["Q"] * 1e3, se["E"]), textcoords="offset points",
                    xytext=(8, -22), fontsize=8)
    ax.set_xlabel("approach gutter flow Q (l/s)")
    ax.set_ylabel("capture efficiency E")
    ax.set_ylim(0.0, 1.05)
    ax.set_xlim(0, q.max())
    ax.set_title("0.6 × 0.6 m parallel-bar grate on grade, T = 1.2 m, Sx = 0.05, n = 0.013, dx = 2 cm", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
