#!/usr/bin/python3
"""Readers shared by the plotting and study scripts: a run's series.csv and its snapshots.

As a command, prints columns of a run's series as a table:
    scripts/inletsph_series.py RUN [COLUMN ...]     (no column: the list of column names)

series.csv (src/csvlog.c): '#' comment lines, a header of column names, one row per
csv_dt; every value in SI units (the units are in a comment line).
Snapshots: RUNDIR/snap_<step>.h5, root attribute time (s), datasets /particles/<field>
and, for runs with grates, /grids/pond_<grate> (src/snapshot.h).
params.ini: the run's fully resolved scene (src/run.c), values with their units and comments.
"""
import configparser
import csv
import glob
import os

import numpy as np


def read_series(path):
    """Columns of a series.csv as numpy arrays, by name."""
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    r = list(csv.DictReader(rows))
    return {k: np.array([float(x[k]) for x in r]) for k in r[0].keys()}


def read_params(run):
    """A run's params.ini as (ConfigParser, num), num(section, key) the value's number in SI
    (the resolved file writes SI values; a unit word or comment after it is dropped)."""
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",), strict=False)
    cp.read(os.path.join(run, "params.ini"))

    def num(sec, key):
        return float(cp[sec][key].split(";")[0].split()[0])

    return cp, num


def snapshots(run):
    """(time, path) of every snapshot of a run, in time order (needs h5py)."""
    import h5py

    out = []
    for p in glob.glob(os.path.join(run, "snap_*.h5")):
        with h5py.File(p, "r") as f:
            out.append((float(f.attrs["time"]), p))
    return sorted(out)


def rate(t, v, t0, half):
    """Mean rate of the cumulative series v(t) over [t0 - half, t0 + half] (clipped to the data)."""
    a, b = max(t[0], t0 - half), min(t[-1], t0 + half)
    if b <= a:
        return float("nan")
    return (np.interp(b, t, v) - np.interp(a, t, v)) / (b - a)


def main(argv):
    """Print the named columns of RUN/series.csv (or the column names), one row per line."""
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.split("\n\n")[1].strip())
        return 0 if len(argv) >= 2 else 1
    path = argv[1] if argv[1].endswith(".csv") else os.path.join(argv[1], "series.csv")
    s = read_series(path)
    cols = argv[2:]
    if not cols:
        print(" ".join(s.keys()))
        return 0
    bad = [c for c in cols if c not in s]
    if bad:
        print(f"{path}: no column {', '.join(bad)} (columns: {' '.join(s.keys())})")
        return 1
    print(" ".join(f"{c:>14}" for c in cols))
    for i in range(len(s[cols[0]])):
        print(" ".join(f"{s[c][i]:14.6g}" for c in cols))
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main(sys.argv))
