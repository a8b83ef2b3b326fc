#!/usr/bin/python3
"""HEC-22 (FHWA HEC-22, 3rd ed.) gutter and grate-inlet equations in SI units, as functions
another script can import. Source of every equation and constant:
tests/data/hec22_equations.md (sections 1.1-1.7), which names the primary sources.

    import hec22
    Q = hec22.gutter_flow(n, Sx, SL, T)                  # eq. 4-2, m3/s
    E = hec22.on_grade(n=0.013, Sx=0.05, SL=0.02, T=1.2, L=0.6, W=0.6, grate="P-50")

Command line:
    scripts/hec22.py --check          verify the functions against the numbers worked by hand
                                      in tests/data/hec22_worked_examples.csv (and
                                      runs/street.ini); exit 1 on a failure
    scripts/hec22.py --scene SL [n Sx T]   print the approach of studies/hec22_on_grade/hec22_on_grade.ini at a
                                      slope SL (velocity for the -P overrides) and HEC-22's E

numpy only (matplotlib is not needed here).
"""
import csv
import math
import os
import sys

import numpy as np

G = 9.81  # m/s2

# Eq. 4-2 (modified Manning / Izzard): Q = (KU_GUTTER/n) Sx^1.67 SL^0.5 T^2.67, SI
KU_GUTTER = 0.376
# Eq. 4-18 frontal interception Rf = 1 - KU_RF (V - Vo), SI
KU_RF = 0.295
# Eq. 4-19 side interception Rs = 1 / (1 + KU_RS V^1.8 / (Sx L^2.3)), SI
KU_RS = 0.0828
# Eq. 4-26 weir and 4-27 orifice (grate in sag), SI
CW_SAG = 1.66
CO_SAG = 0.67

_HERE = os.path.dirname(os.path.abspath(__file__))
SPLASH_CSV = os.path.join(_HERE, "..", "tests", "data", "hec22_splashover_coefficients.csv")
WORKED_CSV = os.path.join(_HERE, "..", "tests", "data", "hec22_worked_examples.csv")


# ----------------------------------------------------------------------------------- gutter
def gutter_flow(n, Sx, SL, T):
    """Eq. 4-2: gutter flow Q (m3/s) of a spread T (m) on a uniform cross slope Sx, longitudinal
    slope SL, Manning n."""
    return KU_GUTTER / n * Sx ** 1.67 * SL ** 0.5 * T ** 2.67


def spread(n, Sx, SL, Q):
    """Eq. 4-2 solved for the spread T (m) of a flow Q (m3/s)."""
    return (Q * n / (KU_GUTTER * Sx ** 1.67 * SL ** 0.5)) ** (1.0 / 2.67)


def gutter_depth(Sx, T):
    """Depth at the curb d = T Sx (m)."""
    return T * Sx


def gutter_area(Sx, T):
    """Triangular flow area A = T^2 Sx / 2 (m2)."""
    return 0.5 * T * T * Sx


def gutter_velocity(n, Sx, SL, T):
    """Mean approach velocity V = Q / A (m/s), as HEC-22 and SWMM use it."""
    return gutter_flow(n, Sx, SL, T) / gutter_area(Sx, T)


# ------------------------------------------------------------------------------ on grade
def frontal_ratio(W, T):
    """Eq. 4-16, uniform cross slope: Eo = 1 - (1 - W/T)^2.67 (1 when the spread is no wider
    than the grate)."""
    r = np.clip(1.0 - np.asarray(W, float) / np.asarray(T, float), 0.0, 1.0)
    return 1.0 - r ** 2.67


def frontal_ratio_composite(W, T, Sw, Sx):
    """Eq. 4-4, composite (depressed) gutter of width W and slope Sw next to a cross slope Sx."""
    a = Sw / Sx
    return 1.0 / (1.0 + a / ((1.0 + a / (T / W - 1.0)) ** 2.67 - 1.0))


def _read_csv(path):
    """The rows of a CSV of tests/data ('#' lines skipped) as dicts of strings."""
    with open(path) as f:
        return list(csv.DictReader([ln for ln in f if not ln.startswith("#")]))


