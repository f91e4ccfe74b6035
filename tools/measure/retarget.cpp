// SPDX-License-Identifier: MIT
// Absolute orientation: Horn, "Closed-form solution of absolute orientation using unit
// quaternions" (JOSA A, 1987).
#include "retarget.h"

#include <cmath>
#include <cstdio>
#include <unordered_map>

namespace poselod {
namespace {

std::string tail(const std::string& name) {
  const size_t colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

// Orthonormal rotation part of an affine map's linear part (Gram-Schmidt on the columns).
void rotation_of(const Affine3& a, double r[3][3]) {
  double c[3][3];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) c[j][i] = a.m[i][j];
  auto normalize = [](double* v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0)
      for (int i = 0; i < 3; ++i) v[i] /= n;
  };
  normalize(c[0]);
  double d = c[1][0] * c[0][0] + c[1][1] * c[0][1] + c[1][2] * c[0][2];
  for (int i = 0; i < 3; ++i) c[1][i] -= d * c[0][i];
  normalize(c[1]);
  const double x[3] = {c[0][1] * c[1][2] - c[0][2] * c[1][1], c[0][2] * c[1][0] - c[0][0] * c[1][2],
                       c[0][0] * c[1][1] - c[0][1] * c[1][0]};
  const double sign = (x[0] * c[2][0] + x[1] * c[2][1] + x[2] * c[2][2]) < 0 ? -1.0 : 1.0;
  for (int i = 0; i < 3; ++i) c[2][i] = sign * x[i];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = c[j][i];
}

void mul(const double a[3][3], const double b[3][3], double out[3][3]) {
  double t[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = t[i][j];
}

void transpose(const double a[3][3], double out[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = a[j][i];
}

// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi).
void largest_eigenvector(double a[4][4], double out[4]) {
  double v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = 0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    if (off < 1e-30) break;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) {
        if (std::fabs(a[p][q]) < 1e-300) continue;
        const double theta = 0.5 * std::atan2(2 * a[p][q], a[q][q] - a[p][p]);
        const double c = std::cos(theta), s = std::sin(theta);
        for (int k = 0; k < 4; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (a[i][i] > a[best][best]) best = i;
  for (int i = 0; i < 4; ++i) out[i] = v[i][best];
}


}  // namespace

bool Retargeter::init(const ImportedScene& source, const ImportedScene& target, std::string* error) {
  source_ = &source;
  target_ = &target;
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  // Each file's own bind pose (posed_scene.h: the rest pose in gltfpack's quantized files).
  source_bind_ = bind_globals(source);
  target_bind_ = bind_globals(target);
  target_bind_local_ = bind_locals(target);
  auto bind_position = [](const std::vector<Affine3>& bind, size_t node, int axis) { return bind[node].m[axis][3]; };
  std::unordered_map<std::string, int32_t> by_name;
  for (size_t i = 0; i < ss.nodes.size(); ++i)
    if (ss.is_joint(i)) by_name.emplace(tail(ss.nodes[i].name), int32_t(i));
  source_of_.assign(ts.nodes.size(), -1);
  matched_ = 0;
  for (uint32_t i : ts.order()) {
    if (!ts.is_joint(i)) continue;
    auto it = by_name.find(tail(ts.nodes[i].name));
    if (it == by_name.end()) continue;
    source_of_[i] = it->second;
    ++matched_;
    if (root_ < 0) root_ = int32_t(i);  // first in traversal order: topmost
  }
  if (matched_ < 3) {
    *error = "only " + std::to_string(matched_) + " joints match by name between the two files";
    return false;
  }
  // Best-fit rotation of the matched bind positions (each set centred and scaled to unit size).
  double cs[3] = {0, 0, 0}, ct[3] = {0, 0, 0};
  for (size_t i = 0; i < source_of_.size(); ++i) {
    if (source_of_[i] < 0) continue;
    for (int k = 0; k < 3; ++k) {
      cs[k] += bind_position(source_bind_, size_t(source_of_[i]), k) / double(matched_);
      ct[k] += bind_position(target_bind_, i, k) / double(matched_);
    }
  }
  double scale_s = 0, scale_t = 0;
  for (size_t i = 0; i < source_of_.size(); ++i) {
    if (source_of_[i] < 0) continue;
    for (int k = 0; k < 3; ++k) {
      scale_s += std::pow(bind_position(source_bind_, size_t(source_of_[i]), k) - cs[k], 2);
      scale_t += std::pow(bind_position(target_bind_, i, k) - ct[k], 2);
    }
  }
  scale_s = std::sqrt(scale_s) + 1e-30;
  scale_t = std::sqrt(scale_t) + 1e-30;
  double m[3][3] = {};
  for (size_t i = 0; i < source_of_.size(); ++i) {
    if (source_of_[i] < 0) continue;
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = (bind_position(source_bind_, size_t(source_of_[i]), k) - cs[k]) / scale_s;
      b[k] = (bind_position(target_bind_, i, k) - ct[k]) / scale_t;
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[r][c] += a[r] * b[c];
  }
  double n[4][4] = {{m[0][0] + m[1][1] + m[2][2], m[1][2] - m[2][1], m[2][0] - m[0][2], m[0][1] - m[1][0]},
                    {m[1][2] - m[2][1], m[0][0] - m[1][1] - m[2][2], m[0][1] + m[1][0], m[2][0] + m[0][2]},
                    {m[2][0] - m[0][2], m[0][1] + m[1][0], -m[0][0] + m[1][1] - m[2][2], m[1][2] + m[2][1]},
                    {m[0][1] - m[1][0], m[2][0] + m[0][2], m[1][2] + m[2][1], -m[0][0] - m[1][1] + m[2][2]}};
  double q[4];
  largest_eigenvector(n, q);  // (w, x, y, z)
  const double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, quat[4] = {q[1], q[2], q[3], q[0]};
  const Affine3 r = affine_from_trs(t, quat, s);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rotation_[i][j] = r.m[i][j];
  // Hip heights above the lowest matched joint.
  double low_s = HUGE_VAL, low_t = HUGE_VAL;
  for (size_t i = 0; i < source_of_.size(); ++i) {
    if (source_of_[i] < 0) continue;
    low_s = std::min(low_s, bind_position(source_bind_, size_t(source_of_[i]), 1));
    low_t = std::min(low_t, bind_position(target_bind_, i, 1));
  }
  const double hs = bind_position(source_bind_, size_t(source_of_[size_t(root_)]), 1) - low_s;
  const double ht = bind_position(target_bind_, size_t(root_), 1) - low_t;
  height_ratio_ = hs > 1e-9 ? ht / hs : scale_t / scale_s;
  return true;
}

TestPose Retargeter::pose(const AnimationClip& clip, double time) const {
  const Skeleton& ss = source_->skeleton;
  const Skeleton& ts = target_->skeleton;
  std::vector<NodeTrs> trs;
  clip.sample(ss, time, &trs);
  std::vector<Affine3> sl(ss.nodes.size()), sg;
  for (size_t i = 0; i < ss.nodes.size(); ++i) sl[i] = ss.nodes[i].has_matrix ? ss.nodes[i].rest_matrix : trs[i].matrix();
  ss.globals_from_locals(sl, &sg);

  double rt[3][3];
  transpose(rotation_, rt);
  std::vector<Affine3> tg(ts.nodes.size()), tl(ts.nodes.size());
  for (uint32_t i : ts.order()) {
    const int32_t parent = ts.nodes[i].parent;
    const Affine3 pg = parent >= 0 ? tg[size_t(parent)] : Affine3::identity();
    const int32_t s = source_of_[i];
    if (s < 0) {
      tl[i] = target_bind_local_[i];
      tg[i] = pg * tl[i];
      continue;
    }
    // World rotation change of the source joint since its bind pose, in the target's frame.
    double rs[3][3], rsb[3][3], rsbt[3][3], delta[3][3];
    rotation_of(sg[size_t(s)], rs);
    rotation_of(source_bind_[size_t(s)], rsb);
    transpose(rsb, rsbt);
    mul(rs, rsbt, delta);
    mul(rotation_, delta, delta);
    mul(delta, rt, delta);
    const Affine3& bind = target_bind_[i];
    Affine3 g;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) g.m[r][c] = delta[r][0] * bind.m[0][c] + delta[r][1] * bind.m[1][c] + delta[r][2] * bind.m[2][c];
    double pos[3];
    if (int32_t(i) == root_) {
      double d[3];
      for (int k = 0; k < 3; ++k) d[k] = sg[size_t(s)].m[k][3] - source_bind_[size_t(s)].m[k][3];
      for (int k = 0; k < 3; ++k)
        pos[k] = bind.m[k][3] + height_ratio_ * (rotation_[k][0] * d[0] + rotation_[k][1] * d[1] + rotation_[k][2] * d[2]);
    } else {
      const Affine3& bind_local = target_bind_local_[i];
      const double local_t[3] = {bind_local.m[0][3], bind_local.m[1][3], bind_local.m[2][3]};
      pg.apply(local_t, pos);
    }
    for (int k = 0; k < 3; ++k) g.m[k][3] = pos[k];
    tg[i] = g;
    bool ok = false;
    tl[i] = inverse(pg, &ok) * g;
  }
  TestPose out;
  char label[96];
  std::snprintf(label, sizeof(label), "%s@%.2f", clip.name.c_str(), time);
  out.label = std::string("anim ") + label;
  for (size_t i = 0; i < ts.nodes.size(); ++i) out.names.push_back(ts.nodes[i].name);
  out.locals = std::move(tl);
  return out;
}

}  // namespace poselod
