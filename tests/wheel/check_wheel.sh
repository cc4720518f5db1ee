#!/usr/bin/env bash
# The installable package, end to end: builds the wheel as `pip install .` would (through
# scikit-build-core, with ccache: build-wheel/ sits beside build/ so that the objects of
# `make`'s build are reused), installs it into a fresh venv, and from a folder outside the
# source tree renders a frame through the wheel's `lancer render`, `lancer batch` and the
# Python module. Each image must equal the build tree's render of the same frame, bit for
# bit, and every library the wheel links must come from a package listed in
# python/wheel-runtime-packages.txt.
#
#   tests/wheel/check_wheel.sh [WORK_DIR]      (default build-wheel/check; needs `make build`)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=${1:-$repo/build-wheel/check}
rm -rf "$work"
mkdir -p "$work"
export CCACHE_BASEDIR=$repo

start=$SECONDS
"$repo/.venv/bin/python" -m pip wheel -q --disable-pip-version-check --no-deps -w "$work/dist" "$repo"
echo "wheel: $(ls "$work"/dist) in $((SECONDS - start)) s"
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install -q --disable-pip-version-check "$work"/dist/lancer-*.whl

cd "$work"  # nothing of the source tree on any path from here
scene=$repo/scenes/turntable.json
small=(--set film.width=64 --set film.height=48 --set film.spp=2)
"$work/venv/bin/python" -c 'import lancer, sys; assert lancer.__file__.startswith(sys.prefix), lancer.__file__'
"$work/venv/bin/lancer" render "$scene" --frame 5 --threads 1 -o "$work/cli.exr" "${small[@]}"
"$work/venv/bin/lancer" batch "$scene" --frames 5 --workers 1 -o "$work/batch" --no-progress "${small[@]}"
"$work/venv/bin/python" - "$scene" "$work/module.exr" <<'PY'
import sys, lancer
scene = lancer.load(sys.argv[1], overrides=["film.width=64", "film.height=48", "film.spp=2", "frame=5"])
scene.render(threads=1)
scene.write(sys.argv[2])
PY
"$repo/build/bin/lancer" render "$scene" --frame 5 --threads 1 -o "$work/tree.exr" "${small[@]}" > /dev/null
"$work/venv/bin/python" - "$work" <<'PY'
import sys, numpy as np
from lancer import _lancer
work = sys.argv[1]
reference, names, _ = _lancer.read_exr(f"{work}/tree.exr")
for name in ("cli.exr", "batch/turntable.0005.exr", "module.exr"):
    data, data_names, _ = _lancer.read_exr(f"{work}/{name}")
    assert data_names == names and np.array_equal(data, reference), f"{name} differs from the build tree's render"
print("wheel renders: lancer render, lancer batch and the module equal the build tree's image")
PY

# Runtime packages: the package of every library a wheel binary names (NEEDED).
site=$("$work/venv/bin/python" -c 'import lancer, os; print(os.path.dirname(lancer.__file__))')
missing=0
ldcache=$(ldconfig -p)  # read whole: an early exit of a reader would SIGPIPE ldconfig under pipefail
needed=$(find "$site" -name '*.so' -o -path '*/bin/lancer' | xargs -n1 readelf -d |
  awk '/NEEDED/ {gsub(/[\[\]]/, "", $5); print $5}' | sort -u | grep -v '^liblancer_core' || true)
for lib in $needed; do
  file=$(awk -v l="$lib" '$1 == l && !found {print $NF; found = 1}' <<< "$ldcache")
  [ -n "$file" ] || { echo "error: $lib is not installed"; missing=1; continue; }
  # dpkg names files by the path it installed, before Debian's merged /usr: try both.
  real=$(readlink -f "$file")
  owners=$({ dpkg -S "$real" || dpkg -S "${real#/usr}" || dpkg -S "$file"; } 2>/dev/null || true)
  package=${owners%%:*}
  case $package in libc6 | libgcc-s1) continue ;; esac
  grep -qx "$package" "$repo/python/wheel-runtime-packages.txt" ||
    { echo "error: $lib comes from $package, missing in python/wheel-runtime-packages.txt"; missing=1; }
done
[ $missing = 0 ] && echo "runtime packages: every linked library is in python/wheel-runtime-packages.txt"
exit $missing
