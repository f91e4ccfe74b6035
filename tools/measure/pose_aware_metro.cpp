// SPDX-License-Identifier: MIT
// Metro: Cignoni, Rocchini & Scopigno, "Metro: measuring error on simplified surfaces" (1998).
#include "pose_aware_metro.h"

#include <algorithm>
#include <cmath>

namespace poselod {

struct PoseAwareMetro::PoseData {
  PosedGeometry geometry;
  SurfaceIndex index;
};

PoseAwareMetro::PoseAwareMetro() = default;
PoseAwareMetro::~PoseAwareMetro() = default;

bool PoseAwareMetro::init(const ImportedScene& reference, std::vector<TestPose> poses, const MetroOptions& options,
                          std::string* error) {
  poses_ = std::move(poses);
  options_ = options;
  float lo[3], hi[3];
  diagonal_ = bind_bounds(reference, lo, hi);
  data_.clear();
  for (const TestPose& pose : poses_) {
    auto d = std::make_unique<PoseData>();
    d->geometry = pose_scene(reference, pose);
    if (!d->index.build(d->geometry.positions, d->geometry.indices, error)) {
      *error = "reference in pose '" + pose.label + "': " + *error;
      return false;
    }
    data_.push_back(std::move(d));
  }
  return true;
}

const PosedGeometry& PoseAwareMetro::reference_geometry(size_t pose) const { return data_[pose]->geometry; }

bool PoseAwareMetro::measure(const ImportedScene& candidate, Measurement* out, std::string* error) const {
  Measurement m;
  m.diagonal = diagonal_;
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PosedGeometry g = pose_scene(candidate, poses_[i]);
    SurfaceIndex index;
    if (!index.build(g.positions, g.indices, error)) {
      *error = "candidate in pose '" + poses_[i].label + "': " + *error;
      return false;
    }
    const PoseData& r = *data_[i];
    PoseDistance pd;
    pd.label = poses_[i].label;
    pd.distance = surface_distance(r.geometry.positions, r.geometry.indices, r.index, g.positions, g.indices, index,
                                   options_.samples, options_.seed + 7919 * i);
    m.poses.push_back(pd);
  }
  const size_t n = m.poses.size();
  std::vector<double> h(n);
  for (size_t i = 0; i < n; ++i) {
    h[i] = m.poses[i].distance.hausdorff;
    m.hausdorff_mean += h[i] / double(n);
    m.rms_mean += m.poses[i].distance.rms / double(n);
    m.mean_mean += m.poses[i].distance.mean / double(n);
    if (h[i] > m.hausdorff_max) {
      m.hausdorff_max = h[i];
      m.worst_pose = i;
    }
  }
  double var = 0;
  for (double x : h) var += (x - m.hausdorff_mean) * (x - m.hausdorff_mean) / double(n);
  m.hausdorff_std = std::sqrt(var);
  std::vector<double> sorted = h;
  std::sort(sorted.begin(), sorted.end());
  if (n > 0) m.hausdorff_p95 = sorted[std::min(n - 1, size_t(std::ceil(0.95 * double(n))) - 1)];
  *out = std::move(m);
  return true;
}

std::vector<float> PoseAwareMetro::face_errors(const PosedGeometry& candidate, size_t pose) const {
  const size_t nt = candidate.triangle_count();
  std::vector<float> points(nt * 4 * 3);
  for (size_t t = 0; t < nt; ++t) {
    const float* c[3];
    for (int k = 0; k < 3; ++k) c[k] = &candidate.positions[size_t(candidate.indices[t * 3 + size_t(k)]) * 3];
    for (int i = 0; i < 3; ++i) {
      points[(t * 4) * 3 + size_t(i)] = (c[0][i] + c[1][i] + c[2][i]) / 3.0f;
      for (int k = 0; k < 3; ++k) points[(t * 4 + 1 + size_t(k)) * 3 + size_t(i)] = c[k][i];
    }
  }
  std::vector<float> d(nt * 4), out(nt);
  data_[pose]->index.distances(points.data(), nt * 4, d.data());
  for (size_t t = 0; t < nt; ++t) out[t] = std::max(std::max(d[t * 4], d[t * 4 + 1]), std::max(d[t * 4 + 2], d[t * 4 + 3]));
  return out;
}

}  // namespace poselod
