# inletsph - top-level Makefile (GNU make). Targets:
#   make            build ./inletsph
#   make test       every test, in this order: unit tests, the HEC-22 formula check, the
#                   history-word check and the documents' link check (the unit phase), MPI
#                   tests on 1, 2 and 3 ranks (case 1 also on 4), then the physics validations
#   make unit       the unit phase only (seconds)
#   make validate   the physics validations only
#   make mpitest    the MPI tests only
#   make bench      benchmark (not a test): particle-steps per second per core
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
CHECKS = tests/hec22_check.sh tests/history_words.sh tests/doc_links.sh
MPIT  = $(patsubst tests/%.c,tests/bin/%,$(wildcard tests/mpi_*.c))

all: inletsph

build/%.o: src/%.c | build
	$(CC) $(CFLAGS) -MMD -MP -c $< -o $@
build:
	mkdir -p build
$(LIB): $(OBJ)
	ar rcs $@ $^
inletsph: build/main.o $(LIB)
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)
tests/bin/%: tests/%.c tests/testutil.h tests/mpiutil.h $(LIB)
	@mkdir -p tests/bin
	$(CC) $(CFLAGS) -Itests -o $@ $< $(LIB) $(LDLIBS) $(TEST_LDLIBS)
$(VUTIL): tests/validate_util.c tests/validate_util.h tests/testutil.h | build
	$(CC) $(CFLAGS) -Itests -c $< -o $@
tests/bin/validate_%: tests/validate_%.c tests/validate_util.h tests/testutil.h $(VUTIL) $(LIB)
	@mkdir -p tests/bin
	$(CC) $(CFLAGS) -Itests -o $@ $< $(VUTIL) $(LIB) $(LDLIBS) $(TEST_LDLIBS)

# The LD_PRELOAD shim of test_faults (tests/fullfs.c): a full disk under one folder.
SHIM = tests/bin/libfullfs.so
$(SHIM): tests/fullfs.c
	@mkdir -p tests/bin
	$(CC) -O2 -g -Wall -Wextra -shared -fPIC -o $@ $< -ldl
tests/bin/test_faults tests/bin-asan/test_faults: $(SHIM)

unit: $(UNIT) inletsph
	@scripts/run_tests.sh unit $(UNIT) $(CHECKS)
validate: $(VALID) inletsph
	@scripts/run_tests.sh validate $(VALID)
mpitest: $(MPIT) inletsph
	@scripts/run_tests.sh mpi $(MPIT)
test: $(UNIT) $(VALID) $(MPIT) inletsph
	@scripts/run_tests.sh all $(UNIT) $(CHECKS) $(MPIT) $(VALID)
build/bench: bench/bench.c $(LIB)
	$(CC) $(CFLAGS) -o $@ $< $(LIB) $(LDLIBS)
build/study_%: studies/%/*.c $(LIB)
	$(CC) $(CFLAGS) -o $@ $(filter %.c,$^) $(LIB) $(LDLIBS)
study: $(patsubst studies/%/,build/study_%,$(dir $(wildcard studies/*/*.c)))
bench: inletsph build/bench
	@scripts/bench.sh

# the quick speed-accuracy chart (docs/speed_accuracy.md): two one-rank runs at a time, niced
chart: inletsph
	nice -n 5 scripts/speed_accuracy.py --quick

clean:
	rm -rf build tests/bin inletsph

.PHONY: all unit validate mpitest test bench study chart clean
-include $(OBJ:.o=.d) build/main.d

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
clean-asan:
	rm -rf build-asan tests/bin-asan
clean: clean-asan
.PHONY: asan clean-asan
-include $(ASAN_OBJ:.o=.d)
