# sph2d: build, test, install, benchmark and validation report.
#
#   make deps      Debian packages (only the missing ones) and the Python venv .venv
#   make           build/bin/sph2d, build/lib/libsph2d.so, build/plugins/*.so
#   make test      every CMocka and pytest test     (SANITIZE=1: under ASan + UBSan), then
#                  test-oom: an allocation failure at each allocation of three small runs
#   make report    the validation suite at default resolution -> reports/latest/
#   make nightly   the same, compared with the stored baselines (exit 1 on regression) -> reports/nightly/
#   make bench     the dam-break benchmark -> build/bench/bench.csv
#   make bench-compare [REV=HEAD~1] [ROUNDS=2] [WORK=1e7] [ARGS=...]   this tree against a
#                  baseline commit, as ratios
#   make fuzz [FUZZ_TIME=600]   libFuzzer on the case reader, seeded with every case -> build-fuzz/
#   make install PREFIX=/usr/local
#   make clean

SANITIZE ?= 0
ifeq ($(SANITIZE),1)
BUILD ?= build-san
SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
OPT ?= -O1 -g
else
BUILD ?= build
SANFLAGS :=
OPT ?= -O3 -g
endif
PREFIX ?= /usr/local
THREADS ?= 2
# V=1 shows the full compiler command lines
ifeq ($(V),1)
Q :=
say = @true
else
Q := @
say = @printf '  %-6s %s\n' $(1) $(2)
endif

CC ?= cc
WARN := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Werror=implicit-function-declaration
# -fno-math-errno: nothing reads errno after a math call, and sqrt then compiles to one instruction
CFLAGS_ALL := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(OPT) $(WARN) -fPIC -fopenmp -fno-math-errno \
  $(SANFLAGS) $(CFLAGS)
LDFLAGS_ALL := -fopenmp $(SANFLAGS) $(LDFLAGS)

# HDF5 and GSL come from Debian's packages (pkg-config for HDF5's serial flavour).
HDF5_CFLAGS = $(shell pkg-config --cflags hdf5-serial 2>/dev/null || pkg-config --cflags hdf5 2>/dev/null)
HDF5_LIBS = $(shell pkg-config --libs hdf5-serial 2>/dev/null || pkg-config --libs hdf5 2>/dev/null)
GSL_LIBS = $(shell pkg-config --libs gsl 2>/dev/null || echo -lgsl -lgslcblas -lm)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

# ---------------------------------------------------------------- dependencies
APT_PACKAGES := gcc g++ make pkg-config libgsl-dev libhdf5-dev libcmocka-dev hdf5-tools valgrind
VENV := .venv
PY := $(VENV)/bin/python
DEPS_STAMP := $(VENV)/.sph2d-deps

.PHONY: all deps apt-deps build-all test test-c test-py test-oom test-ci-san report nightly bench bench-compare install clean lib cli plugins fuzz

all: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory build-all

deps: $(DEPS_STAMP)

# apt-get only for what dpkg says is missing; nothing at all when everything is there.
apt-deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  export DEBIAN_FRONTEND=noninteractive; \
	  $$SUDO apt-get update -q && $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	fi

$(DEPS_STAMP): validation/requirements.txt validation/pyproject.toml
	@$(MAKE) --no-print-directory apt-deps
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r validation/requirements.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e validation
	@touch $@

