# cranesim - plain Makefile.  `make` builds ./cranesim, `make test` builds and
# runs every test (`make test T=friction` one of them), `make deps` installs
# missing Debian packages.
#   OPENMP=0   serial build (every test passes without OpenMP)
#   SAN=1      address and undefined-behaviour sanitizers (or `make sanitize`)
#   MPI=1      Open MPI build: `mpirun -n N ./cranesim run STUDY.ini` spreads
#              a sweep over N processes (OpenMP threads inside each)
#   STATIC_LIBS=0  GSL and SUNDIALS as shared objects (static by default
#              where Debian ships the archives)
# `make` alone builds ./cranesim (the included $(CONFIG_MK) below has a
# rule, which would otherwise be the first target)
.DEFAULT_GOAL := all
CC      ?= cc
OPENMP  ?= 1
SAN     ?= 0
MPI     ?= 0
CSTD     = -std=c11 -D_POSIX_C_SOURCE=200809L
WARN     = -Wall -Wextra -Wshadow -Wno-unused-parameter
# -O3: the engine's small fixed-size loops (4 x 4 transforms, 13 x 13
# factors) unroll and vectorise, a whole run 15 % faster with the same
# numbers (no -ffast-math; x86-64-v2 has no FMA to contract into)
OPT     ?= -O3 -march=x86-64-v2
# the layers, lowest first (tests/test_layers.sh: none includes a higher
# one's header); include/cranesim holds the public API, each layer's
# private headers sit beside its .c files
LAYERS   = base engine numerics io study fit cli
INC      = -Iinclude/cranesim $(LAYERS:%=-Isrc/%)
CFLAGS  += $(CSTD) $(WARN) $(OPT) -g $(INC) $(PKG_CFLAGS) -MMD -MP
BUILD    = build
ifeq ($(OPENMP),1)
  CFLAGS  += -fopenmp
  LDFLAGS += -fopenmp
  BUILD   := $(BUILD)/omp
else
  CFLAGS  += -Wno-unknown-pragmas   # the OpenMP pragmas, ignored on purpose
  BUILD   := $(BUILD)/serial
endif
ifeq ($(MPI),1)
  CC       = mpicc
  CFLAGS  += -DCS_MPI
  BUILD   := $(BUILD)-mpi
endif
ifeq ($(SAN),1)
  OPT      = -O1 -fno-omit-frame-pointer
  CFLAGS  += -fsanitize=address,undefined -fno-sanitize-recover=undefined
  LDFLAGS += -fsanitize=address,undefined
  BUILD   := $(BUILD)-san
endif


# Debian packages the build and the tests need
# (Open MPI: for `make MPI=1` and the test that runs a study on 2 ranks)
DEBS     = pkgconf libinih-dev libnlopt-dev libsundials-dev libgsl-dev gnuplot-nox openmpi-bin libopenmpi-dev \
           clang libclang-rt-14-dev help2man
DEPS_OK  = $(BUILD)/.deps-ok
# packages only the tests need (make run does not): a headless browser that
# loads report.html (tests/test_report_html.sh)
TEST_DEBS    = chromium
TEST_DEPS_OK = $(BUILD)/.test-deps-ok

# libraries: pkg-config where Debian ships a .pc file (inih, nlopt, gsl),
# plain flags for SUNDIALS (Debian 12's 6.4 ships none).  Their flags are
# asked of pkg-config only after `make deps` has installed the packages:
# $(CONFIG_MK) is made from them by a rule that depends on the install, and
# is included, so GNU make remakes it first and then reads this Makefile
# again with the flags (on a bare machine the first `make run` installs,
# writes it, restarts and links; tests/test_fresh_make.sh checks it).
# Goals that need no library (clean, uninstall) skip it.
PKGS      ?= inih nlopt gsl
CONFIG_MK  = $(BUILD)/config.mk
NOLIB_GOALS = clean uninstall
ifneq ($(filter-out $(NOLIB_GOALS),$(or $(MAKECMDGOALS),all)),)
include $(CONFIG_MK)
endif
$(CONFIG_MK): $(DEPS_OK)
	@cf=$$(pkg-config --cflags $(PKGS)) && lf=$$(pkg-config --libs $(PKGS)) || \
	  { echo "Makefile: pkg-config cannot find $(PKGS) after make deps" >&2; exit 1; }; \
	printf 'PKG_CFLAGS := %s\nPKG_LIBS := %s\n' "$$cf" "$$lf" > $@.tmp && mv -f $@.tmp $@

# GSL and SUNDIALS link statically where the archive is there (Debian's
# -dev packages ship it): a default run takes 0.1 s as a whole process, and
# loading and relocating their shared objects took 1.2 ms of it.
# STATIC_LIBS=0 links every library as a shared object.
STATIC_LIBS ?= 1
STATIC_SET   = gsl gslcblas sundials_cvode sundials_sunlinsoldense sundials_sunmatrixdense \
               sundials_nvecserial
