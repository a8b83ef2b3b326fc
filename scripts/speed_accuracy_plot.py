#!/usr/bin/python3
"""Figures and the text summary of the speed-accuracy chart, from its CSV
(scripts/speed_accuracy.py writes it; rows as csv.DictReader gives them).

    speed_accuracy_MODE_error.png        each case's primary error against core-seconds
    speed_accuracy_MODE_more.png         the other metrics (dam-break column, unshifted front,
                                         wall-pressure swing, spurious speed, steady L2)
    speed_accuracy_MODE_convergence.png  error against resolution, with the observed order
    speed_accuracy_MODE_wall_pressure.png  the 2-D dam break's wall pressure, delta-SPH off/on
"""
import json
import math
import os

import numpy as np

from speed_accuracy import CASES, FAMILIES

MARKER = dict(FAMILIES)
REFERENCE = FAMILIES[-1][0]  # the reference code's family
COLOUR = {f: c for (f, _), c in zip(FAMILIES, ["k", "C0", "C1", "C2", "C3", "C4", "C5", "C6", "C8", "C7", "C9"])}
TITLE = {c["name"]: c["title"] for c in CASES}
MORE = [("dambreak_2d", "front_err", "2-D dam break: front, unshifted"),
        ("dambreak_2d", "column_err", "2-D dam break: |H error| of the back-wall column"),
        ("dambreak_2d", "p_wall_swing", "2-D dam break: wall-pressure swing (RMS, $\\rho_0 g H_0$)"),
        ("dambreak_3d", "column_err", "3-D dam break: |H error| of the back-wall column"),
        ("hydrostatic_2d", "v_spurious", "hydrostatic tank: spurious speed / $\\sqrt{gH}$"),
        ("poiseuille", "l2_steady", "Poiseuille: steady L2 / peak")]


def num(r, k):
    """A CSV field as a float (NaN if empty or absent)."""
    try:
        return float(r.get(k, ""))
    except ValueError:
        return math.nan


def groups(rows, case):
    """The case's runs by variant, each list in ladder order (coarse to fine)."""
    out = {}
    for r in rows:
        if r["case"] == case:
            out.setdefault((r["family"], r["variant"]), []).append(r)
    for v in out.values():
        v.sort(key=lambda r: -num(r, "dx"))
    fam_order = [f for f, _ in FAMILIES]
    return dict(sorted(out.items(), key=lambda kv: (fam_order.index(kv[0][0]), kv[0][1])))


def pareto(points):
    """The points (cost, error) no other point beats in both, by cost."""
    front, best = [], math.inf
    for c, e in sorted(points):
        if e < best:
            front.append((c, e))
            best = e
    return front


def panel(ax, rows, case, key, title):
    """One log-log panel: key against core_s, a marker per family, the ladder of each variant
    joined, inletsph's Pareto front (the reference code's points are not part of it), unstable
    runs as crosses at the top at their cost to failure."""
    g = groups(rows, case)
    pts, own, crosses = [], [], []
    for (fam, var), rs in g.items():
        seen = {}
        for r in rs:
            seen.setdefault(r["status"], []).append(r)
        ok = [(num(r, "core_s"), num(r, key)) for r in seen.get("ok", []) if num(r, key) > 0]
        first = [v for (f, v) in g if f == fam].index(var) == 0
        face = COLOUR[fam] if first else "none"
        if ok:
            c, e = zip(*ok)
            ax.plot(c, e, "-", color=COLOUR[fam], lw=0.7, alpha=0.6)
            ax.plot(c, e, MARKER[fam], mfc=face, mec=COLOUR[fam], ms=6, ls="none",
                    label=rs[0].get("label") or var)
            pts += ok
            own += ok if fam != REFERENCE else []
        crosses += [(num(r, "core_s"), COLOUR[fam]) for r in seen.get("unstable", [])]
    if not pts:
        ax.set_visible(False)
        return
    lo, hi = min(e for _, e in pts), max(e for _, e in pts)
    top = hi * 2.5
    front = pareto(own)
    if len(front) > 1:
        fc, fe = zip(*front)
        ax.plot(fc, fe, "-", color="0.3", lw=2.0, alpha=0.35, drawstyle="steps-post", zorder=0,
                label="Pareto front (inletsph)")
    for c, col in crosses:
        ax.plot([c], [top / 1.6], "x", color=col, ms=9, mew=2)
    if crosses:
        ax.plot([], [], "x", color="0.3", ms=8, mew=2, label="unstable (at its cost to failure)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import FuncFormatter

    # label the minor ticks at 2 and 5 x a power of ten only (all of them crowd a wide range,
    # none leaves a panel within one decade unlabelled)
    ax.xaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if v > 0 and round(v / 10 ** math.floor(math.log10(v) + 1e-9)) in (2, 5) else ""))
    ax.set_ylim(lo / 2.0, top)
    ax.set_xlabel("core-seconds (CPU time of the run)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=6, loc="best", ncol=2 if len(g) > 6 else 1)


def fig_error(rows, path):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(16, 10))
    for ax, case in zip(axs.flat, CASES):
        t = next((num(r, "t_end") for r in rows if r["case"] == case["name"]), math.nan)
        panel(ax, rows, case["name"], "error", f"{case['title']}\n(each run to t = {t:g} s)")
        ax.set_ylabel("error")
    fig.suptitle("inletsph speed-accuracy chart: error against cost for the same simulated time", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_more(rows, path):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(16, 10))
    for ax, (case, key, title) in zip(axs.flat, MORE):
        panel(ax, rows, case, key, title)
        ax.set_ylabel(key)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def order(rows):
    """Observed order p of a variant's ladder, error ~ dx^p: the least-squares slope of log
    error on log dx (positive when the error falls with dx)."""
    dx = np.array([num(r, "dx") for r in rows])
    e = np.array([num(r, "error") for r in rows])
    ok = (e > 0) & np.isfinite(e) & np.array([r["status"] == "ok" for r in rows])
    if ok.sum() < 3:
        return math.nan
    return float(np.polyfit(np.log(dx[ok]), np.log(e[ok]), 1)[0])


