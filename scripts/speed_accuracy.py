#!/usr/bin/python3
"""Speed-accuracy chart: runs a matrix of solver settings on the cases with reference answers
and draws each run's error against its cost (docs/speed_accuracy.md).

    scripts/speed_accuracy.py --quick            # the quick matrix (make chart)
    scripts/speed_accuracy.py                    # the full matrix
    scripts/speed_accuracy.py --dsph DIR         # also DualSPHysics 5.4's 2-D dam break
    scripts/speed_accuracy.py --list [--quick]   # print the matrix, run nothing
    scripts/speed_accuracy.py --plot-only        # redraw from the results already there
    scripts/speed_accuracy.py --quick --plot-only --dsph DIR   # add DualSPHysics to a chart

Each run is ./inletsph on one rank on a scene file with -P overrides; its errors are computed
from its own series.csv and snapshots (scripts/speed_accuracy_metrics.py) and its cost is the
CPU time (user + system) of the process: the core-seconds of the run, which on an idle
machine equal its wall time and stay honest on a shared one. The matrix: for each case its
own scene (the case's default), then one axis at a time around it (h/dx, the viscous form,
artificial viscosity, delta-SPH, eddy viscosity, the wall condition, CFL, the speed of sound),
each over the case's resolution ladder. Results are kept per run (OUT/runs/CASE/VARIANT/LEVEL/
result.json) and reused when the command and the binary are the same (--fresh reruns);
snapshots are deleted once measured (--keep-snapshots keeps them).

Writes OUT/speed_accuracy.csv (one row per run) and the figures FIGDIR/speed_accuracy_MODE_*.png
with the CSV copied beside them (MODE quick or full).
"""
import argparse
import concurrent.futures
import csv
import glob
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import speed_accuracy_metrics as metrics  # noqa: E402

INTEGRATOR = "symplectic_euler"  # the solver's only one (sim_step, docs/method.md)

