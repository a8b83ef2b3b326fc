#!/usr/bin/env bash
# make bench: particle-steps per second per core (median of repeats), bytes per particle
# (by what holds them) and the share of the compute roof, for the 3-D dam break at
# h = 1.3 dx and h = 1.732 dx, the 2-D dam break, the default street (runs/street.ini) and
# the paper's case 1 (runs/case1_baseline.ini), each from its initial state, then strong
# scaling; ends with the rows as a table. About 5 minutes on 2 idle cores.
# Not a test: the machines are shared and noisy; compare versions as a ratio in one run.
set -eu
cd "$(dirname "$0")/.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
STEPS=${BENCH_STEPS:-20}
REPS=${BENCH_REPS:-3}
B=build/bench
echo "inletsph bench ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $STEPS steps x $REPS repeats)"
# private scratch files: two benches at once (or another user's) must not share them
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# each row's output, its table line kept for the end
row() { "$@" | tee -a "$tmp/rows" | grep -v '^|'; }
row $B bench/dambreak3d.ini "$STEPS" "$REPS" particles.h_factor=1.3
row $B bench/dambreak3d.ini "$STEPS" "$REPS" particles.h_factor=1.732
row $B bench/dambreak2d.ini "$((STEPS * 5))" "$REPS" particles.h_factor=1.3
# the users' scenes: a few steps from the initial state (the street's set-up samples
# 207 000 boundary points; case 1 starts with its channel nearly empty and fills)
row $B runs/street.ini "$((STEPS / 4))" "$REPS"
row $B runs/case1_baseline.ini "$STEPS" "$REPS"
# strong scaling: the same 3-D dam break on 1 and 2 ranks, alternated so that both see the
# same machine load, with a control: two independent 1-rank runs at once, one per core
# (what the machine delivers to two busy cores at all). Efficiency = 2-rank rate per core
# over the 1-rank rate (raw), and over the control's rate (the parallel overhead proper).
rate() { sed -n 's/.*median \([0-9.e+]*\) particle.*/\1/p'; }
S3=bench/dambreak3d.ini
r1=(); r2=(); rc=()
for i in $(seq "$REPS"); do
    r1+=("$(mpirun -n 1 $B $S3 "$STEPS" 1 particles.h_factor=1.3 | rate)")
    taskset -c 0 $B $S3 "$STEPS" 1 particles.h_factor=1.3 > "$tmp/c0" &
    taskset -c 1 $B $S3 "$STEPS" 1 particles.h_factor=1.3 > "$tmp/c1"
    wait
    rc+=("$(cat "$tmp/c0" "$tmp/c1" | rate | awk '{s += $1} END {print s / NR}')")
    out=$(mpirun -n 2 $B $S3 "$STEPS" 1 particles.h_factor=1.3)
    echo "$out" | grep -v 'median\|^|'
    r2+=("$(echo "$out" | rate)")
    [ "$i" = 1 ] && echo "$out" | grep '^|' > "$tmp/row2"
done
python3 - "$tmp" "${r1[@]}" -- "${rc[@]}" -- "${r2[@]}" <<'EOF'
import sys, statistics
tmp = sys.argv[1]; a = sys.argv[2:]; i = a.index('--'); j = a.index('--', i + 1)
m1, mc, m2 = (statistics.median(float(x) for x in v) for v in (a[:i], a[i+1:j], a[j+1:]))
print(f"strong scaling, 3-D dam break (medians of {i}): 1 rank {m1:.4g}; two 1-rank runs at once "
      f"{mc:.4g} each (two busy cores get {100*mc/m1:.0f} % of one's speed each); 2 ranks {m2:.4g} "
      f"particle-steps/s per core: efficiency {100*m2/m1:.0f} % raw, {100*m2/mc:.0f} % of the two-run control")
# the table's 2-rank row: the first repeat's, its rate and roof share the medians'
f = open(tmp + '/row2').read().strip().split('|')
roof = float(f[10].split()[0]) * m2 / float(f[6])
f[6], f[10] = f' {m2:.3g} ', f' {roof:.1f} % '
open(tmp + '/rows', 'a').write('|'.join(f) + '\n')
EOF
echo
echo "| scene | h/dx | particles | neighbours | ranks | particle-steps/s per core | bytes/particle |" \
     "fields / pairs / cells / boundary points / wall images / halo / other | flop/pair | roof |"
echo "|---|---|---|---|---|---|---|---|---|---|"
grep '^|' "$tmp/rows"
