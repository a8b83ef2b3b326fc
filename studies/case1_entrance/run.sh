#!/bin/sh
# Where the paper's case 1 water enters the grate, and whether it flows back under the
# entrance (the paper's section 4, Figure 5): the 2-D slice through one gap
# (case1_gap_2d.ini) at dx = 1 cm, 5 mm and 2.5 mm, and the 3-D strip one bar pitch wide
# (case1_strip.ini) at 1 cm and 5 mm, each with the scenes' walls (wall.tension = on,
# wall.layer_tension = off) and, at the finer spacings, with walls that do not pull
# (tension = off); the 5 mm strip also with the near-wall layer free to go into tension
# (layer_tension = on), run to 2 s because at 2.05 s it goes unstable (a clump of particles
# on the bar top), which is why the cases hold that layer out of tension. Then scripts/entrance_flow.py
# from 1 s on.
#   studies/case1_entrance/run.sh [OUTDIR]   (default out/case1_entrance; 9 min on one core,
#                                             most of it the 5 mm strips)
# The full 3-D case at 5 mm (8 x the particles, 2 x the steps of runs/case1_baseline.ini):
#   ./inletsph -o out/case1_5mm -P particles.dx=0.005 -P time.t_end=1.5 runs/case1_baseline.ini
#   /usr/bin/python3 scripts/entrance_flow.py out/case1_5mm --t0 1
set -e
cd "$(dirname "$0")/../.."
here=studies/case1_entrance
out=${1:-out/case1_entrance}
mkdir -p "$out"
run() { name=$1; shift; ./inletsph -q -o "$out/$name" "$@"; }
for dx in 0.01 0.005 0.0025; do
    run gap2d_$dx -P particles.dx=$dx $here/case1_gap_2d.ini
done
for dx in 0.005 0.0025; do
    run gap2d_off_$dx -P particles.dx=$dx -P wall.tension=off $here/case1_gap_2d.ini
done
run strip_0.01 $here/case1_strip.ini
run strip_0.005 -P particles.dx=0.005 $here/case1_strip.ini
run strip_off_0.005 -P particles.dx=0.005 -P wall.tension=off $here/case1_strip.ini
run strip_layer_on_0.005 -P particles.dx=0.005 -P wall.layer_tension=on -P time.t_end=2 $here/case1_strip.ini
/usr/bin/python3 scripts/entrance_flow.py --opening 0.21 0.31 --top 0 --depth 0.02 --t0 1 \
    "$out"/gap2d_0.01 "$out"/gap2d_0.005 "$out"/gap2d_0.0025 "$out"/gap2d_off_0.005 "$out"/gap2d_off_0.0025 \
    "$out"/strip_0.01 "$out"/strip_0.005 "$out"/strip_off_0.005 "$out"/strip_layer_on_0.005
