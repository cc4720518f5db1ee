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

.PHONY: all deps venv build demo test clean format

all: build

# Debian packages: installed only when one is missing (dpkg-query is quick).
deps: $(BUILD)/.deps-ok
$(BUILD)/.deps-ok: Makefile
	@missing=$$(for p in $(DEB_PACKAGES); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:" $$missing; \
	  if [ "$$(id -u)" != 0 ]; then echo "error: run as root (or install: $$missing)"; exit 1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	fi
	@mkdir -p $(BUILD) && touch $@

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

format:
	git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD) out
