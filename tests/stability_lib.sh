# Helpers of the stability-map boundary checks (tests/stability_*_check.sh), sourced from the
# repository root: one point of scripts/stability_modes.py --point at a time into $out/row,
# and a check on its fields.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out=$(mktemp -d "${TMPDIR:-/tmp}/stability_check.XXXXXX") || exit 2
trap 'rm -rf "$out"' EXIT
status=0

point() { # MODE N VARIANT: one point of the map, its row as key=value lines in $out/row
    /usr/bin/python3 scripts/stability_modes.py --mode "$1" --point "$2" --variant "$3" \
        --out "$out" > "$out/row" 2> "$out/err" || { cat "$out/err"; return 1; }
}
field() { sed -n "s/^$1=//p" "$out/row"; }
check() { # DESCRIPTION AWK-CONDITION: pass or fail on the last point's fields
    if awk -v rc="$(field exit_code)" -v t="$(field t_reached)" -v cd="$(field cd)" \
           -v n="$(field particles_through)" -v share="$(field share_below_half_dx)" \
           -v v="$(field v_spurious)" -v crossed="$(field crossed)" \
           -v pm="$(field p_mean_rel)" -v ps="$(field p_std_rel)" -v prms="$(field p_rms)" \
           -v a="$(field attach)" -v out="$(field outside)" \
           "BEGIN { exit !($2) }"; then
        echo "ok: $1"
    else
        echo "FAIL: $1"; cat "$out/row"; status=1
    fi
}
reason() { # DESCRIPTION TEXT: pass if the last point stopped for the reason starting TEXT
    if grep -q "^reason=$2" "$out/row"; then
        echo "ok: $1"
    else
        echo "FAIL: $1"; cat "$out/row"; status=1
    fi
}
