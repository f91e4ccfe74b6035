// SPDX-License-Identifier: MIT
#pragma once

// `poselod demo [DIR]`: the main job of a fresh checkout. Writes the procedural demo character
// (make_figure) to DIR/figure.glb and bakes it to 10% of its triangles with the pose method
// (DIR/figure_pose.glb) and the static bind-pose method (DIR/figure_static.glb), each with a JSON
// report next to it.

#include <string>

namespace poselod {

extern const char* kDemoHelp;

struct DemoOptions {
  std::string directory = "out";
  bool quiet = false;
};

int run_demo(const DemoOptions& options);

}  // namespace poselod
