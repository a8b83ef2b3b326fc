#!/bin/sh
# The gap rule: the 2-D pond of grate_orifice_2d.ini drains through a bar grate (5 bars 2.5 cm
# wide, clear gaps 5.4 cm) at three particle spacings (gaps of 2.2, 4.3 and 8.7 dx); then the
# effective orifice coefficient against the head for each (grate_orifice.py).
#   studies/grate_orifice/run.sh [OUTDIR]    (default out/grate_orifice; about an hour on one
#                                             core, most of it the finest run)
set -e
cd "$(dirname "$0")/../.."
here=studies/grate_orifice
out=${1:-out/grate_orifice}
mkdir -p "$out"
./inletsph -q -o "$out/dx25" -P particles.dx=0.025 $here/grate_orifice_2d.ini
./inletsph -q -o "$out/dx125" -P particles.dx=0.0125 $here/grate_orifice_2d.ini
# the finest to 0.6 s only (the head is still ~0.2 m there): 4 x the steps of dx = 1.25 cm
./inletsph -q -o "$out/dx0625" -P particles.dx=0.00625 -P time.t_end=0.6 $here/grate_orifice_2d.ini
/usr/bin/python3 $here/grate_orifice.py $here/grate_orifice_resolution.png "$out/dx25" "$out/dx125" "$out/dx0625"
