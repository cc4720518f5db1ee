# Conveniences around the one CMake build. `make demo` and `make test` each install
# what is missing (Debian packages, the Python venv), build, then render or test.
# Both are idempotent: a second run only rebuilds what changed.

SHELL := /bin/bash
BUILD ?= build
VENV ?= .venv
JOBS ?= $(shell nproc)
PY := $(VENV)/bin/python

DEB_PACKAGES := cmake ninja-build g++ ccache pkg-config python3-dev python3-venv \
  libembree-dev libtbb-dev libopenimageio-dev openimageio-tools libopencolorio-dev \
  libosd-dev libopenexr-dev libimath-dev libopenvdb-dev libboost-iostreams-dev \
  pybind11-dev catch2 libbenchmark-dev nlohmann-json3-dev libcli11-dev libfmt-dev
# Only for `make test-asan` and `make fuzz` (clang's sanitizers and libFuzzer; the runtimes
# are in libclang-rt).
FUZZ_DEB_PACKAGES := clang-14 libclang-rt-14-dev

# The build of the sanitizer tests and the fuzzers (docs/hardening.md).
SANITIZER_BUILD ?= build-asan
FUZZ_SECONDS ?= 20

# ccache keys on paths relative to the clone, so that a clone in another folder (a fresh
# CI checkout) hits the cache of an earlier one.
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps fuzz-deps venv build demo test test-asan fuzz wheel-check clean format

all: build

# Debian packages: installed only when one is missing (dpkg-query is quick).
define install-missing
@missing=$$(for p in $(1); do \
    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
if [ -n "$$missing" ]; then \
  echo "installing Debian packages:" $$missing; \
  if [ "$$(id -u)" != 0 ]; then echo "error: run as root (or install: $$missing)"; exit 1; fi; \
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
fi
endef

deps: $(BUILD)/.deps-ok
$(BUILD)/.deps-ok: Makefile
	$(call install-missing,$(DEB_PACKAGES))
	@mkdir -p $(BUILD) && touch $@

fuzz-deps: $(SANITIZER_BUILD)/.deps-ok
$(SANITIZER_BUILD)/.deps-ok: Makefile | deps
	$(call install-missing,$(FUZZ_DEB_PACKAGES))
	@mkdir -p $(SANITIZER_BUILD) && touch $@

# The venv holds numpy and pytest; the lancer package itself is the build tree's
# python/ folder, linked into the venv by a .pth file (an editable install).
venv: $(VENV)/.venv-ok
$(VENV)/.venv-ok: python/requirements.txt | deps
	@test -x $(PY) || python3 -m venv $(VENV)
	@$(PY) -m pip install -q --disable-pip-version-check -r python/requirements.txt
	@touch $@

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DPython_EXECUTABLE=$$(command -v python3)

build: $(BUILD)/CMakeCache.txt venv
	cmake --build $(BUILD) -j $(JOBS)
	@site=$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])'); \
	  echo "$(CURDIR)/$(BUILD)/python" > $$site/lancer.pth

demo: build
	@mkdir -p out
	$(BUILD)/bin/lancer render scenes/whitted.json -o out/whitted.exr --preview out/whitted.png

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# One instrumented build serves the sanitizer tests and the fuzzers: clang 14 with
# -DLANCER_FUZZ=ON (cmake/LancerSanitizers.cmake) gives every library ASan, UBSan and the
# fuzzer's coverage hooks, which cost the tests little, and a second build of the core and
# plugins would double the CI's longest stage. -O1 and line tables only (-g1): quick to
# compile, stacks with file and line. CCACHE_NOHASHDIR: with -g, ccache would otherwise
# hash the build folder's path and miss for every other clone; the cost is that the line
# tables of a cached object name the folder of the clone that compiled it.
SANITIZER_CMAKE := cmake -S . -B $(SANITIZER_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  '-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG' -DLANCER_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DPython_EXECUTABLE=$$(command -v python3)
# Any finding fails the run: UBSan is built non-recoverable, halt_on_error says it twice.
# new_delete_type_mismatch=0: OpenImageIO 2.4's TextureSystem::destroy frees its 184-byte
# implementation through a sized delete of 1 byte, which ASan reports at the exit of every
# process that made a TextureSystem (docs/hardening.md, "Suppressions").
# intercept_tls_get_addr=0: up to LLVM 16, the runtime's __tls_get_addr interceptor takes a
# dynamic TLS block (the plugins' thread_locals, dlopen'ed) whose address happens to end in
# the size of glibc 2.19's TLS header for such a header, and reads the two words before it
# as a range: LeakSanitizer's tracer then crashes at exit ("Tracer caught signal 11") in a
# test that passed, a different test from run to run.
SANITIZER_ENV := CCACHE_NOHASHDIR=1 \
  ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:new_delete_type_mismatch=0:intercept_tls_get_addr=0 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp

$(SANITIZER_BUILD)/CMakeCache.txt: | fuzz-deps
	$(SANITIZER_CMAKE)

# The C++ tests (Catch2, the test plugins, the fuzz targets' replays of their seeds and
# regression inputs) under AddressSanitizer and UndefinedBehaviorSanitizer. The Python
# tests are not part of it (cmake/LancerSanitizers.cmake says why).
test-asan: $(SANITIZER_BUILD)/CMakeCache.txt
	$(SANITIZER_ENV) cmake --build $(SANITIZER_BUILD) -j $(JOBS)
	cd $(SANITIZER_BUILD) && $(SANITIZER_ENV) ctest --output-on-failure -j $(JOBS)

# The libFuzzer targets (tests/fuzz), each run for FUZZ_SECONDS from its seeds with a
# fixed seed (tests/fuzz/run_fuzzers.sh).
fuzz: $(SANITIZER_BUILD)/CMakeCache.txt
	$(SANITIZER_ENV) cmake --build $(SANITIZER_BUILD) -j $(JOBS) --target lancer_fuzz_targets
	$(SANITIZER_ENV) tests/fuzz/run_fuzzers.sh $(SANITIZER_BUILD) $(FUZZ_SECONDS)

# The wheel (pip install ., pyproject.toml) built, installed into a fresh venv and rendered
# from outside the source tree (tests/wheel/check_wheel.sh; docs/batch.md).
wheel-check: build
	tests/wheel/check_wheel.sh

format:
	git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(SANITIZER_BUILD) build-wheel out
