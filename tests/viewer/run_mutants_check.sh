#!/bin/sh
# run_mutants_check.sh MAKE_PLOD_MUTANTS RAW_SEEDS_DIR WORKDIR
# Writes corrupted streams with their C++ verdicts (make_plod_mutants) and checks the viewer's
# JavaScript reader against them (check_plod_mutants.mjs). Exit code 77 (skipped) without node.
set -e
if ! command -v node > /dev/null 2>&1; then
  echo "skipped: node is not installed"
  exit 77
fi
rm -rf "$3"
mkdir -p "$3"
"$1" "$2" "$3"
exec node "$(cd "$(dirname "$0")" && pwd)/check_plod_mutants.mjs" "$3"
