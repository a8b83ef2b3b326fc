#!/bin/sh
# The boundaries of the stability map's jet family (docs/speed_accuracy.md, "Jets and
# impacts"): a 2-D jet b = 4 cm wide falling 0.12 m on a floor at V
# (tests/scenes/jet_impact_2d.ini, dx = 4 mm, to 0.3 s), the stagnation pressure over
# 0.15-0.3 s against Bernoulli's 1/2 rho Vi^2 (Vi = sqrt(V^2 + 2 g 0.12 m)); each point one
# run of scripts/stability_modes.py --point on one rank (deterministic: the same build gives
# the map's numbers exactly). The thresholds sit between the two sides' measured values, not
# at them. About 45 core-seconds (four runs); run by make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

# c0 fixed at 20 m/s: 2 m/s (c0 = 7.9 Vi) runs; 4 m/s (4.7 Vi) stops at the first impact
point jet 2 "c0 20 m/s" && check "jet 2 m/s, c0 20 m/s: runs to 0.3 s (map: exit 0)" 'rc == 0 && t == 0.3'
point jet 4 "c0 20 m/s" && check "jet 4 m/s, c0 20 m/s: stops with exit 2 at the impact (map: 0.029 s)" \
    'rc == 2 && t >= 0.02 && t <= 0.05'
reason "jet 4 m/s, c0 20 m/s: the reason is the density stop" "density far outside the equation of state's range"
# the automatic c0 (40 m/s): delta-SPH gives the stagnation pressure, the defaults scatter
# (at 8 m/s: at 4 m/s delta-SPH's mean is 0.886, just outside the 10 % band)
point jet 8 delta-SPH && check \
    "jet 8 m/s, delta-SPH: stagnation pressure within 10 % of 1/2 rho Vi^2, scatter <= 0.35 (map: 0.925, 0.234)" \
    'rc == 0 && pm >= 0.9 && pm <= 1.1 && ps <= 0.35'
point jet 4 default && check "jet 4 m/s, defaults: runs, the pressure scatters >= 0.6 (map: 1.237)" \
    'rc == 0 && ps >= 0.6'
exit $status
