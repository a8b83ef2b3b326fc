# inletsph - top-level Makefile (GNU make). Targets:
#   make            build ./inletsph
#   make test       every test, in this order: unit tests, the HEC-22 formula check, the
#                   history-word check, the documents' link check and the replay of the kept
#                   fuzz inputs under ASan and UBSan (the unit phase), MPI
#                   tests on 1, 2 and 3 ranks (case 1 also on 4), then the physics validations
#   make unit       the unit phase only (seconds)
#   make validate   the physics validations only
#   make mpitest    the MPI tests only
#   make bench      benchmark (not a test): particle-steps per second per core
#   make asan       the unit tests built with ASan and UBSan; make asan-ci adds the MPI tests
#                   and a few steps of every scene of runs/ (CI runs it after make test)
#   make fuzz       the libFuzzer harnesses of tests/fuzz/, FUZZ_TIME seconds each (clang)
#   make clean
CC      = mpicc
PKGS    = hdf5-openmpi gsl inih osmesa libpng
CFLAGS ?= -O3 -march=native -g
override CFLAGS += -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Wno-unused-parameter \
          -Iinclude $(shell pkg-config --cflags $(PKGS))
LDLIBS  = $(shell pkg-config --libs $(PKGS)) -lmetis -lm
TEST_LDLIBS = $(shell pkg-config --libs cmocka)

SRC   = $(filter-out src/main.c,$(wildcard src/*.c))
OBJ   = $(SRC:src/%.c=build/%.o)
LIB   = build/libinletsph.a
UNIT  = $(patsubst tests/%.c,tests/bin/%,$(wildcard tests/test_*.c))
VALID = $(patsubst tests/%.c,tests/bin/%,$(filter-out tests/validate_util.c,$(wildcard tests/validate_*.c)))
VUTIL = build/validate_util.o
CHECKS = tests/hec22_check.sh tests/history_words.sh tests/doc_links.sh tests/fuzz/replay.sh tests/stability_check.sh
# checks that run the solver for a minute or more: make test only, beside the validations
VCHECKS = tests/stability_obstacle_check.sh tests/stability_modes_check.sh tests/stability_plate_check.sh tests/stability_jet_check.sh tests/stability_long_check.sh tests/stability_edge_check.sh tests/stability_sheet_check.sh
MPIT  = $(patsubst tests/%.c,tests/bin/%,$(wildcard tests/mpi_*.c))
FUZZ_NAMES  = scene stl checkpoint snapshot
FUZZ_REPLAY = $(FUZZ_NAMES:%=tests/bin-asan/fuzz_%) # the fuzz harnesses for the replay (make fuzz below)

all: inletsph

build/%.o: src/%.c | build
	$(CC) $(CFLAGS) -MMD -MP -c $< -o $@
build:
	mkdir -p build
$(LIB): $(OBJ)
	ar rcs $@ $^
inletsph: build/main.o $(LIB)
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)
tests/bin/%: tests/%.c tests/testutil.h tests/mpiutil.h tests/testscene.h $(LIB)
	@mkdir -p tests/bin
	$(CC) $(CFLAGS) -Itests -o $@ $< $(LIB) $(LDLIBS) $(TEST_LDLIBS)
$(VUTIL): tests/validate_util.c tests/validate_util.h tests/testutil.h | build
	$(CC) $(CFLAGS) -Itests -MMD -MP -c $< -o $@
tests/bin/validate_%: tests/validate_%.c tests/validate_util.h tests/testutil.h $(VUTIL) $(LIB)
	@mkdir -p tests/bin
	$(CC) $(CFLAGS) -Itests -o $@ $< $(VUTIL) $(LIB) $(LDLIBS) $(TEST_LDLIBS)

# The LD_PRELOAD shim of test_faults (tests/fullfs.c): a full disk under one folder.
SHIM = tests/bin/libfullfs.so
$(SHIM): tests/fullfs.c
	@mkdir -p tests/bin
	$(CC) -O2 -g -Wall -Wextra -shared -fPIC -o $@ $< -ldl
tests/bin/test_faults tests/bin-asan/test_faults: $(SHIM)

unit: $(UNIT) inletsph $(FUZZ_REPLAY)
	@scripts/run_tests.sh unit $(UNIT) $(CHECKS)
validate: $(VALID) inletsph
	@scripts/run_tests.sh validate $(VALID) $(VCHECKS)
mpitest: $(MPIT) inletsph
	@scripts/run_tests.sh mpi $(MPIT)
test: $(UNIT) $(VALID) $(MPIT) inletsph $(FUZZ_REPLAY)
	@scripts/run_tests.sh all $(UNIT) $(CHECKS) $(MPIT) $(VALID) $(VCHECKS)
build/bench: bench/bench.c $(LIB)
	$(CC) $(CFLAGS) -o $@ $< $(LIB) $(LDLIBS)
build/study_%: studies/%/*.c $(LIB)
	$(CC) $(CFLAGS) -o $@ $(filter %.c,$^) $(LIB) $(LDLIBS)
study: $(patsubst studies/%/,build/study_%,$(dir $(wildcard studies/*/*.c)))
bench: inletsph build/bench
	@bench/run.sh

