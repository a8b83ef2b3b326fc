#!/bin/sh
# HEC-22 on grade: hec22_on_grade.ini at its two approach flows, flow 1 at the
# scene's SL = 0.02 (V below the P-50's splash-over velocity Vo) and flow 2 at SL = 0.12
# (V above Vo, the overrides from scripts/hec22.py --scene 0.12), one rank each and both at
# once; then scripts/hec22_approach.py over 0.5-1 s (the measured approach, HEC-22's E for
# it and the simulated E with its batch error) and the figure E against approach flow.
#   studies/hec22_on_grade/run.sh [OUTDIR [FIGURE [-P section.key=value ...]]]
#       default out/hec22_on_grade and studies/hec22_on_grade/hec22_on_grade.png (paths from the
#       repository root); the -P overrides go to both runs (-P particles.dx=0.01 for a
#       finer one; keep t_end >= 1 s for the 0.5-1 s window)
# Measured: 764 and 986 s for the two runs at once on a 2-core AMD EPYC with AVX2 at
# 2.45 GHz; 355 and 518 s on one with AVX-512. A run whose series reached the
# t_end of its own params.ini is not run again (delete its folder to rerun it).
set -e
cd "$(dirname "$0")/../.."
here=studies/hec22_on_grade
out=${1:-out/hec22_on_grade}
fig=${2:-$here/hec22_on_grade.png}
[ $# -gt 2 ] && shift 2 || set --
mkdir -p "$out"
scene=$here/hec22_on_grade.ini
done_run() { # DIR: its series reached the t_end its params.ini resolved
    [ -f "$1/params.ini" ] && [ -f "$1/series.csv" ] || return 1
    t_end=$(sed -n '/^\[time\]/,/^\[/s/^t_end = \([^ ]*\).*/\1/p' "$1/params.ini")
    tail -n 1 "$1/series.csv" | awk -F, -v t="$t_end" '{ exit !(t != "" && $1 + 0 >= t - 1e-9) }'
}
flow2=$(/usr/bin/python3 scripts/hec22.py --scene 0.12 | sed -n 's/^overrides: //p')
[ -n "$flow2" ] || { echo "hec22_on_grade/run.sh: no overrides from scripts/hec22.py" >&2; exit 1; }
done_run "$out/flow1" || ./inletsph -q -o "$out/flow1" "$@" "$scene" > "$out/flow1.log" 2>&1 &
p1=$!
# shellcheck disable=SC2086 # the overrides are separate words
done_run "$out/flow2" || ./inletsph -q -o "$out/flow2" $flow2 "$@" "$scene" > "$out/flow2.log" 2>&1 &
p2=$!
# wait for both before judging either, so that a failed flow 1 leaves no flow 2 running
r1=0; r2=0
wait $p1 || r1=$?
wait $p2 || r2=$?
[ $r1 -eq 0 ] || echo "hec22_on_grade/run.sh: flow 1 failed, see $out/flow1.log" >&2
[ $r2 -eq 0 ] || echo "hec22_on_grade/run.sh: flow 2 failed, see $out/flow2.log" >&2
[ $r1 -eq 0 ] && [ $r2 -eq 0 ] || exit 1
for f in 1 2; do
    /usr/bin/python3 scripts/hec22_approach.py "$out/flow$f" --t0 0.5 --t1 1.0 --json "$here/flow$f.json" |
        grep -E "^HEC-22 E measured approach, Eo from Eo_flux|captured / \(captured"
done
/usr/bin/python3 $here/plot_hec22_on_grade.py "$fig" "$here/flow1.json" "$here/flow2.json"
echo "hec22_on_grade/run.sh: figure $fig"