def splash_table(path=SPLASH_CSV):
    """The cubic-fit coefficients of Chart 5B (SWMM 5.2.4 via hec22_equations.md 1.4): a dict
    grate name -> row (floats where numeric). Names are the CSV's, e.g. 'P-50 (P-1-7/8)'."""
    rows = {}
    for r in _read_csv(path):
        rows[r["grate"]] = {k: (v if k == "grate" else float(v)) for k, v in r.items()}
    return rows


def _grate_row(grate, table=None):
    table = table or splash_table()
    if grate in table:
        return table[grate]
    hits = [k for k in table if k.split(" ")[0] == grate or k.startswith(grate + " ")]
    if len(hits) != 1:
        raise KeyError("grate %r: one of %s" % (grate, ", ".join(table)))
    return table[hits[0]]


def splash_over_velocity(grate, L, table=None):
    """Vo (m/s) of a grate of length L (m) from the cubic fit Vo = a + b L - c L^2 + d L^3
    (SI coefficients of the CSV). grate: a CSV name or its first word ('P-50', 'P-30',
    'Reticuline', ...). Valid over the chart range, L ~ 0.3-1.2 m."""
    r = _grate_row(grate, table)
    L = np.asarray(L, float)
    return r["alpha_SI"] + r["beta_SI"] * L - r["gamma_SI"] * L ** 2 + r["eta_SI"] * L ** 3


def splash_over_velocity_us(grate, L_ft, table=None):
    """The same fit in its own US units (L in ft, Vo in ft/s), as SWMM evaluates it."""
    r = _grate_row(grate, table)
    L = np.asarray(L_ft, float)
    return r["alpha_US"] + r["beta_US"] * L - r["gamma_US"] * L ** 2 + r["eta_US"] * L ** 3


def frontal_interception(V, Vo):
    """Eq. 4-18: Rf = 1 - 0.295 (V - Vo) for V > Vo, else 1 (clipped at 0 for very fast flow)."""
    V = np.asarray(V, float)
    return np.clip(np.where(V > Vo, 1.0 - KU_RF * (V - Vo), 1.0), 0.0, 1.0)


def side_interception(V, Sx, L):
    """Eq. 4-19: Rs = 1 / (1 + 0.0828 V^1.8 / (Sx L^2.3))."""
    return 1.0 / (1.0 + KU_RS * np.asarray(V, float) ** 1.8 / (Sx * L ** 2.3))


def efficiency(Eo, Rf, Rs):
    """Eq. 4-21: E = Rf Eo + Rs (1 - Eo)."""
    return Rf * Eo + Rs * (1.0 - Eo)


def on_grade(n, Sx, SL, T, L, W, grate="P-50", V=None, Eo=None):
    """Everything of a grate on grade in a uniform gutter, as a dict: Q, d, A, V, Eo, Vo, Rf,
    Rs, E. V and Eo may be given (a measured approach) instead of the eq. 4-2 values."""
    Q = gutter_flow(n, Sx, SL, T)
    V = gutter_velocity(n, Sx, SL, T) if V is None else V
    Eo = frontal_ratio(W, T) if Eo is None else Eo
    Vo = float(splash_over_velocity(grate, L))
    Rf = float(frontal_interception(V, Vo))
    Rs = float(side_interception(V, Sx, L))
    return dict(Q=Q, T=T, d=gutter_depth(Sx, T), A=gutter_area(Sx, T), V=float(V), Eo=float(Eo),
                Vo=Vo, Rf=Rf, Rs=Rs, E=float(efficiency(Eo, Rf, Rs)))


# ---------------------------------------------------------------------------------- sag
def sag_perimeter(L, W, curb=True):
    """Weir perimeter P (m): L + 2W for a grate against a curb, 2(L + W) away from one."""
    return L + 2.0 * W if curb else 2.0 * (L + W)


def sag_area(L, W, open_ratio):
    """Clear opening area A = L W (opening ratio) (m2)."""
    return L * W * open_ratio