# The cases: scene, metric, reference length for the resolution column (name, metres), the
# ladder of dx (coarse to fine; each dx divides the fluid block and any periodic length, so
# the fill has no gap or short layer), the -P overrides every run of the case gets, the scene's
# own values of the axes (checked against each run's params.ini), and which ladder levels
# each variant runs in the quick and the full mode ("*" = every variant not named). The quick
# mode runs each case's default over the three coarsest levels and the other variants at one
# level (the costly 3-D and 8 s cases only the variants their flow turns on), about 500
# core-seconds in all (docs/speed_accuracy.md); the full mode runs each default over four or five
# levels and every variant over three (the 2-D dam break's four), 1.8 core-hours in the runs.
CASES = [
    dict(name="dambreak_2d", scene="tests/scenes/dambreak_2d.ini", metric="dambreak",
         title="2-D dam break: front vs Martin & Moyce (fitted delay)",
         lref=("a", 0.1), ladder=[0.01, 0.005, 0.00333, 0.002, 0.001],
         fixed=["time.t_end=0.42", "output.snapshot_dt=0.001", "output.csv_dt=0.01"],
         base=dict(viscosity="morris", alpha=0.0, density_diffusion="off", eddy_viscosity="off",
                   wall_mode="no_slip"),
         quick={"default": [0, 1, 2], "delta_on": [0, 1, 2], "*": [1]},
         full={"default": [0, 1, 2, 3, 4], "delta_on": [0, 1, 2, 3, 4], "*": [0, 1, 2, 3]}),
    dict(name="poiseuille", scene="tests/scenes/poiseuille.ini", metric="poiseuille",
         title="start-up Poiseuille: worst L2 vs Morris et al.",
         lref=("L", 0.001), ladder=[1e-4, 5e-5, 2.5e-5, 1.25e-5],
         fixed=["time.t_end=1", "output.snapshot_dt=0.0225", "output.csv_dt=0.05"],
         base=dict(viscosity="morris", alpha=0.0, density_diffusion="off", eddy_viscosity="off",
                   wall_mode="no_slip"),
         quick={"default": [0, 1, 2], "*": [1]}, full={"default": [0, 1, 2, 3], "*": [0, 1, 2]}),
    dict(name="hydrostatic_2d", scene="tests/scenes/hydrostatic_2d.ini", metric="hydrostatic",
         title="hydrostatic tank: RMS interior pressure error",
         lref=("H", 0.3), ladder=[0.025, 0.02, 0.0125, 0.00625, 0.003125],
         fixed=["output.snapshot_dt=0", "output.csv_dt=0.05"],
         base=dict(viscosity="morris", alpha=0.05, density_diffusion="off", eddy_viscosity="off",
                   wall_mode="free_slip"),
         quick={"default": [0, 1, 2], "*": [1]},
         full={"default": [0, 1, 2, 3, 4], "delta_on": [0, 1, 2, 3], "wendland": [0, 1, 2, 3], "*": [0, 1, 2]}),
    dict(name="open_channel", scene="tests/scenes/open_channel.ini", metric="channel",
         title="open channel: depth-averaged U vs the log law",
         lref=("H", 0.01), ladder=[0.0025, 0.002, 0.00142857, 0.001, 0.0005],
         fixed=["time.t_end=8", "output.snapshot_dt=0.5", "output.csv_dt=0.1"],
         base=dict(viscosity="morris", alpha=0.0, density_diffusion="off", eddy_viscosity="on",
                   wall_mode="wall_law"),
         quick={"default": [0, 1, 2], "eddy_off": [0], "no_slip": [0], "delta_on": [0]},
         full={"default": [0, 1, 2, 3, 4], "*": [0, 1, 2]}),
    # the shaft 0.40 m deep (its 3 dx sink below the slab down to dx = 7.5 cm), the domain
    # deepened to hold it: a free outfall either way, so the captured flow is the scene's
    dict(name="hec22_sag", scene="studies/hec22_sag/hec22_sag.ini", metric="sag",
         title="grate in a sag (3-D): Q vs HEC-22",
         lref=("W", 0.45), ladder=[0.075, 0.06, 0.05, 0.04, 0.03],
         fixed=["time.t_end=0.62", "grate.inlet.shaft_depth=0.40", "domain.lo=-0.10,-0.10,-0.55",
                "output.snapshot_dt=0", "output.csv_dt=0.01"],
         base=dict(viscosity="morris", alpha=0.0, density_diffusion="on", eddy_viscosity="on",
                   wall_mode="free_slip"),
         quick={"default": [0, 1, 2], "delta_off": [0]},
         full={"default": [0, 1, 2, 3, 4], "*": [0, 1, 2]}),
    dict(name="dambreak_3d", scene="studies/speed_accuracy/dambreak_3d.ini", metric="dambreak",
         title="3-D dam break: front vs Martin & Moyce (fitted delay)",
         lref=("a", 0.1), ladder=[0.0125, 0.01, 0.00833, 0.00667, 0.005],
         fixed=["time.t_end=0.25", "output.snapshot_dt=0.001", "output.csv_dt=0.01"],
         base=dict(viscosity="morris", alpha=0.0, density_diffusion="off", eddy_viscosity="off",
                   wall_mode="no_slip"),
         quick={"default": [0, 1, 2], "delta_on": [0, 1]},
         full={"default": [0, 1, 2, 3, 4], "*": [0, 1, 2]}),
]

# Option families: the marker of each, and its variants around a case's base (name, label,
# overrides), made by variants() from the base values.
FAMILIES = [("default", "o"), ("h/dx", "s"), ("viscous form", "D"), ("artificial viscosity", "v"),
            ("delta-SPH", "^"), ("eddy viscosity", "P"), ("wall", "X"), ("CFL", "<"),
            ("speed of sound", ">"), ("kernel", "h"), ("DualSPHysics 5.4", "*")]


