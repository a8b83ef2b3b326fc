#!/usr/bin/env bash
# make bench: particle-steps per second per core (median of repeats) and bytes per
# particle, for the 3-D dam break at h = 1.3 dx and h = 1.732 dx and the 2-D dam break.
# Not a test: the machines are shared and noisy; compare versions as a ratio in one run.
set -eu
cd "$(dirname "$0")/.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
STEPS=${BENCH_STEPS:-20}
REPS=${BENCH_REPS:-3}
B=build/bench
echo "inletsph bench ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $STEPS steps x $REPS repeats)"
$B bench/dambreak3d.ini "$STEPS" "$REPS" particles.h_factor=1.3
$B bench/dambreak3d.ini "$STEPS" "$REPS" particles.h_factor=1.732
$B bench/dambreak2d.ini "$((STEPS * 5))" "$REPS" particles.h_factor=1.3
# strong scaling: the same 3-D dam break on 1 and 2 ranks, alternated so that both see the
# same machine load; efficiency = (2-rank rate per core) / (1-rank rate per core)
r1=(); r2=()
for i in $(seq "$REPS"); do
    r1+=("$(mpirun -n 1 $B bench/dambreak3d.ini "$STEPS" 1 particles.h_factor=1.3 | tee /dev/stderr | sed -n 's/.*median \([0-9.e+]*\) particle.*/\1/p')")
    r2+=("$(mpirun -n 2 $B bench/dambreak3d.ini "$STEPS" 1 particles.h_factor=1.3 | tee /dev/stderr | sed -n 's/.*median \([0-9.e+]*\) particle.*/\1/p')")
done
python3 - "${r1[@]}" -- "${r2[@]}" <<'EOF'
import sys, statistics
a = sys.argv[1:]; k = a.index('--'); r1 = [float(x) for x in a[:k]]; r2 = [float(x) for x in a[k+1:]]
m1, m2 = statistics.median(r1), statistics.median(r2)
print(f"strong scaling, 3-D dam break: 1 rank {m1:.4g}, 2 ranks {m2:.4g} particle-steps/s per core "
      f"(medians of {len(r1)}): parallel efficiency {100*m2/m1:.0f} %")
EOF
