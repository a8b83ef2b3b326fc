#!/usr/bin/python3
"""Collect the validations' RESULT lines into the tables of docs/validation.md.

    scripts/validation_report.py --run [--doc FILE]         run every tests/bin/validate_*
                                                            (built by make), one at a time
    scripts/validation_report.py LOGFILE... [--doc FILE]    read saved output instead

Each validation prints, besides its human lines, one line per checked quantity
(tests/validate_util.h, vu_check):

    RESULT validate_dambreak front_unshifted_max 0.211 band=report unit=- pass=1

In FILE (default docs/validation.md) the script rewrites every block between
<!-- results: validate_NAME --> and <!-- /results --> with a Markdown table of that
validation's results (quantity, value, band, pass), and the text between <!-- results-meta -->
and <!-- /results-meta --> with the date, `uname -m`, the CPU model and the command; the rest
of the file is left as it is. With log files the date is the newest log's modification date
and the machine is this one. Exit 1 if any result failed, if a validation run by --run exited
non-zero, or if a marker's validation produced no results; 2 on a usage error.
"""
import argparse
import datetime
import os
import platform
import re
import shlex
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
RESULT = re.compile(r"^RESULT (\S+) (\S+) (\S+) band=(\S+) unit=(\S+) pass=([01])\s*$")
BLOCK = re.compile(r"(<!-- results: (\S+) -->)(.*?)(<!-- /results -->)", re.S)
META = re.compile(r"(<!-- results-meta -->)(.*?)(<!-- /results-meta -->)", re.S)


def parse(lines, results):
    """Add the RESULT lines among `lines` to results: {validation: {quantity: row}}, in the
    order first seen (a quantity seen again, as in a log of two runs, keeps the last row)."""
    for line in lines:
        m = RESULT.match(line)
        if m:
            name, quantity, value, band, unit, ok = m.groups()
            results.setdefault(name, {})[quantity] = dict(value=value, band=band, unit=unit, ok=ok == "1")


def run_all(results):
    """Run each tests/bin/validate_* from the repository root, echoing its output; returns the
    names of those that exited non-zero."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    bindir = os.path.join(ROOT, "tests", "bin")
    names = sorted(n for n in os.listdir(bindir) if n.startswith("validate_")) if os.path.isdir(bindir) else []
    if not names:
        sys.exit("validation_report.py: no tests/bin/validate_* (run make first)")
    failed = []
    for n in names:
        print("=== %s" % n, flush=True)
        p = subprocess.Popen([os.path.join("tests", "bin", n)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        lines = []
        for line in p.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            lines.append(line)
        if p.wait() != 0:
            failed.append(n)
        parse(lines, results)
    return failed


def cpu_model():
    """The CPU's model name from /proc/cpuinfo (the machine class), or platform's guess."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def meta_line(date, args):
    """The meta line; the command is this script from the repository root with args."""
    command = " ".join(["scripts/validation_report.py"] + [shlex.quote(a) for a in args])
    return "Results of %s on %s, %s (%d CPUs): `%s`." % (
        date, platform.machine(), cpu_model(), os.cpu_count() or 0, command)


def table(rows):
    """The Markdown table of one validation's results."""
    out = ["| quantity | value | band | pass |", "|---|---|---|---|"]
    for q, r in rows.items():
        value = r["value"] if r["unit"] == "-" else "%s %s" % (r["value"], r["unit"])
        if r["band"] == "report":
            band, ok = "(reported)", "–"
        else:
            op = re.match(r"[<>=]+", r["band"]).group(0)
            band, ok = "%s %s" % (op, r["band"][len(op):]), "yes" if r["ok"] else "**no**"
        out.append("| `%s` | %s | %s | %s |" % (q, value, band, ok))
    return "\n".join(out)


def keep_newlines(old, new):
    """new, with the line breaks old had at its start and end (markers on lines of their own)."""
    return ("\n" if old.startswith("\n") else "") + new + ("\n" if old.endswith("\n") else "")


def rewrite(text, results, meta):
    """text with its result blocks and meta line replaced; returns (text, validations without
    results)."""
    missing = []

    def block(m):
        name = m.group(2)
        if not results.get(name):
            missing.append(name)
            return m.group(0)
        return m.group(1) + keep_newlines(m.group(3), table(results[name])) + m.group(4)

    text = BLOCK.sub(block, text)
    text = META.sub(lambda m: m.group(1) + keep_newlines(m.group(2), meta) + m.group(3), text)
    return text, missing


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--run", action="store_true", help="run every tests/bin/validate_*")
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation.md"), help="the file to update")
    ap.add_argument("logs", nargs="*", metavar="LOGFILE", help="saved output of the validations")
    a = ap.parse_args()
    if a.run == bool(a.logs):
        ap.error("give --run or log files (not both)")
    results, exit_failed = {}, []
    if a.run:
        exit_failed = run_all(results)
        date = datetime.date.today().isoformat()
    else:
        for path in a.logs:
            with open(path, errors="replace") as f:
                parse(f, results)
        date = datetime.date.fromtimestamp(max(os.path.getmtime(p) for p in a.logs)).isoformat()
    with open(a.doc) as f:
        text = f.read()
    if not BLOCK.search(text):
        sys.exit("validation_report.py: %s has no <!-- results: validate_NAME --> block" % a.doc)
    new, missing = rewrite(text, results, meta_line(date, sys.argv[1:]))
    if new != text:
        with open(a.doc, "w") as f:
            f.write(new)
    failed = ["%s %s" % (n, q) for n in results for q, r in results[n].items() if not r["ok"]]
    named = set(m.group(2) for m in BLOCK.finditer(text))
    for n in sorted(set(results) - named):
        print("validation_report.py: note: no block for %s in %s" % (n, a.doc), file=sys.stderr)
    for what, items in (("failed", failed), ("exited non-zero", exit_failed), ("no results", missing)):
        if items:
            print("validation_report.py: %s: %s" % (what, ", ".join(items)), file=sys.stderr)
    n = sum(len(r) for r in results.values())
    print("validation_report.py: %d results of %d validations, %d failed; %s %s" % (
        n, len(results), len(failed), a.doc, "updated" if new != text else "unchanged"), file=sys.stderr)
    return 1 if failed or exit_failed or missing else 0


if __name__ == "__main__":
    sys.exit(main())
