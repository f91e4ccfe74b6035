// SPDX-License-Identifier: MIT
#include "surface_distance.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "triangle_area.h"

namespace poselod {
namespace {

RTCDevice shared_device() {
  static RTCDevice device = rtcNewDevice("verbose=0");
  return device;
}

// Squared distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_sq(const double p[3], const double a[3], const double b[3], const double c[3]) {
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int i = 0; i < 3; ++i) {
    ab[i] = b[i] - a[i];
    ac[i] = c[i] - a[i];
    ap[i] = p[i] - a[i];
    bp[i] = p[i] - b[i];
    cp[i] = p[i] - c[i];
  }
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  auto dist = [&](double u, double v) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double q = a[i] + u * ab[i] + v * ac[i] - p[i];
      d2 += q * q;
    }
    return d2;
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return dot(ap, ap);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dot(bp, bp);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return dist(d1 / (d1 - d3), 0);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dot(cp, cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return dist(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return dist(1 - w, w);
  }
  const double denom = 1.0 / (va + vb + vc);
  return dist(vb * denom, vc * denom);
}

// Squared distance from p to triangle `t` of an indexed float mesh.
double triangle_sq(const double p[3], const float* positions, const uint32_t* indices, uint32_t t) {
  double v[3][3];
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) v[k][i] = positions[size_t(indices[size_t(t) * 3 + size_t(k)]) * 3 + size_t(i)];
  return point_triangle_sq(p, v[0], v[1], v[2]);
}

struct QueryState {
  const float* positions;
  const uint32_t* indices;
  double p[3];
  double best_sq;
  uint32_t best_prim;
};

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<QueryState*>(args->userPtr);
  const double d = triangle_sq(q->p, q->positions, q->indices, args->primID);
  if (d < q->best_sq) {
    q->best_sq = d;
    q->best_prim = args->primID;
    args->query->radius = float(std::sqrt(d)) * 1.000001f + 1e-30f;  // shrink the search sphere
    return true;
  }
  return false;
}

// Ends the query at the first triangle within `bound` of the point.
struct WithinState {
  const float* positions;
  const uint32_t* indices;
  double p[3];
  double bound_sq;
  bool found;
  uint32_t prim;  // the triangle within the bound, when found
};

bool within_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<WithinState*>(args->userPtr);
  if (q->found) return false;
  if (triangle_sq(q->p, q->positions, q->indices, args->primID) <= q->bound_sq) {
    q->found = true;
    q->prim = args->primID;
    args->query->radius = 0.0f;  // nothing else needs visiting
    return true;
  }
  return false;
}

}  // namespace

struct SurfaceIndex::Impl {
  RTCScene scene = nullptr;
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

SurfaceIndex::SurfaceIndex() : impl_(new Impl) {}
SurfaceIndex::~SurfaceIndex() = default;

bool SurfaceIndex::build(const std::vector<float>& positions, const std::vector<uint32_t>& indices, std::string* error,
                         Build quality) {
  const size_t nv = positions.size() / 3, nt = indices.size() / 3;
  if (nt == 0 || nv == 0) {
    *error = "cannot measure an empty surface";
    return false;
  }
  for (uint32_t i : indices)
    if (i >= nv) {
      *error = "triangle index out of range";
      return false;
    }
  RTCDevice device = shared_device();
  if (!device) {
    *error = "cannot create an Embree device";
    return false;
  }
  impl_->positions = positions;
  impl_->indices = indices;
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  impl_->scene = rtcNewScene(device);
  const RTCBuildQuality q = quality == Build::kFast ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM;
  rtcSetSceneBuildQuality(impl_->scene, q);
  if (quality == Build::kFast) rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_COMPACT);  // smaller nodes
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  unsigned* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    *error = "Embree could not allocate geometry buffers";
    return false;
  }
  std::copy(positions.begin(), positions.end(), vb);
  std::copy(indices.begin(), indices.end(), ib);
  rtcSetGeometryBuildQuality(geom, q);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) {
    *error = "Embree failed to build the BVH";
    return false;
  }
  return true;
}

double SurfaceIndex::distance(const float point[3]) const { return closest(point, nullptr); }

double SurfaceIndex::closest(const float point[3], uint32_t* triangle) const {
  QueryState state{impl_->positions.data(), impl_->indices.data(), {point[0], point[1], point[2]}, HUGE_VAL, 0};
  RTCPointQuery query;
  query.x = point[0];
  query.y = point[1];
  query.z = point[2];
  query.radius = std::numeric_limits<float>::infinity();
  query.time = 0.0f;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, &closest_callback, &state);
  if (triangle) *triangle = state.best_prim;
  return std::sqrt(state.best_sq);
}

