#!/usr/bin/env bash
# Installs the build (BUILD_DIR, default ./build) into a temporary prefix, then, from outside
# the source tree: builds and runs the CMake consumer of tools/examples/cpp (one program on
# skinspace::skinspace, one table reader on skinspace::table whose link line must hold no MPI
# and no Monte Carlo), builds it once more through pkg-config, and imports the installed Python
# package. Prints what it checks; exits non-zero on the first failure. Called by `setup.sh --test`.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
build_dir=$(cd "${BUILD_DIR:-build}" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build_dir" --prefix "$prefix" >/dev/null
echo "check_install: installed into $prefix ($(find "$prefix" -type f | wc -l) files)"

# The consumer, configured and built in a folder outside the source tree.
cp -r "$src/tools/examples/cpp" "$work/consumer"
cd "$work"
cmake -S consumer -B consumer/build -G Ninja -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build consumer/build >/dev/null
link=$(ninja -C consumer/build -t commands table_reader | tail -n 1)
echo "check_install: table_reader link line: $link"
if grep -Eq 'mpi|skinspace_(mc|bake|color|inverse)|OpenColorIO' <<<"$link"; then
  echo "check_install: FAIL: a table reader links the generator, colour or MPI" >&2
  exit 1
fi
# Programs in <prefix>/bin find the data in <prefix>/share/skinspace by their own location
# (no SKINSPACE_ROOT; statically linked programs elsewhere fall back to the configured prefix
# or take $SKINSPACE_ROOT).
cp consumer/build/table_reader consumer/build/consumer "$prefix/bin/"
env -u SKINSPACE_ROOT "$prefix/bin/table_reader"
env -u SKINSPACE_ROOT "$prefix/bin/consumer"
SKINSPACE_ROOT="$prefix/share/skinspace" consumer/build/table_reader

# pkg-config: the same program through the .pc file.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
g++ -std=c++17 -O1 consumer/table_reader.cpp -o table_reader_pc $(pkg-config --cflags --libs skinspace)
SKINSPACE_ROOT="$prefix/share/skinspace" ./table_reader_pc
echo "check_install: pkg-config build runs"

# The Python package from the prefix.
py=$(find "$prefix" -type d -name skinspace -path '*dist-packages*' | head -n 1)
if [ -n "$py" ]; then
  env -u SKINSPACE_ROOT PYTHONPATH="$(dirname "$py")" /usr/bin/python3 -c \
    'import skinspace, numpy as np; t = skinspace.Table(); r = t.invert(np.array([[0.45, 0.30, 0.24]]), method="flann"); assert r["in_gamut"][0], r; print("check_install: python", skinspace.__version__, "from", skinspace.__file__, "data", skinspace.data_dir())'
fi
echo "check_install: OK"
