// SPDX-License-Identifier: MIT
// Recursive stratified sampling: Press, Teukolsky, Vetterling & Flannery, "Numerical Recipes"
// (section 7.8), as used by DeCoro & Rusinkiewicz 2005 (section 3.2). Latin hypercube sampling:
// McKay, Beckman & Conover 1979. Equal-area swing parametrization after Arvo 1995.
#include "poselod/offline/pose_sampler.h"

#include "internal/invalid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <glm/gtc/type_ptr.hpp>

#include "internal/random.h"
#include "internal/vec3.h"

namespace poselod {
namespace {

constexpr double kPi = 3.14159265358979323846;

using internal::load3;
using internal::Vec3;

// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double normal_quantile(double p) {
  p = std::min(std::max(p, 1e-15), 1.0 - 1e-15);
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425, hi = 1 - lo;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > hi) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Maps u in [0, 1) through the distribution's inverse CDF. With `equal_area` a box is sampled
// uniformly in sin(value) (the latitude of an equal-area patch).
double draw(const ParamDistribution& p, double u, bool equal_area) {
  switch (p.kind) {
    case DistributionKind::kFixed: return p.mean;
    case DistributionKind::kBox:
      if (equal_area) {
        const double a = std::sin(p.lo), b = std::sin(p.hi);
        return std::asin(std::min(1.0, std::max(-1.0, a + u * (b - a))));
      }
      return p.lo + u * (p.hi - p.lo);
    case DistributionKind::kGaussian: {
      if (!(p.sigma > 0)) return std::min(std::max(p.mean, p.lo), p.hi);
      const double clo = normal_cdf((p.lo - p.mean) / p.sigma), chi = normal_cdf((p.hi - p.mean) / p.sigma);
      const double x = p.mean + p.sigma * normal_quantile(clo + u * (chi - clo));
      return std::min(std::max(x, p.lo), p.hi);
    }
  }
  return p.mean;
}

// Rotation taking unit `from` to unit `to` by the shortest arc.
Affine3 shortest_arc(const Vec3& from, const Vec3& to) {
  Vec3 axis = glm::cross(from, to);
  const double s = glm::length(axis), c = glm::dot(from, to);
  if (s < 1e-12) return Affine3::identity();
  axis /= s;
  return affine_rotation(glm::value_ptr(axis), std::atan2(s, c));
}

// Rotation of one joint from its parameters, in its parent's frame: swing(flex, side) * twist.
Affine3 joint_rotation(const JointAxes& ax, double flex, double side, double twist, double cone_u0, double cone_u1,
                       double cone_angle) {
  const Vec3 bone = load3(ax.bone), flex_axis = load3(ax.flex), side_axis = load3(ax.side);
  Vec3 target;
  if (cone_angle > 0) {
    const double cos_t = 1.0 - cone_u0 * (1.0 - std::cos(cone_angle));
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * kPi * cone_u1;
    target = cos_t * bone + sin_t * (std::cos(phi) * flex_axis + std::sin(phi) * side_axis);
  } else {
    const double cs = std::cos(side), ss = std::sin(side), cf = std::cos(flex), sf = std::sin(flex);
    target = cs * (cf * bone + sf * flex_axis) + ss * side_axis;
  }
  return shortest_arc(bone, target) * affine_rotation(ax.bone, twist);
}

// Unit quaternion of the rotation part of an affine map (scale removed by normalizing columns).
void rotation_of(const Affine3& a, double out[3][3]) {
  for (int c = 0; c < 3; ++c) {
    double n = 0;
    for (int r = 0; r < 3; ++r) n += a.m[r][c] * a.m[r][c];
    n = std::sqrt(n);
    for (int r = 0; r < 3; ++r) out[r][c] = n > 0 ? a.m[r][c] / n : (r == c ? 1.0 : 0.0);
  }
}

// r * v for a row-major 3x3 rotation.
Vec3 rotated(const double r[3][3], const Vec3& v) {
  return Vec3(r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z, r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
              r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z);
}

double rotation_angle(const double r[3][3]) {
  const double tr = r[0][0] + r[1][1] + r[2][2];
  return std::acos(std::min(1.0, std::max(-1.0, 0.5 * (tr - 1.0))));
}

// Delta rotation D (parent frame) with local = D * bind_local (linear parts, scale removed).
void delta_rotation(const Affine3& local, const Affine3& bind_local, double out[3][3]) {
  double a[3][3], b[3][3];
  rotation_of(local, a);
  rotation_of(bind_local, b);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i][j] = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2];  // a * b^T
}

