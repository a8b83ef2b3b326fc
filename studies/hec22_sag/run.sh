#!/bin/sh
# HEC-22 grate in a sag: hec22_sag.ini (a 0.45 m pond draining through a 600 x 450 mm open
# grate) as it is and 50 % clogged (17 plates of 9 cm), then the figures of this folder:
#   hec22_sag.png     captured flow against the head, with HEC-22's weir and orifice laws;
#   hec22_sag50.png   the clogged grate beside the open one;
#   ponding_sag.png   the ponding maps of the open grate at 0.25, 1 and 2 s.
#   studies/hec22_sag/run.sh [OUTDIR]   (default out/hec22_sag; 5 + 7 min on 2 ranks of a
#                                        2-core AMD EPYC with AVX2 at 2.45 GHz)
# The steady-weir check (sag_steady.ini, 80 l/s fed from upstream) is run by hand:
#   mpirun -n 2 ./inletsph -o out/sag_steady80 studies/hec22_sag/sag_steady.ini
set -e
cd "$(dirname "$0")/../.."
here=studies/hec22_sag
out=${1:-out/hec22_sag}
ranks=${INLETSPH_RANKS:-2}
mkdir -p "$out"
mpirun -n "$ranks" ./inletsph -q -o "$out/open" $here/hec22_sag.ini
mpirun -n "$ranks" ./inletsph -q -o "$out/clogged50" -P grate.inlet.blockage=0.5 \
    -P grate.inlet.plate_size=0.09 $here/hec22_sag.ini
/usr/bin/python3 $here/plot_hec22_sag.py $here/hec22_sag.png "$out/open"
/usr/bin/python3 $here/plot_hec22_sag.py $here/hec22_sag50.png "$out/open" "$out/clogged50"
/usr/bin/python3 scripts/plot_ponding_map.py $here/ponding_sag.png "$out/open" --times 0.25,1,2
