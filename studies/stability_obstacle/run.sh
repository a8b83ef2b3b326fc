#!/bin/sh
# A 3-D dam break against a box on the floor (obstacle_3d.ini, Kleefsman et al. 2005's tank at
# 18 particles per column height) run to 2 s with the solver's defaults and with
# physics.density_diffusion = off, two runs at once on one rank each; prints each run's exit
# code and its outcome (the stop's step, time and particle where it went unstable).
#   studies/stability_obstacle/run.sh [OUTDIR]   (default out/stability_obstacle; about
#                                                 20 min on 2 cores, AVX-512)
cd "$(dirname "$0")/../.." || exit 2
out=${1:-out/stability_obstacle}
mkdir -p "$out"
scene=studies/stability_obstacle/obstacle_3d.ini
./inletsph -q -o "$out/defaults" $scene > "$out/defaults.log" 2>&1 &
p1=$!
./inletsph -q -o "$out/delta_off" -P physics.density_diffusion=off $scene > "$out/delta_off.log" 2>&1 &
p2=$!
wait $p1; rc1=$?
wait $p2; rc2=$?
for r in "defaults $rc1" "delta_off $rc2"; do
    set -- $r
    printf '%-10s exit %s: %s\n' "$1" "$2" "$(grep -E "unstable at step|done, " "$out/$1.log" | head -n 1)"
done
