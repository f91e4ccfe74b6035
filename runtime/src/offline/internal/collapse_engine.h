// SPDX-License-Identifier: MIT
#pragma once

// The greedy edge-collapse loop behind SimplifyJob (see simplify_job.h for the rules it keeps).
// Its members are defined over several files, one step each (collapse_engine.cpp lists them).
// Works in normalized coordinates (the mesh's bounding box mapped into [-1, 1]) so float
// quadrics keep their precision; errors are converted back to model units at the edges.
// The collapse loop is single-threaded: the collapse order is a strict priority order and must be
// deterministic. Setup (point classes, posed positions for the flip checks) runs over fixed blocks
// in parallel, each point written by one block only.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "internal/dsd_lanes.h"
#include "internal/edge_heap.h"
#include "internal/point_class.h"
#include "poselod/offline/collapse_log.h"
#include "poselod/offline/influences.h"
#include "poselod/offline/simplify_job.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/offline/welded_mesh.h"

namespace poselod {
namespace internal {

struct EngineSetup {
  const SkinnedMesh* mesh = nullptr;
  const WeldedMesh* welded = nullptr;
  double center[3] = {0, 0, 0};
  double scale = 1;                   // model = normalized * scale + center
  SimplifyOptions options;
  std::vector<float> quadrics;        // [point][11][slice], normalized space
  size_t quadric_slices = 1;          // 1, or the pose count for kDsd
  const SkinningPoses* dsd_poses = nullptr;    // normalized space, kDsd only
  const SkinningPoses* check_poses = nullptr;  // normalized space, may be null
  CollapseLog* log = nullptr;                  // when set, every collapse is recorded
  std::vector<uint8_t> locked_points;          // empty, or per point: nonzero = kLocked
};

class CollapseEngine {
 public:
  explicit CollapseEngine(EngineSetup setup);

  // Collapses until at most `target_triangle_count` triangles are left, no valid collapse is
  // left, or the next collapse would exceed options.max_error.
  void run(ProgressFn progress, void* progress_user);

  void write_mesh(SkinnedMesh* out) const;
  // Fills the log's base state (call after run()).
  void finish_log() const;
  const std::vector<CollapseRecord>& records() const { return records_; }
  size_t triangle_count() const { return alive_triangle_count_; }
  size_t locked_point_count() const;
  double max_error() const { return max_error_; }
  // The error (model units) of the collapse options.max_error stopped run() before; 0 when the
  // limit did not stop it.
  double stopped_error() const { return stopped_error_; }

 private:
  struct Candidate {
    double cost = 0;
    uint32_t remove = 0, keep = 0;
    double pos[3] = {0, 0, 0};
    double t = 1;       // interpolation parameter towards `keep`
    bool moves = false; // the kept point takes a new position
  };
  struct WedgeMap {
    uint32_t count = 0;
    uint32_t from[8], to[8];
  };

  // Setup.
  void classify_points();
  void build_heap();
  // One pass over u's triangles for edge u-v: the triangles on the edge (in u's list order) and
  // u's distinct wedges.
  struct EdgeScan {
    static constexpr uint32_t kMaxWedges = 8;
    uint32_t count = 0;  // triangles on the edge (may exceed 3; the first 3 are kept)
    uint32_t tri[3] = {0, 0, 0};
    uint32_t wedge_count = 0;
    uint32_t wedges[kMaxWedges] = {};
    bool many_wedges = false;  // more than kMaxWedges distinct wedges
  };
  // Candidates.
  void scan_edge(uint32_t u, uint32_t v, EdgeScan* out) const;
  bool can_move(uint32_t u, uint32_t v, bool border_edge, const EdgeScan& scan, WedgeMap* map) const;
  int options_for_edge(uint32_t a, uint32_t b, Candidate* out) const;
  void evaluate(Candidate& c, bool optimal) const;
  // DSD cost of moving u and v to w (t: interpolation parameter towards v, for the influences).
  double dsd_cost(uint32_t u, uint32_t v, const double w[3], double t) const;
  bool valid(const Candidate& c, WedgeMap* map);
  bool link_condition(uint32_t u, uint32_t v, const EdgeScan& scan);
  bool geometry_ok(const Candidate& c, const InfluenceSet& infl);
  // The queue entry of edge a-b (its cheapest option), or false when it has none. Only reads.
  bool edge_entry(uint32_t a, uint32_t b, EdgeEntry* out) const;
  void push_edge(uint32_t a, uint32_t b);
  // Mutation.
  void apply(const Candidate& c, const WedgeMap& map);
  // The log: the touched wedges' data before a collapse, then what it removed and changed.
  void record_before(const Candidate& c, const WedgeMap& map);
  void record_after(const Candidate& c, const WedgeMap& map, double error);
  void adjacency_push(uint32_t p, uint32_t t);
  void adjacency_remove(uint32_t p, uint32_t t);
  InfluenceSet blended(const Candidate& c) const;
  // Render vertex `v` as it would be written out now: float_stride_ floats (model-space xyz,
  // then the attributes) and the input's influence slots.
  void output_vertex(uint32_t v, float* floats, uint16_t* joints, float* weights) const;
  void wedges_of(uint32_t p, std::vector<uint32_t>* out) const;
  void skin_check(const InfluenceSet& infl, const double w[3], float* out) const;

  // apply()'s and the log's working lists, kept between collapses so they do not allocate each time.
  struct CollapseScratch {
    std::vector<uint32_t> touched, kept, kept_live, list, live;
    std::vector<float> before_floats, before_weights, now, now_weights;
    std::vector<uint16_t> before_joints, now_joints;
  };

  EngineSetup setup_;
  CollapseScratch scratch_;
  size_t point_count_ = 0;
  uint32_t slot_count_ = 0;  // influence slots of the input (0, 4 or 8)
  // Per point (normalized coordinates; version bumps whenever the point changes).
  std::vector<double> x_, y_, z_;
  std::vector<uint8_t> point_alive_, on_border_, moved_;
  std::vector<PointClass> point_class_;
  std::vector<uint32_t> version_;
  std::vector<InfluenceSet> influences_;
  std::vector<float> quadrics_;  // [point][kQuadricCoeffCount][slice]
  // kDsd: the poses' skinning matrices laid out for the lane loops, [joint][12][pose] in double
  // (the values of dsd_poses->matrices), and the build of those loops this CPU runs (dsd_lanes.h).
  std::vector<double> pose_matrices_;
  const DsdLanes* lanes_ = &dsd_lanes();
  size_t check_count_ = 0;
  std::vector<float> check_pos_;  // [point][check][3]
  std::vector<float> check_scratch_;  // [check][3]

  std::vector<VertexAttribute> attributes_;  // working copies, per render vertex
  uint32_t float_stride_ = 3;

  std::vector<uint32_t> tri_points_, tri_wedges_;  // per triangle: three points, three wedges (render vertices)
  std::vector<uint8_t> tri_alive_;
  size_t alive_triangle_count_ = 0;

  // Each point's triangles: adj_count_ of them at adjacency_[adj_offset_], room for adj_capacity_.
  std::vector<uint32_t> adj_offset_, adj_count_, adj_capacity_, adjacency_;

  mutable std::vector<uint32_t> mark_;
  mutable uint32_t mark_generation_ = 0;

  EdgeHeap heap_;
  std::vector<CollapseRecord> records_;
  double max_error_ = 0;
  double stopped_error_ = 0;
};

}  // namespace internal
}  // namespace poselod
