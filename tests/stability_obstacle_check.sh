#!/bin/sh
# The 3-D dam break against a box on the floor (studies/stability_obstacle/obstacle_3d.ini,
# Kleefsman et al. 2005's tank) at dx = 6 cm, 9 particles per column height, to 1.2 s, two runs
# at once on one rank each. The solver's defaults (delta-SPH on) must run to the end with the
# density within +-12.5 % of rho0, half the abort's +-25 % band (measured 0.936-1.078 rho0 to
# 1.6 s); with physics.density_diffusion = off the run must stop with exit 2, its step, time
# and particle on stderr and its final state, in the corner between the box's near face
# (x = 2.3955 m) and the floor, after the water reaches the box (t >= 0.4 s). Measured: exit 2
# at 0.827 s, the particle at (2.372, 0.368, 0.036) m; at 11 and 18 particles per height the
# same corner at 1.357 s and 1.063 s (studies/stability_obstacle/README.md). About 60
# core-seconds; run by make test and make validate; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out=$(mktemp -d "${TMPDIR:-/tmp}/stability_obstacle.XXXXXX") || exit 2
trap 'rm -rf "$out"' EXIT
status=0
run() { # NAME OVERRIDE...: one run in the background, stdout+stderr in $out/NAME.log
    name=$1; shift
    ./inletsph -q -o "$out/$name" -P particles.dx=0.06 -P time.t_end=1.2 -P output.snapshot_dt=0 "$@" \
        studies/stability_obstacle/obstacle_3d.ini > "$out/$name.log" 2>&1
}
run defaults & p1=$!
run delta_off -P physics.density_diffusion=off & p2=$!
wait $p1; rc1=$?
wait $p2; rc2=$?

# the density's range over the run (series.csv: rho_min, rho_max per row), in rho0 = 1000 kg/m^3
range=$(awk -F, '/^#/ { next }
                 /^time,/ { for (i = 1; i <= NF; i++) { if ($i == "rho_min") a = i; if ($i == "rho_max") b = i }; next }
                 a && b { if (lo == "" || $a < lo) lo = $a; if ($b > hi) hi = $b }
                 END { if (lo != "") printf "%.4f %.4f", lo / 1000, hi / 1000 }' "$out/defaults/series.csv" 2>/dev/null)
if [ "$rc1" -eq 0 ] && grep -q "done, [0-9]* steps to t = 1.2 s" "$out/defaults.log" &&
   printf '%s\n' "$range" | awk '{ exit !($1 >= 0.875 && $2 <= 1.125) }'; then
    echo "stable: the defaults (delta-SPH on) reach t = 1.2 s, density range $range rho0 (within 0.875-1.125)"
else
    echo "FAIL stable: the defaults: exit $rc1, density range '$range' rho0 (expected exit 0 within 0.875-1.125)"
    tail -n 5 "$out/defaults.log"; status=1
fi

msg=$(grep -E "unstable at step [0-9]+, t = [0-9.]+ s: particle id [0-9]+ at \(" "$out/delta_off.log")
where=$(printf '%s\n' "$msg" | sed -n 's/.* t = \([0-9.]*\) s: particle id [0-9]* at (\([^,]*\), [^,]*, \([^)]*\)).*/\1 \2 \3/p')
if [ "$rc2" -eq 2 ] && [ -f "$out/delta_off/snap_unstable.h5" ] && [ -n "$where" ] &&
   printf '%s\n' "$where" | awk '{ exit !($1 >= 0.4 && $1 <= 1.2 && $2 >= 2.25 && $2 <= 2.3955 && $3 <= 0.161) }'; then
    echo "unstable: delta-SPH off stops in the box's front corner (exit 2): ${msg#inletsph: }"
else
    echo "FAIL unstable: delta-SPH off: exit $rc2 (expected 2, t in 0.4-1.2 s, x in 2.25-2.3955 m, z <= 0.161 m)"
    tail -n 5 "$out/delta_off.log"; status=1
fi
exit $status
