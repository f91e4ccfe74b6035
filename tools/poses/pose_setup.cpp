// SPDX-License-Identifier: MIT
#include "pose_setup.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "poselod/offline/rig_tables.h"

namespace poselod {
namespace {

constexpr double kMotionThreshold = 10.0;  // degrees

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

bool select_clips(const std::vector<AnimationClip>& clips, const std::string& selection,
                  std::vector<const AnimationClip*>* out, std::string* error) {
  out->clear();
  if (selection == "none") return true;
  if (selection == "all") {
    for (const AnimationClip& c : clips) out->push_back(&c);
    return true;
  }
  for (const std::string& name : split(selection, ',')) {
    const AnimationClip* found = nullptr;
    for (const AnimationClip& c : clips)
      if (c.name == name) found = &c;
    if (!found) {
      std::string names;
      for (const AnimationClip& c : clips) names += (names.empty() ? "" : ", ") + c.name;
      *error = "no animation named '" + name + "' (there are: " + (names.empty() ? "none" : names) + ")";
      return false;
    }
    out->push_back(found);
  }
  return true;
}

bool setup_poses(const Skeleton& skeleton, const std::vector<AnimationClip>& clips, const PoseSetupOptions& options,
                 PoseSetup* out, std::string* error) {
  PoseSetup setup;
  // Clip selection.
  std::vector<const AnimationClip*> selected;
  if (!select_clips(clips, options.clips, &selected, error)) {
    *error = "--clips: " + *error;
    return false;
  }
  for (const AnimationClip* c : selected) setup.clip_names.push_back(c->name);
  setup.clip_motion_degrees = selected.empty() ? 0.0 : clip_motion_range(skeleton, selected) * 180.0 / 3.14159265358979323846;
  const bool moves = setup.clip_motion_degrees > kMotionThreshold;

  // The table model, refined by the config.
  bool humanoid = false;
  PoseModel model = humanoid_pose_model(skeleton, &humanoid);
  if (!humanoid) model = generic_pose_model(skeleton);
  setup.humanoid = humanoid;
  size_t matched = 0;
  if (options.config) {
    matched = apply_pose_config(*options.config, skeleton, &model);
    model.description += ", pose config (" + std::to_string(matched) + " joints matched)";
  }

  std::string source = options.source;
  if (options.config && !options.config->source.empty() && options.source == "auto") source = options.config->source;
  double fraction = options.clip_fraction;
  if (options.config && options.config->clip_fraction >= 0) fraction = options.config->clip_fraction;
  if (source == "auto") source = moves ? ((humanoid || options.config) ? "mixed" : "clips") : "table";
  if ((source == "clips" || source == "fitted" || source == "mixed") && selected.empty()) {
    *error = "pose source '" + source + "' needs animation clips, but " +
             (clips.empty() ? std::string("the file has none") : std::string("--clips selected none"));
    return false;
  }

  PoseSamplerJob job;
  job.skeleton = &skeleton;
  job.clips = selected;
  job.seed = options.seed;
  job.sampler = options.sampler;
  job.bind_weight = options.bind_weight;
  job.out = &setup.poses;
  PoseModel fitted;
  std::ostringstream desc;
  if (source == "clips") {
    job.clip_pose_count = options.pose_count;
    desc << options.pose_count << " frames of clips";
  } else if (source == "fitted") {
    fitted = fit_pose_model(skeleton, selected, model.body);
    job.model = &fitted;
    job.model_pose_count = options.pose_count;
    desc << options.pose_count << " poses from ranges fitted to the clips (" << fitted.varying_joint_count() << " joints move)";
  } else if (source == "table") {
    job.model = &model;
    job.model_pose_count = options.pose_count;
    desc << options.pose_count << " poses from the " << model.description;
  } else {  // mixed
    const size_t from_clips = size_t(std::lround(fraction * double(options.pose_count)));
    job.clip_pose_count = from_clips;
    job.model_pose_count = options.pose_count - from_clips;
    job.model = &model;
    desc << from_clips << " frames of clips + " << job.model_pose_count << " poses from the " << model.description;
  }
  if (!selected.empty()) {
    desc << "; clips:";
    for (const std::string& n : setup.clip_names) desc << " " << n;
    char buf[64];
    std::snprintf(buf, sizeof(buf), " (largest joint motion %.0f degrees)", setup.clip_motion_degrees);
    desc << buf;
  }
  if (options.bind_weight > 0) desc << "; bind pose weight " << options.bind_weight;
  if (Status s = job.run(error); s != Status::kOk) return false;
  setup.source = source;
  setup.description = desc.str();
  *out = std::move(setup);
  return true;
}

}  // namespace poselod
