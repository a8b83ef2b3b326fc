#!/bin/sh
# The boundaries of the stability map's convex-edge family (docs/speed_accuracy.md, "Convex
# edges"): a 2-D sheet 2.4 cm deep at 2 m/s off an edge where the floor turns down at theta
# (tests/scenes/edge_nappe_2d.ini, dx = 4 mm, to 0.5 s); the attachment a of the nappe's
# lower surface half-way down its cavity (0: the ballistic nappe, 1: on the slope); each point
# one run of scripts/stability_modes.py --point on one rank (deterministic: the same build
# gives the map's numbers exactly). The thresholds sit between the two sides' measured values,
# not at them. About 40 core-seconds (four runs); run by make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

# the defaults: a 90-degree brink gives the ballistic nappe; a 60-degree edge stops at the
# sheet's arrival (the near-wall layer in tension)
point edge 90 default && check "edge 90 deg, defaults: the nappe separates, a <= 0.1 (map: 0.011)" \
    'rc == 0 && a != "" && a <= 0.1'
point edge 60 default && check "edge 60 deg, defaults: stops with exit 2 at the sheet's arrival (map: 0.117 s)" \
    'rc == 2 && t >= 0.08 && t <= 0.2'
reason "edge 60 deg, defaults: the reason is the density stop" "density far outside the equation of state's range"
# wall.layer_tension = off: the sheet separates at 45 degrees; delta-SPH alone runs but clings
point edge 45 "layer_tension off" && check \
    "edge 45 deg, layer_tension off: the nappe separates, a <= 0.3 (map: 0.072)" 'rc == 0 && a != "" && a <= 0.3'
point edge 45 delta-SPH && check "edge 45 deg, delta-SPH: runs, the sheet clings, a >= 0.5 (map: 0.717)" \
    'rc == 0 && a >= 0.5'
exit $status
