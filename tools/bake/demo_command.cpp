// SPDX-License-Identifier: MIT
#include "demo_command.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "../procedural/procedural_gltf.h"
#include "../procedural/procedural_rig.h"
#include "bake_command.h"

namespace poselod {

const char* kDemoHelp =
    "usage: poselod demo [DIR] [--quiet]\n"
    "\n"
    "Writes the procedural demo character to DIR/figure.glb (default DIR: out) and bakes it to 10%\n"
    "of its triangles with --method pose (DIR/figure_pose.glb) and --method static\n"
    "(DIR/figure_static.glb), with a JSON report for each (DIR/*.report.json).\n";

int run_demo(const DemoOptions& options) {
  if (mkdir(options.directory.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "poselod: error: cannot create '%s' (%s)\n", options.directory.c_str(), std::strerror(errno));
    return 1;
  }
  const std::string dir = options.directory + "/";
  FigureOptions figure;
  figure.resolution = 96;
  const ProceduralRig rig = make_figure(figure);
  std::string error;
  if (!write_rig_gltf(rig, dir + "figure.glb", &error)) {
    std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
    return 1;
  }
  if (!options.quiet)
    std::fprintf(stderr, "poselod: wrote %sfigure.glb (%zu triangles, %zu joints, %zu clips)\n", dir.c_str(),
                 rig.mesh.triangle_count(), rig.skeleton.nodes.size(), rig.clips.size());
  for (Method method : {Method::kPose, Method::kStatic}) {
    BakeOptions bake;
    bake.input = dir + "figure.glb";
    bake.output = dir + "figure_" + to_string(method) + ".glb";
    bake.report = dir + "figure_" + to_string(method) + ".report.json";
    bake.ratio = 0.1;
    bake.method = method;
    bake.quiet = options.quiet;
    if (const int r = run_bake(bake); r != 0) return r;
  }
  return 0;
}

}  // namespace poselod
