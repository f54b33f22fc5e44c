#!/usr/bin/env bash
# installed_examples.sh BUILD_DIR SOURCE_DIR CXX CXX_FLAGS: Malha as a user meets it. Installs
# the build tree into a fresh prefix, builds apps/examples against that prefix alone (CMake's
# find_package(Malha)) and topology_report with pkg-config alone, and runs them.
set -euo pipefail
build=$1 src=$2 cxx=$3 flags=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/malha/solver/simulation.hpp include/malha/topology/halfedge_mesh.hpp include/malha/io/scene.hpp \
         lib/cmake/Malha/MalhaConfig.cmake lib/cmake/Malha/MalhaConfigVersion.cmake lib/pkgconfig/malha.pc bin/malha; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
if find "$prefix/include" -name '*_impl.hpp' | grep -q .; then echo "an internal header was installed"; exit 1; fi
"$prefix/bin/malha" --help > /dev/null

# CMake: the examples' own project, nothing of the build tree on its paths.
cmake -S "$src/apps/examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_CXX_FLAGS="$flags" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/examples" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/examples/topology_report" "$src/data/meshes/uv_sphere.obj" | grep -q '"euler_characteristic": 2'
"$work/examples/hang_sheet" | grep -Eq '^fixed corners moved by 0 m$'

# pkg-config: one compiler line (a prefix off the loader's path needs its rpath, as pkg-config
# users of shared libraries give it).
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
# shellcheck disable=SC2046,SC2086
"$cxx" -std=c++17 $flags "$src/apps/examples/topology_report.cpp" -o "$work/topology_report_pc" $(pkg-config --cflags --libs malha) \
  -Wl,-rpath,"$prefix/lib"
"$work/topology_report_pc" "$src/data/torus.off" | grep -q '"genus": 1'
# Python, where the build has it: the installed package imports and runs from its prefix alone.
if [ -d "$build/python/malha" ]; then
  PYTHONPATH=$prefix/lib/python3/dist-packages /usr/bin/python3 -c '
import sys, malha
assert malha.__file__.startswith(sys.argv[1]), malha.__file__
sim = malha.Simulation(malha.Problem({"surface": {"rows": 5, "cols": 5}}))
assert sim.run(3) == 3
' "$prefix"
fi
echo "installed package: CMake and pkg-config consumers built and ran"
