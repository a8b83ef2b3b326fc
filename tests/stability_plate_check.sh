#!/bin/sh
# The boundaries of the stability map's thin-plate family (docs/speed_accuracy.md, "Thin
# plates"): still water 0.2 m | 0.1 m deep across a vertical plate t thick
# (tests/scenes/plate_levels_2d.ini, dx = 5 mm, to 0.5 s), each point one run of
# scripts/stability_modes.py --point on one rank (deterministic: the same build gives the
# map's numbers exactly). The still-water band is the hydrostatic tank's: the largest speed
# over 0.3-0.5 s below 1 % of sqrt(g H). The thresholds sit between the two sides' measured
# values, not at them. About 60 core-seconds (three runs); run by make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

point plate 6 default && check "plate 6 dx: the water stays still, speed <= 1 % of sqrt(gH) (map: 0.02 %)" \
    'rc == 0 && v <= 0.01 && crossed == 0'
point plate 4 default && check "plate 4 dx: runs, but the water moves, speed >= 1.2 % of sqrt(gH) (map: 2.5 %)" \
    'rc == 0 && v >= 0.012'
point plate 1 default && check "plate 1 dx: stops with exit 2 (map: 0.306 s)" 'rc == 2 && t >= 0.2 && t <= 0.45'
reason "plate 1 dx: the reason is the density stop" "density far outside the equation of state's range"
exit $status
