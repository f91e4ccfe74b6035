// SPDX-License-Identifier: MIT
#include "poselod/offline/simplify_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "internal/collapse_engine.h"
#include "internal/invalid.h"
#include "poselod/base/simd.h"
#include "poselod/offline/quadric_accumulate_job.h"
#include "poselod/offline/welded_mesh.h"

namespace poselod {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// K in normalized coordinates x_n = (x - c) / s: K_n = [A | (A c + t - c) / s].
SkinningPoses normalized_poses(const SkinningPoses& poses, const double c[3], double s) {
  SkinningPoses out = poses;
  for (size_t i = 0; i < poses.pose_count; ++i) {
    for (size_t j = 0; j < poses.joint_count; ++j) {
      const float* k = poses.matrix(i, j);
      float* o = out.matrix(i, j);
      for (int r = 0; r < 3; ++r) {
        const double ac = double(k[r * 4]) * c[0] + double(k[r * 4 + 1]) * c[1] + double(k[r * 4 + 2]) * c[2];
        o[r * 4 + 3] = float((ac + k[r * 4 + 3] - c[r]) / s);
      }
    }
  }
  return out;
}

// The normalized frame of the collapse engine: the bounding box centre and half its largest
// extent, so that the points lie in [-1, 1] (float quadrics keep their precision there).
void normalized_frame(const WeldedMesh& welded, internal::EngineSetup* setup) {
  const size_t np = welded.point_count;
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t p = 0; p < np; ++p) {
    const double v[3] = {welded.x[p], welded.y[p], welded.z[p]};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  double extent = 0;
  for (int k = 0; k < 3; ++k) {
    setup->center[k] = np ? 0.5 * (lo[k] + hi[k]) : 0.0;
    extent = std::max(extent, np ? hi[k] - lo[k] : 0.0);
  }
  setup->scale = extent > 0 ? 0.5 * extent : 1.0;
}

// The welded points in the normalized frame (padded streams, as the quadric job reads them).
struct NormalizedPoints {
  std::vector<float> x, y, z;
};

NormalizedPoints normalized_points(const WeldedMesh& welded, const internal::EngineSetup& setup) {
  const size_t padded = padded_count(welded.point_count);
  NormalizedPoints n;
  n.x.resize(padded);
  n.y.resize(padded);
  n.z.resize(padded);
  for (size_t p = 0; p < padded; ++p) {
    n.x[p] = float((double(welded.x[p]) - setup.center[0]) / setup.scale);
    n.y[p] = float((double(welded.y[p]) - setup.center[1]) / setup.scale);
    n.z[p] = float((double(welded.z[p]) - setup.center[2]) / setup.scale);
  }
  return n;
}

// Each point's quadrics (one, or one per pose for dsd), point-major for the collapse loop and
// pose-minor within a point, so the per-pose cost runs across poses in contiguous lanes:
// setup->quadrics[point][kQuadricCoeffCount][slice].
bool accumulate_quadrics(const WeldedMesh& welded, const NormalizedPoints& n, const SkinningPoses& quadric_poses,
                         const SimplifyOptions& options, Method method, internal::EngineSetup* setup) {
  const size_t np = welded.point_count;
  const bool separate = method == Method::kDsd && quadric_poses.pose_count > 0;
  setup->quadric_slices = separate ? std::max<size_t>(quadric_poses.pose_count, 1) : 1;
  setup->quadrics.assign(np * setup->quadric_slices * kQuadricCoeffCount, 0.0f);
  if (np == 0) return true;
  QuadricAccumulateJob job = QuadricAccumulateJob::from_welded(welded);
  job.x = n.x;
  job.y = n.y;
  job.z = n.z;
  job.fold_weight = options.fold_weight;
  job.border_weight = options.border_weight;
  job.separate_poses = separate;
  // Per-pose quadrics (dsd) one pose at a time, each interleaved into the engine's layout as soon
  // as it is made, so only one pose's streams exist beside it (each pose's quadric depends on its
  // pose alone: the same values as all poses in one run).
  std::vector<QuadricStreams> quadrics;
  SkinningPoses one;
  job.out = &quadrics;
  for (size_t s = 0; s < setup->quadric_slices; ++s) {
    if (separate) one = quadric_poses.select({s});
    job.poses = separate ? &one : &quadric_poses;
    if (job.run() != Status::kOk || quadrics.size() != 1) return false;
    for (unsigned c = 0; c < kQuadricCoeffCount; ++c) {
      const float* src = quadrics[0].coeff[c].data();
      for (size_t p = 0; p < np; ++p) setup->quadrics[(p * kQuadricCoeffCount + c) * setup->quadric_slices + s] = src[p];
    }
  }
  return true;
}

// --regularize: a point quadric at each point's own position, in the reference pose for one
// pose-independent quadric, in each pose for the per-pose (dsd) quadrics.
void add_point_quadrics(const WeldedMesh& welded, const NormalizedPoints& n, const SkinningPoses& quadric_poses,
                        double weight, internal::EngineSetup* setup) {
  const size_t slices_n = setup->quadric_slices;
  for (size_t p = 0; p < welded.point_count; ++p) {
    for (size_t slice = 0; slice < slices_n; ++slice) {
      double pos[3] = {n.x[p], n.y[p], n.z[p]};
      if (slices_n > 1) {
        uint16_t joints[kMaxInfluences];
        float weights[kMaxInfluences];
        uint32_t count = 0;
        for (uint32_t k = 0; k < welded.influence_count; ++k)
          if (welded.weights[k][p] != 0) joints[count] = welded.joints[k][p], weights[count++] = welded.weights[k][p];
        double m[12];
        quadric_poses.blend(slice, joints, weights, count, m);
        for (int r = 0; r < 3; ++r) pos[r] = m[r * 4] * n.x[p] + m[r * 4 + 1] * n.y[p] + m[r * 4 + 2] * n.z[p] + m[r * 4 + 3];
      }
      float* q = &setup->quadrics[p * kQuadricCoeffCount * slices_n + slice];
      const Quadric r = Quadric::from_point(pos[0], pos[1], pos[2], weight * q[kW * slices_n]);
      const double add[kQuadricCoeffCount] = {r.a00, r.a11, r.a22, r.a01, r.a02, r.a12, r.b0, r.b1, r.b2, r.c, r.w};
      for (unsigned c = 0; c < kQuadricCoeffCount; ++c) q[c * slices_n] = float(q[c * slices_n] + add[c]);
    }
  }
}

// The flip-check poses: `count` of the sampled poses, evenly spaced through the set.
SkinningPoses flip_check_poses(const SkinningPoses& sampled, size_t count) {
  const size_t n = std::min<size_t>(count, sampled.pose_count);
  std::vector<size_t> pick;
  for (size_t i = 0; i < n; ++i) pick.push_back(i * sampled.pose_count / n);
  return sampled.select(pick);
}

// Of a log that collapsed down to the base mesh, the collapses a plain run would have made:
// those before the first that reaches the target's triangle count or would exceed max_error.
// Their largest error goes to `max_error`, the error of the one max_error kept out (or 0) to
// `stopped_error`.
size_t plain_run_collapses(const CollapseLog& log, size_t triangles, const SimplifyOptions& options, double* max_error,
                           double* stopped_error) {
  size_t c = 0;
  *max_error = 0;
  *stopped_error = 0;
  while (c < log.collapse_count() && triangles > options.target_triangle_count) {
    if (log.error[c] > options.max_error) {
      *stopped_error = double(log.error[c]);
      break;
    }
    triangles -= log.killed_offsets[c + 1] - log.killed_offsets[c];
    *max_error = std::max(*max_error, double(log.error[c]));
    ++c;
  }
  return c;
}

}  // namespace

