// SPDX-License-Identifier: MIT
#pragma once

// `poselod measure REF.glb CAND.glb [options]`: the pose-aware Metro distance between two files
// over test poses (test_poses.h), as a table on stdout and optionally JSON (--json FILE) with
// per-pose and aggregate numbers in model units and as a fraction of REF's bind-pose diagonal.

namespace poselod {

class ArgReader;

int measure_main(ArgReader& args);

}  // namespace poselod
