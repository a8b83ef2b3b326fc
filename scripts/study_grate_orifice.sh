#!/bin/sh
# Resolution study of the flow through a bar grate (issue 4, HEC-22 sag): the 2-D pond of
# runs/studies/grate_orifice_2d.ini at three particle spacings, then the effective orifice
# coefficient against the head for each (scripts/grate_orifice.py).
#   sh scripts/study_grate_orifice.sh [OUTDIR]      (default out/grate_orifice; ~1 h on 1 core,
#                                                    most of it the finest run)
set -e
out=${1:-out/grate_orifice}
mkdir -p "$out"
./inletsph -q -o "$out/dx25" -P particles.dx=0.025 runs/studies/grate_orifice_2d.ini
./inletsph -q -o "$out/dx125" -P particles.dx=0.0125 runs/studies/grate_orifice_2d.ini
# the finest to 0.6 s only (the head is still ~0.2 m there): 4 x the steps of dx = 1.25 cm
./inletsph -q -o "$out/dx0625" -P particles.dx=0.00625 -P time.t_end=0.6 runs/studies/grate_orifice_2d.ini
/usr/bin/python3 scripts/grate_orifice.py "$out/co_vs_head.png" "$out/dx25" "$out/dx125" "$out/dx0625"
