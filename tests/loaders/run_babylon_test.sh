#!/bin/sh
# run_babylon_test.sh POSELOD WORKDIR INPUT.glb
# Bakes INPUT.glb to an LOD chain twice, plain and with --compress, and loads both in Babylon.js
# (babylon_load.mjs). Exit code 77 (skipped) when node or the npm packages are missing.
set -e
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node > /dev/null 2>&1; then
  echo "skipped: node is not installed"
  exit 77
fi
mkdir -p "$2"
"$1" bake "$3" -o "$2/chain.glb" --lods 0.5,0.1 --quiet
"$1" bake "$3" -o "$2/chain_compressed.glb" --lods 0.5,0.1 --compress --quiet
exec node "$here/babylon_load.mjs" "$2/chain.glb" "$2/chain_compressed.glb"
