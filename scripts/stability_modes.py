#!/usr/bin/python3
"""Failure modes of the stability map beyond the dam break: narrow gaps, thin films, thin
plates, jets, long runs, convex edges and falling sheets, each a 2-D scene family scanned in
its parameter, with the options that move the boundary (docs/speed_accuracy.md, "The
stability map": "Narrow gaps", "Thin films", "Thin plates", "Jets and impacts", "Long runs",
"Convex edges", "Falling sheets").

    scripts/stability_modes.py --mode gap         # slot w = 1, 2, 3, 4, 6, 8 dx
    scripts/stability_modes.py --mode film        # sheet t = 1, 2, 3, 4, 6 particles
    scripts/stability_modes.py --mode plate       # plate t = 0.25, 0.5, 1, 2, 3, 4, 6, 8 dx
    scripts/stability_modes.py --mode jet         # jet V = 1, 2, 4, 8 m/s on a floor
    scripts/stability_modes.py --mode long        # still tank to t = 2, 4, 8, 32 s
    scripts/stability_modes.py --mode edge        # sheet off an edge, slope 15-90 degrees
    scripts/stability_modes.py --mode sheet       # falling sheet, V0 = 0.25-4 m/s
    scripts/stability_modes.py --mode gap --plot-only
    scripts/stability_modes.py --mode gap --point 4 --variant h1.3 --out DIR   # one point

gap: tests/scenes/gap_slot_2d.ini, a reservoir H = 0.1 m deep draining through a slot w wide
in a floor plate 1 dx thick (dx = 5 mm), to 0.3 s. Its measure: the discharge coefficient
Cd = (volume through the slot) / integral of w sqrt(2 g H(t)) dt over 0.1 s to the end (the
start-up left out), H(t) = H0 - V(t)/L the reservoir's mean depth (L = 0.3 m its width), against
Cd = pi / (pi + 2) = 0.611 (Kirchhoff's free streamline for a slot in a thin plate; Lamb,
Hydrodynamics, section 74) and against the widest slot's Cd of the same settings (8 dx).
film: tests/scenes/film_slope_2d.ini, a sheet 5 cm long released on a slope of 0.3
(dx = 1 mm), to 0.4 s, snapshots every 0.05 s. Its measures: the largest share, over the
snapshots, of the particles within dx/2 of another (clumped above 5 %), the least such
distance, the largest gap between neighbours along the slope at the end (against the
kernel's support 2h) and the density's range over the run.
plate: tests/scenes/plate_levels_2d.ini, still water 0.2 m deep on one side of a vertical
plate t thick and 0.1 m on the other (dx = 5 mm), to 0.5 s. Its measures: the largest speed
over 0.3 s to the end against sqrt(g H), H = 0.2 m (still: below 1 %, the hydrostatic tank's
band), the largest over the whole run, the particles that crossed to the shallow side, and the
density's range.
jet: tests/scenes/jet_impact_2d.ini, a jet b = 4 cm wide falling 0.12 m on a floor at V
(dx = 4 mm), to 0.3 s, the pressure probe at the stagnation point. Its measures over 0.15 s to
the end (the jet's impact and start-up left out): the probe's mean and standard deviation
against 1/2 rho Vi^2 (Vi = sqrt(V^2 + 2 g 0.12 m)), the largest pressure of the impact against
the water hammer rho c0 Vi, and the density's range.
long: tests/scenes/hydrostatic_2d.ini at dx = 2 cm (H = 0.3 m, 15 particles deep) run to
t = 2, 4, 8 and 32 s (the tank validation runs 2 s). Its measures at the end, by the tank
validation's rules: the RMS and worst interior pressure error against rho g (H - z) (band 5 %),
the speed against sqrt(g H) (band 1 %), and the share of particles within dx/2 of another
(clumped above 5 %, as the films).
edge: tests/scenes/edge_nappe_2d.ini, a sheet d = 2.4 cm deep at V = 2 m/s running off a
sharp convex edge where the floor turns down at theta = 15-90 degrees (dx = 4 mm), to 0.5 s,
snapshots every 0.05 s. Its measure, over the snapshots from 0.3 s (the nappe formed): at a
drop dz below the edge (half the drop to where the ballistic nappe lands on the slope,
V^2 tan^2(theta) / g, at most 0.1 m), the nappe's lower surface x_in (the 5th percentile of x
of the particles within 2 dx of that level) against the ballistic path's x_b = V sqrt(2 dz / g)
and the slope's x_w = dz / tan(theta): the attachment a = (x_b - x_in) / (x_b - x_w), 0 for
a nappe that separates as it should, 1 for a sheet that clings to the slope (above 0.5:
"clings").
sheet: tests/scenes/jet_fall_2d.ini, a sheet b0 = 4 cm wide (10 dx, dx = 4 mm) falling freely
from a face at V0, to 0.6 s, snapshots every 0.05 s. Gravity stretches it: by continuity its
width at a depth z is b(z) = b0 V0 / sqrt(V0^2 + 2 g z), from 0.84 dx (V0 = 0.25 m/s) to 8 dx
(4 m/s) at the measuring depth 0.45 m. Its measure, over the snapshots from 0.35 s: the share
of the particles 0.35-0.45 m below the face lying outside the sheet, |x| > b(z)/2 + dx
(a particle of tolerance; "breaks" above 5 %), and the sheet's width there (the particles'
x range + dx) against b.
Each point is one run of ./inletsph on one rank with -P overrides, two at a time under
nice -n 5, through stability_map.run_case. Writes OUT/stability_MODE.csv and
FIGDIR/stability_MODE.png with the CSV beside it, and prints the table; --point runs one
point and prints its row as key=value lines (tests/stability_modes_check.sh).
"""
import argparse
import concurrent.futures
import math
import os
import re
import shutil
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import stability_map as smap  # noqa: E402
from inletsph_series import read_series  # noqa: E402

