#!/usr/bin/env bash
# One-way nesting, the pair of runs/ (docs/nesting.md): the coarse approach
# (runs/approach_long.ini, 52 m at dx = 4 cm) records its interface, then the fine inlet
# (runs/inlet_fine.ini, 2.5 m around a P-50 grate at dx = 1 cm) replays it; prints the fine
# run's steady capture efficiency from its inlet_summary.csv.
# Usage: scripts/nest_pair.sh [RANKS] [OUT]
#   RANKS  MPI ranks of each run (default 2)
#   OUT    folder of the two output folders (default out): OUT/approach_long, OUT/inlet_fine
# NEST_T_END=SECONDS runs both to that time instead of their scenes' t_end (a short check
# of the chain; the fine run then keeps its own steady_from only if it lies before it).
# Exit status: 0, or the first failing run's.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-2}
out=${2:-out}
P=()
if [ -n "${NEST_T_END:-}" ]; then P=(-P "time.t_end=$NEST_T_END" -P "output.snapshot_dt=$NEST_T_END"); fi
coarse=$out/approach_long
fine=$out/inlet_fine
echo "nest_pair: 1/2 the approach, $n rank(s), into $coarse"
mpirun -n "$n" ./inletsph -q -o "$coarse" "${P[@]}" runs/approach_long.ini
record=$(cd "$coarse" && pwd)/interface_approach.h5
echo "nest_pair: 2/2 the inlet, replaying $record, into $fine"
Pf=("${P[@]}")
if [ -n "${NEST_T_END:-}" ]; then Pf+=(-P "grate.inlet.steady_from=$(awk -v t="$NEST_T_END" 'BEGIN { print t / 2 }')"); fi
mpirun -n "$n" ./inletsph -q -o "$fine" -P "inflow.approach.from=$record" "${Pf[@]}" runs/inlet_fine.ini
echo "nest_pair: capture efficiency of the fine run ($fine/inlet_summary.csv):"
awk -F, '!/^#/ && $1 != "grate" { printf "  grate %s: E = %s +- %s over t = %s..%s s (captured %s of %s m3/s approaching)\n",
    $1, $4, $5, $2, $3, $6, $7 }' "$fine/inlet_summary.csv"
