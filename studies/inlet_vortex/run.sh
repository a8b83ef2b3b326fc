#!/bin/sh
# Inlet vortex: the circulation about a sag grate's vertical axis and its orifice coefficient
# against the ponded depth, for the draining pond of studies/hec22_sag/hec22_sag.ini (0.45 m
# down to 0.07 m, symmetric about the opening's mid-length) and the steady levels of
# studies/hec22_sag/sag_steady.ini fed from upstream at 80 and 160 l/s (an asymmetric
# approach), then the figure inlet_vortex.png and the table inlet_vortex.csv of this folder.
#   studies/inlet_vortex/run.sh [OUTDIR]   (default out/inlet_vortex; 3 runs on 2 ranks, about
#                                           25 min on a 2-core AMD EPYC with AVX2)
set -e
cd "$(dirname "$0")/../.."
here=studies/inlet_vortex
out=${1:-out/inlet_vortex}
ranks=${INLETSPH_RANKS:-2}
mkdir -p "$out"
mpirun -n "$ranks" ./inletsph -q -o "$out/draining" -P output.snapshot_dt=0.05 studies/hec22_sag/hec22_sag.ini
for q in 0.08 0.16; do
    mpirun -n "$ranks" ./inletsph -q -o "$out/steady$q" -P output.snapshot_dt=0.1 -P time.t_end=3 \
        -P "inflow.upstream.flow_rate=$q m3/s" studies/hec22_sag/sag_steady.ini
done
/usr/bin/python3 $here/vortex.py $here/inlet_vortex.png "$out/draining" "$out/steady0.08" "$out/steady0.16" \
    --csv $here/inlet_vortex.csv --t1 2.9