G = 9.81
CD_THIN_PLATE = math.pi / (math.pi + 2)  # Kirchhoff: a slot in a thin plate

GAP = dict(scene="tests/scenes/gap_slot_2d.ini", dx=0.005, centre=0.15, depth=0.10, width=0.30,
           floor=-0.005, t0=0.1, values=(1, 2, 3, 4, 6, 8), param="w_dx",
           variants=[("h1.3", []),
                     ("h1.3 delta-SPH", ["physics.density_diffusion=on"]),
                     ("h1.3 layer_tension off", ["wall.layer_tension=off"]),
                     ("h1.732", ["particles.h_factor=1.732"]),
                     ("h1.732 delta-SPH", ["particles.h_factor=1.732",
                                           "physics.density_diffusion=on"])])
FILM = dict(scene="tests/scenes/film_slope_2d.ini", dx=0.001, x=(0.02, 0.07), h_factor=1.3,
            values=(1, 2, 3, 4, 6), param="t_dx", clumped=0.05,
            variants=[("default", []),
                      ("film eq10", ["wall.film=eq10"]),
                      ("layer_tension off", ["wall.layer_tension=off"]),
                      ("delta-SPH", ["physics.density_diffusion=on"])])
PLATE = dict(scene="tests/scenes/plate_levels_2d.ini", dx=0.005, x=0.2, top=0.28, deep=0.2,
             t0=0.3, still=0.01, values=(0.25, 0.5, 1, 2, 3, 4, 6, 8), param="plate_dx",
             variants=[("default", []),
                       ("delta-SPH", ["physics.density_diffusion=on"]),
                       ("h1.732", ["particles.h_factor=1.732"]),
                       ("no-slip", ["wall.mode=no_slip"])])
JET = dict(scene="tests/scenes/jet_impact_2d.ini", fall=0.12, t0=0.15, rho0=1000.0, band=0.10,
           values=(1, 2, 4, 8), param="v_jet",
           variants=[("default", []),
                     ("delta-SPH", ["physics.density_diffusion=on"]),
                     ("c0 20 m/s", ["fluid.c0=20"]),
                     ("c0 20 m/s delta-SPH", ["fluid.c0=20", "physics.density_diffusion=on"])])
LONG = dict(scene="tests/scenes/hydrostatic_2d.ini", dx=0.02, values=(2, 4, 8, 32), param="t_end",
            p_band=0.05, still=0.01, clumped=0.05,
            variants=[("default", []),
                      ("delta-SPH", ["physics.density_diffusion=on"]),
                      ("alpha 0", ["physics.alpha=0"]),
                      ("h1.732", ["particles.h_factor=1.732"]),
                      ("wendland", ["physics.kernel=wendland"]),
                      ("wendland h2", ["physics.kernel=wendland", "particles.h_factor=2"])])