archive_of   = $(if $(filter 1,$(STATIC_LIBS)),$(if $(filter $(1),$(STATIC_SET)),$(wildcard $(shell $(CC) -print-file-name=lib$(1).a))))
link_lib     = $(or $(call archive_of,$(1)),-l$(1))
NUM_LIBS    := $(foreach w,$(PKG_LIBS) -lsundials_cvode -lsundials_sunlinsoldense \
                 -lsundials_sunmatrixdense -lsundials_nvecserial -lm,$(if $(filter -l%,$(w)),$(call link_lib,$(w:-l%=%)),$(w)))
LDLIBS  += $(NUM_LIBS)

# the commit goes into results manifests; sys.o rebuilds when it changes
GIT     := $(shell git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(shell git diff --quiet HEAD 2>/dev/null || echo -dirty)

# the library: every layer but the command line, which is the program
LIB_SRC  = $(foreach l,$(filter-out cli,$(LAYERS)),$(wildcard src/$(l)/*.c))
LIB_OBJ  = $(LIB_SRC:src/%.c=$(BUILD)/%.o)
CLI_OBJ  = $(patsubst src/%.c,$(BUILD)/%.o,$(wildcard src/cli/*.c))
LIB      = $(BUILD)/libcranesim.a
TESTS    = $(patsubst tests/%.c,%,$(filter-out tests/check.c,$(wildcard tests/test_*.c)))
TEST_BIN = $(TESTS:%=$(BUILD)/tests/%)

.PHONY: all deps test-deps test sanitize bench bench-ident clean run plots fuzz install uninstall
all: cranesim

deps: $(DEPS_OK)
$(DEPS_OK): Makefile
	@missing=""; for p in $(DEBS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
	@mkdir -p $(BUILD) && touch $@

test-deps: $(TEST_DEPS_OK)
$(TEST_DEPS_OK): Makefile | $(DEPS_OK)
	@missing=""; for p in $(TEST_DEBS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing for the tests:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
	@touch $@

# every object depends on the headers it includes (-MMD -MP writes the .d files)
$(BUILD)/%.o: src/%.c | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@
-include $(wildcard $(BUILD)/*/*.d $(BUILD)/tests/*.d)

$(BUILD)/git-$(GIT).stamp:
	@mkdir -p $(BUILD) && rm -f $(BUILD)/git-*.stamp && touch $@
$(BUILD)/base/sys.o: CFLAGS += -DCS_GIT='"$(GIT)"'
$(BUILD)/base/sys.o: $(BUILD)/git-$(GIT).stamp

$(LIB): $(LIB_OBJ)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/cranesim: $(CLI_OBJ) $(LIB)
	$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

# ./cranesim is the program of the last plain build (sanitizer builds keep
# theirs in $(BUILD) only)
cranesim: $(BUILD)/cranesim
ifeq ($(SAN),0)
	@cmp -s $< $@ || { cp $< $@.new && mv -f $@.new $@; }
endif
.PHONY: cranesim

# tests may include the private headers of every layer (the block solver, ...)
$(BUILD)/tests/%: tests/%.c tests/check.c tests/check.h $(LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests $< tests/check.c $(LIB) $(LDFLAGS) $(LDLIBS) -o $@

# run every test binary, then the command-line tests and (in the default
# OpenMP build) the MPI test against the MPI build; one closing line.
# make test T=NAME runs one test and builds only what it needs: T=friction
# (or T=test_friction) tests/test_friction.c; T=cli tests/test_cli.sh, and
# so T=layers, report_html, fresh_make, mpi, fuzz
T_NAME   = $(patsubst %.c,%,$(patsubst %.sh,%,$(patsubst test_%,%,$(T))))
TEST_RUN = $(if $(T),$(filter $(BUILD)/tests/test_$(T_NAME),$(TEST_BIN)),$(TEST_BIN))
ifeq ($(OPENMP)$(SAN)$(MPI),100)
ifneq ($(if $(T),$(filter mpi,$(T_NAME)),all),)
MPI_EXE  = build/omp-mpi/cranesim
endif
ifneq ($(if $(T),$(filter fuzz,$(T_NAME)),all),)
WITH_FUZZ = 1
FUZZ_RUN = $(FUZZ_DIR)
endif
endif
test: $(TEST_DEPS_OK) $(TEST_RUN) $(BUILD)/cranesim
ifneq ($(MPI_EXE),)
	@$(MAKE) --no-print-directory MPI=1 $(MPI_EXE)
endif
ifneq ($(WITH_FUZZ),)
	@$(MAKE) --no-print-directory $(FUZZERS) > /dev/null
endif
	@./tests/run_tests.sh $(BUILD)/tests $(BUILD)/cranesim "$(MPI_EXE)" "$(FUZZ_RUN)" "$(T)"

sanitize:
	$(MAKE) SAN=1 test

# (a sanitizer build, SAN=1, leaves ./cranesim alone and runs its own)
run: cranesim
	$(if $(filter 0,$(SAN)),./cranesim,$(BUILD)/cranesim) simulate --out results/default

# figures and report of a results folder: make plots RESULTS=results/paper
plots: cranesim
	@test -n "$(RESULTS)" || { echo "usage: make plots RESULTS=results/<name>"; exit 2; }
	./scripts/plot.sh $(RESULTS) ./cranesim

$(BUILD)/bench_integrators: tests/bench_integrators.c $(LIB)
	$(CC) $(CFLAGS) $< $(LIB) $(LDFLAGS) $(LDLIBS) -o $@

$(BUILD)/bench_wall: tests/bench_wall.c
	$(CC) $(CFLAGS) $< -o $@

# figures, never timed tests: integrators' accuracy against cost, sweeps
bench: cranesim $(BUILD)/bench_integrators $(BUILD)/bench_wall
ifneq ($(MPI_EXE),)
	@$(MAKE) --no-print-directory MPI=1 $(MPI_EXE)
endif
	./scripts/bench.sh ./cranesim $(BUILD)/bench_integrators $(BUILD)/bench_wall

# the randomized identification suite (docs/benchmarks.md): rig records of
# seeded random truths made by scripts/independent_rig.py (Debian's scipy,
# installed here when missing), fitted from the generic start and scored;
#   make bench-ident IDENT_COUNT=20 IDENT_SETS=abcf IDENT_DIR=/tmp/suite
# (the records take 2-5 min a truth to make; IDENT_DIR keeps them for reruns)
BENCH_DEBS  = python3-scipy python3-numpy
IDENT_COUNT ?= 5
IDENT_SETS  ?= abc
IDENT_SEED  ?= 2026
IDENT_DIR   ?= build/ident_suite_$(IDENT_SEED)_$(IDENT_COUNT)
bench-ident: cranesim
	@for p in $(BENCH_DEBS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; fi
	@mkdir -p $(IDENT_DIR)
	./scripts/bench_ident.sh ./cranesim $(IDENT_DIR) --count $(IDENT_COUNT) --seed $(IDENT_SEED) --sets $(IDENT_SETS)
	./scripts/bench_coverage.sh ./cranesim --count 20
	./scripts/bench_crane_ident.sh ./cranesim --count 5 --seed $(IDENT_SEED)

# libFuzzer harnesses (clang, ASan, UBSan) for the model, study, data-CSV,
# drive-table and --set parsers and for measured records (a study and its
# data files in one input), seeded from the shipped files:
#   make fuzz FUZZ_S=600     each for 600 s (make test runs them for 3 s)
FUZZ_S     ?= 60
FUZZ_DIR    = build/fuzz
FUZZ_FLAGS  = -std=c11 -D_POSIX_C_SOURCE=200809L -O1 -g -fno-omit-frame-pointer $(INC) \
              $(PKG_CFLAGS) -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_OBJ    = $(LIB_SRC:src/%.c=$(FUZZ_DIR)/%.o)
FUZZERS     = $(patsubst tests/fuzz/%.c,$(FUZZ_DIR)/%,$(wildcard tests/fuzz/fuzz_*.c))
$(FUZZ_DIR)/%.o: src/%.c | $(DEPS_OK)
	@mkdir -p $(dir $@)
	clang $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@
$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_OBJ)
	clang $(FUZZ_FLAGS) -fsanitize=fuzzer $< $(FUZZ_OBJ) $(filter-out -fopenmp,$(LDLIBS)) -o $@
-include $(wildcard $(FUZZ_DIR)/*/*.d)
.SECONDARY: $(FUZZ_OBJ)
fuzz: $(FUZZERS)
	./scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_S)

# install like a Unix tool: the program, its man page (made by help2man
# from `cranesim --help` and `--version`, so the two cannot drift), the
# shipped studies with their data and models, and the docs:
#   make install PREFIX=/usr/local DESTDIR=      make uninstall (the same)
PREFIX  ?= /usr/local
DESTDIR ?=
BINDIR   = $(DESTDIR)$(PREFIX)/bin
MAN1DIR  = $(DESTDIR)$(PREFIX)/share/man/man1
DATADIR  = $(DESTDIR)$(PREFIX)/share/cranesim
DOCDIR   = $(DESTDIR)$(PREFIX)/share/doc/cranesim
$(BUILD)/cranesim.1: $(BUILD)/cranesim
	help2man --no-info --no-discard-stderr --section=1 \
	  --name="truck-mounted crane dynamics with LuGre joint friction" $< > $@.tmp && mv -f $@.tmp $@
install: cranesim $(BUILD)/cranesim.1
	install -d $(BINDIR) $(MAN1DIR) $(DATADIR) $(DOCDIR)
	install -m 755 $(BUILD)/cranesim $(BINDIR)/cranesim
	install -m 644 $(BUILD)/cranesim.1 $(MAN1DIR)/cranesim.1
	cp -R studies $(DATADIR)/ && chmod -R u=rwX,go=rX $(DATADIR)/studies
	install -m 644 README.md docs/*.md $(DOCDIR)/
uninstall:
	rm -f $(BINDIR)/cranesim $(MAN1DIR)/cranesim.1
	rm -rf $(DATADIR) $(DOCDIR)

clean:
	rm -rf build cranesim
