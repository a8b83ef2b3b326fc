#!/usr/bin/env bash
# Run test binaries and print one closing summary line "N passed, N failed".
# Usage: scripts/run_tests.sh LABEL BIN...   (run from the repository root)
# Binaries named tests/bin/mpi_* run under mpirun with 1, 2 and 3 ranks; mpi_decomp's
# check of the paper's case 1 (its argument case1) runs on 4 ranks as well.
set -u
label=$1; shift
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
pass=0; fail=0; failed=()
run_one() { # "BIN [ARG...]" [RANKS]
    local cmd; read -r -a cmd <<< "$1"
    if [ -n "${2:-}" ]; then mpirun -n "$2" "${cmd[@]}"; else "${cmd[@]}"; fi
}
jobs=()
for t in "$@"; do
    case "$(basename "$t")" in
        mpi_decomp) for n in 1 2 3; do jobs+=("$t:$n"); done; jobs+=("$t case1:4") ;;
        mpi_*) for n in 1 2 3; do jobs+=("$t:$n"); done ;;
        *) jobs+=("$t:") ;;
    esac
done
for j in "${jobs[@]}"; do
    t=${j%:*}; n=${j##*:}
    name=${t##*/}${n:+ (-n $n)}
    start=$(date +%s%N)
    echo "=== $name"
    if run_one "$t" "$n"; then
        pass=$((pass+1)); status=ok
    else
        fail=$((fail+1)); failed+=("$name"); status=FAILED
    fi
    ms=$(( ($(date +%s%N) - start) / 1000000 ))
    printf -- "--- %s %s (%d.%03d s)\n" "$name" "$status" $((ms/1000)) $((ms%1000))
done
echo
echo "[$label] test programs:"
[ ${#failed[@]} -gt 0 ] && echo "failed: ${failed[*]}"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
