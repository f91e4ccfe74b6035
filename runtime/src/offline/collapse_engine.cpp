// SPDX-License-Identifier: MIT
// Greedy quadric edge collapse: Garland & Heckbert, "Surface simplification using quadric error
// metrics" (SIGGRAPH 1997), with the pose-independent quadrics and weight rule of DeCoro &
// Rusinkiewicz, "Pose-independent simplification of articulated meshes" (I3D 2005), and the
// per-pose cost of Mohr & Gleicher, "Deformation sensitive decimation" (2003) as a baseline.
// This file: the engine's setup and the collapse loop. The steps it calls, in pipeline order:
//   point_class.cpp          classify each point (free, feature, locked)
//   collapse_queue.cpp       queue every edge at its cheapest option
//   collapse_candidates.cpp  the options of an edge: direction, placement and cost
//   collapse_validity.cpp    checks before a collapse: wedges, link condition, flips in poses
//   collapse_apply.cpp       perform it on the working mesh
//   collapse_record.cpp      record it in the log (the progressive mesh's vertex split)
//   collapse_output.cpp      write the simplified mesh
#include "internal/collapse_engine.h"

#include <algorithm>
#include <cmath>

#include "internal/parallel.h"

namespace poselod {
namespace internal {

namespace {

// Sweeps over all edges when the queue runs dry: the first, then one more each time collapses
// became possible again (an edge whose link condition or flip check failed can pass after its
// neighbourhood changed). Real meshes need a handful; the cap bounds adversarial ones.
constexpr size_t kMaxSweeps = 64;

}  // namespace

CollapseEngine::CollapseEngine(EngineSetup setup) : setup_(std::move(setup)) {
  const WeldedMesh& w = *setup_.welded;
  const SkinnedMesh& mesh = *setup_.mesh;
  point_count_ = w.point_count;
  slot_count_ = w.influence_count;
  const size_t np = point_count_;

  x_.resize(np);
  y_.resize(np);
  z_.resize(np);
  for (size_t p = 0; p < np; ++p) {
    x_[p] = (double(w.x[p]) - setup_.center[0]) / setup_.scale;
    y_[p] = (double(w.y[p]) - setup_.center[1]) / setup_.scale;
    z_[p] = (double(w.z[p]) - setup_.center[2]) / setup_.scale;
  }
  point_alive_.assign(np, 1);
  moved_.assign(np, 0);
  version_.assign(np, 0);
  influences_.resize(np);
  for (size_t p = 0; p < np; ++p) {
    InfluenceSet in;
    in.count = slot_count_;
    for (uint32_t k = 0; k < slot_count_; ++k) {
      in.joint[k] = w.joints[k][p];
      in.weight[k] = w.weights[k][p];
    }
    influences_[p] = normalize_influences(in, kMaxInfluences);
  }
  quadrics_ = std::move(setup_.quadrics);
  if (const SkinningPoses* dp = setup_.dsd_poses) {
    const size_t S = dp->pose_count, J = dp->joint_count;
    pose_matrices_.resize(J * 12 * S);
    for (size_t j = 0; j < J; ++j)
      for (size_t i = 0; i < S; ++i) {
        const float* k = dp->matrix(i, j);
        for (int e = 0; e < 12; ++e) pose_matrices_[(j * 12 + size_t(e)) * S + i] = double(k[e]);
      }
  }

  attributes_ = mesh.attributes;
  for (const VertexAttribute& a : attributes_) float_stride_ += a.component_count;
  if (CollapseLog* log = setup_.log) {
    *log = CollapseLog();
    log->float_stride = float_stride_;
    log->influence_count = mesh.influence_count;
    uint32_t materials = 1;
    for (uint32_t m : mesh.materials) materials = std::max(materials, m + 1);
    log->material_count = materials;
    for (uint32_t t : w.triangle_source) log->triangle_material.push_back(mesh.materials[t]);
    for (auto* offsets : {&log->removed_offsets, &log->killed_offsets, &log->corner_offsets, &log->update_offsets})
      offsets->push_back(0);
  }

  const size_t nt = w.triangle_count();
  tri_points_ = w.triangle_points;
  tri_wedges_ = w.triangle_vertices;
  tri_alive_.assign(nt, 1);
  alive_triangle_count_ = nt;

  // Adjacency pool: each point's list starts with room to grow by half.
  adj_offset_.resize(np);
  adj_count_.resize(np);
  adj_capacity_.resize(np);
  size_t total = 0;
  for (size_t p = 0; p < np; ++p) {
    const uint32_t n = w.point_triangle_offsets[p + 1] - w.point_triangle_offsets[p];
    adj_offset_[p] = uint32_t(total);
    adj_count_[p] = n;
    adj_capacity_[p] = n + n / 2 + 2;
    total += adj_capacity_[p];
  }
  adjacency_.resize(total);
  for (size_t p = 0; p < np; ++p)
    std::copy(w.point_triangles.begin() + w.point_triangle_offsets[p],
              w.point_triangles.begin() + w.point_triangle_offsets[p + 1], adjacency_.begin() + adj_offset_[p]);
  mark_.assign(np, 0);

  // Posed positions for the flip check.
  if (setup_.check_poses && setup_.options.pose_flip_check && slot_count_ > 0) check_count_ = setup_.check_poses->pose_count;
  check_pos_.resize(np * check_count_ * 3);
  check_scratch_.resize(check_count_ * 3);
  if (check_count_ > 0)
    parallel_for_blocks(np, kPointBlock, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p) {
        const double pos[3] = {x_[p], y_[p], z_[p]};
        skin_check(influences_[p], pos, &check_pos_[p * check_count_ * 3]);
      }
    });

