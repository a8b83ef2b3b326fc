# inletsph - top-level Makefile (GNU make). Targets:
#   make            build ./inletsph
#   make test       every test, in this order: unit tests, the HEC-22 formula check and the
#                   history-word check (the unit phase), MPI tests on 1, 2 and 3 ranks, then the
#                   physics validations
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
CHECKS = tests/hec22_check.sh tests/history_words.sh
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
build/study_%: studies/%.c $(LIB)
	$(CC) $(CFLAGS) -o $@ $< $(LIB) $(LDLIBS)
study: $(patsubst studies/%.c,build/study_%,$(wildcard studies/*.c))
bench: inletsph build/bench
	@scripts/bench.sh

clean:
	rm -rf build tests/bin inletsph

.PHONY: all unit validate mpitest test bench study clean
-include $(OBJ:.o=.d) build/main.d
