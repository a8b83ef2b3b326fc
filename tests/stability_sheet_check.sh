#!/bin/sh
# The boundary of the stability map's falling sheets (docs/speed_accuracy.md, "Falling
# sheets"): a 2-D sheet 4 cm (10 dx) wide falling freely from a face at V0
# (tests/scenes/jet_fall_2d.ini, dx = 4 mm, to 0.6 s), thinned by continuity to
# b = b0 V0 / sqrt(V0^2 + 2 g z); the share of its particles 0.35-0.45 m below the face lying
# outside b/2 + dx. Each point one run of scripts/stability_modes.py --point on one rank
# (deterministic: the same build gives the map's numbers exactly). The thresholds sit between
# the two sides' measured values, not at them. About 20 core-seconds (two runs); run by make
# test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

point sheet 1 default && check "sheet at 1 m/s (3.2 dx at 0.45 m): holds, <= 5 % outside (map: 0.8 %)" \
    'rc == 0 && out != "" && out <= 0.05'
point sheet 0.5 default && check "sheet at 0.5 m/s (1.7 dx at 0.45 m): breaks, >= 20 % outside (map: 41.8 %)" \
    'rc == 0 && out >= 0.2'
exit $status
