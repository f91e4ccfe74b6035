// SPDX-License-Identifier: MIT
#include "test_poses.h"

#include <cstdio>
#include <set>
#include <sstream>

#include "gltf/gltf_io.h"
#include "poselod/offline/rig_tables.h"
#include "retarget.h"

namespace poselod {

TestPose clip_pose(const ImportedScene& ref, const AnimationClip& clip, double time) {
  std::vector<NodeTrs> trs;
  clip.sample(ref.skeleton, time, &trs);
  TestPose p;
  char label[96];
  std::snprintf(label, sizeof(label), "%s@%.2f", clip.name.c_str(), time);
  p.label = label;
  p.given.assign(ref.skeleton.nodes.size(), 0);
  for (const AnimationChannel& c : clip.channels) p.given[c.node] = 1;
  for (size_t n = 0; n < ref.skeleton.nodes.size(); ++n) {
    p.names.push_back(ref.skeleton.nodes[n].name);
    p.locals.push_back(ref.skeleton.nodes[n].has_matrix ? ref.skeleton.nodes[n].rest_matrix : trs[n].matrix());
  }
  return p;
}

namespace {

double frame_time(const AnimationClip& clip, size_t k, size_t n) {
  return clip.start_time() + clip.duration() * (double(k) + 0.5) / double(n);
}

}  // namespace

bool make_test_poses(const ImportedScene& ref, const TestPoseOptions& options, std::vector<TestPose>* out,
                     std::string* error) {
  std::vector<TestPose> poses;
  if (options.bind) {
    TestPose bind;
    bind.label = "bind";
    bind.bind = true;
    poses.push_back(bind);
  }
  std::vector<const AnimationClip*> clips;
  if (!select_clips(ref.clips, options.clips, &clips, error)) return false;
  for (const AnimationClip* clip : clips) {
    const size_t frames = clip->duration() > 0 ? options.frames_per_clip : 1;  // a still clip counts once
    for (size_t k = 0; k < frames; ++k) poses.push_back(clip_pose(ref, *clip, frame_time(*clip, k, frames)));
  }
  std::set<std::string> matched_anim;
  for (const std::string& file : options.anim_from) {
    tinygltf::Model model;
    std::vector<std::string> warnings;
    ImportedScene source;
    if (!load_gltf(file, &model, error, &warnings)) return false;
    if (!import_scene(model, &source, error)) {
      *error = file + ": " + *error;
      return false;
    }
    Retargeter retargeter;
    if (!retargeter.init(source, ref, error)) {
      *error = "--anim-from " + file + ": " + *error;
      return false;
    }
    // With several files, a named clip comes from whichever file has it.
    std::vector<const AnimationClip*> source_clips;
    if (options.anim_clips == "all") {
      for (const AnimationClip& c : source.clips) source_clips.push_back(&c);
    } else {
      std::stringstream names(options.anim_clips);
      for (std::string name; std::getline(names, name, ',');)
        for (const AnimationClip& c : source.clips)
          if (c.name == name) {
            source_clips.push_back(&c);
            matched_anim.insert(name);
          }
    }
    for (const AnimationClip* clip : source_clips) {
      const size_t frames = clip->duration() > 0 ? options.frames_per_clip : 1;
      for (size_t k = 0; k < frames; ++k) poses.push_back(retargeter.pose(*clip, frame_time(*clip, k, frames)));
    }
  }
  if (!options.anim_from.empty() && options.anim_clips != "all") {
    std::stringstream names(options.anim_clips);
    for (std::string name; std::getline(names, name, ',');)
      if (!name.empty() && !matched_anim.count(name)) {
        *error = "--anim-clips: no file given with --anim-from has a clip named '" + name + "'";
        return false;
      }
  }
  if (options.sampled > 0) {
    bool humanoid = false;
    PoseModel model = humanoid_pose_model(ref.skeleton, &humanoid);
    if (!humanoid) model = generic_pose_model(ref.skeleton);
    if (options.config) apply_pose_config(*options.config, ref.skeleton, &model);
    PoseSet set;
    PoseSamplerJob job;
    job.skeleton = &ref.skeleton;
    job.model = &model;
    job.model_pose_count = options.sampled;
    job.seed = options.seed;
    job.sampler = options.sampler;
    job.out = &set;
    if (job.run(error) != Status::kOk) return false;
    const Skeleton& sk = ref.skeleton;
    // The sampler poses the skeleton about Skeleton::bind_global; where a skin's bind frame is
    // not the identity (posed_scene.h: gltfpack's dequantization), each node's sampled global is
    // carried by the change from the one bind pose to the other,
    // C_n = bind_globals[n] * inverse(Skeleton::bind_global(n)) (the bind frame, for a joint).
    std::vector<Affine3> change(sk.nodes.size());
    const std::vector<Affine3> bind = bind_globals(ref);
    for (size_t n = 0; n < sk.nodes.size(); ++n) {
      bool same = true;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) same = same && bind[n].m[r][c] == sk.bind_global(n).m[r][c];
      if (!same) change[n] = bind[n] * inverse(sk.bind_global(n));
    }
    std::vector<Affine3> globals(sk.nodes.size());
    for (size_t p = 0; p < set.pose_count; ++p) {
      TestPose pose;
      pose.label = "sampled " + std::to_string(p);
      for (size_t n = 0; n < sk.nodes.size(); ++n) globals[n] = change[n] * set.global(p, n);
      for (size_t n = 0; n < sk.nodes.size(); ++n) {
        const int32_t parent = sk.nodes[n].parent;
        bool ok = false;
        const Affine3 local = parent >= 0 ? inverse(globals[size_t(parent)], &ok) * globals[n] : globals[n];
        pose.names.push_back(sk.nodes[n].name);
        pose.locals.push_back(local);
      }
      poses.push_back(std::move(pose));
    }
  }
  if (poses.empty()) {
    *error = "no test poses (the bind pose is off and no clips or sampled poses were asked for)";
    return false;
  }
  *out = std::move(poses);
  return true;
}

}  // namespace poselod