struct Dim {
  uint32_t node;
  uint8_t param;  // 0 flex / cone u0, 1 side / cone u1, 2 twist, 3-5 translate, 6-8 scale
};

std::vector<Dim> dimensions(const PoseModel& model) {
  std::vector<Dim> dims;
  for (size_t n = 0; n < model.joints.size(); ++n) {
    const JointPoseSpec& j = model.joints[n];
    if (j.rotates())
      for (uint8_t p = 0; p < 3; ++p) dims.push_back({uint32_t(n), p});
    if (j.translates())
      for (uint8_t p = 3; p < 6; ++p) dims.push_back({uint32_t(n), p});
    if (j.scales())
      for (uint8_t p = 6; p < 9; ++p) dims.push_back({uint32_t(n), p});
  }
  return dims;
}

// u[sample * dim_count + d] in [0, 1).
std::vector<double> unit_samples(SamplerKind kind, size_t count, size_t dim_count, uint64_t seed) {
  std::vector<double> u(count * dim_count);
  internal::Rng rng(seed, 1);
  if (kind == SamplerKind::kRandom) {
    for (double& v : u) v = rng.uniform();
  } else if (kind == SamplerKind::kLatinHypercube) {
    std::vector<uint32_t> perm(count);
    for (size_t d = 0; d < dim_count; ++d) {
      std::iota(perm.begin(), perm.end(), 0u);
      for (size_t i = count; i > 1; --i) std::swap(perm[i - 1], perm[rng.below(uint32_t(i))]);
      for (size_t s = 0; s < count; ++s) u[s * dim_count + d] = (perm[s] + rng.uniform()) / double(count);
    }
  } else {
    // Recursive stratified sampling: bisect the longest side (the first among equals).
    struct Region {
      std::vector<double> lo, hi;
      size_t first, count;
    };
    std::vector<Region> stack;
    stack.push_back({std::vector<double>(dim_count, 0.0), std::vector<double>(dim_count, 1.0), 0, count});
    while (!stack.empty()) {
      Region r = std::move(stack.back());
      stack.pop_back();
      if (r.count < 2 || dim_count == 0) {
        for (size_t s = r.first; s < r.first + r.count; ++s)
          for (size_t d = 0; d < dim_count; ++d) u[s * dim_count + d] = r.lo[d] + rng.uniform() * (r.hi[d] - r.lo[d]);
        continue;
      }
      size_t longest = 0;
      for (size_t d = 1; d < dim_count; ++d)
        if (r.hi[d] - r.lo[d] > r.hi[longest] - r.lo[longest]) longest = d;
      const double mid = 0.5 * (r.lo[longest] + r.hi[longest]);
      Region a = r, b = r;
      a.hi[longest] = mid;
      b.lo[longest] = mid;
      a.count = r.count / 2;
      b.first = r.first + a.count;
      b.count = r.count - a.count;
      stack.push_back(std::move(b));
      stack.push_back(std::move(a));
    }
  }
  return u;
}

void append_globals(const Skeleton& skeleton, const std::vector<Affine3>& locals, PoseSet* out) {
  std::vector<Affine3> g;
  skeleton.globals_from_locals(locals, &g);
  out->globals.insert(out->globals.end(), g.begin(), g.end());
}

// The bind pose, with weight `weight`.
void append_bind_pose(const Skeleton& sk, double weight, std::vector<Affine3>* locals, PoseSet* set) {
  for (size_t n = 0; n < sk.nodes.size(); ++n) (*locals)[n] = sk.bind_local(n);
  append_globals(sk, *locals, set);
  set->weights.push_back(weight);
  set->labels.push_back("bind");
}