def variants(case, c0):
    """The case's variants: (name, family, label, overrides); c0 is the case's speed of sound
    at its default (10 x its largest speed v, the rule of docs/method.md)."""
    b = case["base"]
    flip = {"on": "off", "off": "on"}
    other_visc = "km" if b["viscosity"] == "morris" else "morris"
    alpha = 0.05 if b["alpha"] == 0 else 0.0
    out = [("default", "default", "default (the case's scene)", []),
           ("h1.732", "h/dx", "h = 1.732 dx", ["particles.h_factor=1.732"]),
           (other_visc, "viscous form", f"viscosity = {other_visc}", [f"physics.viscosity={other_visc}"]),
           (f"alpha{alpha:g}", "artificial viscosity", f"alpha = {alpha:g}", [f"physics.alpha={alpha:g}"]),
           (f"delta_{flip[b['density_diffusion']]}", "delta-SPH", f"delta-SPH {flip[b['density_diffusion']]}",
            [f"physics.density_diffusion={flip[b['density_diffusion']]}"]),
           (f"eddy_{flip[b['eddy_viscosity']]}", "eddy viscosity",
            f"eddy viscosity {flip[b['eddy_viscosity']]}",
            [f"physics.eddy_viscosity={flip[b['eddy_viscosity']]}"])]
    # the remedy the long-run map found (docs/speed_accuracy.md, Long runs): Wendland C2 at the
    # h it holds the lattice with; the case's other settings unchanged
    out.append(("wendland", "kernel", "Wendland C2, h = 2 dx",
                ["physics.kernel=wendland", "particles.h_factor=2"]))
    for mode in ("no_slip", "wall_law"):
        if mode != b["wall_mode"]:
            out.append((mode, "wall", f"wall {mode}", [f"wall.mode={mode}"]))
    for cfl in (0.1, 0.4):
        out.append((f"cfl{cfl:g}", "CFL", f"CFL {cfl:g}", [f"time.cfl={cfl:g}"]))
    v = c0 / 10.0
    for f in (5, 20):
        out.append((f"c0x{f}", "speed of sound", f"c0 = {f} v", [f"fluid.c0={f * v:.6g}"]))
    return out


def levels_for(case, variant, quick):
    table = case["quick" if quick else "full"]
    return table.get(variant, table.get("*", []))


def dambreak_T_end():
    """The 2-D dam break's end time in Martin & Moyce's T = t sqrt(2g/a)."""
    db = next(c for c in CASES if c["name"] == "dambreak_2d")
    t_end = float(next(o for o in db["fixed"] if o.startswith("time.t_end=")).split("=")[1])
    return t_end * math.sqrt(2 * 9.81 / db["lref"][1])


def check_c0(binary, case):
    """The case's speed of sound at its default, from the solver's --check line."""
    cmd = [binary, "--check", "-P", f"particles.dx={case['ladder'][0]}"]
    cmd += [a for o in case["fixed"] for a in ("-P", o)] + [case["scene"]]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    m = re.search(r"c0 = ([0-9.eE+-]+) m/s", out)
    if not m:
        raise RuntimeError(f"no c0 in the --check output of {case['scene']}:\n{out}")
    return float(m.group(1))


def matrix(binary, quick, only=None, only_variants=None, extra=()):
    """Every run of the mode: dicts with case, variant, family, label, level, dx, command. Each
    override of `extra` (KEY=VALUE) is added to every run, and named in its variant and label."""
    tag = "".join(f"+{o}" for o in extra)
    runs = []
    for case in CASES:
        if only and case["name"] not in only:
            continue
        c0 = check_c0(binary, case)
        for name, family, label, ov in variants(case, c0):
            if only_variants and name not in only_variants:
                continue
            for lev in levels_for(case, name, quick):
                dx = case["ladder"][lev]
                args = [f"particles.dx={dx:g}"] + case["fixed"] + ov + list(extra)
                runs.append(dict(case=case["name"], variant=name + tag, family=family, label=label + tag,
                                 level=lev, dx=dx, c0_default=c0, overrides=args,
                                 scene=case["scene"], metric=case["metric"], lref=case["lref"]))
    return runs


def file_hash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


def params_settings(run_dir):
    """Every axis of the chart as the run resolved it (its params.ini)."""
    cp, num = metrics.read_params(run_dir)
    word = lambda s, k: cp[s][k].split()[0]  # noqa: E731
    return dict(dx=num("particles", "dx"), h_factor=num("particles", "h_factor"),
                viscosity=word("physics", "viscosity"), alpha=num("physics", "alpha"),
                density_diffusion=word("physics", "density_diffusion"),
                eddy_viscosity=word("physics", "eddy_viscosity"), wall_mode=word("wall", "mode"),
                cfl=num("time", "cfl"), c0_set=num("fluid", "c0"), t_end=num("time", "t_end"),
                kernel=word("physics", "kernel") if cp.has_option("physics", "kernel") else "cubic")


def timed_run(cmd, cwd, log_path, env):
    """Run cmd with its output in log_path; returns (exit code, wall seconds, core-seconds:
    the user + system CPU time of the process and its children)."""
    t0 = time.time()
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, env=env)
        _, status, ru = os.wait4(p.pid, 0)
    return os.waitstatus_to_exitcode(status), time.time() - t0, ru.ru_utime + ru.ru_stime