  classify_points();
}

// Each point's class depends only on its own triangles: fixed blocks in parallel, each with its own
// lists (reused for every point of the block).
void CollapseEngine::classify_points() {
  const size_t np = point_count_;
  point_class_.assign(np, PointClass::kFree);
  on_border_.assign(np, 0);
  parallel_for_blocks(np, kPointBlock, [&](size_t block_begin, size_t block_end) {
    PointClassScratch scratch;
    for (size_t p = block_begin; p < block_end; ++p) {
      const PointTopology topology = classify_point(uint32_t(p), adjacency_.data() + adj_offset_[p], adj_count_[p],
                                                    tri_points_.data(), tri_wedges_.data(), &scratch);
      const bool locked = !setup_.locked_points.empty() && setup_.locked_points[p];
      point_class_[p] = locked ? PointClass::kLocked : topology.point_class;
      on_border_[p] = topology.on_border;
    }
  });
}

size_t CollapseEngine::locked_point_count() const {
  size_t n = 0;
  for (size_t p = 0; p < point_count_; ++p) n += point_class_[p] == PointClass::kLocked;
  return n;
}

void CollapseEngine::run(ProgressFn progress, void* progress_user) {
  const size_t target = setup_.options.target_triangle_count;
  const double max_cost =
      std::isfinite(setup_.options.max_error) ? (setup_.options.max_error / setup_.scale) * (setup_.options.max_error / setup_.scale) : HUGE_VAL;
  const size_t start = alive_triangle_count_;
  const size_t span = start > target ? start - target : 1;
  size_t next_report = 0;
  bool stopped_by_error = false;
  size_t collapses_since_build = 1, sweeps = 0;
  std::vector<uint32_t> nbr;
  // Bounded work: every pop removes an entry, every push follows a performed collapse (at most one
  // per edge around the kept point) or a failed option (at most one per pop), and a new sweep over
  // all edges needs a collapse since the last one and happens at most kMaxSweeps times.
  while (alive_triangle_count_ > target && !stopped_by_error) {
    if (heap_.empty()) {
      if (collapses_since_build == 0 || sweeps == kMaxSweeps) break;  // nothing valid left (or given up)
      ++sweeps;
      collapses_since_build = 0;
      build_heap();
      if (heap_.empty()) break;
    }
    const EdgeEntry e = heap_.pop();
    if (!point_alive_[e.a] || !point_alive_[e.b] || version_[e.a] + version_[e.b] != e.stamp) continue;

    Candidate opts[3];
    const int n = options_for_edge(e.a, e.b, opts);
    for (int i = 1; i < n; ++i)  // order by (cost, removed point); n <= 2
      for (int k = i; k > 0 && (opts[k].cost < opts[k - 1].cost ||
                                (opts[k].cost == opts[k - 1].cost && opts[k].remove < opts[k - 1].remove));
           --k)
        std::swap(opts[k], opts[k - 1]);
    int chosen = -1;
    WedgeMap map;
    for (int i = 0; i < n; ++i) {
      if (valid(opts[i], &map)) {
        chosen = i;
        break;
      }
    }
    if (chosen < 0) continue;
    const Candidate& c = opts[chosen];
    if (float(c.cost) > e.cost) {  // the cheaper option became invalid: requeue at the real cost
      heap_.push({float(c.cost), e.a, e.b, e.stamp});
      continue;
    }
    if (c.cost > max_cost) {
      stopped_by_error = true;
      stopped_error_ = std::sqrt(c.cost) * setup_.scale;
      break;
    }
    apply(c, map);
    ++collapses_since_build;

    // Requeue every edge around the kept point.
    const uint32_t v = c.keep;
    nbr.clear();
    for (uint32_t k = adj_offset_[v], end = k + adj_count_[v]; k < end; ++k)
      for (int j = 0; j < 3; ++j) {
        const uint32_t q = tri_points_[adjacency_[k] * 3 + j];
        if (q != v) nbr.push_back(q);
      }
    std::sort(nbr.begin(), nbr.end());
    nbr.erase(std::unique(nbr.begin(), nbr.end()), nbr.end());
    for (uint32_t q : nbr) push_edge(v, q);
    // Lazy invalidation leaves stale entries behind (every edge of both points, per collapse):
    // when they outnumber the live edges, drop them in one linear pass rather than one pop each.
    if (heap_.size() > 4 * alive_triangle_count_ + 64)
      heap_.filter([&](const EdgeEntry& x) { return point_alive_[x.a] && point_alive_[x.b] && version_[x.a] + version_[x.b] == x.stamp; });

    if (progress) {
      const size_t done = start - alive_triangle_count_;
      if (done >= next_report) {
        progress(progress_user, "collapse", std::min(1.0, double(done) / double(span)));
        next_report = done + span / 100 + 1;
      }
    }
  }
  if (progress) progress(progress_user, "collapse", 1.0);
}

}  // namespace internal
}  // namespace poselod
