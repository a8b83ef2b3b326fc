#!/usr/bin/python3
"""Gather a sweep's capture efficiencies into one table and a figure.

Usage: scripts/slurm/gather.py DIR [--x section.key] [--grate NAME]

DIR is a sweep's folder (scripts/slurm/sweep.sbatch): DIR/table.txt names the tasks (a name,
then section.key=value overrides) and DIR/NAME/ holds each task's run. For every task and
grate, the row of DIR/NAME/inlet_summary.csv (src/inlet_stats.c: grate, t_from_s, t_to_s, E,
E_err, Q_captured_m3s, Q_approach_m3s, open_area_m2, open_ratio, blocked_fraction), with the
swept keys' values as the run resolved them (DIR/NAME/params.ini, SI units). A task without
inlet_summary.csv (failed, unstable, not finished) gets a row with its state and no numbers.

Writes DIR/sweep.csv, DIR/sweep.md (the same as a Markdown table) and DIR/sweep.png: E with
its error bar against the swept value (--x, default the first key the table varies; a
non-numeric key, e.g. grate.inlet.bars, gives one point per value). Prints the Markdown
table. Exit status 0, or 1 if DIR has no table.
"""
import argparse
import csv
import os
import shlex
import sys

SUMMARY = ["grate", "t_from_s", "t_to_s", "E", "E_err", "Q_captured_m3s", "Q_approach_m3s", "open_area_m2",
           "open_ratio", "blocked_fraction"]


def read_table(path):
    """[(name, {key: value})] in task order."""
    tasks = []
    with open(path) as f:
        for line in f:
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            w = shlex.split(line)
            tasks.append((w[0], dict(x.split("=", 1) for x in w[1:] if "=" in x)))
    return tasks


def read_params(path):
    """{section.key: value} of a params.ini (value without unit and comment)."""
    out, sec = {}, ""
    if not os.path.exists(path):
        return out
    with open(path) as f:
        for line in f:
            line = line.split(";", 1)[0].strip()
            if line.startswith("["):
                sec = line.strip("[]")
            elif "=" in line:
                k, v = (x.strip() for x in line.split("=", 1))
                out["%s.%s" % (sec, k)] = v
    return out


def number(v):
    """The value's number (its first word), or None."""
    try:
        return float(v.split()[0].rstrip(","))
    except (ValueError, IndexError, AttributeError):
        return None


def state_of(run):
    """Why a task has no summary: what its files say."""
    if not os.path.isdir(run):
        return "not started"
    if os.path.exists(os.path.join(run, "snap_unstable.h5")):
        return "unstable"
    if os.path.exists(os.path.join(run, "checkpoint.h5")):
        return "not finished (checkpoint)"
    return "failed"


def gather(d, tasks, keys, grate):
    rows = []
    for name, ov in tasks:
        run = os.path.join(d, name)
        par = read_params(os.path.join(run, "params.ini"))
        vals = {k: par.get(k, ov.get(k, "")) for k in keys}
        p = os.path.join(run, "inlet_summary.csv")
        if not os.path.exists(p):
            rows.append(dict(task=name, state=state_of(run), **vals))
            continue
        with open(p) as f:
            for r in csv.DictReader(line for line in f if not line.startswith("#")):
                if grate and r["grate"] != grate:
                    continue
                rows.append(dict(task=name, state="done", **vals, **{k: r[k] for k in SUMMARY}))
    return rows


def write_tables(d, rows, keys):
    cols = ["task"] + keys + ["state"] + SUMMARY
    with open(os.path.join(d, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, restval="")
        w.writeheader()
        w.writerows(rows)
    show = ["task"] + keys + ["state", "grate", "E", "E_err", "Q_captured_m3s", "Q_approach_m3s", "t_from_s",
                              "t_to_s"]
    md = ["| " + " | ".join(show) + " |", "|" + "---|" * len(show)]
    md += ["| " + " | ".join(str(r.get(c, "")) for c in show) + " |" for r in rows]
    with open(os.path.join(d, "sweep.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    return "\n".join(md)


def plot(d, rows, x):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("gather: no matplotlib, no figure", file=sys.stderr)
        return
    done = [r for r in rows if r["state"] == "done"]
    if not done:
        return
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    nums = [number(r[x]) for r in done]
    for g in sorted({r["grate"] for r in done}):
        sel = [(n, r) for n, r in zip(nums, done) if r["grate"] == g]
        if all(n is not None for n, _ in sel):
            sel.sort(key=lambda t: t[0])
            xs = [n for n, _ in sel]
        else:
            xs = list(range(len(sel)))
            ax.set_xticks(xs, [r[x] for _, r in sel])
        ax.errorbar(xs, [float(r["E"]) for _, r in sel], yerr=[float(r["E_err"]) for _, r in sel], marker="o",
                    capsize=3, label="grate %s" % g)
    ax.set_xlabel(x + " (params.ini, SI)")
    ax.set_ylabel("capture efficiency E")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "sweep.png"), dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--x", help="swept key (section.key); default: the first the table varies")
    ap.add_argument("--grate", help="only this grate")
    a = ap.parse_args()
    tp = os.path.join(a.dir, "table.txt")
    if not os.path.exists(tp):
        print("gather: no %s" % tp, file=sys.stderr)
        return 1
    tasks = read_table(tp)
    keys = []
    for _, ov in tasks:
        keys += [k for k in ov if k not in keys]
    varied = [k for k in keys if len({ov.get(k) for _, ov in tasks}) > 1]
    x = a.x or (varied or keys or ["time.t_end"])[0]
    if x not in keys:
        keys.insert(0, x)
    rows = gather(a.dir, tasks, keys, a.grate)
    print(write_tables(a.dir, rows, keys))
    plot(a.dir, rows, x)
    print("gather: %d tasks, %d rows into %s/sweep.csv, sweep.md, sweep.png" % (len(tasks), len(rows), a.dir))
    return 0


if __name__ == "__main__":
    sys.exit(main())
