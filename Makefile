# vtm — GNU make build.
#
#   make           build/vtm (the CLI) and build/libvtm.a
#   make demo      install missing Debian packages, build, mesh the built-in demo
#   make docs      regenerate the pictures docs/demo-*.svg of the README
#   make test      install missing Debian packages, build and run every test
#   make bench     build and run the benchmarks (needs CGAL, the peer)
#   make python    the Python module into build/python/vtm (PYTHONPATH=build/python;
#                  `pip install --no-build-isolation ./python` installs it)
#   make sweep     the CLI on every model of CGAL's demo data, a row each
#                  (bench/sweep.cpp; options in SWEEP_FLAGS='--only joint --cgal')
#   make sanitize  the tests built with AddressSanitizer and UBSan (clang++-14,
#                  -Werror, build-asan/) and run; SANITIZE_TESTS='test_formats'
#                  for some
#   make fuzz      the libFuzzer targets of tests/fuzz/, one per reader and one
#                  for the whole pipeline, built on the same objects into
#                  build-asan/fuzz/ and run FUZZ_SECONDS (60) seconds each on a
#                  scratch copy of their seed corpus (tests/fuzz/corpus/);
#                  FUZZ_TARGETS='off vtu' for some, FUZZ_RUNS=N for N
#                  executions each instead
#   make tsan      the threaded tests under ThreadSanitizer (build-tsan/);
#                  TSAN_TESTS='test_parallel' for some
#   make clean
#
# CXXFLAGS, CPPFLAGS and LDFLAGS are yours: `make CXXFLAGS='-O3 -march=native'`
# or `make LDFLAGS=-static`. The flags vtm needs are kept apart in VTM_*.

CXX      ?= g++
CXXFLAGS ?= -O2 -g
BUILD    ?= build

# Required: C++17, IEEE double evaluation for the exact predicates (no fused
# multiply-add contraction, no fast-math), and the include paths.
EIGEN_CFLAGS := $(shell pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)
VTM_CXXFLAGS := -std=c++17 -ffp-contract=off -fno-fast-math -Wall -Wextra -MMD -MP
VTM_CPPFLAGS := -I. $(EIGEN_CFLAGS)
VTM_LDLIBS   := -pthread
PEER_LDLIBS  := -lgmpxx -lgmp -lmpfr

