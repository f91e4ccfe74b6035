// SPDX-License-Identifier: MIT
// Times the bake phases on the procedural figure: pose sampling, quadrics and collapse, for the
// pose, static and dsd methods. Warm-up run, then the median (and min, max) of N runs. With
// progressive=1 the collapses go on to the base mesh with the collapse log and the progressive
// mesh built from it (what --stream and --lods bake); the collapse time then includes the log.
//
//   bench_bake [resolution=96] [runs=5] [poses=32] [threads=0] [methods=pose,static,dsd] [progressive=0]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/simplify_job.h"
#include "procedural/procedural_rig.h"

using namespace poselod;
using bench::Timing;
using bench::summarize;
using bench::cpu_model;

namespace {

}  // namespace

int main(int argc, char** argv) {
  const size_t resolution = argc > 1 ? size_t(std::atoi(argv[1])) : 96;
  const int runs = argc > 2 ? std::atoi(argv[2]) : 5;
  const size_t pose_count = argc > 3 ? size_t(std::atoi(argv[3])) : 32;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 0;
  const std::string methods = argc > 5 ? argv[5] : "pose,static,dsd";
  const bool progressive = argc > 6 && std::atoi(argv[6]) != 0;
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  const ProceduralRig figure = make_figure(FigureOptions{resolution, 3});
  const size_t nt = figure.mesh.triangle_count();
  std::printf("figure resolution %zu: %zu vertices, %zu triangles, %zu poses, threads %s, %d runs\n", resolution,
              figure.mesh.vertex_count(), nt, pose_count, threads > 0 ? std::to_string(threads).c_str() : "all", runs);

  std::vector<double> sampling;
  SkinningPoses poses;
  for (int r = 0; r <= runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string error;
    if (!sample_table_poses(figure, pose_count, &poses, &error)) return 1;
    if (r > 0) sampling.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const Timing ts = summarize(sampling);
  std::printf("%-8s %-8s %8zu tris  poses %3zu  median %8.2f ms  (min %.2f, max %.2f)\n", "sample", "-", nt, pose_count,
              ts.median * 1e3, ts.min * 1e3, ts.max * 1e3);

  for (Method method : {Method::kPose, Method::kStatic, Method::kDsd}) {
    if (methods.find(to_string(method)) == std::string::npos) continue;
    for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
      std::vector<double> quadrics, collapse;
      size_t out_tris = 0;
      for (int r = 0; r <= runs; ++r) {
        SkinnedMesh out;
        SimplifyStats stats;
        ProgressiveMeshData chain;
        SimplifyJob job;
        if (progressive) job.out_progressive = &chain;
        job.mesh = &figure.mesh;
        job.poses = &poses;
        job.options.method = method;
        job.options.placement = placement;
        job.options.target_triangle_count = nt / 10;
        job.out_mesh = &out;
        job.out_stats = &stats;
        if (job.run() != Status::kOk) return 1;
        out_tris = progressive ? chain.view().triangles_at(0) : out.triangle_count();  // base when progressive
        if (r == 0) continue;  // warm-up
        quadrics.push_back(stats.seconds_quadrics);
        collapse.push_back(stats.seconds_collapse + stats.seconds_progressive);
      }
      const Timing q = summarize(quadrics), c = summarize(collapse);
      const double vp = double(figure.mesh.vertex_count()) * double(method == Method::kStatic ? 1 : pose_count);
      std::printf("%-8s %-8s %8zu -> %zu tris  quadrics median %8.2f ms (%.0f Mv*p/s)  collapse median %8.2f ms "
                  "(%.0f k collapses/s)\n",
                  to_string(method), to_string(placement), nt, out_tris, q.median * 1e3, vp / q.median * 1e-6,
                  c.median * 1e3, double(nt - out_tris) / 2.0 / c.median * 1e-3);
    }
  }
  return 0;
}
