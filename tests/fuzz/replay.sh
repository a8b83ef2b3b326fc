#!/usr/bin/env bash
# Replay the kept fuzz inputs (tests/fuzz/corpus/NAME/) through every harness, built with
# gcc, AddressSanitizer and UBSan but without libFuzzer (tests/bin-asan/fuzz_NAME, from
# tests/fuzz/replay.c); any sanitizer report fails. Run from the repository root (make
# unit, make test).
set -u
export ASAN_OPTIONS=detect_leaks=1
export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
rc=0
for b in tests/bin-asan/fuzz_*; do
    [ -x "$b" ] || { echo "replay: no harness built (make tests/bin-asan/fuzz_scene ...)"; exit 1; }
    # HDF5 keeps what it read of a corrupt file when an open fails inside it (no leak check),
    # and mallocs sizes read from a corrupt header (NULL, as without ASan)
    opts=detect_leaks=1
    case $b in *snapshot|*checkpoint) opts=detect_leaks=0:allocator_may_return_null=1 ;; esac
    ASAN_OPTIONS=$opts "$b" || { echo "replay: $b FAILED"; rc=1; }
done
exit $rc
