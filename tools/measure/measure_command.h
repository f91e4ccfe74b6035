// SPDX-License-Identifier: MIT
#pragma once

// `poselod measure REF.glb CAND.glb [options]`: the pose-aware Metro distance between two files
// over test poses (test_poses.h), as a table on stdout and optionally JSON (--json FILE) with
// per-pose and aggregate numbers in model units and as a fraction of REF's bind-pose diagonal.
// Refused with one line (exit 1): a --json file that is one of the files read or cannot be
// created in its folder (checked before loading, cli/cli_args.h check_outputs); poses other than
// the bind pose when CAND has no joint named as one of REF's (REF's poses cannot move it, so the
// motion cannot be compared). Only some of CAND's joints matching is a warning.

#include <string>
#include <vector>

namespace poselod {

// The command line after "measure"; the exit code.
int measure_main(const std::vector<std::string>& args);

}  // namespace poselod
