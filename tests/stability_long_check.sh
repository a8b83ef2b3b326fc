#!/bin/sh
# The boundary of the stability map's long runs (docs/speed_accuracy.md, "Long runs"): the
# still 2-D tank (tests/scenes/hydrostatic_2d.ini at dx = 2 cm, H = 0.3 m, 15 particles deep)
# run past the tank validation's 2 s, measured at its end by the validation's rules (the RMS
# interior pressure error against rho g (H - z), band 5 %) and by the share of particles within
# dx/2 of another (clumped above 5 %); each point one run of scripts/stability_modes.py --point
# on one rank (deterministic: the same build gives the map's numbers exactly). The thresholds
# sit between the two sides' measured values, not at them. About 75 core-seconds (three runs);
# run by make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
. tests/stability_lib.sh

point long 4 default && check "tank to 4 s: pressure within 5 %, no pairs (map: 0.33 %, 0 %)" \
    'rc == 0 && prms <= 0.05 && share <= 0.05'
point long 8 default && check \
    "tank to 8 s: runs, but the lattice has paired, >= 25 % clumped, pressure >= 5 % off (map: 49 %, 12.8 %)" \
    'rc == 0 && share >= 0.25 && prms >= 0.05'
point long 8 "wendland h2" && check \
    "tank to 8 s, Wendland C2 at h = 2 dx: pressure within 2.5 %, no pairs (map: 0.69 %, 0 %)" \
    'rc == 0 && prms <= 0.025 && share <= 0.05'
exit $status