EDGE = dict(scene="tests/scenes/edge_nappe_2d.ini", dx=0.004, v=2.0, bottom=-0.2, t0=0.3,
            dz_max=0.1, clings=0.5, values=(15, 30, 45, 60, 75, 90), param="theta_deg",
            variants=[("default", []),
                      ("layer_tension off", ["wall.layer_tension=off"]),
                      ("tension off", ["wall.tension=off"]),
                      ("edges edge", ["wall.edges=edge"]),
                      ("delta-SPH", ["physics.density_diffusion=on"]),
                      ("delta-SPH layer_tension off", ["physics.density_diffusion=on",
                                                       "wall.layer_tension=off"])])
SHEET = dict(scene="tests/scenes/jet_fall_2d.ini", dx=0.004, b0=0.04, band=(0.35, 0.45), t0=0.35,
             broken=0.05, values=(0.25, 0.5, 1, 2, 4), param="v0",
             variants=[("default", []),
                       ("delta-SPH", ["physics.density_diffusion=on"]),
                       ("h1.732", ["particles.h_factor=1.732"]),
                       ("wendland h2", ["physics.kernel=wendland", "particles.h_factor=2"])])
COMMON = ["variant", "status", "exit_code", "steps", "t_reached", "reason", "core_s"]
FIELDS = dict(gap=["w_dx", *COMMON, "cd", "cd_rel", "particles_through", "command"],
              film=["t_dx", *COMMON, "nn_min_dx", "share_below_half_dx", "gap_max_dx",
                    "rho_min", "rho_max", "verdict", "command"],
              plate=["plate_dx", *COMMON, "v_spurious", "v_max_run", "crossed", "rho_min", "rho_max",
                     "verdict", "command"],
              jet=["v_jet", *COMMON, "p_mean_rel", "p_std_rel", "p_peak_hammer", "c0", "rho_min",
                   "rho_max", "verdict", "command"],
              long=["t_end", *COMMON, "p_rms", "p_max", "v_spurious", "share_below_half_dx",
                    "nn_min_dx", "verdict", "command"],
              sheet=["v0", *COMMON, "b_dx", "outside", "width_rel", "rho_min", "rho_max", "verdict",
                     "command"],
              edge=["theta_deg", *COMMON, "attach", "dz", "x_in", "x_b", "x_w", "rho_min", "rho_max",
                    "verdict", "command"])


def gap_overrides(n):
    """The slot w = n dx: the two floor plates' inner edges at the centre -+ w/2."""
    w = n * GAP["dx"]
    return [f"box.floor_left.hi={GAP['centre'] - w / 2:.6g},0",
            f"box.floor_right.lo={GAP['centre'] + w / 2:.6g},{GAP['floor']:g}"]


def film_overrides(n):
    """The sheet t = n particles thick."""
    return [f"fluid.sheet.hi={FILM['x'][1]:g},{n * FILM['dx']:.6g}"]


def plate_overrides(n):
    """The plate t = n dx: its right face and the shallow block's left edge at x + t."""
    right = PLATE["x"] + n * PLATE["dx"]
    return [f"box.plate.hi={right:.6g},{PLATE['top']:g}", f"fluid.right.lo={right:.6g},0"]


def plate_measure(n):
    def measure(d, res):
        from speed_accuracy_metrics import snapshot_fields
        s = read_series(os.path.join(d, "series.csv"))
        scale = math.sqrt(G * PLATE["deep"])
        right = PLATE["x"] + n * PLATE["dx"]
        m = s["time"] >= PLATE["t0"]
        snaps = [f["pos"][:, 0] for _, f, _ in snapshot_fields(d, ["pos"])]
        out = dict(v_max_run=f"{s['vmax'].max() / scale:.4f}", rho_min=f"{s['rho_min'].min():.1f}",
                   rho_max=f"{s['rho_max'].max():.1f}",
                   crossed=int((snaps[-1] > right).sum() - (snaps[0] > right).sum()))
        if res["exit_code"] == 0 and m.any():
            v = float(s["vmax"][m].max()) / scale
            out.update(v_spurious=f"{v:.4f}", verdict="still" if v <= PLATE["still"] else "moving")
        else:
            out["verdict"] = "unstable" if res["exit_code"] == 2 else "failed"
        return out
    return measure


def jet_overrides(v):
    """The jet's speed at the face."""
    return [f"inflow.jet.velocity={v:g}"]


