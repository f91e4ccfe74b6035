// SPDX-License-Identifier: MIT
#include "poselod/offline/pose_model.h"

#include "internal/invalid.h"
#include "internal/vec3.h"

#include <cmath>

namespace poselod {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool param_ok(const ParamDistribution& p, bool positive) {
  if (!std::isfinite(p.lo) || !std::isfinite(p.hi) || !std::isfinite(p.mean) || !std::isfinite(p.sigma)) return false;
  if (p.lo > p.hi || p.sigma < 0) return false;
  if (positive && (p.lo <= 0 || p.mean <= 0)) return false;
  return true;
}

using internal::load3;
using internal::normalized_or_zero;
using internal::linear_of;
using internal::store3;
using internal::translation_of;
using internal::Vec3;

// Removes the component along unit `d`; false when too little is left.
bool orthogonalize(Vec3* v, const Vec3& d) {
  *v -= glm::dot(*v, d) * d;
  if (glm::length(*v) < 1e-3) return false;
  *v = normalized_or_zero(*v);
  return true;
}

// Completes bone + flex into an orthonormal frame; picks any perpendicular if flex is parallel.
void complete_frame(Vec3* bone, Vec3* flex, Vec3* side) {
  *bone = normalized_or_zero(*bone);
  if (!orthogonalize(flex, *bone)) {
    for (const Vec3& alt : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}) {
      Vec3 f = alt;
      if (orthogonalize(&f, *bone)) {
        *flex = f;
        break;
      }
    }
  }
  *side = normalized_or_zero(glm::cross(*bone, *flex));
}

// The axes of a joint given in the pose config (parent frame), completed into a frame.
JointAxes explicit_axes(const JointPoseSpec& spec) {
  Vec3 bone = load3(spec.bone_axis), flex = load3(spec.flex_axis), side;
  complete_frame(&bone, &flex, &side);
  JointAxes ax;
  store3(bone, ax.bone);
  store3(flex, ax.flex);
  store3(side, ax.side);
  return ax;
}

}  // namespace

Status PoseModel::validate(const Skeleton& skeleton, std::string* out_message) const {
  if (joints.size() != skeleton.nodes.size())
    return internal::invalid(out_message, "the pose model has " + std::to_string(joints.size()) + " joints for " +
                                 std::to_string(skeleton.nodes.size()) + " nodes");
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointPoseSpec& j = joints[i];
    const std::string where = "pose model joint '" + skeleton.nodes[i].name + "'";
    if (!param_ok(j.flex, false) || !param_ok(j.side, false) || !param_ok(j.twist, false))
      return internal::invalid(out_message, where + " has an invalid rotation range");
    if (j.side.lo < -0.5 * kPi - 1e-9 || j.side.hi > 0.5 * kPi + 1e-9)
      return internal::invalid(out_message, where + " has a side range outside [-90, 90] degrees");
    if (!(j.cone_angle >= 0 && j.cone_angle <= kPi + 1e-9))
      return internal::invalid(out_message, where + " has a cone angle outside [0, 180] degrees");
    for (int a = 0; a < 3; ++a) {
      if (!param_ok(j.translate[a], false)) return internal::invalid(out_message, where + " has an invalid translation range");
      if (!param_ok(j.scale[a], true)) return internal::invalid(out_message, where + " has an invalid scale range");
    }
    if (j.explicit_axes) {
      const Vec3 bone = load3(j.bone_axis), flex = load3(j.flex_axis);
      if (glm::length(bone) < 1e-9 || glm::length(glm::cross(bone, flex)) < 1e-6 * glm::length(bone) * glm::length(flex))
        return internal::invalid(out_message, where + " has zero or parallel axes");
    }
  }
  return Status::kOk;
}

size_t PoseModel::varying_joint_count() const {
  size_t n = 0;
  for (const auto& j : joints) n += !j.fixed();
  return n;
}

std::vector<JointAxes> PoseModel::axes(const Skeleton& skeleton) const {
  const size_t n = skeleton.nodes.size();
  std::vector<JointAxes> out(n);
  const Vec3 up = normalized_or_zero(load3(body.up));
  Vec3 fwd = load3(body.forward);
  orthogonalize(&fwd, up);
  const Vec3 left = glm::cross(up, fwd);  // the body's left for a right-handed frame facing `forward`
  Vec3 root(0, 0, 0);
  if (body.root >= 0 && size_t(body.root) < n) root = translation_of(skeleton.bind_global(size_t(body.root)));

  for (size_t node = 0; node < n && node < joints.size(); ++node) {
    const JointPoseSpec& spec = joints[node];
    if (spec.explicit_axes) {
      out[node] = explicit_axes(spec);
      continue;
    }
    const int32_t parent = skeleton.nodes[node].parent;
    const Affine3 parent_global = parent >= 0 ? skeleton.bind_global(size_t(parent)) : Affine3::identity();
    bool ok = false;
    Affine3 to_parent = inverse(parent_global, &ok);
    if (!ok) to_parent = Affine3::identity();
    // Bone direction in world space at bind.
    const Vec3 p = translation_of(skeleton.bind_global(node));
    Vec3 d(0, 0, 0);
    size_t child_count = 0;
    for (uint32_t c : skeleton.children(node)) {
      d += translation_of(skeleton.bind_global(c)) - p;
      ++child_count;
    }
    if (child_count == 0 || glm::length(d) < 1e-9) {
      if (parent >= 0) d = p - translation_of(parent_global);
      if (glm::length(d) < 1e-9) d = up;
    }
    d = normalized_or_zero(d);
    const double lateral = glm::dot(p - root, left);
    const Vec3 out_dir = lateral < 0 ? -left : left;
    const auto named = [&](BodyDirection b) {
      switch (b) {
        case BodyDirection::kForward: return fwd;
        case BodyDirection::kBack: return -fwd;
        case BodyDirection::kUp: return up;
        case BodyDirection::kDown: return -up;
        case BodyDirection::kOut: return out_dir;
        case BodyDirection::kIn: return -out_dir;
      }
      return fwd;
    };
    Vec3 flex = named(spec.flex_toward), side;
    const Vec3 side_hint = named(spec.side_toward);
    if (!orthogonalize(&flex, d)) {
      // The flex direction runs along the bone: swing towards the side direction's perpendicular.
      flex = side_hint;
      Vec3 dd = d;
      complete_frame(&dd, &flex, &side);
    }
    side = normalized_or_zero(glm::cross(d, flex));
    if (glm::dot(side, side_hint) < 0) side = -side;
    // Into the parent's frame; re-orthonormalize (the parent may carry scale).
    Vec3 bp = normalized_or_zero(linear_of(to_parent, d)), fp = linear_of(to_parent, flex), ax_side;
    const Vec3 sp = linear_of(to_parent, side);
    complete_frame(&bp, &fp, &ax_side);
    if (glm::dot(ax_side, sp) < 0) ax_side = -ax_side;
    JointAxes& ax = out[node];
    store3(bp, ax.bone);
    store3(fp, ax.flex);
    store3(ax_side, ax.side);
  }
  return out;
}

PoseModel fixed_pose_model(const Skeleton& skeleton) {
  PoseModel m;
  m.joints.resize(skeleton.nodes.size());
  m.description = "bind pose only";
  return m;
}

}  // namespace poselod
