#!/bin/sh
# The halo of a street split among ranks, measured, computed and modelled (README.md):
#   halo_vs_ranks.png  halo over owned particles against the rank count for runs/street.ini
#                      and street_50m.ini at dx = 4 cm: measured by build/bench after 2 steps
#                      on 2, 4, 8, 16 ranks (oversubscribed: counts only, not times), computed
#                      by ./inletsph --check -n from the set-up's map, and the halo model
#   studies/cluster_sizing/run.sh [OUTDIR]   (default out/cluster_sizing; about 2 min of a
#                                             2-core AMD EPYC with AVX2 at 2.45 GHz)
# The 1 cm sizing of docs/cluster.md is by hand (91 s and 3.1 GB on one core for 22 m):
#   ./inletsph --check -n 2,8,16,32,64,128 -P particles.dx=0.01 runs/street.ini
set -e
cd "$(dirname "$0")/../.."
here=studies/cluster_sizing
out=${1:-out/cluster_sizing}
mkdir -p "$out"
make -s inletsph build/bench
for s in runs/street.ini $here/street_50m.ini; do
    n=$(basename "$s" .ini)
    ./inletsph --check -n 2,4,8,16 "$s" > "$out/${n}_check.txt"
    for p in 2 4 8 16; do
        BENCH_PHASES=1 mpirun --oversubscribe -n "$p" build/bench "$s" 2 1 > "$out/${n}_bench_$p.txt"
    done
done
/usr/bin/python3 $here/plot_halo.py $here/halo_vs_ranks.png "$out"