def run_one(job, binary, out, binhash, fresh, keep):
    """Run one job (or reuse its result), measure it, return its result dict."""
    d = os.path.join(out, "runs", job["case"], job["variant"], f"L{job['level']}")
    cmd = [binary, "-o", d] + [a for o in job["overrides"] for a in ("-P", o)] + [job["scene"]]
    res_path = os.path.join(d, "result.json")
    if not fresh and os.path.exists(res_path):
        with open(res_path) as f:
            old = json.load(f)
        if old.get("command") == cmd[1:] and old.get("binary") == binhash:
            return old
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    rc, wall, core = timed_run(cmd, ROOT, os.path.join(d, "run.log"), env)
    res = dict(job, command=cmd[1:], binary=binhash, exit_code=rc, wall_s=wall, core_s=core,
               code="inletsph")
    res["status"] = {0: "ok", 2: "unstable"}.get(rc, "failed")
    ser_path = os.path.join(d, "series.csv")
    if os.path.exists(ser_path):
        ser = metrics.read_series(ser_path)
        res.update(particles=int(max(ser["n_fluid"])), steps=int(ser["step"][-1]),
                   t_sim=float(ser["time"][-1]), snapshots=len(glob.glob(os.path.join(d, "snap_*.h5"))))
    if os.path.exists(os.path.join(d, "params.ini")):
        res["settings"] = params_settings(d)
    if res["status"] == "ok":
        try:
            res["metrics"] = metrics.METRICS[job["metric"]](d)
        except Exception as e:  # a metric that cannot be measured is a result too
            res["status"], res["metric_error"] = "no_metric", repr(e)
    if not keep:
        for s in glob.glob(os.path.join(d, "snap_*.h5")) + glob.glob(os.path.join(d, "checkpoint.h5")):
            os.remove(s)
    with open(res_path, "w") as f:
        json.dump(res, f, indent=1)
    return res


COLUMNS = ["case", "code", "family", "variant", "label", "level", "resolution", "dx", "h_factor", "kernel", "viscosity",
           "alpha", "density_diffusion", "eddy_viscosity", "wall_mode", "cfl", "c0", "c0_factor",
           "integrator", "particles", "steps", "t_sim", "t_end", "wall_s", "core_s", "status",
           "exit_code", "error"]


def csv_row(r):
    """One CSV row of a run's result."""
    s = r.get("settings", {})
    c0 = s.get("c0_set") or r["c0_default"]
    row = dict(case=r["case"], code=r["code"], family=r["family"], variant=r["variant"],
               label=r["label"], level=r["level"], resolution=f"{r['lref'][0]}/dx = {r['lref'][1] / r['dx']:.4g}",
               dx=r["dx"], integrator=r.get("integrator", INTEGRATOR), c0=f"{c0:.6g}",
               c0_factor=f"{10 * c0 / r['c0_default']:.3g}" if r.get("c0_default") else "",
               status=r["status"], exit_code=r["exit_code"], wall_s=f"{r['wall_s']:.2f}",
               core_s=f"{r['core_s']:.2f}")
    for k in ("h_factor", "kernel", "viscosity", "alpha", "density_diffusion", "eddy_viscosity", "wall_mode",
              "cfl", "t_end"):
        row[k] = s.get(k, "")
    for k in ("particles", "steps", "t_sim"):
        row[k] = r.get(k, "")
    for k, v in r.get("metrics", {}).items():
        if not k.startswith("_"):
            row[k] = f"{v:.6g}" if isinstance(v, float) else v
    return row