def jet_measure(v):
    def measure(d, res):
        s = read_series(os.path.join(d, "series.csv"))
        out = dict(rho_min=f"{s['rho_min'].min():.1f}", rho_max=f"{s['rho_max'].max():.1f}")
        vi = math.sqrt(v * v + 2 * G * JET["fall"])
        stag = 0.5 * JET["rho0"] * vi * vi
        with open(os.path.join(d, "run.log")) as f:  # the resolved c0 (params.ini has 0: auto)
            c0 = float(re.search(r"c0 = ([0-9.eE+-]+) m/s", f.read()).group(1))
        p = read_series(os.path.join(d, "probes.csv"))
        m = p["time"] >= JET["t0"]
        out.update(c0=f"{c0:.4g}",
                   p_peak_hammer=f"{p['p_stag'].max() / (JET['rho0'] * c0 * vi):.3f}")
        if res["exit_code"] == 0 and m.sum() > 2:
            mean, std = float(p["p_stag"][m].mean()), float(p["p_stag"][m].std())
            ok = abs(mean / stag - 1) <= JET["band"]
            out.update(p_mean_rel=f"{mean / stag:.3f}", p_std_rel=f"{std / stag:.3f}",
                       verdict="ok" if ok else "off")
        else:
            out["verdict"] = "unstable" if res["exit_code"] == 2 else "failed"
        return out
    return measure


def long_overrides(t):
    """The tank at dx = 2 cm run to t, its one snapshot at the end."""
    return [f"particles.dx={LONG['dx']:g}", f"time.t_end={t:g}", f"output.snapshot_dt={t:g}"]


def long_measure(t):
    def measure(d, res):
        from pairing import nearest
        from speed_accuracy_metrics import hydrostatic, snapshot_fields
        if res["exit_code"] != 0:
            return dict(verdict="unstable" if res["exit_code"] == 2 else "failed")
        tank = hydrostatic(d)
        nn = nearest(snapshot_fields(d, ["pos"])[-1][1]["pos"][:, :2]) / LONG["dx"]
        share = float((nn < 0.5).mean())
        ok = (tank["error"] <= LONG["p_band"] and tank["v_spurious"] <= LONG["still"] and
              share <= LONG["clumped"])
        return dict(p_rms=f"{tank['error']:.4f}", p_max=f"{tank['p_err_max']:.4f}",
                    v_spurious=f"{tank['v_spurious']:.5f}", share_below_half_dx=f"{share:.3f}",
                    nn_min_dx=f"{nn.min():.3f}", verdict="ok" if ok else "drifts")
    return measure


def edge_overrides(deg):
    """The floor flat to the edge at x = 0, then down at deg to the domain's floor."""
    run = -EDGE["bottom"] / math.tan(math.radians(deg)) if deg < 90 else 0.0
    return [f"polygon.floor.vertices=-0.22,0;0,0;{run:.6g},{EDGE['bottom']:g}"]


def edge_measure(deg):
    def measure(d, res):
        from speed_accuracy_metrics import snapshot_fields
        s = read_series(os.path.join(d, "series.csv"))
        out = dict(rho_min=f"{s['rho_min'].min():.1f}", rho_max=f"{s['rho_max'].max():.1f}")
        if res["exit_code"] != 0:
            out["verdict"] = "unstable" if res["exit_code"] == 2 else "failed"
            return out
        v, tan = EDGE["v"], math.tan(math.radians(deg)) if deg < 90 else math.inf
        dz = min(v * v * tan * tan / G, EDGE["dz_max"])
        x_b, x_w = v * math.sqrt(2 * dz / G), dz / tan
        pos = np.concatenate([f["pos"][:, :2] for t, f, _ in snapshot_fields(d, ["pos"])
                              if t >= EDGE["t0"] - 1e-9])
        band = pos[np.abs(pos[:, 1] + dz) <= 2 * EDGE["dx"], 0]
        if band.size < 10:
            out["verdict"] = "no nappe"
            return out
        x_in = float(np.percentile(band, 5))
        a = (x_b - x_in) / (x_b - x_w)
        out.update(attach=f"{a:.3f}", dz=f"{dz:.4f}", x_in=f"{x_in:.4f}", x_b=f"{x_b:.4f}",
                   x_w=f"{x_w:.4f}", verdict="clings" if a > EDGE["clings"] else "separates")
        return out
    return measure


def sheet_overrides(v0):
    """The sheet's speed at the face."""
    return [f"inflow.top.velocity={v0:g}"]