# ---------------------------------------------------------------- build
CORE_SRC := $(wildcard core/src/*.c core/src/*/*.c)
# core/src/ by part: io/ (case and output files), solver/ (the passes of a step), boundaries/
# (wall models), bodies/ (rigid bodies), host/ (the plugin host); internal headers are found
# from every part
CORE_DIRS := $(sort $(patsubst %/,%,$(dir $(CORE_SRC))))
CORE_INC := $(addprefix -I,$(CORE_DIRS))
CORE_OBJ := $(CORE_SRC:core/src/%.c=$(BUILD)/obj/core/%.o)
# ALLOC_FAULT=1 (make test-oom): the core's allocations go through counting wrappers that
# fail the N-th one on request (core/tests/oom/alloc_fault.h)
ifeq ($(ALLOC_FAULT),1)
CFLAGS_ALL += -include core/tests/oom/alloc_fault.h
CORE_OBJ += $(BUILD)/obj/alloc_fault.o
endif
CLI_SRC := $(wildcard core/cli/*.c)
CLI_OBJ := $(CLI_SRC:core/cli/%.c=$(BUILD)/obj/cli/%.o)
PLUGIN_DIRS := $(patsubst %/,%,$(dir $(wildcard plugins/*/*.c)))
PLUGIN_NAMES := $(sort $(notdir $(PLUGIN_DIRS)))
PLUGIN_SO := $(PLUGIN_NAMES:%=$(BUILD)/plugins/%.so)
TEST_SRC := $(wildcard core/tests/test_*.c)
TEST_BIN := $(TEST_SRC:core/tests/%.c=$(BUILD)/tests/%)
TEST_PLUGIN_SRC := $(wildcard core/tests/plugins/*.c)
# fixtures written in C++ (plugin.h compiles as C++17; the entry keeps its C name)
TEST_PLUGIN_CXX := $(wildcard core/tests/plugins/*.cpp)
TEST_PLUGIN_SO := $(TEST_PLUGIN_SRC:core/tests/plugins/%.c=$(BUILD)/tests/plugins/%.so) \
  $(TEST_PLUGIN_CXX:core/tests/plugins/%.cpp=$(BUILD)/tests/plugins/%.so)
# LD_PRELOAD objects of the reliability tests (a disk that fills up, a read-only folder)
TEST_PRELOAD_SO := $(patsubst core/tests/preload/%.c,$(BUILD)/tests/preload/%.so,$(wildcard core/tests/preload/*.c))
HEADERS := $(wildcard core/include/sph2d/*.h) $(wildcard core/src/*.h core/src/*/*.h)

# libsph2d.so.$(SOVERSION) carries that soname (binaries record it); libsph2d.so links to it.
# SOVERSION changes when the library's API or the layout of a struct callers allocate does.
SOVERSION := 2
LIB := $(BUILD)/lib/libsph2d.so
LIB_REAL := $(BUILD)/lib/libsph2d.so.$(SOVERSION)
BIN := $(BUILD)/bin/sph2d
BENCH_BIN := $(BUILD)/bin/sph2d-bench
GITREV_H := $(BUILD)/gen/gitrev.h

build-all: $(LIB) $(BIN) $(PLUGIN_SO)
lib: $(LIB)
cli: $(BIN)
plugins: $(PLUGIN_SO)

# The git revision, rewritten only when it changes so that nothing rebuilds needlessly.
$(GITREV_H): FORCE
	@mkdir -p $(dir $@)
	@rev=$$(git describe --always --dirty --abbrev=12 2>/dev/null || echo unknown); \
	line="#define SPH2D_GIT_REVISION \"$$rev\""; \
	[ -f $@ ] && [ "$$(cat $@)" = "$$line" ] || echo "$$line" > $@
FORCE:

# only the file that records the revision waits for (and rebuilds on) the generated header
$(BUILD)/obj/core/io/output_write.o: $(GITREV_H)

# -MMD: each object also depends on every file its source includes (pair_loop_v3.c includes
# pair_loop.c, which is no header), recorded in a .d file next to it
$(BUILD)/obj/core/%.o: core/src/%.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(call say,CC,$<)
	$(Q)$(CC) $(CFLAGS_ALL) -MMD -MP -Icore/include $(CORE_INC) -I$(BUILD)/gen $(HDF5_CFLAGS) \
	  -c $< -o $@
-include $(CORE_OBJ:.o=.d)

