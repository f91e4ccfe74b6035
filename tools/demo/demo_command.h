// SPDX-License-Identifier: MIT
#pragma once

// `poselod demo [DIR]`: the main job of a fresh checkout. Writes the procedural demo character
// (make_figure) to DIR/figure.glb and bakes it to 10% of its triangles with each of
// demo_methods() (DIR/figure_METHOD.glb, each with a JSON report next to it), writes a LOD chain
// and the progressive stream, and pictures and measures the bakes (kDemoHelp says what exactly).

#include <string>
#include <vector>

#include "poselod/offline/simplify_job.h"

namespace poselod {

// The usage line and what the demo writes: the top of `poselod demo --help` (demo_cli.cpp).
extern const char* kDemoHelp;

// The methods the demo bakes with, in order: dsd (the default), pose and static.
const std::vector<Method>& demo_methods();

struct DemoOptions {
  std::string directory = "out";
  bool quiet = false;
};

int run_demo(const DemoOptions& options);

// `poselod demo [DIR] [--quiet]`: the command line after "demo" (demo_cli.cpp); the exit code.
int demo_main(const std::vector<std::string>& args);

}  // namespace poselod
