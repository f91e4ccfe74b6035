// SPDX-License-Identifier: MIT
#pragma once

// Exact point-to-surface distances with Embree 3 point queries (rtcPointQuery), and the
// two-sided surface distance of Metro (Cignoni, Rocchini & Scopigno 1998): points sampled
// uniformly by area on each surface (fixed seed) plus all vertices, each measured to the exact
// closest point of the other surface.
//
// Hausdorff is the largest distance over all samples and vertices of both sides; RMS and mean
// are over the area samples only (vertices are not spread by area). Deterministic for any thread
// count: each sample's distance is independent and the sums run in sample order.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace poselod {

class SurfaceIndex {
 public:
  SurfaceIndex();
  ~SurfaceIndex();
  SurfaceIndex(const SurfaceIndex&) = delete;
  SurfaceIndex& operator=(const SurfaceIndex&) = delete;

  // How much the build invests in the tree: kFast (Morton-code build, about 3x quicker, compact
  // nodes) for a tree built per level and pose and asked a few thousand questions, kBalanced
  // (binned SAH) for one asked many.
  enum class Build { kFast, kBalanced };

  // Builds the BVH over the triangles (copies the data). Fails on an empty or invalid mesh.
  // Distances do not depend on the build quality, only their cost does.
  bool build(const std::vector<float>& positions, const std::vector<uint32_t>& indices, std::string* error,
             Build quality = Build::kBalanced);

  // Distance from each of `count` points (xyz) to the closest point of the surface.
  void distances(const float* points, size_t count, float* out) const;
  double distance(const float point[3]) const;
  // distance(), and the closest triangle (its index in `indices` / 3) when `triangle` is set.
  double closest(const float point[3], uint32_t* triangle) const;

  // max(floor, the largest distance from the `count` points to the surface), exact. Only points
  // farther than the running bound get an exact closest-point query; the others just need one
  // triangle within the bound (a query whose radius is the bound, ended at the first hit), which
  // is what makes a Hausdorff distance cheap when most points lie near the surface. The bound
  // starts at max(floor, the exact distances of a few evenly strided points). Deterministic for
  // any thread count: the result does not depend on the order in which points are visited.
  double max_distance(const float* points, size_t count, double floor) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `count` points uniformly distributed by area (stratified along the area CDF), fixed seed.
std::vector<float> sample_surface(const std::vector<float>& positions, const std::vector<uint32_t>& indices, size_t count,
                                  uint64_t seed);

struct OneSidedDistance {
  double max = 0;   // over samples and vertices
  double rms = 0, mean = 0;  // over area samples
};

struct SurfaceDistance {
  OneSidedDistance a_to_b, b_to_a;
  double hausdorff = 0, rms = 0, mean = 0;  // symmetric: max, and over both sample sets
};

SurfaceDistance surface_distance(const std::vector<float>& pa, const std::vector<uint32_t>& ia, const SurfaceIndex& index_a,
                                 const std::vector<float>& pb, const std::vector<uint32_t>& ib, const SurfaceIndex& index_b,
                                 size_t samples_per_surface, uint64_t seed);

}  // namespace poselod
