// SPDX-License-Identifier: MIT
#pragma once

// SimplifyJob: pose-aware edge-collapse simplification of one SkinnedMesh.
//
//   weld (welded_mesh.h) -> quadrics over the poses (quadric_accumulate_job.h) -> greedy edge
//   collapses ordered by cost (Garland & Heckbert 1997) with validity checks -> output mesh.
//
// Methods (all run in the same engine, so comparisons isolate the error metric):
//  - kPose   (DeCoro & Rusinkiewicz 2005): one pose-independent quadric per point,
//             sum_i rho_i M^T Q(P_i) M, cost evaluated in the reference pose;
//  - kStatic (QSlim): quadrics of the bind pose only;
//  - kDsd    (Mohr & Gleicher 2003): per-pose quadrics kept apart; a collapse costs the sum over
//             poses of each pose's quadric at the new vertex skinned into that pose (O(poses)).
// Placement: kOptimal solves the 3x3 system of Q_u + Q_v (fallback: best of u, v and the
// midpoint); kSubset keeps one endpoint and leaves its data untouched (half-edge collapse).
// New vertex weights follow the paper (3.4): t = |u-w| / (|u-w| + |v-w|), w = (1-t) w_u + t w_v,
// capped to `influence_cap` and renormalized; other attributes are interpolated with the same t.
//
// Validity of a collapse: the link condition (manifold stays manifold), no border point leaves
// its border, seams and material boundaries only collapse along themselves (wedges are mapped,
// never merged across), no face normal turns by more than 90 degrees in the reference pose, and,
// with `pose_flip_check`, none flips in a few of the sampled poses; no degenerate or duplicate
// face is created. Points on non-manifold edges or with more than two wedge groups never move.
//
// Collapse order ties break by (cost, point index): the output is deterministic and does not
// depend on the thread count (only the quadric phase runs in parallel).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "poselod/base/span.h"
#include "poselod/base/status.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/offline/skinning_poses.h"

namespace poselod {

enum class Method : uint8_t { kPose = 0, kStatic = 1, kDsd = 2 };
enum class Placement : uint8_t { kOptimal = 0, kSubset = 1 };

const char* to_string(Method method);
const char* to_string(Placement placement);

struct SimplifyOptions {
  Method method = Method::kPose;  // the paper's method; the bake tool defaults to kDsd (measured best)
  Placement placement = Placement::kOptimal;
  size_t target_triangle_count = 0;  // stop at or below this many triangles
  double max_error = std::numeric_limits<double>::infinity();  // model units; stop before exceeding it
  uint32_t influence_cap = 4;        // 1..mesh.influence_count (ignored for static meshes)
  bool pose_flip_check = true;       // reject collapses that flip a face in sampled poses
  uint32_t flip_check_pose_count = 8;
  float border_weight = 1.0f;        // QSlim border constraint weight (times squared edge length)
  float fold_weight = 1.0f;          // fold constraint weight (quadric_accumulate_job.h); 0: off
  // Regularization (as in meshoptimizer 1.x): a point quadric at each point's own reference
  // position with `regularize` times the point's quadric weight, biasing collapses towards even
  // tessellation (for kDsd: in each pose, at the point's posed position). 0 disables it;
  // meshoptimizer uses 0.1.
  float regularize = 0.0f;
  // kDsd only: how a collapse's per-pose errors combine, as their power mean with exponent
  // `pose_norm`, weighted by each pose's weight times the quadric's area in that pose:
  //   E = ( sum_i rho_i w_i (e_i / w_i)^p / sum_i rho_i w_i )^(1/p)
  // where e_i / w_i is the area-weighted mean squared distance in pose i. 1 is the plain mean
  // (Mohr & Gleicher's DSD), 2 the root mean square over poses (measured best on held-out motion,
  // bench/RESULTS.md); larger values approach the worst pose. Must be in [1, 16].
  float pose_norm = 2.0f;
};

// One performed collapse: point `removed` went into `kept` (point indices of the welded mesh),
// with the collapse error after the step in model units.
struct CollapseRecord {
  uint32_t removed = 0;
  uint32_t kept = 0;
  float error = 0;
};

struct SimplifyStats {
  size_t input_vertex_count = 0, input_triangle_count = 0;
  size_t output_vertex_count = 0, output_triangle_count = 0;
  size_t point_count = 0, locked_point_count = 0, dropped_degenerate_count = 0;
  size_t collapse_count = 0;
  size_t pose_count = 0;
  double max_error = 0;           // largest collapse error performed, model units
  double stopped_error = 0;       // the error of the first collapse max_error kept out (0: it did not stop)
  // Phase times: welding, pose-integrated quadrics, the collapse loop (to the target, or to the
  // base with out_progressive), and building the progressive mesh from the collapse log.
  double seconds_weld = 0, seconds_quadrics = 0, seconds_collapse = 0, seconds_progressive = 0;
  bool reached_target = false;    // false: stopped by topology, validity or max_error
};

// Progress callback: phase name ("quadrics", "collapse") and fraction done in [0, 1].
using ProgressFn = void (*)(void* user, const char* phase, double fraction);

struct SimplifyJob {
  // Fails with kInvalidArgument (with a message in `out_message` when not null) if:
  //  - mesh or out_mesh is null, or mesh->validate() fails;
  //  - the mesh is skinned, the method is not kStatic and poses is null or fails validate(), or
  //    poses->joint_count is smaller than mesh->joint_count;
  //  - options.influence_cap is 0 or larger than mesh->influence_count (skinned meshes);
  //  - options.regularize is negative or not finite;
  //  - locked_vertices is not empty and not mesh->vertex_count() long.
  Status validate(std::string* out_message = nullptr) const;
  Status run(std::string* out_message = nullptr) const;  // validate() first

  const SkinnedMesh* mesh = nullptr;
  const SkinningPoses* poses = nullptr;  // sampled poses; may be null for kStatic or static meshes
  SimplifyOptions options;
  ProgressFn progress = nullptr;
  void* progress_user = nullptr;
  // Optional, one per vertex of `mesh`: a nonzero entry locks the vertex's point (it is never
  // removed and never moves), e.g. where the mesh's border meets another mesh's, so that the two
  // stay joined at every level. Not owned; empty: nothing locked beyond the topology's own.
  span<const uint8_t> locked_vertices;

  SkinnedMesh* out_mesh = nullptr;                   // replaced by the simplified mesh
  std::vector<CollapseRecord>* out_records = nullptr;  // optional, fine to coarse
  SimplifyStats* out_stats = nullptr;                // optional
  // Optional: the whole collapse sequence as a progressive mesh. The collapses then go on past
  // the target, down to `progressive_base_triangle_count` triangles or until no valid collapse is
  // left; out_mesh is the level the target and max_error select, with the same geometry the
  // simplification would have stopped at (its vertices and triangles in progressive order).
  ProgressiveMeshData* out_progressive = nullptr;
  size_t progressive_base_triangle_count = 0;
};

}  // namespace poselod