const char* to_string(Method method) {
  switch (method) {
    case Method::kPose: return "pose";
    case Method::kStatic: return "static";
    case Method::kDsd: return "dsd";
  }
  return "unknown";
}

const char* to_string(Placement placement) {
  switch (placement) {
    case Placement::kOptimal: return "optimal";
    case Placement::kSubset: return "subset";
  }
  return "unknown";
}

Status SimplifyJob::validate(std::string* out_message) const {
  if (!mesh || !out_mesh) return internal::invalid(out_message, "mesh and out_mesh must be set");
  if (Status s = mesh->validate(out_message); s != Status::kOk) return s;
  const bool skinned = mesh->influence_count > 0;
  if (skinned && options.method != Method::kStatic) {
    if (!poses) return internal::invalid(out_message, "a skinned mesh needs poses for the pose and dsd methods");
    if (poses->validate() != Status::kOk) return internal::invalid(out_message, "invalid poses");
    if (poses->joint_count < mesh->joint_count) return internal::invalid(out_message, "poses have fewer joints than the mesh");
  }
  if (skinned && (options.influence_cap == 0 || options.influence_cap > mesh->influence_count))
    return internal::invalid(out_message, "influence_cap must be between 1 and the mesh's influence count");
  if (poses && skinned && poses->validate() != Status::kOk) return internal::invalid(out_message, "invalid poses");
  if (!(options.fold_weight >= 0) || !std::isfinite(options.fold_weight) || !(options.border_weight >= 0))
    return internal::invalid(out_message, "border and fold weights must be non-negative numbers");
  if (!(options.regularize >= 0) || !std::isfinite(options.regularize))
    return internal::invalid(out_message, "regularize must be a non-negative number");
  if (!(options.pose_norm >= 1.0f && options.pose_norm <= 16.0f))
    return internal::invalid(out_message, "pose_norm must be a number in [1, 16]");
  if (!locked_vertices.empty() && locked_vertices.size() != mesh->vertex_count())
    return internal::invalid(out_message, "locked_vertices has " + std::to_string(locked_vertices.size()) +
                                              " entries for " + std::to_string(mesh->vertex_count()) + " vertices");

  return Status::kOk;
}

