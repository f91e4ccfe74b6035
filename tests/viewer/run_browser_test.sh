#!/bin/sh
# run_browser_test.sh POSELOD WORKDIR SHARED_MODELS MORPH.glb
# Writes the demo's outputs with `poselod demo` into WORKDIR/demo (and the figure as a compressed
# LOD chain, figure_lods_cc.glb), bakes MORPH.glb (a leg with a
# morph target and a clip animating it) to a stream in WORKDIR/morph and, when SHARED_MODELS
# holds Soldier.glb, that to a LOD chain and a stream in WORKDIR/shared; then runs
# browser_test.mjs on them (headless Chromium through Playwright); its screenshots go to
# WORKDIR/screenshots.
# Exit code 77 (skipped) when node is missing; browser_test.mjs itself gives 77 without Chromium
# or playwright-core.
set -e
poselod="$1"
work="$2"
shared="${3:-}"
morph="$4"
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node > /dev/null 2>&1; then
  echo "skipped: node is not installed"
  exit 77
fi
if [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ] || [ ! -f "$here/../../tools/viewer/node_modules/playwright-core/index.mjs" ]; then
  exec node "$here/browser_test.mjs"  # says which is missing, exit code 77
fi
mkdir -p "$work/morph"
"$poselod" demo "$work/demo" --quiet
"$poselod" bake "$work/demo/figure.glb" -o "$work/demo/figure_lods_cc.glb" --lods 0.5,0.2,0.05 --compress --quiet
cp "$morph" "$work/morph/leg_morph.glb"
"$poselod" bake "$work/morph/leg_morph.glb" -o "$work/morph/leg_morph_out.glb" --stream "$work/morph/leg_morph.plod" --quiet
set -- --poselod "$poselod" --dir "$work/demo" --out "$work/screenshots" --morph "$work/morph"
if [ -n "$shared" ] && [ -f "$shared/Soldier.glb" ]; then
  mkdir -p "$work/shared"
  "$poselod" bake "$shared/Soldier.glb" -o "$work/shared/Soldier_lods.glb" --lods 0.5,0.2,0.05 \
    --stream "$work/shared/Soldier.plod" --quiet
  cp "$shared/Soldier.glb" "$work/shared/Soldier.glb"
  exec node "$here/browser_test.mjs" "$@" --shared "$work/shared"
fi
echo "shared models absent ($shared): the real-character session is skipped"
exec node "$here/browser_test.mjs" "$@"
