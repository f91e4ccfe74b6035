#!/bin/sh
# SPDX-License-Identifier: MIT
# Installs a poselod build tree into a fresh prefix and builds tests/consumer against it (the whole
# package: poselod::poselod); installs the playback component alone into a second prefix and builds
# the playback program against that, with oneTBB hidden from find_package; runs what it built and
# checks that the playback program links no TBB and that the playback install holds nothing else.
#
#   run_consumer.sh <poselod build dir> <work dir> <consumer source dir> <example .cpp> <stream.plod>
set -eu
build=$1
work=$2
src=$3
example=$4
stream=$5
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
test -f "$prefix/include/poselod/playback/progressive_mesh.h"
test -f "$prefix/lib/cmake/poselod/poselodConfig.cmake" || test -f "$prefix/lib64/cmake/poselod/poselodConfig.cmake"
# The viewer page beside the command, with three.js when the source tree has it installed; the
# installed `poselod view` finds it there and says where it serves (it blocks: stopped by timeout).
test -f "$prefix/share/poselod/viewer/index.html"
test -f "$prefix/share/poselod/viewer/src/plod.js"
if [ -f "$src/../../tools/viewer/node_modules/three/build/three.module.js" ]; then
  test -f "$prefix/share/poselod/viewer/node_modules/three/build/three.module.js"
  test -f "$prefix/share/poselod/viewer/node_modules/fzstd/esm/index.mjs"
  test -f "$prefix/share/poselod/viewer/node_modules/three/examples/jsm/loaders/GLTFLoader.js"
  cp "$stream" "$work/any.glb"  # served as bytes, never parsed by the command
  timeout 3 env -u POSELOD_VIEWER_DIR "$prefix/bin/poselod" view "$work/any.glb" --port 0 > "$work/view.out" 2>&1 || true
  grep -q "viewer at http://127.0.0.1:" "$work/view.out" || { echo "FAILED: the installed poselod view: $(cat "$work/view.out")"; exit 1; }
fi

cmake -S "$src" -B "$work/full" -DCMAKE_PREFIX_PATH="$prefix" -DPOSELOD_EXAMPLE="$example" > "$work/full.log"
cmake --build "$work/full" -j 2 >> "$work/full.log"
"$work/full/simplify_grid"
"$work/full/play_stream" "$stream" 4096 | tail -n 2

playback_prefix=$work/playback_prefix
cmake --install "$build" --prefix "$playback_prefix" --component playback > "$work/install_playback.log"
test -f "$playback_prefix/include/poselod/playback/plod_decoder.h"
test -f "$playback_prefix/include/poselod/playback.h"
test -f "$playback_prefix/include/poselod/base/status.h"
for unwanted in include/poselod/offline bin/poselod share/poselod; do
  if [ -e "$playback_prefix/$unwanted" ]; then
    echo "FAILED: the playback component installed $unwanted"
    exit 1
  fi
done
if ls "$playback_prefix"/lib*/libposelod_offline.a > /dev/null 2>&1; then
  echo "FAILED: the playback component installed the offline library"
  exit 1
fi
# Asking an install of the playback component for the offline part fails, naming it.
if cmake -S "$src" -B "$work/missing" -DCMAKE_PREFIX_PATH="$playback_prefix" -DPOSELOD_EXAMPLE="$example" \
    > "$work/missing.log" 2>&1; then
  echo "FAILED: find_package(poselod) of a playback-only install succeeded"
  exit 1
fi
grep -q "offline" "$work/missing.log" || { echo "FAILED: the error does not name the missing component"; cat "$work/missing.log"; exit 1; }

cmake -S "$src" -B "$work/playback" -DCMAKE_PREFIX_PATH="$playback_prefix" -DPOSELOD_EXAMPLE="$example" -DPLAYBACK_ONLY=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON --no-warn-unused-cli > "$work/playback.log"
cmake --build "$work/playback" -j 2 >> "$work/playback.log"
"$work/playback/play_stream" "$stream" 4096 | tail -n 1
if ldd "$work/playback/play_stream" | grep -q -i tbb; then
  echo "FAILED: the playback-only program links oneTBB"
  exit 1
fi
echo "consumer: installed package found, both builds ran; the playback component alone builds and needs no oneTBB"
