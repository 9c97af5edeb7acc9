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

.PHONY: all demo docs test bench sweep clean deps tests benches python python-module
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

clean:
	rm -rf $(BUILD) demo.mesh

-include $(shell find $(BUILD)/obj $(BUILD)/python/obj -name '*.d' 2>/dev/null)
