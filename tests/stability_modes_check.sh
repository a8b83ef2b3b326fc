#!/bin/sh
# The boundaries of the stability map's narrow-gap and thin-film families
# (docs/speed_accuracy.md, "Narrow gaps" and "Thin films"), each point one run of
# scripts/stability_modes.py --point on one rank (deterministic: the same build gives the
# map's numbers exactly), on either side of each boundary the map found. The thresholds sit
# between the two sides' measured values, not at them, so a change of the solver that moves a
# metric by less than the margin passes. About 75 core-seconds (seven runs); run by make unit
# and make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

# Narrow gaps (tests/scenes/gap_slot_2d.ini, dx = 5 mm, to 0.3 s). The scene's defaults
# (delta-SPH off, wall.layer_tension on) stop at the slot's lip at every width of 2-8 dx; at
# 4 dx at 0.159 s. With layer_tension off the map found: 1 dx clogs (2 particles through,
# Cd 0), 2 dx passes (46 particles), 4 dx passes 0.82 x the 8-dx run's Cd (0.485 against 0.594).
point gap 4 h1.3 && check "gap 4 dx, defaults: stops with exit 2 at the lip (map: 0.159 s)" \
    'rc == 2 && t >= 0.13 && t <= 0.19'
reason "gap 4 dx, defaults: the reason is the density stop" \
    "density far outside the equation of state's range"
point gap 4 "h1.3 layer_tension off" && check \
    "gap 4 dx, layer_tension off: runs, Cd >= 0.45 (0.76 x the 8-dx run's 0.594; map: 0.485)" \
    'rc == 0 && t == 0.3 && cd >= 0.45'
point gap 2 "h1.3 layer_tension off" && check \
    "gap 2 dx, layer_tension off: passes water, >= 20 particles (map: 46)" 'rc == 0 && n >= 20'
point gap 1 "h1.3 layer_tension off" && check \
    "gap 1 dx, layer_tension off: runs but clogs, <= 5 particles through (map: 2)" \
    'rc == 0 && n <= 5'

# Thin films (tests/scenes/film_slope_2d.ini, dx = 1 mm, to 0.4 s): the largest share of
# particles within dx/2 of another over the run; a sheet is clumped above 5 %. The solver
# never stops these runs (the density stays within 12 % of rho0): clumping is silent.
point film 2 default && check "film 2 particles, defaults: runs, clumps <= 5 % (map: 4.0 %)" \
    'rc == 0 && share <= 0.05'
point film 3 default && check "film 3 particles, defaults: runs but clumps >= 10 % (map: 17.3 %)" \
    'rc == 0 && share >= 0.10'
point film 2 "film eq10" && check "film 2 particles, wall.film = eq10: clumps >= 15 % (map: 30.0 %)" \
    'rc == 0 && share >= 0.15'
exit $status
