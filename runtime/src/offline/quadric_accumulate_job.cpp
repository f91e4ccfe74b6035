// SPDX-License-Identifier: MIT
#include "poselod/offline/quadric_accumulate_job.h"

#include <algorithm>

#include "internal/parallel.h"
#include "internal/quadric_kernels.h"
#include "poselod/base/simd.h"

namespace poselod {
namespace {

using internal::ConstQuadricPtrs;
using internal::QuadricPtrs;

QuadricPtrs ptrs(QuadricStreams& s) {
  QuadricPtrs p;
  for (unsigned c = 0; c < kQuadricCoeffCount; ++c) p.c[c] = s.coeff[c].data();
  return p;
}
ConstQuadricPtrs cptrs(const QuadricStreams& s) {
  ConstQuadricPtrs p;
  for (unsigned c = 0; c < kQuadricCoeffCount; ++c) p.c[c] = s.coeff[c].data();
  return p;
}

bool csr_ok(span<const uint32_t> offsets, span<const uint32_t> list, size_t rows, size_t item_count) {
  if (offsets.size() != rows + 1 || offsets[0] != 0 || offsets[rows] != list.size()) return false;
  for (size_t r = 0; r < rows; ++r)
    if (offsets[r] > offsets[r + 1]) return false;
  for (uint32_t i : list)
    if (i >= item_count) return false;
  return true;
}

// Skinning matrices of points [begin, end) into `m` (12 streams, end - begin floats each).
void blend_block(const QuadricAccumulateJob& job, const float* K, size_t begin, size_t end, float* const* m) {
  const size_t n = end - begin;
  const uint16_t* js[kMaxInfluences];
  const float* ws[kMaxInfluences];
  for (uint32_t s = 0; s < job.influence_count; ++s) {
    js[s] = job.joints[s].data() + begin;
    ws[s] = job.weights[s].data() + begin;
  }
  if (job.influence_count == 8) {
    internal::blend_matrices<8>(n, js, ws, K, m);
  } else if (job.influence_count == 4) {
    internal::blend_matrices<4>(n, js, ws, K, m);
  } else {
    for (int e = 0; e < 12; ++e) std::fill(m[e], m[e] + n, (e == 0 || e == 5 || e == 10) ? 1.0f : 0.0f);
  }
}

}  // namespace

QuadricAccumulateJob QuadricAccumulateJob::from_welded(const WeldedMesh& w) {
  QuadricAccumulateJob job;
  job.point_count = w.point_count;
  job.x = w.x;
  job.y = w.y;
  job.z = w.z;
  job.influence_count = w.influence_count;
  for (uint32_t s = 0; s < w.influence_count; ++s) {
    job.joints[s] = w.joints[s];
    job.weights[s] = w.weights[s];
  }
  job.triangles = w.triangle_points;
  job.point_triangle_offsets = w.point_triangle_offsets;
  job.point_triangles = w.point_triangles;
  job.border_edges = w.border_edges;
  job.border_edge_triangle = w.border_edge_triangle;
  job.point_border_offsets = w.point_border_offsets;
  job.point_borders = w.point_borders;
  job.fold_edges = w.fold_edges;
  job.fold_edge_triangles = w.fold_edge_triangles;
  job.point_fold_offsets = w.point_fold_offsets;
  job.point_folds = w.point_folds;
  return job;
}

Status QuadricAccumulateJob::validate() const {
  const size_t padded = padded_count(point_count);
  if (point_count == 0 || x.size() < padded || y.size() < padded || z.size() < padded)
    return Status::kInvalidArgument;
  if (influence_count != 0 && influence_count != 4 && influence_count != 8) return Status::kInvalidArgument;
  if (!poses || poses->validate() != Status::kOk || !out) return Status::kInvalidArgument;
  for (uint32_t s = 0; s < influence_count; ++s) {
    if (joints[s].size() < padded || weights[s].size() < padded) return Status::kInvalidArgument;
    for (size_t i = 0; i < padded; ++i)
      if (joints[s][i] >= poses->joint_count) return Status::kInvalidArgument;
  }
  if (triangles.size() % 3 != 0) return Status::kInvalidArgument;
  for (uint32_t p : triangles)
    if (p >= point_count) return Status::kInvalidArgument;
  const size_t triangle_count = triangles.size() / 3, edge_count = border_edge_triangle.size();
  if (!csr_ok(point_triangle_offsets, point_triangles, point_count, triangle_count)) return Status::kInvalidArgument;
  if (border_edges.size() != edge_count * 2) return Status::kInvalidArgument;
  for (uint32_t p : border_edges)
    if (p >= point_count) return Status::kInvalidArgument;
  for (uint32_t t : border_edge_triangle)
    if (t >= triangle_count) return Status::kInvalidArgument;
  if (!csr_ok(point_border_offsets, point_borders, point_count, edge_count)) return Status::kInvalidArgument;
  const size_t fold_count = fold_edges.size() / 2;
  if (fold_edges.size() % 2 != 0 || fold_edge_triangles.size() != fold_count * 2) return Status::kInvalidArgument;
  for (uint32_t p : fold_edges)
    if (p >= point_count) return Status::kInvalidArgument;
  for (uint32_t t : fold_edge_triangles)
    if (t >= triangle_count) return Status::kInvalidArgument;
  if (fold_count > 0 && !csr_ok(point_fold_offsets, point_folds, point_count, fold_count)) return Status::kInvalidArgument;
  if (!(fold_weight >= 0) || !(border_weight >= 0)) return Status::kInvalidArgument;
  return Status::kOk;
}

Status QuadricAccumulateJob::run() const {
  if (Status s = validate(); s != Status::kOk) return s;
  const size_t padded = padded_count(point_count);
  const size_t triangle_count = triangles.size() / 3, edge_count = border_edge_triangle.size();
  const size_t pose_count = poses->pose_count;

  out->assign(separate_poses ? pose_count : 1, QuadricStreams());
  for (QuadricStreams& q : *out) q.resize(padded);

  std::vector<float> px(padded), py(padded), pz(padded);
  std::vector<float> mats(12 * padded);  // this pose's blended matrices, 12 streams
  const size_t fold_count = fold_weight > 0 ? fold_edges.size() / 2 : 0;
  QuadricStreams faces, borders, folds;
  faces.resize(triangle_count);
  borders.resize(edge_count);
  folds.resize(fold_count);

  for (size_t pose = 0; pose < pose_count; ++pose) {
    const float* K = poses->matrix(pose, 0);
    const float rho = separate_poses ? 1.0f : float(poses->weights[pose]);
    QuadricStreams& target = (*out)[separate_poses ? pose : 0];

    // 1. Skin the points of this pose.
    internal::parallel_for_blocks(padded, internal::kPointBlock, [&](size_t begin, size_t end) {
      float* m[12];
      for (int e = 0; e < 12; ++e) m[e] = mats.data() + size_t(e) * padded + begin;
      blend_block(*this, K, begin, end, m);
      internal::apply_matrices(end - begin, m, x.data() + begin, y.data() + begin, z.data() + begin,
                               px.data() + begin, py.data() + begin, pz.data() + begin);
    });

    // 2. Face and border-edge quadrics in the posed mesh.
    internal::parallel_for_blocks(triangle_count, internal::kFaceBlock, [&](size_t begin, size_t end) {
      internal::face_quadrics(begin, end, triangles.data(), px.data(), py.data(), pz.data(), ptrs(faces));
    });
    internal::parallel_for_blocks(edge_count, internal::kFaceBlock, [&](size_t begin, size_t end) {
      internal::border_quadrics(begin, end, border_edges.data(), border_edge_triangle.data(), triangles.data(),
                                px.data(), py.data(), pz.data(), border_weight, ptrs(borders));
    });
    internal::parallel_for_blocks(fold_count, internal::kFaceBlock, [&](size_t begin, size_t end) {
      internal::fold_quadrics(begin, end, fold_edges.data(), fold_edge_triangles.data(), triangles.data(), px.data(),
                              py.data(), pz.data(), fold_weight, ptrs(folds));
    });

    // 3. Gather per point, pull back through M_v, accumulate with the pose weight.
    internal::parallel_for_blocks(point_count, internal::kPointBlock, [&](size_t begin, size_t end) {
      const size_t n = end - begin;
      float qbuf[kQuadricCoeffCount][internal::kPointBlock];
      float* q[kQuadricCoeffCount];
      for (unsigned c = 0; c < kQuadricCoeffCount; ++c) {
        q[c] = qbuf[c];
        std::fill(q[c], q[c] + n, 0.0f);
      }
      for (size_t i = 0; i < n; ++i) {
        internal::gather_row(i, point_triangle_offsets.data(), point_triangles.data(), begin + i, cptrs(faces), q);
        internal::gather_row(i, point_border_offsets.data(), point_borders.data(), begin + i, cptrs(borders), q);
        if (fold_count > 0)
          internal::gather_row(i, point_fold_offsets.data(), point_folds.data(), begin + i, cptrs(folds), q);
      }
      QuadricPtrs dst = ptrs(target);
      if (separate_poses) {
        for (unsigned c = 0; c < kQuadricCoeffCount; ++c)
          for (size_t i = 0; i < n; ++i) dst.c[c][begin + i] = q[c][i];
        return;
      }
      const float* m[12];
      for (int e = 0; e < 12; ++e) m[e] = mats.data() + size_t(e) * padded + begin;
      internal::pullback_accumulate(n, q, m, rho, dst, begin);
    });
  }
  return Status::kOk;
}

}  // namespace poselod
