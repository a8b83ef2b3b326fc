#!/bin/sh
# The paper's three cases (runs/case1_baseline.ini, case2_blocked.ini, case3_tapered.ini) to
# 6 s, then the tables docs/inlets.md gives and the figures of this folder:
#   - scripts/inlet_table.py: the volume down through the grate by 0.75 / 1.5 / 3 / 6 s, the
#     front-half share, the ponding over the opening over 2-3 s, E over 2-6 s;
#   - scripts/inlet_budget.py: E, front share and storage change per second;
#   - scripts/grate_gap_flow.py: fill, depth and Cd of the gaps that carry the flow
#     (0.5-1.5 s and 4-6 s);
#   - capture_cases.png (scripts/plot_capture.py) and ponding_case1.png
#     (scripts/plot_ponding_map.py, case 1 at 0.75 and 1.5 s).
#   studies/paper_cases/run.sh [OUTDIR [-P section.key=value ...]]
#       default out/paper_cases; the -P overrides go to all three (e.g. -P particles.dx=0.005
#       -P time.t_end=1.5 for the 5 mm runs). The cases run one after the other on
#       INLETSPH_RANKS ranks (default 2): about 10 min each on a 2-core AMD EPYC with AVX2.
# A case whose series reached the t_end of its own params.ini is not run again.
set -e
cd "$(dirname "$0")/../.."
here=studies/paper_cases
out=${1:-out/paper_cases}
[ $# -gt 0 ] && shift
ranks=${INLETSPH_RANKS:-2}
mkdir -p "$out"
done_run() { # DIR: its series reached the t_end its params.ini resolved
    [ -f "$1/params.ini" ] && [ -f "$1/series.csv" ] || return 1
    t_end=$(sed -n '/^\[time\]/,/^\[/s/^t_end = \([^ ]*\).*/\1/p' "$1/params.ini")
    tail -n 1 "$1/series.csv" | awk -F, -v t="$t_end" '{ exit !(t != "" && $1 + 0 >= t - 1e-9) }'
}
for c in case1_baseline case2_blocked case3_tapered; do
    done_run "$out/$c" ||
        mpirun -n "$ranks" ./inletsph -q -o "$out/$c" -P time.t_end=6 "$@" runs/$c.ini > "$out/$c.log" 2>&1 ||
        { echo "paper_cases/run.sh: $c failed, see $out/$c.log" >&2; exit 1; }
done
runs="$out/case1_baseline $out/case2_blocked $out/case3_tapered"
# shellcheck disable=SC2086 # three run folders
{
    /usr/bin/python3 scripts/inlet_table.py $runs --times 0.75,1.5,3,6 --window 2,3
    /usr/bin/python3 scripts/inlet_budget.py $runs
    /usr/bin/python3 scripts/grate_gap_flow.py $runs --t0 0.5 --t1 1.5
    /usr/bin/python3 scripts/grate_gap_flow.py $runs --t0 4 --t1 6
} | tee "$out/tables.txt"
/usr/bin/python3 scripts/plot_capture.py $here/capture_cases.png $runs
/usr/bin/python3 scripts/plot_ponding_map.py $here/ponding_case1.png "$out/case1_baseline" --times 0.75,1.5
echo "paper_cases/run.sh: tables in $out/tables.txt, figures in $here/"
