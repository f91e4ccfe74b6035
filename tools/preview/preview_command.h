// SPDX-License-Identifier: MIT
#pragma once

// `poselod preview IN.glb OUT.png [--compare A.glb ...] [--pose SPEC ...] [--color MODE]`:
// pictures of one or more files side by side (columns) in chosen poses (rows), with a camera
// framing the first file's bind-pose bounds. The first file is the reference for the error
// colouring and for the face-area scale.
//
// Pose specs: bind | CLIP@TIME (a clip of the first file, seconds) | sampled:N (the N-th pose
// sampled from the pose model, --seed) | anim:FILE:CLIP@TIME (a clip of another file,
// retargeted by joint name). Colour modes: flat | area (log face area, red = most simplified) |
// random (per face) | error (distance to the first file in that pose, white to red).
//
// Before loading anything, the picture's name must end in .png, must not be one of the files
// read, and its folder must take new files (cli/cli_args.h check_outputs). A file whose joints
// the first file's poses cannot all reach by name gets a warning on stderr when posed rows are
// drawn (those joints keep their rest transforms).

#include <string>
#include <vector>

#include "measure/posed_scene.h"

namespace poselod {

struct PreviewRequest {
  std::vector<std::string> files;  // the first is the reference
  std::vector<std::string> labels; // column labels (default: file names)
  std::vector<std::string> poses = {"bind"};
  std::vector<TestPose> extra_poses;  // rows after the `poses` specs (e.g. a measured worst pose)
  std::string color = "flat";
  std::string output;
  bool edges = false;
  int width = 320, height = 480;
  float azimuth = 25, elevation = 10;
  double error_max = 0;  // model units; 0: error_max_relative times the bind-pose diagonal
  double error_max_relative = 0.02;
  std::string title;
  uint64_t seed = 7;
};

// Renders and writes the picture; on failure returns false with a message.
bool run_preview(const PreviewRequest& request, std::string* error);

// The command line after "preview"; the exit code.
int preview_main(const std::vector<std::string>& args);

}  // namespace poselod