// Weld, normalize, sample the quadrics over the poses, collapse, and (with out_progressive) keep
// the whole collapse sequence as a progressive mesh and take the plain run's level from it.
Status SimplifyJob::run(std::string* out_message) const {
  if (Status s = validate(out_message); s != Status::kOk) return s;
  const auto t0 = std::chrono::steady_clock::now();
  const bool skinned = mesh->influence_count > 0;
  const Method method = skinned ? options.method : Method::kStatic;

  WeldedMesh welded = weld_mesh(*mesh);
  const double seconds_weld = seconds_since(t0);
  const auto t_quadrics = std::chrono::steady_clock::now();
  const size_t np = welded.point_count, welded_triangles = welded.triangle_count();
  internal::EngineSetup setup;
  setup.mesh = mesh;
  setup.welded = &welded;
  setup.options = options;
  if (!locked_vertices.empty()) {
    setup.locked_points.assign(np, 0);
    for (size_t v = 0; v < locked_vertices.size(); ++v)
      if (locked_vertices[v]) setup.locked_points[welded.point_of_vertex[v]] = 1;
  }
  normalized_frame(welded, &setup);

  // Poses in normalized space.
  const size_t joint_count = std::max<size_t>(mesh->joint_count, 1);
  SkinningPoses quadric_poses = SkinningPoses::make_bind_pose(poses ? poses->joint_count : joint_count);
  SkinningPoses sampled;
  const bool have_poses = skinned && poses && poses->validate() == Status::kOk;
  if (have_poses) sampled = normalized_poses(*poses, setup.center, setup.scale);
  if (method != Method::kStatic) quadric_poses = sampled;

  if (progress) progress(progress_user, "quadrics", 0.0);
  {
    const NormalizedPoints points = normalized_points(welded, setup);  // float precision near 0
    if (!accumulate_quadrics(welded, points, quadric_poses, options, method, &setup))
      return internal::invalid(out_message, "quadric accumulation failed");
    if (progress) progress(progress_user, "quadrics", 1.0);
    if (options.regularize > 0) add_point_quadrics(welded, points, quadric_poses, double(options.regularize), &setup);
  }
  const double seconds_quadrics = seconds_since(t_quadrics);
  if (method == Method::kDsd) setup.dsd_poses = &quadric_poses;
  SkinningPoses check;
  if (have_poses && options.pose_flip_check && options.flip_check_pose_count > 0) {
    check = flip_check_poses(sampled, options.flip_check_pose_count);
    setup.check_poses = &check;
  }

  const auto t1 = std::chrono::steady_clock::now();
  CollapseLog log;
  if (out_progressive) {
    setup.log = &log;
    setup.options.target_triangle_count = std::min(progressive_base_triangle_count, options.target_triangle_count);
    setup.options.max_error = std::numeric_limits<double>::infinity();
  }
  // The engine goes before the progressive mesh is built from its log, so the two never hold
  // memory at the same time.
  auto engine = std::make_unique<internal::CollapseEngine>(std::move(setup));
  engine->run(progress, progress_user);
  double seconds_collapse = seconds_since(t1);
  const auto t2 = std::chrono::steady_clock::now();
  size_t collapse_count = engine->records().size();
  double max_error = engine->max_error(), stopped_error = engine->stopped_error();
  const size_t locked_points = engine->locked_point_count();
  std::vector<CollapseRecord> records;
  if (out_records) records = engine->records();
  if (out_progressive) {
    engine->finish_log();
    engine.reset();
    welded = WeldedMesh();  // the log has all the progressive mesh needs
    *out_progressive = build_progressive_mesh(log, mesh->attributes, mesh->joint_count);
    collapse_count = plain_run_collapses(log, welded_triangles, options, &max_error, &stopped_error);
    const uint32_t splits = uint32_t(log.collapse_count() - collapse_count);
    log = CollapseLog();
    *out_mesh = level_mesh(*out_progressive, splits);
  } else {
    engine->write_mesh(out_mesh);
    engine.reset();
    seconds_collapse = seconds_since(t1);  // with writing the mesh out
  }
  const double seconds_progressive = out_progressive ? seconds_since(t2) : 0.0;

  if (out_records) {
    *out_records = std::move(records);
    out_records->resize(collapse_count);
  }
  if (out_stats) {
    SimplifyStats st;
    st.input_vertex_count = mesh->vertex_count();
    st.input_triangle_count = mesh->triangle_count();
    st.output_vertex_count = out_mesh->vertex_count();
    st.output_triangle_count = out_mesh->triangle_count();
    st.point_count = np;
    st.locked_point_count = locked_points;
    st.dropped_degenerate_count = mesh->triangle_count() - welded_triangles;
    st.collapse_count = collapse_count;
    st.pose_count = method == Method::kStatic ? 1 : quadric_poses.pose_count;
    st.max_error = max_error;
    st.stopped_error = stopped_error;
    st.seconds_weld = seconds_weld;
    st.seconds_quadrics = seconds_quadrics;
    st.seconds_collapse = seconds_collapse;
    st.seconds_progressive = seconds_progressive;
    st.reached_target = out_mesh->triangle_count() <= options.target_triangle_count;
    *out_stats = st;
  }
  return Status::kOk;
}

}  // namespace poselod
