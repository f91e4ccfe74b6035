// SPDX-License-Identifier: MIT
#pragma once

// Pose-aware Metro: the two-sided surface distance (surface_distance.h) between a reference and
// a candidate, in each of a list of test poses, each mesh skinned with its own weights and
// inverse bind matrices. Distances are in model units; `diagonal` (the reference's bind-pose
// bounding-box diagonal) normalizes them for reports.
//
// The reference side (posed geometry, samples, BVH) is built once in init() and reused for
// every candidate measured against it.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gltf/gltf_import.h"
#include "posed_scene.h"
#include "surface_distance.h"

namespace poselod {

struct MetroOptions {
  size_t samples = 20000;  // area samples per surface and pose
  uint64_t seed = 1;
};

struct PoseDistance {
  std::string label;
  SurfaceDistance distance;
};

struct Measurement {
  double diagonal = 0;
  std::vector<PoseDistance> poses;
  // Over poses, model units: the Hausdorff distance's mean, max, 95th percentile (nearest rank)
  // and standard deviation, and the mean of the per-pose RMS and mean distances.
  double hausdorff_mean = 0, hausdorff_max = 0, hausdorff_p95 = 0, hausdorff_std = 0;
  double rms_mean = 0, mean_mean = 0;
  size_t worst_pose = 0;  // index of the largest Hausdorff
};

class PoseAwareMetro {
 public:
  PoseAwareMetro();
  ~PoseAwareMetro();
  bool init(const ImportedScene& reference, std::vector<TestPose> poses, const MetroOptions& options, std::string* error);

  bool measure(const ImportedScene& candidate, Measurement* out, std::string* error) const;

  // Distance to the reference of each candidate face in one pose: the largest of its centroid's
  // and its corners' distances (for heat maps). Faces follow pose_scene's order.
  std::vector<float> face_errors(const PosedGeometry& candidate, size_t pose) const;

  const std::vector<TestPose>& poses() const { return poses_; }
  const PosedGeometry& reference_geometry(size_t pose) const;
  double diagonal() const { return diagonal_; }

 private:
  struct PoseData;
  std::vector<TestPose> poses_;
  std::vector<std::unique_ptr<PoseData>> data_;
  MetroOptions options_;
  double diagonal_ = 0;
};

}  // namespace poselod