def write_csv(path, rows):
    cols = COLUMNS + sorted({k for r in rows for k in r} - set(COLUMNS))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, restval="")
        w.writeheader()
        for r in rows:
            w.writerow(r)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the quick matrix (under 15 min on 2 cores)")
    ap.add_argument("--out", default=None, help="run folder (default out/speed_accuracy_MODE)")
    ap.add_argument("--figdir", default=os.path.join(ROOT, "docs", "figures"),
                    help="where the figures and the CSV copy go (default docs/figures)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once, one rank each (default 2)")
    ap.add_argument("--case", action="append", help="only this case (repeatable)")
    ap.add_argument("--variant", action="append", help="only this variant (repeatable)")
    ap.add_argument("--with", dest="extra", action="append", default=[], metavar="KEY=VALUE",
                    help="add this override to every run, named in its variant (repeatable)")
    ap.add_argument("--binary", default=os.path.join(ROOT, "inletsph"))
    ap.add_argument("--dsph", metavar="DIR", help="a DualSPHysics 5.4 checkout with its CPU solver "
                    "built (bin/linux): run its 2-D dam-break validation case at three resolutions")
    ap.add_argument("--dsph-csv", default=os.path.join(ROOT, "docs", "figures", "speed_accuracy_dsph.csv"),
                    help="cache of the DualSPHysics results (reused; drawn whenever it exists)")
    ap.add_argument("--no-dsph", action="store_true", help="leave the DualSPHysics results out")
    ap.add_argument("--list", action="store_true", help="print the matrix and stop")
    ap.add_argument("--plot-only", action="store_true", help="redraw from OUT/speed_accuracy.csv")
    ap.add_argument("--fresh", action="store_true", help="rerun even where a result is there")
    ap.add_argument("--keep-snapshots", action="store_true")
    a = ap.parse_args(argv[1:])
    mode = "quick" if a.quick else "full"
    out = os.path.abspath(a.out or os.path.join(ROOT, "out", f"speed_accuracy_{mode}"))
    binary = os.path.abspath(a.binary)
    csv_path = os.path.join(out, "speed_accuracy.csv")
    if not a.plot_only:
        jobs = matrix(binary, a.quick, a.case, a.variant, a.extra)
        if a.list:
            for j in jobs:
                print(f"{j['case']:15s} {j['variant']:12s} L{j['level']} dx={j['dx']:g}  -P "
                      + " -P ".join(j["overrides"]))
            print(f"{len(jobs)} runs")
            return 0
        os.makedirs(out, exist_ok=True)
        binhash = file_hash(binary)
        # the finest (slowest) first, so the pool's last minutes are not one long run alone
        jobs.sort(key=lambda j: -j["level"])
        results, t0 = [], time.time()
        with concurrent.futures.ProcessPoolExecutor(max_workers=a.jobs) as pool:
            futs = [pool.submit(run_one, j, binary, out, binhash, a.fresh, a.keep_snapshots) for j in jobs]
            for k, fu in enumerate(concurrent.futures.as_completed(futs)):
                r = fu.result()
                results.append(r)
                err = r.get("metrics", {}).get("error", math.nan)
                print(f"[{k + 1}/{len(jobs)} {time.time() - t0:6.0f} s] {r['case']} {r['variant']} "
                      f"L{r['level']}: {r['status']}, {r['core_s']:.1f} core-s, error {err:.4g}", flush=True)
        print(f"{len(jobs)} runs, {a.jobs} at a time: {time.time() - t0:.0f} s wall, "
              f"{sum(r['core_s'] for r in results):.0f} core-s in the runs", flush=True)
        rows = [csv_row(r) for r in sorted(results, key=lambda r: (r["case"], r["variant"], r["level"]))]
        with open(os.path.join(out, "traces.json"), "w") as f:
            json.dump({f"{r['case']}/{r['variant']}/L{r['level']}": r["metrics"]["_trace"]
                       for r in results if "_trace" in r.get("metrics", {})}, f)
    else:
        rows = [r for r in read_csv(csv_path) if r["code"] == "inletsph"]
    if a.dsph:
        import speed_accuracy_dsph

        speed_accuracy_dsph.run_all(a.dsph, a.dsph_csv, out, dambreak_T_end())
    if os.path.exists(a.dsph_csv) and not a.no_dsph:
        rows += read_csv(a.dsph_csv)
    write_csv(csv_path, rows)
    import speed_accuracy_plot

    os.makedirs(a.figdir, exist_ok=True)
    rows = read_csv(csv_path)
    figs = speed_accuracy_plot.draw_all(rows, os.path.join(out, "traces.json"), a.figdir, mode)
    shutil.copy(csv_path, os.path.join(a.figdir, f"speed_accuracy_{mode}.csv"))
    print("\n".join(speed_accuracy_plot.summary(rows)))
    print("figures: " + " ".join(os.path.relpath(f, ROOT) for f in figs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
