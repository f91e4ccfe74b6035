// SPDX-License-Identifier: MIT
#pragma once

// bench_quality's inputs: the model cases (the procedural leg and figure, the models in
// ../shared/models, and the characters cut into one mesh per dominant joint) and the method specs
// the bench bakes them with ("pose optimal", "static+reg0.1 subset", "dsd optimal per-mesh").

#include <cstddef>
#include <string>
#include <vector>

#include "measure/test_poses.h"
#include "poselod/offline/simplify_job.h"

namespace poselod {
namespace quality {

struct ModelCase {
  std::string name, path;
  std::string clips = "all", pose_source = "auto", pose_config;  // what the bake sees
  TestPoseOptions test;                                           // what the measure sees
  std::string held_out;                                           // prose for the report
  bool multipart = false;  // a character in pieces: the multi-part methods and section
  size_t pieces = 0;       // how many meshes the cut made
  std::string cut;         // prose: what was cut, and how
  std::string uncut_path;  // the character before the cut
};

struct MethodCase {
  std::string label;
  bool meshopt = false;
  Method method = Method::kPose;
  Placement placement = Placement::kOptimal;
  float regularize = 0;
  float fold = 1;  // the bake's default
  double bind_weight = 0;
  size_t poses = 0;       // sampled poses for the bake (0: the bake's default)
  float pose_norm = 0;    // dsd's power mean over poses (0: the bake's default)
  uint64_t seed = 0;      // the pose sampler's seed (0: the bake's default)
  bool per_mesh = false;  // BakeOptions::per_mesh: each mesh to its own ratio, no shared budget
  bool uncut = false;     // multi-part cases: bake the uncut character, measure against the pieces
};

// The non-empty pieces of `s` between `sep`s.
std::vector<std::string> split(const std::string& s, char sep);

// Whether `name` is in the comma-separated `only` (every name is, when `only` is empty).
bool wanted(const std::string& only, const std::string& name);

// "pose optimal", "static+reg0.1 subset", "dsd optimal"; "+reg" alone means weight 0.1; a third
// word "per-mesh" bakes each mesh on its own ("dsd optimal per-mesh"), "uncut" bakes a multi-part
// case's character before the cut.
bool parse_method(const std::string& spec, MethodCase* out);

// The comma-separated specs, then meshoptimizer; says on stderr which specs are bad (`*ok` false).
std::vector<MethodCase> parse_methods(const std::string& specs, bool* ok);

// Every case the bench can run: writes the procedural leg and figure (and the leg's pose config)
// into `work`, adds the models found in `models_dir`, then cuts the figure and Xbot into pieces
// (only those `only` asks for). `*notes` gets the multi-part cases skipped, for the report.
bool list_cases(const std::string& work, const std::string& models_dir, const std::string& only,
                std::vector<ModelCase>* cases, std::string* notes, std::string* error);

}  // namespace quality
}  // namespace poselod