# the quick speed-accuracy chart (docs/speed_accuracy.md): two one-rank runs at a time, niced
chart: inletsph
	nice -n 5 scripts/speed_accuracy.py --quick

clean:
	rm -rf build tests/bin inletsph

.PHONY: all unit validate mpitest test bench study chart clean
-include $(OBJ:.o=.d) build/main.d $(VUTIL:.o=.d) # the validations' helper holds struct sim: rebuilt when a header changes

# ---- sanitizers: make asan builds the library and the unit tests with AddressSanitizer and
# UBSan (-O1, frame pointers; float-cast-overflow too, which GCC leaves out of "undefined")
# into build-asan/ and tests/bin-asan/, apart from the normal build, and runs the unit
# tests; UBSan stops a test at its first report, LeakSanitizer skips Open MPI's and
# OSMesa's own allocations (tests/lsan.supp). ./inletsph itself (run by test_cli) stays
# the normal build.
ASAN_FLAGS  = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,float-cast-overflow
ASAN_CFLAGS = $(filter-out -O%,$(CFLAGS)) $(ASAN_FLAGS)
ASAN_OBJ    = $(SRC:src/%.c=build-asan/%.o)
ASAN_LIB    = build-asan/libinletsph.a
ASAN_UNIT   = $(UNIT:tests/bin/%=tests/bin-asan/%)
ASAN_ENV    = ASAN_OPTIONS=detect_leaks=1 \
              LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
              UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
build-asan/%.o: src/%.c | build-asan
	$(CC) $(ASAN_CFLAGS) -MMD -MP -c $< -o $@
build-asan:
	mkdir -p build-asan
$(ASAN_LIB): $(ASAN_OBJ)
	ar rcs $@ $^
build-asan/keep_dso.o: tests/asan_keep_dso.c | build-asan
	$(CC) $(ASAN_CFLAGS) -c $< -o $@
tests/bin-asan/%: tests/%.c tests/testutil.h tests/mpiutil.h $(ASAN_LIB) build-asan/keep_dso.o
	@mkdir -p tests/bin-asan
	$(CC) $(ASAN_CFLAGS) -Itests -Wl,--export-dynamic-symbol=dlclose -o $@ $< build-asan/keep_dso.o \
	    $(ASAN_LIB) $(LDLIBS) $(TEST_LDLIBS)
asan: $(ASAN_UNIT) inletsph
	@$(ASAN_ENV) scripts/run_tests.sh asan $(ASAN_UNIT)
# make asan-ci (CI, after make test): make asan, then the MPI tests on 2 ranks built with
# the sanitizers, then a few steps (time.t_end = ASAN_T_END) of every scene of runs/ on 2
# ranks with the sanitized program build-asan/inletsph; any report in the project's code
# fails it (UBSan halts, ASan aborts, LeakSanitizer exits non-zero past tests/lsan.supp).
ASAN_MPIT   = $(MPIT:tests/bin/%=tests/bin-asan/%)
ASAN_T_END ?= 0.002
build-asan/inletsph: build-asan/main.o $(ASAN_LIB) build-asan/keep_dso.o
	$(CC) $(ASAN_CFLAGS) -Wl,--export-dynamic-symbol=dlclose -o $@ $^ $(LDLIBS)
