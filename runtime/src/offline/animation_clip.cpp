// SPDX-License-Identifier: MIT
#include "poselod/offline/animation_clip.h"

#include "internal/invalid.h"

#include <algorithm>
#include <cmath>

namespace poselod {
namespace {

uint32_t components(ChannelPath path) { return path == ChannelPath::kRotation ? 4 : 3; }

void normalize4(double q[4]) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (n > 0)
    for (int i = 0; i < 4; ++i) q[i] /= n;
  else
    q[0] = q[1] = q[2] = 0, q[3] = 1;
}

void slerp(const float* a, const float* b, double t, double* out) {
  double qa[4] = {a[0], a[1], a[2], a[3]}, qb[4] = {b[0], b[1], b[2], b[3]};
  normalize4(qa);
  normalize4(qb);
  double d = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
  if (d < 0) {
    d = -d;
    for (double& v : qb) v = -v;
  }
  double wa, wb;
  if (d > 0.9995) {
    wa = 1 - t;
    wb = t;
  } else {
    const double theta = std::acos(std::min(1.0, d)), s = std::sin(theta);
    wa = std::sin((1 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  for (int i = 0; i < 4; ++i) out[i] = wa * qa[i] + wb * qb[i];
  normalize4(out);
}

}  // namespace

double AnimationClip::start_time() const {
  double t = HUGE_VAL;
  for (const auto& c : channels)
    if (!c.times.empty()) t = std::min(t, double(c.times.front()));
  return std::isfinite(t) ? t : 0.0;
}

double AnimationClip::end_time() const {
  double t = -HUGE_VAL;
  for (const auto& c : channels)
    if (!c.times.empty()) t = std::max(t, double(c.times.back()));
  return std::isfinite(t) ? t : 0.0;
}

Status AnimationClip::validate(const Skeleton& skeleton, std::string* out_message) const {
  for (size_t i = 0; i < channels.size(); ++i) {
    const AnimationChannel& c = channels[i];
    const std::string where = "animation '" + name + "' channel " + std::to_string(i);
    if (c.node >= skeleton.nodes.size()) return internal::invalid(out_message, where + " targets a missing node");
    if (c.times.empty()) return internal::invalid(out_message, where + " has no keys");
    for (size_t k = 0; k < c.times.size(); ++k) {
      if (!std::isfinite(c.times[k])) return internal::invalid(out_message, where + " has a non-finite key time");
      if (k > 0 && c.times[k] < c.times[k - 1]) return internal::invalid(out_message, where + " has decreasing key times");
    }
    const size_t per_key = components(c.path) * (c.interpolation == Interpolation::kCubicSpline ? 3 : 1);
    if (c.values.size() != c.times.size() * per_key)
      return internal::invalid(out_message, where + " has " + std::to_string(c.values.size()) + " values for " +
                                   std::to_string(c.times.size()) + " keys");
    for (float v : c.values)
      if (!std::isfinite(v)) return internal::invalid(out_message, where + " has a non-finite value");
  }
  return Status::kOk;
}

void AnimationClip::sample(const Skeleton& skeleton, double time, std::vector<NodeTrs>* out) const {
  out->resize(skeleton.nodes.size());
  for (size_t i = 0; i < skeleton.nodes.size(); ++i) (*out)[i] = skeleton.nodes[i].rest;
  for (const AnimationChannel& c : channels) {
    const uint32_t nc = components(c.path);
    const bool cubic = c.interpolation == Interpolation::kCubicSpline;
    const size_t stride = nc * (cubic ? 3 : 1);
    const size_t value_offset = cubic ? nc : 0;  // the value sits between the tangents
    const size_t keys = c.times.size();
    double result[4] = {0, 0, 0, 1};
    size_t k1 = size_t(std::upper_bound(c.times.begin(), c.times.end(), float(time)) - c.times.begin());
    if (k1 == 0 || keys == 1) {
      for (uint32_t i = 0; i < nc; ++i) result[i] = c.values[value_offset + i];
    } else if (k1 >= keys) {
      for (uint32_t i = 0; i < nc; ++i) result[i] = c.values[(keys - 1) * stride + value_offset + i];
    } else {
      const size_t k0 = k1 - 1;
      const double t0 = c.times[k0], t1 = c.times[k1], dt = t1 - t0;
      const double u = dt > 0 ? (time - t0) / dt : 0.0;
      const float* v0 = &c.values[k0 * stride + value_offset];
      const float* v1 = &c.values[k1 * stride + value_offset];
      if (c.interpolation == Interpolation::kStep) {
        for (uint32_t i = 0; i < nc; ++i) result[i] = v0[i];
      } else if (!cubic) {
        if (c.path == ChannelPath::kRotation)
          slerp(v0, v1, u, result);
        else
          for (uint32_t i = 0; i < nc; ++i) result[i] = (1 - u) * v0[i] + u * v1[i];
      } else {
        const float* out_tangent0 = &c.values[k0 * stride + 2 * nc];
        const float* in_tangent1 = &c.values[k1 * stride];
        const double u2 = u * u, u3 = u2 * u;
        const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
        for (uint32_t i = 0; i < nc; ++i)
          result[i] = h00 * v0[i] + h10 * dt * out_tangent0[i] + h01 * v1[i] + h11 * dt * in_tangent1[i];
      }
    }
    NodeTrs& trs = (*out)[c.node];
    if (c.path == ChannelPath::kTranslation) {
      for (int i = 0; i < 3; ++i) trs.t[i] = result[i];
    } else if (c.path == ChannelPath::kScale) {
      for (int i = 0; i < 3; ++i) trs.s[i] = result[i];
    } else {
      normalize4(result);
      for (int i = 0; i < 4; ++i) trs.r[i] = result[i];
    }
  }
}

}  // namespace poselod