def fig_convergence(rows, path):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(16, 10))
    for ax, case in zip(axs.flat, CASES):
        any_ = False
        for (fam, var), rs in groups(rows, case["name"]).items():
            ok = [r for r in rs if r["status"] == "ok" and num(r, "error") > 0]
            if len(ok) < 2:
                continue
            res = [case["lref"][1] / num(r, "dx") for r in ok]
            p = order(rs)
            lab = (rs[0].get("label") or var) + (f" (order {p:.2f})" if not math.isnan(p) else "")
            ax.plot(res, [num(r, "error") for r in ok], "-" + MARKER[fam], color=COLOUR[fam], ms=5, lw=0.8,
                    label=lab)
            any_ = True
        if not any_:
            ax.set_visible(False)
            continue
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"resolution {case['lref'][0]}/dx")
        ax.set_ylabel("error")
        ax.set_title(case["title"], fontsize=9)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_wall_pressure(traces_path, path):
    """The 2-D dam break's downstream-wall pressure (kernel-interpolated at 3 cm above the
    floor) at each level run by both the default (delta-SPH off) and delta-SPH on."""
    import matplotlib.pyplot as plt

    if not os.path.exists(traces_path):
        return False
    with open(traces_path) as f:
        tr = json.load(f)
    levels = sorted({k.split("/")[2] for k in tr if k.startswith("dambreak_2d/default/")}
                    & {k.split("/")[2] for k in tr if k.startswith("dambreak_2d/delta_on/")})
    if not levels:
        return False
    fig, axs = plt.subplots(len(levels), 1, figsize=(10, 2.6 * len(levels)), sharex=True, squeeze=False)
    case = next(c for c in CASES if c["name"] == "dambreak_2d")
    for ax, lev in zip(axs[:, 0], levels):
        for var, col, lab in (("default", "C3", "delta-SPH off (default)"), ("delta_on", "C0", "delta-SPH on")):
            t = tr[f"dambreak_2d/{var}/{lev}"]
            ax.plot(t["t"], t["p"], color=col, lw=0.8, label=lab)
        dx = case["ladder"][int(lev[1:])]
        ax.set_title(f"a/dx = {case['lref'][1] / dx:g}", fontsize=9)
        ax.set_ylabel("$p / \\rho_0 g H_0$")
        ax.set_xlim(0.28, 0.42)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="upper right")
    axs[-1, 0].set_xlabel("t (s)")
    fig.suptitle("2-D dam break: pressure on the downstream wall 3 cm above the floor (snapshots every 1 ms)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def draw_all(rows, traces_path, figdir, mode):
    import matplotlib

    matplotlib.use("Agg")
    base = os.path.join(figdir, f"speed_accuracy_{mode}")
    out = [base + "_error.png", base + "_more.png", base + "_convergence.png"]
    fig_error(rows, out[0])
    fig_more(rows, out[1])
    fig_convergence(rows, out[2])
    if fig_wall_pressure(traces_path, base + "_wall_pressure.png"):
        out.append(base + "_wall_pressure.png")
    return out


def summary(rows):
    """Markdown tables: each case's default ladder with its order, then every variant against
    the default at the finest level both ran (error ratio, cost ratio), unstable runs named."""
    lines = []
    for case in CASES:
        g = groups(rows, case["name"])
        if not g:
            continue
        dflt = {r["level"]: r for r in g.get(("default", "default"), [])}
        lines += ["", f"### {case['name']}: {case['title']}", "",
                  "| variant | level | resolution | error | core-s | error / default | cost / default |",
                  "|---|---|---|---|---|---|---|"]
        for (fam, var), rs in g.items():
            for r in rs:
                d = dflt.get(r["level"])
                e, c = num(r, "error"), num(r, "core_s")
                er = e / num(d, "error") if d and r["status"] == "ok" else math.nan
                cr = c / num(d, "core_s") if d else math.nan
                st = "" if r["status"] == "ok" else f" ({r['status']} at t = {num(r, 't_sim'):.3g} s)"
                lines.append(f"| {var}{st} | {r['level']} | {r['resolution']} | {e:.4g} | {c:.1f} | "
                             f"{er:.3g} | {cr:.3g} |")
            p = order(rs)
            if not math.isnan(p):
                lines.append(f"| {var}: observed order {p:.2f} | | | | | | |")
    return lines