// The value of parameter p (flex, side, twist, translate xyz, scale xyz) of joint j at the unit
// sample v.
double draw_param(const JointPoseSpec& j, uint8_t p, double v) {
  if (j.cone_angle > 0 && p < 2) return v;  // cone parameters stay uniform in [0, 1)
  if (p == 0) return draw(j.flex, v, false);
  if (p == 1) return draw(j.side, v, true);
  if (p == 2) return draw(j.twist, v, false);
  if (p < 6) return draw(j.translate[p - 3], v, false);
  return draw(j.scale[p - 6], v, false);
}

// Parameters of sample s, per node: 9 values (defaults from the fixed distributions).
std::vector<double> draw_sample_params(const PoseModel& model, size_t nodes, const std::vector<Dim>& dims,
                                       const std::vector<double>& u, size_t s) {
  std::vector<double> params(nodes * 9);
  for (size_t n = 0; n < nodes; ++n) {
    const JointPoseSpec& j = model.joints[n];
    const double defaults[9] = {j.flex.mean, j.side.mean, j.twist.mean, j.translate[0].mean, j.translate[1].mean,
                                j.translate[2].mean, j.scale[0].mean, j.scale[1].mean, j.scale[2].mean};
    std::copy(defaults, defaults + 9, params.begin() + n * 9);
  }
  for (size_t d = 0; d < dims.size(); ++d) {
    const JointPoseSpec& j = model.joints[dims[d].node];
    const uint8_t p = dims[d].param;
    params[dims[d].node * 9 + p] = draw_param(j, p, u[s * dims.size() + d]);
  }
  return params;
}

// Local transforms from the parameters: rotation, then translation and scale on the bind.
void pose_locals(const Skeleton& sk, const PoseModel& model, const std::vector<JointAxes>& axes,
                 const std::vector<double>& params, std::vector<Affine3>* locals) {
  for (size_t n = 0; n < sk.nodes.size(); ++n) {
    const JointPoseSpec& j = model.joints[n];
    const Affine3& bind = sk.bind_local(n);
    if (j.fixed()) {
      (*locals)[n] = bind;
      continue;
    }
    const double* q = &params[n * 9];
    const Affine3 rot =
        j.rotates() ? joint_rotation(axes[n], q[0], q[1], q[2], q[0], q[1], j.cone_angle) : Affine3::identity();
    Affine3 l;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        l.m[r][c] = (rot.m[r][0] * bind.m[0][c] + rot.m[r][1] * bind.m[1][c] + rot.m[r][2] * bind.m[2][c]) * q[6 + c];
      l.m[r][3] = bind.m[r][3] + q[3 + r];
    }
    (*locals)[n] = l;
  }
}

// `count` poses drawn from the pose model, each with weight `share`.
void append_model_poses(const Skeleton& sk, const PoseModel& model, size_t count, SamplerKind sampler, uint64_t seed,
                        double share, std::vector<Affine3>* locals, PoseSet* set) {
  const std::vector<JointAxes> axes = model.axes(sk);
  const std::vector<Dim> dims = dimensions(model);
  const std::vector<double> u = unit_samples(sampler, count, dims.size(), seed);
  for (size_t s = 0; s < count; ++s) {
    const std::vector<double> params = draw_sample_params(model, sk.nodes.size(), dims, u, s);
    pose_locals(sk, model, axes, params, locals);
    append_globals(sk, *locals, set);
    set->weights.push_back(share);
    set->labels.push_back("model " + std::to_string(s));
  }
}

// The clip and time at x in [0, 1) of the clips laid end to end (`total` seconds); when they
// all last 0 s, the start of clip s (round robin).
void locate_clip_time(const std::vector<const AnimationClip*>& clips, double total, double x, size_t s,
                      const AnimationClip** out_clip, double* out_time) {
  const AnimationClip* clip = clips.back();
  double time = clip->end_time();
  if (total > 0) {
    double at = x * total;
    for (const AnimationClip* c : clips) {
      const double d = std::max(c->duration(), 0.0);
      if (at <= d || c == clips.back()) {
        clip = c;
        time = c->start_time() + std::min(at, d);
        break;
      }
      at -= d;
    }
  } else {
    clip = clips[s % clips.size()];
    time = clip->start_time();
  }
  *out_clip = clip;
  *out_time = time;
}