ENGINE_SRC := vtm.cpp $(wildcard delaunay/*.cpp)
PICTURES_SRC := $(wildcard examples/pictures/*.cpp)
CLI_SRC    := $(wildcard examples/cli/*.cpp)
TEST_SRC   := $(filter-out tests/test_main.cpp,$(wildcard tests/test_*.cpp))
BENCH_SRC  := $(wildcard bench/bench_*.cpp)

ENGINE_OBJ := $(ENGINE_SRC:%.cpp=$(BUILD)/obj/%.o)
PICTURES_OBJ := $(PICTURES_SRC:%.cpp=$(BUILD)/obj/%.o)
CLI_OBJ    := $(CLI_SRC:%.cpp=$(BUILD)/obj/%.o)
TEST_BIN   := $(TEST_SRC:tests/%.cpp=$(BUILD)/tests/%)
BENCH_BIN  := $(BENCH_SRC:bench/%.cpp=$(BUILD)/bench/%)
SWEEP_BIN  := $(BUILD)/bench/sweep

COMPILE = $(CXX) $(VTM_CPPFLAGS) $(CPPFLAGS) $(VTM_CXXFLAGS) $(CXXFLAGS)

.PHONY: all demo docs test bench sweep clean deps tests benches python python-module fuzz \
        fuzz-targets sanitize tsan
.DEFAULT_GOAL := all

all: $(BUILD)/vtm $(BUILD)/libvtm.a $(BUILD)/examples/mesh_sphere

$(BUILD)/obj/%.o: %.cpp
	@mkdir -p $(@D)
	$(COMPILE) -c $< -o $@

$(BUILD)/libvtm.a: $(ENGINE_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

# The pictures (SVG, PNG: histograms, cutaways, sizing slices) are no part
# of the engine: the CLI and the tests link them.
$(BUILD)/libvtm_pictures.a: $(PICTURES_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/vtm: $(CLI_OBJ) $(BUILD)/libvtm_pictures.a $(BUILD)/libvtm.a
	$(CXX) $(CXXFLAGS) $(LDFLAGS) $(CLI_OBJ) $(BUILD)/libvtm_pictures.a $(BUILD)/libvtm.a -o $@ \
	  $(VTM_LDLIBS)

$(BUILD)/examples/mesh_sphere: $(BUILD)/obj/examples/api/mesh_sphere.o $(BUILD)/libvtm.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LDFLAGS) $^ -o $@ $(VTM_LDLIBS)

$(BUILD)/obj/tests/test_main.o: tests/test_main.cpp
	@mkdir -p $(@D)
	$(COMPILE) -c $< -o $@

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(BUILD)/obj/tests/test_main.o \
                  $(BUILD)/libvtm_pictures.a $(BUILD)/libvtm.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LDFLAGS) $^ -o $@ $(VTM_LDLIBS) $(PEER_LDLIBS)

$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(BUILD)/libvtm.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LDFLAGS) $^ -o $@ $(VTM_LDLIBS) $(PEER_LDLIBS)

# Not in BENCH_SRC (bench/bench_*.cpp): a development tool, not a benchmark.
$(SWEEP_BIN): $(BUILD)/obj/bench/sweep.o $(BUILD)/libvtm.a
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $(LDFLAGS) $^ -o $@ $(VTM_LDLIBS) $(PEER_LDLIBS)

# The Python module (python/): the engine compiled again as position
# independent code, with the pybind11 binding, into a package directory
# build/python/vtm that PYTHONPATH can point at. The system Python.
PYTHON     ?= $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || echo python3)
PY_INCLUDE  = $(shell $(PYTHON) -c "import sysconfig; print(sysconfig.get_paths()['include'])")
PY_SUFFIX   = $(shell $(PYTHON) -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
PY_SRC     := $(ENGINE_SRC) $(wildcard python/src/*.cpp)
PY_OBJ     := $(PY_SRC:%.cpp=$(BUILD)/python/obj/%.o)
PY_MODULE   = $(BUILD)/python/vtm/_vtm$(PY_SUFFIX)

$(BUILD)/python/obj/%.o: %.cpp
	@mkdir -p $(@D)
	$(COMPILE) -fPIC -fvisibility=hidden -I$(PY_INCLUDE) -c $< -o $@

$(BUILD)/python/vtm/__init__.py: python/vtm/__init__.py
	@mkdir -p $(@D)
	cp $< $@

$(PY_MODULE): $(PY_OBJ)
	$(CXX) $(CXXFLAGS) $(LDFLAGS) -shared $(PY_OBJ) -o $@ $(VTM_LDLIBS)

python-module: $(PY_MODULE) $(BUILD)/python/vtm/__init__.py

python:
	@scripts/install-deps --python
	@$(MAKE) --no-print-directory python-module

deps:
	@scripts/install-deps

tests: $(TEST_BIN) $(BUILD)/vtm
benches: $(BENCH_BIN) $(BUILD)/vtm

demo: deps
	@$(MAKE) --no-print-directory all
	$(BUILD)/vtm demo -o demo.mesh

# The pictures of the README (committed under docs/): the demo torus's
# quality histograms and cutaway view.
docs: $(BUILD)/vtm
	@mkdir -p docs $(BUILD)/docs
	$(BUILD)/vtm demo -q -o $(BUILD)/docs/demo.mesh --histogram docs/demo-histogram.svg \
	  --cutaway docs/demo-cutaway.svg

# The doctest binaries, then the Python module's pytest suite; one closing
# line "N passed, N failed" over both.
test:
	@scripts/install-deps --test
	@$(MAKE) --no-print-directory tests python-module
	@VTM_BIN=$(BUILD)/vtm scripts/run-tests --pytest $(BUILD)/python python/tests $(TEST_BIN)

bench:
	@scripts/install-deps --test
	@$(MAKE) --no-print-directory benches
	@set -e; for b in $(BENCH_BIN); do echo "== $$b"; $$b; done

# The sweep's models: CGAL's demo data (package libcgal-demo, installed by
# install-deps --sweep), extracted once; through a temporary directory so
# that an interrupted extraction is redone.
CGAL_DATA  := /usr/share/doc/libcgal-dev/data.tar.gz
SWEEP_FLAGS ?=

sweep:
	@scripts/install-deps --sweep
	@$(MAKE) --no-print-directory $(BUILD)/vtm $(SWEEP_BIN)
	@if [ ! -d $(BUILD)/cgal-data/data/meshes ]; then \
	  echo "extracting $(CGAL_DATA) into $(BUILD)/cgal-data"; \
	  rm -rf $(BUILD)/cgal-data.part && mkdir -p $(BUILD)/cgal-data.part && \
	  tar -xzf $(CGAL_DATA) -C $(BUILD)/cgal-data.part && \
	  rm -rf $(BUILD)/cgal-data && mv $(BUILD)/cgal-data.part $(BUILD)/cgal-data; fi
	$(SWEEP_BIN) --models $(BUILD)/cgal-data/data/meshes $(SWEEP_FLAGS)

# Sanitizers and fuzzing: the rules above in their own build directories,
# compiled by clang++-14 (Debian clang-14 and libclang-rt-14-dev: install-deps
# --fuzz) at -O1 with frame pointers for readable reports. The ASan build
# carries libFuzzer's coverage instrumentation (fuzzer-no-link), so that the
# sanitized tests and the fuzz targets share its objects; -Werror makes it the
# clang warnings check too.
SAN_CXX    ?= clang++-14
SAN_FLAGS  := -O1 -g -fno-omit-frame-pointer
ASAN_FLAGS := $(SAN_FLAGS) -fsanitize=address,undefined -fno-sanitize-recover=undefined \
              -fsanitize=fuzzer-no-link -Werror
TSAN_FLAGS := $(SAN_FLAGS) -fsanitize=thread
SAN_ENV    := ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
TSAN_ENV   := TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan

FUZZ_SECONDS ?= 60
FUZZ_READERS := off obj stl_ascii stl_binary ply_ascii ply_binary_le ply_binary_be medit vtk vtu \
                msh22 msh41 tetgen points points_node
FUZZ_TARGETS ?= $(FUZZ_READERS) pipeline
FUZZ_BIN     := $(FUZZ_TARGETS:%=$(BUILD)/fuzz/fuzz_%)
FUZZ_DEPS    := tests/fuzz/fuzz_check.h $(BUILD)/libvtm.a

fuzz-targets: $(FUZZ_BIN)

$(BUILD)/fuzz/fuzz_pipeline: tests/fuzz/fuzz_pipeline.cpp $(FUZZ_DEPS)
	@mkdir -p $(@D)
	$(COMPILE) -fsanitize=fuzzer $< $(BUILD)/libvtm.a -o $@ $(VTM_LDLIBS)

# One binary per reader from one source: VTM_FUZZ_TARGET picks the reader.
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_readers.cpp $(BUILD)/obj/examples/cli/point_file.o $(FUZZ_DEPS)
	@mkdir -p $(@D)
	$(COMPILE) -fsanitize=fuzzer -DVTM_FUZZ_TARGET='"$*"' $< \
	  $(BUILD)/obj/examples/cli/point_file.o $(BUILD)/libvtm.a -o $@ $(VTM_LDLIBS)

fuzz:
	@scripts/install-deps --fuzz
	@$(MAKE) --no-print-directory BUILD=$(ASAN_BUILD) CXX=$(SAN_CXX) CXXFLAGS='$(ASAN_FLAGS)' \
	  FUZZ_TARGETS='$(FUZZ_TARGETS)' fuzz-targets
	scripts/run-fuzz $(ASAN_BUILD)/fuzz $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# The whole test suite (or SANITIZE_TESTS) under ASan and UBSan, the CLI
# tests driving the sanitized CLI.
SANITIZE_TESTS ?= $(TEST_SRC:tests/%.cpp=%)
sanitize:
	@scripts/install-deps --fuzz
	@$(MAKE) --no-print-directory BUILD=$(ASAN_BUILD) CXX=$(SAN_CXX) CXXFLAGS='$(ASAN_FLAGS)' \
	  $(SANITIZE_TESTS:%=$(ASAN_BUILD)/tests/%) $(ASAN_BUILD)/vtm
	@$(SAN_ENV) VTM_BIN=$(ASAN_BUILD)/vtm scripts/run-tests $(SANITIZE_TESTS:%=$(ASAN_BUILD)/tests/%)

# The tests that run threads, filtered to their threaded cases: the parallel
# loops, the Delaunay's threaded vertex graph, streamed rebuild and rounds
# in zones, the mesher on 1, 2 and 3 threads (which streams its Delaunay
# rebuilds too).
TSAN_TESTS ?= test_parallel test_delaunay test_mesh
TSAN_ARGS_test_delaunay := -tc='vertex_graph*,rebuild streamed*,zones: a streamed*,zones: a cancel*'
TSAN_ARGS_test_mesh     := -tc='bit for bit on 1*'
tsan:
	@scripts/install-deps --fuzz
	@$(MAKE) --no-print-directory BUILD=$(TSAN_BUILD) CXX=$(SAN_CXX) CXXFLAGS='$(TSAN_FLAGS)' \
	  $(TSAN_TESTS:%=$(TSAN_BUILD)/tests/%)
	@$(foreach t,$(TSAN_TESTS),echo "== $(t) $(TSAN_ARGS_$(t))" && \
	  $(TSAN_ENV) $(TSAN_BUILD)/tests/$(t) $(TSAN_ARGS_$(t)) &&) true

clean:
	rm -rf $(BUILD) demo.mesh

-include $(shell find $(BUILD)/obj $(BUILD)/python/obj -name '*.d' 2>/dev/null)
