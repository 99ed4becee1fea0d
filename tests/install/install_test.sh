#!/usr/bin/env bash
# The installed tree and the Debian package work away from the source tree:
#   install_test.sh BUILD_DIR SOURCE_DIR DATA_DIR CXX [PYTHON]
# 1. `cmake --install` into a scratch prefix; the README's Library program (its ```cpp block)
#    is built against it with find_package(octree_graph) and again with pkg-config, and run on a
#    scan the installed program makes; the installed program reads the graph it wrote; with
#    PYTHON (a build with the Python module), the installed package answers a query on it.
# 2. `cpack -G DEB` packs it; the package's contents are checked and, unpacked into a scratch
#    root, its octree-graph runs the demo and export-html (the viewer inside the program).
set -euo pipefail
build=$(cd "$1" && pwd) src=$(cd "$2" && pwd) data=$3 cxx=$4 python=${5:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }

echo "== cmake --install"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" || { cat "$work/install.log"; fail "install failed"; }
for f in bin/octree-graph lib/libog_core.a lib/libog_server.a include/og/graph/octree_graph.hpp \
         lib/cmake/octree_graph/octree_graphConfig.cmake lib/pkgconfig/octree_graph.pc; do
  [[ -f $work/prefix/$f ]] || fail "not installed: $f"
done

echo "== the README's Library program against the installed tree"
mkdir -p "$work/consumer"
awk '/^## Library/ {lib = 1; next} lib && /^```cpp/ {code = 1; next} code && /^```/ {exit} code' \
  "$src/README.md" >"$work/consumer/main.cpp"
grep -q "int main" "$work/consumer/main.cpp" || fail "README.md's Library section has no program"
cat >"$work/consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(og_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(octree_graph 0.2 REQUIRED)
add_executable(example main.cpp)
target_link_libraries(example PRIVATE octree_graph::octree_graph)
CMAKE
cmake -S "$work/consumer" -B "$work/consumer/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "find_package(octree_graph) failed"; }
cmake --build "$work/consumer/build" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "the README program does not build"; }
# pkg-config: the same program from the command line.
# shellcheck disable=SC2046
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" "$cxx" -std=c++20 -O1 "$work/consumer/main.cpp" \
  -o "$work/consumer/example_pc" $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs octree_graph) \
  || fail "the README program does not build with pkg-config --cflags --libs octree_graph"

og="$work/prefix/bin/octree-graph"
echo '{"cloud_spacing": 0.03, "write_mesh": false, "max_frames": 115}' >"$work/synth.json"
(cd "$work" && "$og" synth --preset small --seed 1 --config synth.json --data "$data" --out scan -q) \
  || fail "the installed octree-graph synth failed"
for program in "$work/consumer/build/example" "$work/consumer/example_pc"; do
  rm -rf "$work/run" && mkdir "$work/run"
  (cd "$work/run" && "$program" ../scan "$data") >"$work/run.txt" || { cat "$work/run.txt"; fail "$program failed"; }
  cat "$work/run.txt"
  grep -qE "^[1-9][0-9]* instances, [1-9][0-9]* nodes" "$work/run.txt" || fail "no instances"
  grep -q "the chair closest to the door: node" "$work/run.txt" || fail "no answer"
  grep -q "path: found" "$work/run.txt" || fail "no path"
  "$og" inspect "$work/run/map/scene.ogx" >"$work/inspect.txt" || fail "the installed program cannot read the graph"
done

if [[ -n $python ]]; then
  echo "== the installed Python package"
  pkg="$work/prefix/lib/python3/dist-packages"
  [[ -f $pkg/octree_graph/__init__.py && -f $pkg/octree_graph/__init__.pyi ]] || fail "the Python package is not installed"
  (cd "$work" && PYTHONPATH="$pkg" "$python" -c "
import octree_graph as og
g = og.OctreeGraph.load('run/map/scene.ogx')
best = og.Scene(g, data_dir='$data').query('the chair')[0]
print(f'{len(g)} nodes; the chair: node {best.id} ({best.label}); from', og.__file__)
") >"$work/python.txt" 2>&1 || { cat "$work/python.txt"; fail "the installed Python package failed"; }
  cat "$work/python.txt"
  grep -q "$pkg/octree_graph/__init__.py" "$work/python.txt" || fail "the package was not imported from the install"
fi

# Without --data or $OG_DATA_DIR an installed program looks in <prefix>/share/octree-graph/data
# first: an empty one there means no CLIP table, so synth falls back to the hash encoder.
mkdir -p "$work/prefix/share/octree-graph/data"
(cd "$work" && env -u OG_DATA_DIR "$og" synth --preset small --seed 2 --frames 4 --out scan2) >"$work/synth2.txt" 2>&1 \
  || { cat "$work/synth2.txt"; fail "synth without --data failed"; }
grep -q "text encoder hash-512" "$work/synth2.txt" || { cat "$work/synth2.txt"; fail "the installed data folder was not used"; }
rm -rf "$work/prefix/share/octree-graph/data"

echo "== cpack -G DEB"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" >"$work/cpack.log" 2>&1) \
  || { cat "$work/cpack.log"; fail "cpack failed"; }
deb=$(ls "$work"/deb/octree-graph_*.deb)
dpkg-deb --info "$deb" >"$work/info.txt"
grep -q "Package: octree-graph" "$work/info.txt" || fail "package name"
grep -q "Depends:.*libpng" "$work/info.txt" || { cat "$work/info.txt"; fail "no shared-library dependencies"; }
dpkg-deb --contents "$deb" >"$work/contents.txt"
for f in ./usr/bin/octree-graph ./usr/lib/libog_core.a ./usr/include/og/core/pose.hpp \
         ./usr/lib/cmake/octree_graph/octree_graphConfig.cmake ./usr/lib/pkgconfig/octree_graph.pc; do
  grep -q " $f\$" "$work/contents.txt" || fail "not in the package: $f"
done
dpkg-deb -x "$deb" "$work/root"
# The packaged program, from another directory, with the viewer it carries.
cd "$work"
"$work/root/usr/bin/octree-graph" demo --frames 60 --data "$data" --out "$work/demo" >"$work/demo.txt" 2>&1 \
  || { cat "$work/demo.txt"; fail "the packaged octree-graph demo failed"; }
env -u OG_WEB_DIR "$work/root/usr/bin/octree-graph" export-html "$(ls "$work"/demo/*/scene.ogx | head -1)" \
  "$work/page.html" >"$work/export.txt" || { cat "$work/export.txt"; fail "the packaged export-html failed"; }
grep -q "viewer from the program" "$work/export.txt" || fail "export-html did not use the viewer inside the program"
echo "install_test: ok ($(du -h "$deb" | cut -f1) package)"