double SurfaceIndex::max_distance(const float* points, size_t count, double floor) const {
  if (count == 0) return floor;
  // Seed: a few exact distances (each a lower bound of the maximum).
  constexpr size_t kSeeds = 16;
  const size_t seeds = std::min(count, kSeeds);
  double bound = floor;
  for (size_t k = 0; k < seeds; ++k) bound = std::max(bound, distance(points + (k * count / seeds) * 3));
  // Each block's largest distance above `bound`; blocks are combined by max (order-free).
  constexpr size_t kBlock = 256;
  const size_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<double> block_max(blocks, bound);
  const float radius = float(bound) * (1.0f + 1e-6f) + 1e-30f;  // the float sphere covers the double bound
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    const float* pos = impl_->positions.data();
    const uint32_t* idx = impl_->indices.data();
    for (size_t b = r.begin(); b != r.end(); ++b) {
      double m = bound;
      // The triangle that settled the previous point: consecutive points tend to lie close
      // together, so it often settles this one too without a query. Only a shortcut to the same
      // yes-or-no answer, so results do not depend on it.
      uint32_t hint = ~0u;
      for (size_t i = b * kBlock, end = std::min(count, i + kBlock); i < end; ++i) {
        const float* p = points + i * 3;
        const double pd[3] = {p[0], p[1], p[2]};
        if (hint != ~0u && triangle_sq(pd, pos, idx, hint) <= bound * bound) continue;
        WithinState state{pos, idx, {pd[0], pd[1], pd[2]}, bound * bound, false, 0};
        RTCPointQuery query;
        query.x = p[0];
        query.y = p[1];
        query.z = p[2];
        query.radius = radius;
        query.time = 0.0f;
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(impl_->scene, &query, &context, &within_callback, &state);
        if (state.found) {
          hint = state.prim;
        } else {
          m = std::max(m, closest(p, &hint));
        }
      }
      block_max[b] = m;
    }
  });
  return *std::max_element(block_max.begin(), block_max.end());
}

void SurfaceIndex::distances(const float* points, size_t count, float* out) const {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) out[i] = float(distance(points + i * 3));
  });
}

std::vector<float> sample_surface(const std::vector<float>& positions, const std::vector<uint32_t>& indices, size_t count,
                                  uint64_t seed) {
  const size_t nt = indices.size() / 3;
  std::vector<double> cdf(nt + 1, 0.0);
  for (size_t t = 0; t < nt; ++t) {
    const float* a = &positions[size_t(indices[t * 3]) * 3];
    const float* b = &positions[size_t(indices[t * 3 + 1]) * 3];
    const float* c = &positions[size_t(indices[t * 3 + 2]) * 3];
    cdf[t + 1] = cdf[t] + triangle_area(a, b, c);
  }
  std::vector<float> out;
  if (nt == 0 || !(cdf[nt] > 0)) return out;
  out.reserve(count * 3);
  uint64_t state = seed * 0x9e3779b97f4a7c15ull + 1;
  auto next = [&]() {
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return double((state * 2685821657736338717ull) >> 11) / 9007199254740992.0;
  };
  for (size_t k = 0; k < count; ++k) {
    const double x = (double(k) + next()) / double(count) * cdf[nt];
    size_t t = size_t(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
    t = t == 0 ? 0 : std::min(t - 1, nt - 1);
    double u = next(), v = next();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const float* a = &positions[size_t(indices[t * 3]) * 3];
    const float* b = &positions[size_t(indices[t * 3 + 1]) * 3];
    const float* c = &positions[size_t(indices[t * 3 + 2]) * 3];
    for (int i = 0; i < 3; ++i) out.push_back(float(a[i] + u * (b[i] - a[i]) + v * (c[i] - a[i])));
  }
  return out;
}

namespace {

// Positions of the vertices that some triangle uses.
std::vector<float> used_vertices(const std::vector<float>& p, const std::vector<uint32_t>& idx) {
  std::vector<uint8_t> used(p.size() / 3, 0);
  for (uint32_t i : idx) used[i] = 1;
  std::vector<float> out;
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) out.insert(out.end(), p.begin() + long(v * 3), p.begin() + long(v * 3 + 3));
  return out;
}

OneSidedDistance one_side(const std::vector<float>& samples, const std::vector<float>& vertices, const SurfaceIndex& other,
                          double* sum_sq, double* sum, size_t* n) {
  std::vector<float> ds(samples.size() / 3), dv(vertices.size() / 3);
  other.distances(samples.data(), ds.size(), ds.data());
  other.distances(vertices.data(), dv.size(), dv.data());
  OneSidedDistance r;
  double s2 = 0, s1 = 0;
  for (float d : ds) {
    r.max = std::max(r.max, double(d));
    s2 += double(d) * d;
    s1 += d;
  }
  for (float d : dv) r.max = std::max(r.max, double(d));
  if (!ds.empty()) {
    r.rms = std::sqrt(s2 / double(ds.size()));
    r.mean = s1 / double(ds.size());
  }
  *sum_sq += s2;
  *sum += s1;
  *n += ds.size();
  return r;
}

}  // namespace

SurfaceDistance surface_distance(const std::vector<float>& pa, const std::vector<uint32_t>& ia, const SurfaceIndex& index_a,
                                 const std::vector<float>& pb, const std::vector<uint32_t>& ib, const SurfaceIndex& index_b,
                                 size_t samples_per_surface, uint64_t seed) {
  const std::vector<float> sa = sample_surface(pa, ia, samples_per_surface, seed);
  const std::vector<float> sb = sample_surface(pb, ib, samples_per_surface, seed + 1);
  SurfaceDistance d;
  double sum_sq = 0, sum = 0;
  size_t n = 0;
  d.a_to_b = one_side(sa, used_vertices(pa, ia), index_b, &sum_sq, &sum, &n);
  d.b_to_a = one_side(sb, used_vertices(pb, ib), index_a, &sum_sq, &sum, &n);
  d.hausdorff = std::max(d.a_to_b.max, d.b_to_a.max);
  if (n > 0) {
    d.rms = std::sqrt(sum_sq / double(n));
    d.mean = sum / double(n);
  }
  return d;
}

}  // namespace poselod
