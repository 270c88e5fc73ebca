# uavform developer entry points. `make demo` and `make test` work on a fresh machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_COMMON := -DPython_EXECUTABLE=$(abspath $(PY)) -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
APT_TEST_PKGS := libgtest-dev ccache chromium-headless-shell
# Every build of `make test` compiles through ccache with one compiler name (g++, the one the
# Python build takes from sysconfig), so the Python module's build reuses the C++ library's
# objects that the C++ tests' build compiled with the same flags (docs/performance.md, "CI").
export CXX ?= g++
export CMAKE_CXX_COMPILER_LAUNCHER ?= $(shell command -v ccache 2>/dev/null)
APT_LINT_PKGS := clang-format
APT_DEV_PKGS := libbenchmark-dev clang-tidy
CPP_SOURCES = $(shell find cpp tests/cpp bench examples -name '*.cpp' -o -name '*.hpp' 2>/dev/null)
PY_SOURCES := $(wildcard python tests examples bench)

.PHONY: format-check static-checks apt-lint demo test install install-test cpp-test cpp-asan cpp-consumer pytest format lint bench clean apt-test apt-dev stubs

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip

install: $(PY)
	$(PIP) install -q .

# The package with what the tests need, built in the venv (its build requirements installed
# there first, read from pyproject.toml), so that it compiles against the same Eigen as the
# C++ tests' build and shares its objects through ccache.
install-test: $(PY)
	$(PY) -c "import sys; sys.exit(sys.version_info < (3, 11))" || $(PIP) install -q tomli
	$(PY) -c "import subprocess, sys; toml = __import__('tomllib' if sys.version_info >= (3, 11) \
	  else 'tomli'); subprocess.check_call([sys.executable, '-m', 'pip', 'install', '-q', \
	  *toml.load(open('pyproject.toml', 'rb'))['build-system']['requires']])"
	$(PIP) install -q --no-build-isolation ".[test,dev]"

demo: $(PY)
	$(PIP) install -q ".[all]"
	$(VENV)/bin/uavform airframe
	$(VENV)/bin/uavform run paper --out out/paper.nc --plots out/
	$(VENV)/bin/uavform run mission --html out/mission.html

# Debian packages the C++ tests need (installed only when missing; CI runs as root).
apt-test:
	@missing=""; for p in $(APT_TEST_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then echo "installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) >/dev/null; fi

apt-lint:
	@missing=""; for p in $(APT_LINT_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then echo "installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) >/dev/null; fi

apt-dev:
	@missing=""; for p in $(APT_TEST_PKGS) $(APT_LINT_PKGS) $(APT_DEV_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then echo "installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) >/dev/null; fi

cpp-test: apt-test $(PY)
	$(PIP) install -q cmeel-eigen
	cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DUAVFORM_BUILD_TESTS=ON $(CMAKE_COMMON) >/dev/null
	cmake --build build/cpp -j $(JOBS)
	ctest --test-dir build/cpp --output-on-failure -j $(JOBS)

# The same suite under AddressSanitizer + UndefinedBehaviorSanitizer, at -O1 with line
# tables (the sanitizers' recommended level; 2.5x faster to compile than -O2 -g) and
# without NDEBUG, so Eigen's own bounds and size assertions are checked too.
cpp-asan: apt-test $(PY)
	$(PIP) install -q cmeel-eigen
	cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DUAVFORM_BUILD_TESTS=ON \
	  -DUAVFORM_SANITIZE=address,undefined $(CMAKE_COMMON) >/dev/null
	cmake --build build/asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build/asan --output-on-failure -j $(JOBS)

# One worker per core; a file's tests stay on one worker, so a module's shared fixtures (a
# Monte Carlo study, a long run) are computed once.
pytest: install-test
	$(PY) -m pytest -q -n $(JOBS) --dist loadfile

# The C++ library installed to a fresh prefix and used from its own CMake project
# (examples/cpp, docs/cpp.md), which finds nothing of this tree but that prefix and Eigen
# (the system's, else cmeel-eigen's prefix). Fails if the program fails or prints another
# settling time or steady-state error than the Python package for the same seed, or if the
# guidance law written in C++ (own_law) flies otherwise than the same law in Python.
CONSUMER_PREFIX := build/prefix
cpp-consumer: apt-test install-test
	$(PIP) install -q cmeel-eigen
	cmake -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DUAVFORM_BUILD_TESTS=ON $(CMAKE_COMMON) >/dev/null
	cmake --build build/cpp -j $(JOBS) --target uavform_core
	rm -rf $(CONSUMER_PREFIX) build/consumer
	cmake --install build/cpp --prefix $(CONSUMER_PREFIX) >/dev/null
	eigen=""; if [ ! -f /usr/share/eigen3/cmake/Eigen3Config.cmake ]; then \
	  eigen=";$$($(PY) -m cmeel cmake 2>/dev/null)"; fi; \
	cmake -S examples/cpp -B build/consumer -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
	  -DCMAKE_PREFIX_PATH="$(abspath $(CONSUMER_PREFIX))$$eigen" >/dev/null
	cmake --build build/consumer -j $(JOBS)
	$(PY) examples/cpp/check_against_python.py build/consumer/paper_formation 0
	$(PY) examples/cpp/check_own_law.py build/consumer/own_law 0

# The format, lint and type checks first (a minute), then the suites. The C++ tests run once,
# under the sanitizers (`cpp-test` runs them in the optimized build, for developers); the
# optimized library is built and installed by `cpp-consumer`, whose program must agree with
# the Python package's result.
test: static-checks cpp-asan pytest cpp-consumer

# Regenerate the committed type stubs of the extension module.
stubs: install-test
	rm -rf build/stubs
	$(VENV)/bin/pybind11-stubgen uavform._core -o build/stubs
	cp build/stubs/uavform/_core.pyi python/uavform/_core.pyi

format: apt-lint install-test
	clang-format -i $(CPP_SOURCES)
	$(VENV)/bin/ruff format $(PY_SOURCES)
	$(VENV)/bin/ruff check --fix $(PY_SOURCES)

format-check: apt-lint install-test
	clang-format --dry-run -Werror $(CPP_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)

# What CI checks of the sources besides the tests: the format, ruff's lint and mypy.
static-checks: format-check
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/mypy

# The static checks and clang-tidy's (slower, not in CI).
lint: static-checks apt-dev
	cmake -S . -B build/cpp -G Ninja -DUAVFORM_BUILD_TESTS=ON $(CMAKE_COMMON) >/dev/null
	clang-tidy -p build/cpp --quiet $(shell find cpp/src -name '*.cpp') 2>/dev/null

bench: apt-dev $(PY)
	$(PIP) install -q cmeel-eigen
	cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DUAVFORM_BUILD_BENCH=ON $(CMAKE_COMMON) >/dev/null
	cmake --build build/bench -j $(JOBS)
	@for b in build/bench/*_bench; do [ -x $$b ] && $$b; done; true

clean:
	rm -rf build out
