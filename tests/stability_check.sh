#!/bin/sh
# Two points of the stability map (docs/speed_accuracy.md, "The stability map") on the 2-D dam
# break at a/dx = 10 (dx = 0.01 m) to 0.42 s, past the impact on the far wall at 0.31 s, on one
# rank (deterministic): the scene's own settings (CFL 0.2, c0 = 10 x the largest speed,
# delta-SPH off) run to the end with exit 0, and c0 = 3 x the largest speed, which the map
# found unstable at every CFL, stops in the impact with exit 2, the step, the time and the
# particle on stderr, and its final state. About 2 s; run by make unit and make test; run
# from anywhere.
cd "$(dirname "$0")/.." || exit 2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out=$(mktemp -d "${TMPDIR:-/tmp}/stability_check.XXXXXX") || exit 2
trap 'rm -rf "$out"' EXIT
status=0
run() { # NAME OVERRIDE...: the dam break at the map's dx and end time, stdout+stderr in $out/NAME.log
    name=$1; shift
    set -- -P particles.dx=0.01 -P time.t_end=0.42 -P output.csv_dt=0.01 -P output.snapshot_dt=0 "$@"
    ./inletsph -o "$out/$name" "$@" tests/scenes/dambreak_2d.ini > "$out/$name.log" 2>&1
}

run default
rc=$?
if [ "$rc" -eq 0 ] && grep -q "done, [0-9]* steps to t = 0.42 s" "$out/default.log"; then
    echo "stable: the scene's settings at dx = 0.01 m reach t = 0.42 s (exit 0)"
else
    echo "FAIL stable: the scene's settings at dx = 0.01 m: exit $rc"; cat "$out/default.log"; status=1
fi

# c0 = 3 v, v = sqrt(2 g H) with H = 0.2 m the column's height (the automatic c0 is 10 v); the
# map's stops at a/dx = 10 fall at 0.319-0.336 s, in the impact (0.31 s) and its rebound up the
# far wall; the window 0.28-0.34 s keeps them inside and a stop before the impact out
run c0x3 -P fluid.c0=5.94273
rc=$?
msg=$(grep -E "unstable at step [0-9]+, t = [0-9.]+ s: particle id [0-9]+ at \(" "$out/c0x3.log")
t=$(printf '%s\n' "$msg" | sed -n 's/.* t = \([0-9.]*\) s:.*/\1/p')
if [ "$rc" -eq 2 ] && [ -n "$msg" ] && [ -f "$out/c0x3/snap_unstable.h5" ] &&
   awk -v t="$t" 'BEGIN { exit !(t >= 0.28 && t <= 0.34) }'; then
    echo "unstable: c0 = 3 v stops in the impact (exit 2): ${msg#inletsph: }"
else
    echo "FAIL unstable: c0 = 3 v: exit $rc (expected 2 with the step, time and particle, t in 0.28-0.34 s)"
    cat "$out/c0x3.log"; status=1
fi
exit $status