// `count` poses stratified over the clips' time, each with weight `share`.
void append_clip_poses(const Skeleton& sk, const std::vector<const AnimationClip*>& clips, size_t count,
                       uint64_t seed, double share, std::vector<Affine3>* locals, PoseSet* set) {
  double total = 0;
  for (const AnimationClip* c : clips) total += std::max(c->duration(), 0.0);
  internal::Rng rng(seed, 2);
  std::vector<NodeTrs> trs;
  for (size_t s = 0; s < count; ++s) {
    const double x = (double(s) + rng.uniform()) / double(count);
    const AnimationClip* clip = nullptr;
    double time = 0;
    locate_clip_time(clips, total, x, s, &clip, &time);
    clip->sample(sk, time, &trs);
    for (size_t n = 0; n < sk.nodes.size(); ++n)
      (*locals)[n] = sk.nodes[n].has_matrix ? sk.nodes[n].rest_matrix : trs[n].matrix();
    append_globals(sk, *locals, set);
    set->weights.push_back(share);
    char label[64];
    std::snprintf(label, sizeof(label), " @ %.3f s", time);
    set->labels.push_back("clip " + clip->name + label);
  }
}

}  // namespace

const char* to_string(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::kLatinHypercube: return "lhs";
    case SamplerKind::kStratified: return "stratified";
    case SamplerKind::kRandom: return "random";
  }
  return "unknown";
}

Status PoseSamplerJob::validate(std::string* out_message) const {
  if (!skeleton || !out) return internal::invalid(out_message, "skeleton and out must be set");
  if (model_pose_count > 0) {
    if (!model) return internal::invalid(out_message, "model poses requested without a pose model");
    if (Status s = model->validate(*skeleton, out_message); s != Status::kOk) return s;
  }
  if (clip_pose_count > 0 && clips.empty()) return internal::invalid(out_message, "clip poses requested without clips");
  for (const AnimationClip* c : clips) {
    if (!c) return internal::invalid(out_message, "null clip");
    if (Status s = c->validate(*skeleton, out_message); s != Status::kOk) return s;
  }
  if (!(bind_weight >= 0 && bind_weight < 1)) return internal::invalid(out_message, "bind_weight must be in [0, 1)");
  if (model_pose_count + clip_pose_count == 0 && bind_weight == 0) return internal::invalid(out_message, "no poses requested");
  return Status::kOk;
}

Status PoseSamplerJob::run(std::string* out_message) const {
  if (Status s = validate(out_message); s != Status::kOk) return s;
  const Skeleton& sk = *skeleton;
  const size_t nodes = sk.nodes.size();
  PoseSet set;
  set.node_count = nodes;

  const size_t sampled = model_pose_count + clip_pose_count;
  const bool with_bind = bind_weight > 0 || sampled == 0;
  const double share = sampled > 0 ? (1.0 - (with_bind ? bind_weight : 0.0)) / double(sampled) : 0.0;

  std::vector<Affine3> locals(nodes);
  if (with_bind) append_bind_pose(sk, sampled > 0 ? bind_weight : 1.0, &locals, &set);
  if (model_pose_count > 0) append_model_poses(sk, *model, model_pose_count, sampler, seed, share, &locals, &set);
  if (clip_pose_count > 0) append_clip_poses(sk, clips, clip_pose_count, seed, share, &locals, &set);
  set.pose_count = set.weights.size();
  *out = std::move(set);
  return Status::kOk;
}