asan-ci: asan $(ASAN_MPIT) build-asan/inletsph
	@export $(ASAN_ENV) OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
	    OMPI_MCA_rmaps_base_oversubscribe=1; pass=0; fail=0; out=$$(mktemp -d); \
	for t in $(ASAN_MPIT); do echo "=== $$t (-n 2)"; \
	    if mpirun -n 2 $$t; then pass=$$((pass+1)); else fail=$$((fail+1)); echo "--- $$t FAILED"; fi; done; \
	for s in runs/*.ini; do n=$$(basename $$s .ini); echo "=== build-asan/inletsph $$s (-n 2, t_end $(ASAN_T_END) s)"; \
	    if mpirun -n 2 build-asan/inletsph -q -o $$out/$$n -P time.t_end=$(ASAN_T_END) $$s; \
	    then pass=$$((pass+1)); else fail=$$((fail+1)); echo "--- $$s FAILED"; fi; done; \
	rm -rf $$out; echo; echo "[asan-ci] MPI tests and scenes:"; echo "$$pass passed, $$fail failed"; [ $$fail -eq 0 ]
clean-asan:
	rm -rf build-asan tests/bin-asan
clean: clean-asan
.PHONY: asan asan-ci clean-asan
-include $(ASAN_OBJ:.o=.d) build-asan/main.d

# ---- fuzzing: make fuzz builds the libFuzzer harnesses of tests/fuzz/ (the scene loader
# with -P overrides, the STL reader, the snapshot and checkpoint readers) with clang (Debian's
# clang package; scripts/install_deps.sh leaves it out, CI does not fuzz), ASan
# and UBSan into build-fuzz/, and runs each for FUZZ_TIME seconds (default 60) on a work
# corpus build-fuzz/corpus_NAME/ seeded from tests/fuzz/corpus/NAME/ and, for the scene
# loader, every scene of runs/, studies/, tests/scenes/ and tests/bad/. A crash is written
# to build-fuzz/ and stops the run. make test replays tests/fuzz/corpus/ with the gcc
# sanitizer build (tests/bin-asan/fuzz_NAME, no libFuzzer engine: tests/fuzz/replay.c).
FUZZ_CC     ?= clang
FUZZ_TIME   ?= 60
FUZZ_CFLAGS  = $(filter-out -O% -march=%,$(CFLAGS)) -O1 -g -fno-omit-frame-pointer \
               -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined
FUZZ_OBJ     = $(SRC:src/%.c=build-fuzz/%.o)
FUZZ_LIB     = build-fuzz/libinletsph.a
FUZZ_BIN     = $(FUZZ_NAMES:%=build-fuzz/fuzz_%)
# The HDF5 harnesses run without leak detection (HDF5 keeps what it read of a corrupt file
# when an open fails inside it, and its frames cannot be told from a handle the reader left
# open), with malloc returning NULL for sizes read from a corrupt header (as without ASan:
# HDF5 then fails the open) and in fork mode past timeouts (HDF5 loops on some corrupt
# variable-length strings: tests/fuzz/hangs/).
FUZZ_ENV     = LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
               UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1
build-fuzz/%.o: src/%.c | build-fuzz
	OMPI_CC=$(FUZZ_CC) $(CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@
build-fuzz:
	mkdir -p build-fuzz
$(FUZZ_LIB): $(FUZZ_OBJ)
	ar rcs $@ $^
build-fuzz/keep_dso.o: tests/asan_keep_dso.c | build-fuzz
	OMPI_CC=$(FUZZ_CC) $(CC) $(FUZZ_CFLAGS) -c $< -o $@
build-fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FUZZ_LIB) build-fuzz/keep_dso.o
	OMPI_CC=$(FUZZ_CC) $(CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer -Itests/fuzz -Wl,--export-dynamic-symbol=dlclose \
	    -o $@ $< build-fuzz/keep_dso.o $(FUZZ_LIB) $(LDLIBS)
# the scene harness's seeds: every scene file of the project (the folders hold other files)
build-fuzz/seeds_scene: $(wildcard runs/*.ini studies/*/*.ini tests/scenes/*.ini tests/bad/*.ini) | build-fuzz
	rm -rf $@ && mkdir -p $@ && for f in $^; do cp $$f $@/$$(echo $$f | tr / _); done
tests/bin-asan/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c tests/fuzz/fuzz.h $(ASAN_LIB) build-asan/keep_dso.o
	@mkdir -p tests/bin-asan
	$(CC) $(ASAN_CFLAGS) -Itests/fuzz -Wl,--export-dynamic-symbol=dlclose -o $@ $< tests/fuzz/replay.c \
	    build-asan/keep_dso.o $(ASAN_LIB) $(LDLIBS)
fuzz: $(FUZZ_BIN) build-fuzz/seeds_scene
	@for n in $(FUZZ_NAMES); do \
	    mkdir -p build-fuzz/corpus_$$n build-fuzz/seeds_$$n; echo "=== fuzz_$$n for $(FUZZ_TIME) s"; \
	    dict=; [ -f tests/fuzz/$$n.dict ] && dict=-dict=tests/fuzz/$$n.dict; \
	    h5=; case $$n in snapshot|checkpoint) h5="-fork=1 -ignore_timeouts=1";; esac; \
	    $(FUZZ_ENV)$$([ -n "$$h5" ] && echo :detect_leaks=0:allocator_may_return_null=1) build-fuzz/fuzz_$$n $$h5 $$dict -max_total_time=$(FUZZ_TIME) -rss_limit_mb=2048 -timeout=20 \
	        -max_len=65536 -artifact_prefix=build-fuzz/fuzz_$$n- -print_final_stats=1 build-fuzz/corpus_$$n \
	        tests/fuzz/corpus/$$n build-fuzz/seeds_$$n > build-fuzz/fuzz_$$n.log 2>&1; rc=$$?; \
	    grep -v '^#[0-9]' build-fuzz/fuzz_$$n.log | tail -12; \
	    [ $$rc -eq 0 ] || { echo "fuzz_$$n: exit $$rc (build-fuzz/fuzz_$$n.log; the input in build-fuzz/)"; exit 1; }; \
	done
clean-fuzz:
	rm -rf build-fuzz
clean: clean-fuzz
.PHONY: fuzz clean-fuzz
-include $(FUZZ_OBJ:.o=.d)

# ---- SLURM: make slurmtest brings up a one-node SLURM from Debian's slurm-wlm and munge in
# a temporary folder (tests/slurm/cluster.sh) and runs the job scripts of scripts/slurm/ on
# it (tests/slurm/run_slurm_tests.sh: a 2-task job against mpirun, a time limit mid-run
# with requeue and a bit-identical finish, a movie after it, a sweep array and its table,
# a bad and an unstable scene); it skips with a message where the packages cannot be
# installed. A few minutes on 2 cores.
slurmtest: inletsph
	@tests/slurm/run_slurm_tests.sh
.PHONY: slurmtest