def sheet_width(v0, z):
    """The free-falling sheet's width by continuity at depth z below the face (m)."""
    return SHEET["b0"] * v0 / np.sqrt(v0 * v0 + 2 * G * z)


def sheet_measure(v0):
    def measure(d, res):
        from speed_accuracy_metrics import snapshot_fields
        s = read_series(os.path.join(d, "series.csv"))
        lo, hi = SHEET["band"]
        dx = SHEET["dx"]
        out = dict(rho_min=f"{s['rho_min'].min():.1f}", rho_max=f"{s['rho_max'].max():.1f}",
                   b_dx=f"{sheet_width(v0, hi) / dx:.2f}")
        if res["exit_code"] != 0:
            out["verdict"] = "unstable" if res["exit_code"] == 2 else "failed"
            return out
        inside, total, widths = 0, 0, []
        for t, f, _ in snapshot_fields(d, ["pos"]):
            x, z = f["pos"][:, 0], -f["pos"][:, 1]
            m = (z >= lo) & (z <= hi) & (t >= SHEET["t0"] - 1e-9)
            if m.sum() < 2:
                continue
            inside += int((np.abs(x[m]) <= sheet_width(v0, z[m]) / 2 + dx).sum())
            total += int(m.sum())
            widths.append((x[m].max() - x[m].min() + dx) / sheet_width(v0, 0.5 * (lo + hi)))
        if not total:
            out["verdict"] = "no sheet"
            return out
        share = 1.0 - inside / total
        out.update(outside=f"{share:.3f}", width_rel=f"{float(np.median(widths)):.2f}",
                   verdict="breaks" if share > SHEET["broken"] else "holds")
        return out
    return measure


def gap_measure(n):
    def measure(d, res):
        s = read_series(os.path.join(d, "series.csv"))
        t, vol = s["time"], -s["V_slot"]  # the gauge counts the downward flow as negative
        w = n * GAP["dx"]
        head = GAP["depth"] - vol / GAP["width"]
        m = t >= GAP["t0"]
        out = dict(particles_through=round(vol[-1] / GAP["dx"] ** 2))
        if m.sum() > 2 and t[-1] >= GAP["t0"] + 0.05:
            law = float(np.trapz(w * np.sqrt(2 * G * np.maximum(head[m], 0)), t[m]))
            out["cd"] = f"{(vol[-1] - np.interp(GAP['t0'], t, vol)) / law:.4f}"
        return out
    return measure


def film_measure(n):
    def measure(d, res):
        from pairing import nearest
        from speed_accuracy_metrics import snapshot_fields
        s = read_series(os.path.join(d, "series.csv"))
        dx = FILM["dx"]
        snaps = [(t, f["pos"][:, :2]) for t, f, _ in snapshot_fields(d, ["pos"])]
        nn = [nearest(x) / dx for _, x in snaps]
        share = max(float((v < 0.5).mean()) for v in nn)
        gap = float(np.diff(np.sort(snaps[-1][1][:, 0])).max()) / dx
        ok = res["exit_code"] == 0 and share <= FILM["clumped"]
        return dict(nn_min_dx=f"{min(v.min() for v in nn):.3f}", share_below_half_dx=f"{share:.3f}",
                    gap_max_dx=f"{gap:.2f}", rho_min=f"{s['rho_min'].min():.2f}",
                    rho_max=f"{s['rho_max'].max():.2f}", verdict="ok" if ok else "clumps")
    return measure


# each mode: its family, its overrides for the value n, its measure and its output cadence
MODES = dict(gap=(GAP, gap_overrides, gap_measure, []),
             film=(FILM, film_overrides, film_measure, ["output.snapshot_dt=0.05"]),
             plate=(PLATE, plate_overrides, plate_measure, ["output.snapshot_dt=0.5"]),
             jet=(JET, jet_overrides, jet_measure, []),
             long=(LONG, long_overrides, long_measure, []),
             edge=(EDGE, edge_overrides, edge_measure, []),
             sheet=(SHEET, sheet_overrides, sheet_measure, []))


def jobs(mode, point=None, variant=None):
    fam, over, meas, snap = MODES[mode]
    return [dict(variant=v, **{fam["param"]: n}, scene=fam["scene"], measure=meas(n),
                 overrides=over(n) + snap + ov, tag=f"{v.replace(' ', '_')}_{n}")
            for v, ov in fam["variants"] for n in fam["values"]
            if (point is None or n == point) and (variant is None or v == variant)]


