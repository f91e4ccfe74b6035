#!/bin/sh
# SPDX-License-Identifier: MIT
# Runs a libFuzzer binary for the ctest suite on a fresh working copy of its seed corpus.
#
#   run_fuzz.sh --skip <reason>
#       prints why the fuzzer was not built and exits 77 (the test's SKIP_RETURN_CODE).
#   run_fuzz.sh <fuzzer> <work dir> <seed dir>... -- <libFuzzer options>...
#       recreates <work dir>/corpus from the seed directories (missing ones are ignored, but at
#       least one seed is needed), runs the fuzzer on it in one process with crash artifacts in
#       <work dir>/artifacts, and exits 1 if the fuzzer reports a crash, leak, timeout or
#       out-of-memory (the artifacts are listed).
set -eu

if [ "${1:-}" = "--skip" ]; then
  echo "SKIPPED: ${2:-the fuzzer was not built}"
  exit 77
fi
if [ $# -lt 3 ]; then
  echo "usage: run_fuzz.sh <fuzzer> <work dir> <seed dir>... -- <libFuzzer options>..." >&2
  exit 2
fi
fuzzer=$1
work=$2
shift 2
if [ ! -x "$fuzzer" ]; then
  echo "run_fuzz.sh: fuzzer '$fuzzer' not found (build the default target first)" >&2
  exit 1
fi

corpus=$work/corpus
artifacts=$work/artifacts
rm -rf "$corpus" "$artifacts"
mkdir -p "$corpus" "$artifacts"
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  if [ -d "$1" ]; then
    find "$1" -maxdepth 1 -type f -exec cp {} "$corpus"/ \;
  fi
  shift
done
[ $# -gt 0 ] && shift  # the "--"
seeds=$(find "$corpus" -type f | wc -l)
if [ "$seeds" -eq 0 ]; then
  echo "run_fuzz.sh: no seed inputs (the seed test should have made them)" >&2
  exit 1
fi
echo "fuzzing $fuzzer on $seeds seeds in $corpus"

export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
"$fuzzer" -artifact_prefix="$artifacts/" -print_final_stats=1 "$@" "$corpus" || status=$?
if [ "$status" -ne 0 ]; then
  echo "FAILED: the fuzzer exited with status $status; inputs it saved:"
  ls -l "$artifacts"
  exit 1
fi
echo "no crash; $(find "$corpus" -type f | wc -l) inputs in the corpus now"
