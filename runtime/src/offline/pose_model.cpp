// SPDX-License-Identifier: MIT
#include "poselod/offline/pose_model.h"

#include "internal/invalid.h"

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

double norm3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
void normalize3(double v[3]) {
  const double n = norm3(v);
  if (n > 0)
    for (int i = 0; i < 3; ++i) v[i] /= n;
}
double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
void cross3(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
// Removes the component along unit `d`; false when too little is left.
bool orthogonalize(double v[3], const double d[3]) {
  const double k = dot3(v, d);
  for (int i = 0; i < 3; ++i) v[i] -= k * d[i];
  if (norm3(v) < 1e-3) return false;
  normalize3(v);
  return true;
}

// Completes bone + flex into an orthonormal frame; picks any perpendicular if flex is parallel.
void complete_frame(double bone[3], double flex[3], double side[3]) {
  normalize3(bone);
  if (!orthogonalize(flex, bone)) {
    const double alt[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (const auto& a : alt) {
      double f[3] = {a[0], a[1], a[2]};
      if (orthogonalize(f, bone)) {
        for (int i = 0; i < 3; ++i) flex[i] = f[i];
        break;
      }
    }
  }
  cross3(bone, flex, side);
  normalize3(side);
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
      double c[3];
      cross3(j.bone_axis, j.flex_axis, c);
      if (norm3(j.bone_axis) < 1e-9 || norm3(c) < 1e-6 * norm3(j.bone_axis) * norm3(j.flex_axis))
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
  double up[3] = {body.up[0], body.up[1], body.up[2]}, fwd[3] = {body.forward[0], body.forward[1], body.forward[2]};
  normalize3(up);
  orthogonalize(fwd, up);
  double left[3];
  cross3(up, fwd, left);  // the body's left for a right-handed frame facing `forward`
  double root[3] = {0, 0, 0};
  if (body.root >= 0 && size_t(body.root) < n)
    for (int i = 0; i < 3; ++i) root[i] = skeleton.bind_global(size_t(body.root)).m[i][3];

  for (size_t node = 0; node < n && node < joints.size(); ++node) {
    const JointPoseSpec& spec = joints[node];
    const int32_t parent = skeleton.nodes[node].parent;
    const Affine3 parent_global = parent >= 0 ? skeleton.bind_global(size_t(parent)) : Affine3::identity();
    bool ok = false;
    Affine3 to_parent = inverse(parent_global, &ok);
    if (!ok) to_parent = Affine3::identity();
    JointAxes& ax = out[node];
    if (spec.explicit_axes) {
      for (int i = 0; i < 3; ++i) {
        ax.bone[i] = spec.bone_axis[i];
        ax.flex[i] = spec.flex_axis[i];
      }
      complete_frame(ax.bone, ax.flex, ax.side);
      continue;
    }
    // Bone direction in world space at bind.
    double p[3];
    for (int i = 0; i < 3; ++i) p[i] = skeleton.bind_global(node).m[i][3];
    double d[3] = {0, 0, 0};
    size_t child_count = 0;
    for (uint32_t c : skeleton.children(node)) {
      for (int i = 0; i < 3; ++i) d[i] += skeleton.bind_global(c).m[i][3] - p[i];
      ++child_count;
    }
    if (child_count == 0 || norm3(d) < 1e-9) {
      if (parent >= 0)
        for (int i = 0; i < 3; ++i) d[i] = p[i] - parent_global.m[i][3];
      if (norm3(d) < 1e-9)
        for (int i = 0; i < 3; ++i) d[i] = up[i];
    }
    normalize3(d);
    double out_dir[3];
    const double lateral = (p[0] - root[0]) * left[0] + (p[1] - root[1]) * left[1] + (p[2] - root[2]) * left[2];
    for (int i = 0; i < 3; ++i) out_dir[i] = lateral < 0 ? -left[i] : left[i];
    auto named = [&](BodyDirection b, double v[3]) {
      for (int i = 0; i < 3; ++i) {
        switch (b) {
          case BodyDirection::kForward: v[i] = fwd[i]; break;
          case BodyDirection::kBack: v[i] = -fwd[i]; break;
          case BodyDirection::kUp: v[i] = up[i]; break;
          case BodyDirection::kDown: v[i] = -up[i]; break;
          case BodyDirection::kOut: v[i] = out_dir[i]; break;
          case BodyDirection::kIn: v[i] = -out_dir[i]; break;
        }
      }
    };
    double flex[3] = {0, 0, 1}, side_hint[3] = {1, 0, 0}, side[3] = {1, 0, 0};
    named(spec.flex_toward, flex);
    named(spec.side_toward, side_hint);
    if (!orthogonalize(flex, d)) {
      // The flex direction runs along the bone: swing towards the side direction's perpendicular.
      for (int i = 0; i < 3; ++i) flex[i] = side_hint[i];
      double dd[3] = {d[0], d[1], d[2]};
      complete_frame(dd, flex, side);
    }
    cross3(d, flex, side);
    normalize3(side);
    if (dot3(side, side_hint) < 0)
      for (double& v : side) v = -v;
    // Into the parent's frame; re-orthonormalize (the parent may carry scale).
    double bp[3], fp[3], sp[3];
    to_parent.apply_linear(d, bp);
    to_parent.apply_linear(flex, fp);
    to_parent.apply_linear(side, sp);
    normalize3(bp);
    complete_frame(bp, fp, ax.side);
    for (int i = 0; i < 3; ++i) {
      ax.bone[i] = bp[i];
      ax.flex[i] = fp[i];
    }
    if (dot3(ax.side, sp) < 0)
      for (double& v : ax.side) v = -v;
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