def sag_weir(d, P):
    """Eq. 4-26: Qw = 1.66 P d^1.5 (m3/s), d the mean depth over the grate (m)."""
    return CW_SAG * P * np.asarray(d, float) ** 1.5


def sag_orifice(d, A):
    """Eq. 4-27: Qo = 0.67 A sqrt(2 g d) (m3/s)."""
    return CO_SAG * A * np.sqrt(2.0 * G * np.asarray(d, float))


def sag_transition_depth(A, P):
    """Depth where weir and orifice give the same flow (m):
    Cw P d^1.5 = Co A sqrt(2 g d)  <=>  d = Co sqrt(2g) A / (Cw P) = 1.79 A/P."""
    return CO_SAG * math.sqrt(2.0 * G) / CW_SAG * A / P


def sag_flow(d, P, A, rule="swmm"):
    """Captured flow of a grate in sag at depth d: rule 'swmm' = weir up to 1.79 A/P, orifice
    above (SWMM); 'lesser' = min(weir, orifice) at every depth (Bentley). The two are equal."""
    d = np.asarray(d, float)
    qw, qo = sag_weir(d, P), sag_orifice(d, A)
    if rule == "lesser":
        return np.minimum(qw, qo)
    return np.where(d <= sag_transition_depth(A, P), qw, qo)


# ------------------------------------------------------------------------------ the scene
def scene_approach(SL, n=0.013, Sx=0.05, T=1.2, L=0.6, W=0.6, grate="P-50"):
    """studies/hec22_on_grade/hec22_on_grade.ini's nominal approach at slope SL and HEC-22's E for it."""
    return on_grade(n, Sx, SL, T, L, W, grate)