PoseModel fit_pose_model(const Skeleton& skeleton, const std::vector<const AnimationClip*>& clips,
                         const BodyFrame& body, size_t frames_per_clip) {
  PoseModel model = fixed_pose_model(skeleton);
  model.body = body;
  model.description = "ranges fitted to the clips";
  const size_t nodes = skeleton.nodes.size();
  const std::vector<JointAxes> axes = model.axes(skeleton);
  std::vector<double> lo(nodes * 3, HUGE_VAL), hi(nodes * 3, -HUGE_VAL);
  std::vector<uint8_t> animated(nodes, 0);
  for (const AnimationClip* c : clips)
    for (const AnimationChannel& ch : c->channels)
      if (ch.path == ChannelPath::kRotation && ch.node < nodes) animated[ch.node] = 1;
  std::vector<NodeTrs> trs;
  for (const AnimationClip* c : clips) {
    const size_t frames = std::max<size_t>(frames_per_clip, 2);
    for (size_t f = 0; f < frames; ++f) {
      const double time = c->start_time() + c->duration() * double(f) / double(frames - 1);
      c->sample(skeleton, time, &trs);
      for (size_t n = 0; n < nodes; ++n) {
        if (!animated[n] || !skeleton.is_joint(n)) continue;
        double d[3][3];
        delta_rotation(trs[n].matrix(), skeleton.bind_local(n), d);
        const JointAxes& ax = axes[n];
        // Swing-twist decomposition about the bone axis.
        const Vec3 bone = load3(ax.bone), flex_axis = load3(ax.flex);
        const Vec3 s = rotated(d, bone);
        const double flex = std::atan2(glm::dot(s, flex_axis), glm::dot(s, bone));
        const double side = std::asin(std::min(1.0, std::max(-1.0, glm::dot(s, load3(ax.side)))));
        const Affine3 swing = shortest_arc(bone, s);
        // twist = swing^-1 * d, measured as the rotation of `flex` about the bone.
        const Vec3 fd = rotated(d, flex_axis);
        const Vec3 ft(swing.m[0][0] * fd.x + swing.m[1][0] * fd.y + swing.m[2][0] * fd.z,
                      swing.m[0][1] * fd.x + swing.m[1][1] * fd.y + swing.m[2][1] * fd.z,
                      swing.m[0][2] * fd.x + swing.m[1][2] * fd.y + swing.m[2][2] * fd.z);
        const Vec3 bxf = glm::cross(bone, flex_axis);  // the direction a positive twist turns `flex` to
        const double twist = std::atan2(glm::dot(ft, bxf), glm::dot(ft, flex_axis));
        const double v[3] = {flex, side, twist};
        for (int k = 0; k < 3; ++k) {
          lo[n * 3 + k] = std::min(lo[n * 3 + k], v[k]);
          hi[n * 3 + k] = std::max(hi[n * 3 + k], v[k]);
        }
      }
    }
  }
  const double min_range = 2.0 * kPi / 180.0;  // below 2 degrees a parameter counts as still
  for (size_t n = 0; n < nodes; ++n) {
    if (!(hi[n * 3] >= lo[n * 3])) continue;
    JointPoseSpec& j = model.joints[n];
    ParamDistribution* p[3] = {&j.flex, &j.side, &j.twist};
    for (int k = 0; k < 3; ++k) {
      const double a = lo[n * 3 + k], b = hi[n * 3 + k], margin = 0.1 * (b - a);
      if (b - a < min_range) {
        *p[k] = ParamDistribution::fixed(0.5 * (a + b));
      } else {
        double l = a - margin, h = b + margin;
        if (k == 1) {
          l = std::max(l, -0.5 * kPi);
          h = std::min(h, 0.5 * kPi);
        }
        *p[k] = ParamDistribution::box(l, h);
      }
    }
  }
  return model;
}

double clip_motion_range(const Skeleton& skeleton, const std::vector<const AnimationClip*>& clips,
                         size_t frames_per_clip) {
  double range = 0;
  std::vector<NodeTrs> first, trs;
  for (const AnimationClip* c : clips) {
    const size_t frames = std::max<size_t>(frames_per_clip, 2);
    c->sample(skeleton, c->start_time(), &first);
    for (size_t f = 1; f < frames; ++f) {
      c->sample(skeleton, c->start_time() + c->duration() * double(f) / double(frames - 1), &trs);
      for (size_t n = 0; n < skeleton.nodes.size(); ++n) {
        if (!skeleton.is_joint(n)) continue;
        double d[3][3];
        delta_rotation(trs[n].matrix(), first[n].matrix(), d);
        range = std::max(range, rotation_angle(d));
      }
    }
  }
  return range;
}

}  // namespace poselod