def run(job, binary, out):
    res = {k: job[k] for k in ("variant", "w_dx", "t_dx", "plate_dx", "v_jet", "t_end", "theta_deg", "v0") if k in job}
    res.update(smap.run_case(binary, job["scene"], job["overrides"],
                             os.path.join(out, "runs", job["tag"]), job["measure"]))
    return res


def relative_cd(rows):
    """Each gap run's Cd over the widest slot's of the same settings (where both have one and
    the widest ran to the end)."""
    widest = str(max(GAP["values"]))
    for r in rows:
        ref = next((q for q in rows if q["variant"] == r["variant"] and str(q["w_dx"]) == widest
                    and q["status"] == "stable" and q.get("cd")), None)
        r["cd_rel"] = f"{float(r['cd']) / float(ref['cd']):.3f}" if r.get("cd") and ref else ""


# each mode's figure (two panels: the keys), its x label, title and reference lines
# (panel, y, label), and the columns of its printed table
VIEW = dict(
    gap=dict(keys=("cd", "t_reached"), xlabel="slot width w / dx", logx=False, logy=False,
             title="2-D slot draining to 0.3 s",
             refs=[(0, CD_THIN_PLATE, "pi/(pi+2) = 0.611")],
             cols=["cd", "cd_rel", "particles_through"]),
    film=dict(keys=("share_below_half_dx", "gap_max_dx"), xlabel="sheet thickness t / dx", logx=False, logy=False,
              title="2-D sheet on a slope of 0.3 to 0.4 s",
              refs=[(0, FILM["clumped"], ""), (1, 2 * FILM["h_factor"], "")],
              cols=["nn_min_dx", "share_below_half_dx", "gap_max_dx", "rho_min", "rho_max",
                    "verdict"]),
    plate=dict(keys=("v_spurious", "t_reached"), xlabel="plate thickness t / dx", logx=True, logy=True,
               title="2-D still water 0.2 m | 0.1 m deep across a plate, to 0.5 s",
               refs=[(0, PLATE["still"], "1 %: the tank's band")],
               cols=["v_spurious", "v_max_run", "crossed", "rho_min", "rho_max", "verdict"]),
    jet=dict(keys=("p_mean_rel", "t_reached"), xlabel="jet speed V (m/s)", logx=True, logy=False,
             title="2-D jet on a floor, b = 4 cm, 0.12 m fall",
             refs=[(0, 1.0, "1/2 rho Vi^2")],
             cols=["p_mean_rel", "p_std_rel", "p_peak_hammer", "c0", "rho_min", "rho_max",
                   "verdict"]),
    long=dict(keys=("p_rms", "share_below_half_dx"), xlabel="simulated time t (s)", logx=True, logy=True,
              title="2-D still tank, H = 0.3 m at dx = 2 cm",
              refs=[(0, LONG["p_band"], "5 %: the tank's band"), (1, LONG["clumped"], "")],
              labels={"share_below_half_dx": "share within dx/2 of another (end)"},
              cols=["p_rms", "p_max", "v_spurious", "share_below_half_dx", "nn_min_dx", "verdict"]),
    sheet=dict(keys=("outside", "width_rel"), xlabel="sheet speed at the face V0 (m/s)", logx=True,
               logy=False, title="2-D sheet b0 = 4 cm falling freely, 0.35-0.45 m below the face",
               refs=[(0, SHEET["broken"], "5 %"), (1, 1.0, "b(z) by continuity")],
               cols=["b_dx", "outside", "width_rel", "rho_min", "rho_max", "verdict"]),
    edge=dict(keys=("attach", "t_reached"), xlabel="slope below the edge theta (degrees)", logx=False,
              logy=False, title="2-D sheet d = 2.4 cm at 2 m/s off a convex edge, to 0.5 s",
              refs=[(0, 0.0, "0: the ballistic nappe"), (0, 1.0, "1: on the slope")],
              cols=["attach", "dz", "x_in", "x_b", "x_w", "rho_min", "rho_max", "verdict"]))
LABELS = {"cd": "Cd (exit 2: to the stop)", "t_reached": "time reached (s)",
          "share_below_half_dx": "share within dx/2 of another (most)",
          "gap_max_dx": "largest gap along the slope / dx (end)",
          "v_spurious": "largest speed over 0.3-0.5 s / sqrt(gH)",
          "p_rms": "RMS interior pressure error (end)",
          "p_mean_rel": "stagnation pressure / (1/2 rho Vi^2), mean",
          "p_std_rel": "its standard deviation / (1/2 rho Vi^2)",
          "attach": "attachment a of the nappe's lower surface",
          "outside": "share outside the sheet b(z)/2 + dx",
          "width_rel": "width (x range + dx) / b(z), median"}