# -------------------------------------------------------------------------------- checks
def _check():
    """Each line: what, computed, expected, tolerance. Expected values are the numbers of
    tests/data/hec22_worked_examples.csv (hec22_equations.md worked by hand), with the
    tolerance their printed rounding allows:
    - its Vo table (2 decimals): +-0.0055 m/s. The table is the CSV's 3-decimal column
      rounded again (Tilt bar 30 at 1.2 m: fit 2.2046, CSV 2.205, table 2.21), so half a
      unit of each rounding;
    - the CSV's 3-decimal Vo columns: +-0.0005 m/s; the CSV's SI coefficients against its
      US ones converted (5-decimal coefficients): +-2e-5 m/s;
    - the 1.79 of the sag transition (2 decimals): +-0.005;
    - the approach worked by hand in the header of runs/street.ini: Q = 0.0218 (+-0.00005),
      V = 0.545 = 0.0218/0.04 computed from the rounded Q, so +-0.00175 (0.00005/0.04 + 0.0005).
    Identities (weir = orifice at the transition, limits of Eo, Rf, E) to round-off."""
    fails = 0
    rows = []
    tab = splash_table()
    worked = _read_csv(WORKED_CSV)
    # hec22_equations.md 1.4 table: Vo at L = 0.6 / 0.9 / 1.2 m, 2 decimals
    for w in worked:
        if w["quantity"] != "splash_over_velocity":
            continue
        name, L, e = w["grate"], float(w["L_m"]), float(w["value"])
        rows.append(("Vo %s L=%.1f m (worked table)" % (name, L),
                     float(splash_over_velocity(name, L, tab)), e, 0.0055 + 1e-9))
        rows.append(("Vo %s L=%.1f m (CSV 3 decimals)" % (name, L),
                     float(splash_over_velocity(name, L, tab)), tab[name]["Vo_SI_L%.1fm" % L],
                     0.0005 + 1e-9))
        # the SI coefficients are the exact conversion of the US fit (CSV gives 5 decimals)
        us = float(splash_over_velocity_us(name, L / 0.3048, tab)) * 0.3048
        rows.append(("Vo %s L=%.1f m SI fit = US fit converted" % (name, L),
                     float(splash_over_velocity(name, L, tab)), us, 2e-5))
    # sag transition constant 1.79 (hec22_equations.md 1.7), and weir = orifice there
    c = [float(w["value"]) for w in worked if w["quantity"] == "sag_transition_constant"][0]
    A, P = 0.252, sag_perimeter(0.6, 0.6)
    rows.append(("sag transition / (A/P) = %.2f" % c, sag_transition_depth(A, P) / (A / P), c, 0.005))
    dt = sag_transition_depth(A, P)
    rows.append(("weir = orifice at the transition", float(sag_weir(dt, P)), float(sag_orifice(dt, A)), 1e-12))
    rows.append(("P = L + 2W at a curb (0.6 x 0.6)", P, 1.8, 1e-12))
    # runs/street.ini header: n 0.016, Sx 0.02, SL 0.01, T 2 m -> Q 0.0218, d 0.04, A 0.04, V 0.545
    q = gutter_flow(0.016, 0.02, 0.01, 2.0)
    rows.append(("eq. 4-2 Q (street.ini header)", q, 0.0218, 0.00005))
    rows.append(("d = T Sx (street.ini header)", gutter_depth(0.02, 2.0), 0.04, 1e-12))
    rows.append(("A = T^2 Sx/2 (street.ini header)", gutter_area(0.02, 2.0), 0.04, 1e-12))
    rows.append(("V = Q/A (street.ini header)", gutter_velocity(0.016, 0.02, 0.01, 2.0), 0.545, 0.00175))
    rows.append(("spread(Q) inverts eq. 4-2", spread(0.016, 0.02, 0.01, q), 2.0, 1e-9))
    # limits of the on-grade terms that follow from their forms
    rows.append(("Eo(W = T) = 1", float(frontal_ratio(0.6, 0.6)), 1.0, 1e-12))
    rows.append(("Eo(W/T = 0.5) = 1 - 0.5^2.67", float(frontal_ratio(0.6, 1.2)), 1 - 0.5 ** 2.67, 1e-12))
    rows.append(("Rf(V <= Vo) = 1", float(frontal_interception(1.0, 2.47)), 1.0, 0))
    rows.append(("Rf(V = Vo + 1) = 1 - 0.295", float(frontal_interception(3.47, 2.47)), 0.705, 1e-12))
    rows.append(("E(Eo = 1) = Rf", float(efficiency(1.0, 0.8, 0.1)), 0.8, 1e-12))
    w = max(len(r[0]) for r in rows)
    for what, got, exp, tol in rows:
        ok = abs(got - exp) <= tol
        fails += not ok
        print("%-*s %10.5f  expected %10.5f  tol %.1e  %s" % (w, what, got, exp, tol, "ok" if ok else "FAIL"))
    print("hec22.py --check: %d of %d passed" % (len(rows) - fails, len(rows)))
    return 1 if fails else 0


def _scene(argv):
    SL = float(argv[0])
    n = float(argv[1]) if len(argv) > 1 else 0.013
    Sx = float(argv[2]) if len(argv) > 2 else 0.05
    T = float(argv[3]) if len(argv) > 3 else 1.2
    r = scene_approach(SL, n, Sx, T)
    print("n %g Sx %g SL %g T %g m: Q %.4f m3/s (%.1f l/s), d %.4f m, A %.4f m2, V %.3f m/s" %
          (n, Sx, SL, T, r["Q"], 1e3 * r["Q"], r["d"], r["A"], r["V"]))
    print("P-50, L 0.6 m: Vo %.3f m/s, Eo %.4f, Rf %.4f, Rs %.4f, E %.4f" % (r["Vo"], r["Eo"], r["Rf"], r["Rs"], r["E"]))
    v = "%.3f" % r["V"]
    print("overrides: -P street.main.sl=%g " % SL +
          " ".join("-P fluid.g%d.velocity=%s,0,0 -P inflow.g%d.velocity=%s" % (k, v, k, v) for k in range(3)))
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--check":
        sys.exit(_check())
    if len(sys.argv) > 2 and sys.argv[1] == "--scene":
        sys.exit(_scene(sys.argv[2:]))
    print(__doc__)
    sys.exit(0)
