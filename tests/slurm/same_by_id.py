#!/usr/bin/python3
"""same_by_id.py A.h5 B.h5: two snapshots or checkpoints hold the same content, particles
matched by id (a file's row order follows the rank map of the run that wrote it).

Compares every dataset (rows reordered by /particles/id where a dataset has one row per
particle) and every attribute, bit for bit (NaN equal to NaN). Prints what differs. Exit
status 0 same, 1 different, 2 unreadable."""
import sys

import numpy as np

try:
    import h5py
except ImportError:
    print("same_by_id: h5py is missing (python3-h5py)", file=sys.stderr)
    sys.exit(2)


def same(x, y):
    return x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f")


def compare(a, b, path, order, bad):
    compare_attrs(a, b, path, bad)
    if set(a.keys()) != set(b.keys()):
        bad.append("%s members %s / %s" % (path, sorted(a.keys()), sorted(b.keys())))
        return
    if "id" in a and isinstance(a["id"], h5py.Dataset):
        order = (np.argsort(a["id"][()], kind="stable"), np.argsort(b["id"][()], kind="stable"))
    for k in a:
        if isinstance(a[k], h5py.Group):
            compare(a[k], b[k], path + k + "/", None, bad)
            continue
        x, y = a[k][()], b[k][()]
        compare_attrs(a[k], b[k], path + k, bad)
        if order is not None and x.ndim and y.ndim and len(x) == len(order[0]) and len(y) == len(order[1]):
            x, y = x[order[0]], y[order[1]]
        if not same(np.asarray(x), np.asarray(y)):
            bad.append(path + k)


def compare_attrs(a, b, path, bad):
    for k in set(a.attrs) | set(b.attrs):
        if k not in a.attrs or k not in b.attrs or not same(np.asarray(a.attrs[k]), np.asarray(b.attrs[k])):
            bad.append("%s attribute %s" % (path, k))


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        fa, fb = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
    except OSError as e:
        print("same_by_id: %s" % e, file=sys.stderr)
        return 2
    bad = []
    compare(fa, fb, "/", None, bad)
    if bad:
        print("same_by_id: %s and %s differ: %s" % (sys.argv[1], sys.argv[2], ", ".join(bad[:12])))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