def plot(mode, rows, path):
    import matplotlib
    import matplotlib.ticker
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fam, view = MODES[mode][0], VIEW[mode]
    fig, axes = plt.subplots(1, 2, figsize=(8.4, 3.4))
    for i, (v, _) in enumerate(fam["variants"]):
        pts = [r for r in rows if r["variant"] == v]
        for ax, k in zip(axes, view["keys"]):
            # a point without the measure (a run that stopped) breaks the line: no value is
            # drawn between its neighbours
            xy = [(float(r[fam["param"]]), float(r[k]) if r.get(k) else math.nan) for r in pts]
            if all(math.isnan(y) for _, y in xy):
                continue
            ax.plot(*zip(*xy), "-", color=f"C{i}", label=v, alpha=0.7)
            for (xv, yv), r in zip(xy, pts):
                bad = r["status"] != "stable"
                ax.plot(xv, yv, "x" if bad else "o", color=f"C{i}", ms=8 if bad else 5,
                        mew=2)
    for panel, y, text in view["refs"]:
        axes[panel].axhline(y, color="k", lw=0.8, ls="--")
        if text:
            axes[panel].annotate(text, (fam["values"][0], y), textcoords="offset points",
                                 xytext=(0, 3), fontsize=7)
    for ax, k in zip(axes, view["keys"]):
        ax.set_xlabel(view["xlabel"])
        ax.set_ylabel(view.get("labels", {}).get(k, LABELS[k]), fontsize=8)
        ax.grid(alpha=0.3)
        if view["logx"]:
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xticks(fam["values"])
        ax.set_xticklabels([f"{v:g}" for v in fam["values"]])
    if view["logy"]:
        axes[0].set_yscale("log")
    axes[1].legend(fontsize=7)
    fig.suptitle(view["title"] + ": o exit 0, x exit 2", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def table(mode, rows):
    fam, cols = MODES[mode][0], VIEW[mode]["cols"]
    print(f"{'variant':24s} {fam['param']:>8} {'status':>8} {'t':>7} " +
          " ".join(f"{c:>10s}" for c in cols))
    for r in rows:
        print(f"{r['variant']:24s} {r[fam['param']]:>8} {r['status']:>8} "
              f"{float(r.get('t_reached') or 'nan'):7.3f} " +
              " ".join(f"{str(r.get(c, '')):>10s}" for c in cols))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", choices=tuple(MODES), required=True)
    ap.add_argument("--binary", default=os.path.join(smap.ROOT, "inletsph"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(smap.ROOT, "out", "stability_map"))
    ap.add_argument("--figdir", default=os.path.join(smap.ROOT, "docs", "figures"))
    ap.add_argument("--plot-only", action="store_true")
    ap.add_argument("--point", type=float, help="run only this value (w, t in dx) and print its row")
    ap.add_argument("--variant", help="with --point: the variant's name (default: the first)")
    a = ap.parse_args(argv)
    if a.point is not None:
        fam = MODES[a.mode][0]
        todo = jobs(a.mode, a.point, a.variant or fam["variants"][0][0])
        if not todo:
            ap.error(f"no point {a.point} of variant '{a.variant}' in mode {a.mode}")
        res = run(todo[0], a.binary, a.out)
        for k in FIELDS[a.mode]:
            print(f"{k}={res.get(k, '')}")
        return 0
    name = f"stability_{a.mode}"
    csv_out = os.path.join(a.out, name + ".csv")
    os.makedirs(a.out, exist_ok=True)
    if not a.plot_only:
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as ex:
            rows = list(ex.map(lambda j: run(j, a.binary, a.out), jobs(a.mode)))
    else:
        rows = smap.read_csv(csv_out)
    if a.mode == "gap":
        relative_cd(rows)
    smap.write_csv(rows, csv_out, FIELDS[a.mode])
    os.makedirs(a.figdir, exist_ok=True)
    shutil.copy(csv_out, os.path.join(a.figdir, name + ".csv"))
    plot(a.mode, rows, os.path.join(a.figdir, name + ".png"))
    table(a.mode, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