$(BUILD)/obj/alloc_fault.o: core/tests/oom/alloc_fault.c core/tests/oom/alloc_fault.h
	@mkdir -p $(dir $@)
	$(call say,CC,$<)
	$(Q)$(CC) $(CFLAGS_ALL) -c $< -o $@

$(LIB_REAL): $(CORE_OBJ)
	@mkdir -p $(dir $@)
	$(call say,LD,$@)
	$(Q)$(CC) -shared -Wl,-soname,libsph2d.so.$(SOVERSION) -o $@ $^ $(LDFLAGS_ALL) $(HDF5_LIBS) \
	  $(GSL_LIBS) -ldl -lm

$(LIB): $(LIB_REAL)
	$(Q)ln -sf libsph2d.so.$(SOVERSION) $@

$(BUILD)/obj/cli/%.o: core/cli/%.c $(HEADERS) $(wildcard core/cli/*.h)
	@mkdir -p $(dir $@)
	$(call say,CC,$<)
	$(Q)$(CC) $(CFLAGS_ALL) -Icore/include -c $< -o $@

$(BIN): $(CLI_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	$(call say,LD,$@)
	$(Q)$(CC) -o $@ $(CLI_OBJ) -L$(BUILD)/lib -lsph2d -Wl,-rpath,'$$ORIGIN/../lib' $(LDFLAGS_ALL) -lm

# Each plugin folder builds one shared object from plugin.h alone: no core library.
.SECONDEXPANSION:
$(BUILD)/plugins/%.so: $$(wildcard plugins/%/*.c) $$(wildcard plugins/%/*.h) core/include/sph2d/plugin.h
	@mkdir -p $(dir $@)
	$(call say,PLUGIN,$@)
	$(Q)$(CC) $(CFLAGS_ALL) -fvisibility=hidden -Icore/include -shared -o $@ $(filter %.c,$^) -lm

# ---------------------------------------------------------------- tests
$(BUILD)/tests/plugins/%.so: core/tests/plugins/%.c $(wildcard core/tests/plugins/*.h) core/include/sph2d/plugin.h
	@mkdir -p $(dir $@)
	$(call say,PLUGIN,$@)
	$(Q)$(CC) $(CFLAGS_ALL) -fvisibility=hidden -Icore/include -shared -o $@ $< -lm

CXX ?= g++
$(BUILD)/tests/plugins/%.so: core/tests/plugins/%.cpp core/include/sph2d/plugin.h
	@mkdir -p $(dir $@)
	$(call say,PLUGIN,$@)
	$(Q)$(CXX) -std=c++17 $(OPT) -Wall -Wextra -pedantic -Werror -fPIC -fvisibility=hidden $(SANFLAGS) \
	  -Icore/include -shared -o $@ $< -lm

$(BUILD)/tests/preload/%.so: core/tests/preload/%.c
	@mkdir -p $(dir $@)
	$(call say,PRELOAD,$@)
	$(Q)$(CC) -std=c11 -O1 -g -Wall -Wextra -fPIC -shared -o $@ $< -ldl

$(BUILD)/tests/%: core/tests/%.c $(wildcard core/tests/*.h) $(LIB) $(HEADERS)
	@mkdir -p $(dir $@)
	$(call say,TEST,$@)
	$(Q)$(CC) $(CFLAGS_ALL) -Icore/include $(CORE_INC) -Icore/tests $(HDF5_CFLAGS) \
	  -DSPH2D_TEST_DATA='"$(abspath core/tests)"' -o $@ $< \
	  -L$(BUILD)/lib -lsph2d -Wl,-rpath,'$$ORIGIN/../lib' $(LDFLAGS_ALL) $(CMOCKA_LIBS) $(HDF5_LIBS) -ldl -lm

# Sanitized runs: leaks of the dlopen'ed objects are reported by LSan where ptrace works.
# Sleeping OpenMP waits: spinning threads collapse when another job shares the two cores.
# The C tests' threads sleep at barriers; sphval's runner chooses for the runs of the pytest
# tests (sphval.solver.wait_policy: spinning while the cores are idle is 3x faster here).
# (verify_asan_link_order=0: the reliability tests preload an object before ASan's runtime)
TEST_ENV := SPH2D_BUILD=$(abspath $(BUILD)) SPH2D_PLUGIN_PATH= OMP_NUM_THREADS=2 SPH2D_SANITIZE=$(SANITIZE) \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=0:verify_asan_link_order=0 UBSAN_OPTIONS=print_stacktrace=1

test: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory test-c test-py test-oom

# TEST_SELECT="abi case_io": only those CMocka tests
TEST_SELECT ?=
TEST_RUN := $(if $(TEST_SELECT),$(TEST_SELECT:%=$(BUILD)/tests/test_%),$(TEST_BIN))

test-c: build-all $(TEST_RUN) $(TEST_PLUGIN_SO)
	@fail=0; for t in $(TEST_RUN); do \
	  echo "== $$t"; $(TEST_ENV) OMP_WAIT_POLICY=passive $$t || fail=1; \
	done; [ $$fail = 0 ] || { echo "CMocka tests FAILED"; exit 1; }

test-py: build-all $(TEST_PLUGIN_SO) $(TEST_PRELOAD_SO)
	$(TEST_ENV) $(PY) -m pytest -q validation/tests

# An allocation failure at each allocation of the core in small runs of three cases, one
# run per allocation (SQLite's way), under ASan + UBSan + LSan: each must end with exit 1 and
# "out of memory", never a crash, a sanitizer report or a leak (core/tests/oom/check.py).
OOM_BUILD := build-oom
test-oom: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory BUILD=$(OOM_BUILD) SANITIZE=1 ALLOC_FAULT=1 build-all
	SPH2D_BUILD=$(abspath $(OOM_BUILD)) SPH2D_PLUGIN_PATH= OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive \
	  $(PY) core/tests/oom/check.py

# CI's sanitizer pass (.ci/run, after make test): the CMocka tests of the parsers, the ABI and
# the plugins under ASan + UBSan, on test-oom's sanitized core (its fault injection is idle
# unless asked), so only the tests compile again.  The four stepping-heavy tests (bodies,
# boundary, contact, physics) take 6 minutes under ASan here: `make test-c SANITIZE=1` runs
# them, not CI.
CI_SAN_TESTS := abi case_io eos kernels neighbors rheology layout
test-ci-san: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory BUILD=$(OOM_BUILD) SANITIZE=1 ALLOC_FAULT=1 TEST_SELECT="$(CI_SAN_TESTS)" test-c

# ---------------------------------------------------------------- report, bench
report: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory build-all
	SPH2D_BUILD=$(abspath $(BUILD)) $(VENV)/bin/sphval report-suite --threads $(THREADS) --out reports/latest

# Every case at its default resolution, the report, and the comparison with the baselines in
# validation/baselines/ (exit 1 on a regression); history in runs/nightly/history.csv.
# NIGHTLY_ARGS=--update-baseline stores tonight's runs as the baseline (after an intended change).
NIGHTLY_ARGS ?=
nightly: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory build-all
	SPH2D_BUILD=$(abspath $(BUILD)) $(VENV)/bin/sphval nightly --threads $(THREADS) --quiet --out reports/nightly $(NIGHTLY_ARGS)

$(BENCH_BIN): core/bench/bench.c $(LIB) $(HEADERS)
	@mkdir -p $(dir $@)
	$(call say,LD,$@)
	$(Q)$(CC) $(CFLAGS_ALL) -Icore/include $(CORE_INC) -o $@ $< -L$(BUILD)/lib -lsph2d \
	  -Wl,-rpath,'$$ORIGIN/../lib' $(LDFLAGS_ALL) -lm

bench: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory build-all $(BENCH_BIN)
	@mkdir -p $(BUILD)/bench
	$(BENCH_BIN) --plugin-path $(BUILD)/plugins --csv $(BUILD)/bench/bench.csv $(BENCH_ARGS)

bench-compare: $(DEPS_STAMP)
	@$(MAKE) --no-print-directory build-all $(BENCH_BIN)
	@REV=$(or $(REV),HEAD~1) sh core/bench/compare.sh

# ---------------------------------------------------------------- fuzz
# libFuzzer (clang's, from Debian): in-process, so each input costs a file write and a read,
# not a fork; coverage-guided over the reader's sources, which are built here with clang and
# ASan + UBSan; it prints executions and coverage as it goes.  The seeds are every case at
# coarse resolution, written by sphval; the corpus grows in build-fuzz/corpus, and what it
# finds lands in build-fuzz/findings/ (each becomes a file of core/tests/damaged/).
FUZZ_TIME ?= 600
FUZZ_CC ?= clang-14
FUZZ_PACKAGES := clang-14 libclang-rt-14-dev
FUZZ_DIR := build-fuzz
FUZZ_SRC := core/src/error.c core/src/host/paramset.c \
  $(filter-out core/src/io/output_write.c core/src/io/file_info.c core/src/io/checkpoint.c,$(wildcard core/src/io/*.c))
FUZZ_BIN := $(FUZZ_DIR)/fuzz_case_read
FUZZ_SEEDS := hydrostatic dam_break dam_break_wall wedge wedge_free_fall bodies cylinder_in_tank

$(FUZZ_BIN): core/fuzz/fuzz_case_read.c $(FUZZ_SRC) $(HEADERS)
	@$(MAKE) --no-print-directory apt-deps APT_PACKAGES="$(FUZZ_PACKAGES)"
	@mkdir -p $(dir $@)
	$(call say,FUZZ,$@)
	$(Q)$(FUZZ_CC) -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -g -O1 -fno-omit-frame-pointer \
	  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Icore/include $(CORE_INC) \
	  $(HDF5_CFLAGS) core/fuzz/fuzz_case_read.c $(FUZZ_SRC) -o $@ $(HDF5_LIBS) $(GSL_LIBS) -lm

fuzz: $(DEPS_STAMP) $(FUZZ_BIN)
	@mkdir -p $(FUZZ_DIR)/seeds $(FUZZ_DIR)/corpus $(FUZZ_DIR)/findings
	@for c in $(FUZZ_SEEDS); do $(VENV)/bin/sphval build $$c --resolution coarse \
	  -o $(FUZZ_DIR)/seeds/$$c.h5 >/dev/null || exit 1; done
	ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=core/fuzz/lsan.supp $(FUZZ_BIN) -max_total_time=$(FUZZ_TIME) -timeout=20 -print_final_stats=1 \
	  -artifact_prefix=$(FUZZ_DIR)/findings/ $(FUZZ_DIR)/corpus $(FUZZ_DIR)/seeds

# ---------------------------------------------------------------- install
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/sph2d/plugins \
	  $(DESTDIR)$(PREFIX)/include/sph2d $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 755 $(BIN) $(DESTDIR)$(PREFIX)/bin/sph2d
	install -m 755 $(LIB_REAL) $(DESTDIR)$(PREFIX)/lib/libsph2d.so.$(SOVERSION)
	ln -sf libsph2d.so.$(SOVERSION) $(DESTDIR)$(PREFIX)/lib/libsph2d.so
	install -m 644 core/include/sph2d/plugin.h core/include/sph2d/sph2d.h $(DESTDIR)$(PREFIX)/include/sph2d/
	install -m 755 $(PLUGIN_SO) $(DESTDIR)$(PREFIX)/lib/sph2d/plugins/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(shell sed -n 's/^#define SPH2D_VERSION "\(.*\)"/\1/p' core/include/sph2d/sph2d.h)|g' \
	  core/sph2d.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/sph2d.pc

clean:
	rm -rf build build-san build-fuzz build-oom
