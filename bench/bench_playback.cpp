// SPDX-License-Identifier: MIT
// Runtime costs of the progressive mesh, in one run on one machine:
//  1. Level changes of ProgressivePlayback on a procedural figure baked (dsd, 32 poses, target 0)
//     with subset placement (index buffer only) and optimal placement (indices and vertex data):
//     full sweeps base -> full and full -> base, a random walk of +-1..64 splits around the middle
//     levels (the per-frame case), and random jumps. "Indices written" per change is the number of
//     index-buffer entries the splits crossed touch: 3 per added triangle plus the corners they
//     move, counted the same when the splits are undone (undoing rewrites the corners and drops
//     the triangles from the drawn prefix). The reference is a plain memcpy of index buffers in
//     the same run: the full level's, and one the size of the random walk's mean target level
//     (what re-uploading the level instead of updating it would copy).
//  2. select_splits_batch over many instances with log-uniform distances (0.5 .. 500 m) and a
//     24-entry level table taken from the baked mesh at log-uniform triangle counts (1 pixel
//     threshold, 0.1 hysteresis), next to select_splits called per instance, with random current
//     levels and with steady ones (last frame's selection at the same distances).
//  3. Decoding: each bake written as a `.plod` (write_plod, the bake's defaults) and decoded whole by
//     PlodDecoder in 64 KiB feeds on one thread: full-detail triangles and stream bytes per second
//     (decompression, checks and the rebuilt coarse side of every split included).
// Warm-up run, then the median (and min, max) of N runs. A checksum of the results is printed.
//
//   bench_playback [resolution=150] [runs=7] [instances=1000000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.h"
#include "poselod/offline/plod_writer.h"
#include "poselod/offline/progressive_mesh_data.h"
#include "poselod/offline/simplify_job.h"
#include "poselod/playback/lod_select.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/progressive_mesh.h"
#include "procedural/procedural_rig.h"

using namespace poselod;
using bench::Timing;
using bench::summarize;
using bench::cpu_model;
using bench::Clock;
using bench::seconds;

namespace {

// Called through a volatile pointer so the copies cannot be merged or dropped.
void* (*volatile copy_bytes)(void*, const void*, size_t) = std::memcpy;

uint64_t mix(uint64_t h, uint64_t v) { return (h ^ v) * 0x100000001b3ull; }

// Uniform in [0, 1) from the top 24 bits of a 32-bit draw.
float unit(std::mt19937& rng) { return float(rng() >> 8) * (1.0f / 16777216.0f); }

struct Config {
  Placement placement;
  bool vertex_data;  // write vertex data as well as indices
};

struct Sizes {
  uint32_t splits, base_tris, full_tris, base_verts, full_verts;
};

// Times memcpy of `count` uint32 (src -> dst), `reps` copies per run: seconds per copy.
Timing time_memcpy(const std::vector<uint32_t>& src, std::vector<uint32_t>& dst, size_t count, int reps, int runs,
                   uint64_t& checksum) {
  std::vector<double> t;
  for (int r = 0; r <= runs; ++r) {
    const auto t0 = Clock::now();
    for (int k = 0; k < reps; ++k) copy_bytes(dst.data(), src.data(), count * 4);
    const auto t1 = Clock::now();
    checksum = mix(checksum, dst[size_t(r) * 7919 % count]);
    if (r > 0) t.push_back(seconds(t0, t1) / reps);
  }
  return summarize(t);
}

void print_case(const char* name, const Timing& t, double changes, double indices, double memcpy_rate) {
  const double rate = indices / t.median;
  std::printf("  %-14s %9.0f changes %11.0f indices  median %9.3f ms (min %.3f, max %.3f)  %8.1f us/change  "
              "%7.1f M indices/s  = %.3f x memcpy\n",
              name, changes, indices, t.median * 1e3, t.min * 1e3, t.max * 1e3, t.median / changes * 1e6,
              rate * 1e-6, rate / memcpy_rate);
}

// Level-change benchmarks on one baked progressive mesh.
void bench_playback(const ProgressiveMeshData& data, const Config& config, int runs, uint64_t& checksum) {
  const ProgressiveMeshView view = data.view();
  const uint32_t n = view.split_count;
  const uint32_t full_tris = view.triangle_count();
  std::vector<uint32_t> indices(size_t(full_tris) * 3);
  std::vector<float> floats, weights;
  std::vector<uint16_t> joints;
  PlaybackBuffers buffers;
  buffers.indices = indices;
  if (config.vertex_data) {
    floats.resize(size_t(view.vertex_count) * view.float_stride);
    joints.resize(size_t(view.vertex_count) * view.influence_count);
    weights.resize(size_t(view.vertex_count) * view.influence_count);
    buffers.floats = floats;
    buffers.joints = joints;
    buffers.weights = weights;
  }
  ProgressivePlayback playback;
  if (playback.reset(view, buffers) != Status::kOk) {
    std::printf("  playback reset failed\n");
    std::exit(1);
  }

  // cost[s]: index entries written by splits [0, s); a move a -> b writes |cost[b] - cost[a]|.
  std::vector<uint64_t> cost(size_t(n) + 1, 0);
  uint64_t vertex_writes = 0;  // vertices added plus vertex updates over all splits
  for (uint32_t s = 0; s < n; ++s) {
    cost[s + 1] = cost[s] + 3ull * (view.split_triangle_offsets[s + 1] - view.split_triangle_offsets[s]) +
                  (view.split_corner_offsets[s + 1] - view.split_corner_offsets[s]);
    vertex_writes += (view.split_vertex_offsets[s + 1] - view.split_vertex_offsets[s]) +
                     (view.split_update_offsets[s + 1] - view.split_update_offsets[s]);
  }
  auto written = [&](uint32_t a, uint32_t b) { return double(a < b ? cost[b] - cost[a] : cost[a] - cost[b]); };
  const size_t vertex_bytes = view.float_stride * 4 + view.influence_count * 6;
  std::printf("%s placement, %s: %u splits, %u -> %u triangles, %u -> %u vertices; %.1f index entries/split",
              to_string(config.placement), config.vertex_data ? "indices + vertex data" : "indices only", n,
              playback.triangles_at(0), full_tris, view.base_vertex_count, view.vertex_count, double(cost[n]) / n);
  if (config.vertex_data)
    std::printf(", %.2f vertex writes/split (%zu bytes each)", double(vertex_writes) / n, vertex_bytes);
  std::printf("\n");

  // Reference: memcpy of the full level's index buffer.
  std::vector<uint32_t> copy(indices.size());
  playback.set_split_count(n);
  const std::vector<uint32_t> full(indices.begin(), indices.end());
  const int full_reps = std::max(1, int(20000000 / (full.size() + 1)));
  const Timing mc = time_memcpy(full, copy, full.size(), full_reps, runs, checksum);
  const double memcpy_rate = double(full.size()) / mc.median;
  std::printf("  %-14s %9d copies %11zu indices  median %9.3f ms per copy (min %.3f, max %.3f)  %7.1f M indices/s "
              "(%.1f GB/s)\n",
              "memcpy full", full_reps, full.size(), mc.median * 1e3, mc.min * 1e3, mc.max * 1e3, memcpy_rate * 1e-6,
              memcpy_rate * 4e-9);

  // (a) Full sweeps, one jump each way.
  const int sweeps = std::max(1, int(8000000 / (cost[n] + 1)));
  std::vector<double> up, down;
  for (int r = 0; r <= runs; ++r) {
    double tu = 0, td = 0;
    for (int k = 0; k < sweeps; ++k) {
      playback.set_split_count(0);
      const auto t0 = Clock::now();
      playback.set_split_count(n);
      const auto t1 = Clock::now();
      checksum = mix(checksum, indices[size_t(k) % indices.size()]);
      const auto t2 = Clock::now();
      playback.set_split_count(0);
      const auto t3 = Clock::now();
      checksum = mix(checksum, playback.triangle_count());
      tu += seconds(t0, t1);
      td += seconds(t2, t3);
    }
    if (r > 0) {
      up.push_back(tu);
      down.push_back(td);
    }
  }
  print_case("base -> full", summarize(up), sweeps, double(sweeps) * written(0, n), memcpy_rate);
  print_case("full -> base", summarize(down), sweeps, double(sweeps) * written(n, 0), memcpy_rate);

  // (b) Random walk of +-1..64 splits, reflected inside the middle half of the splits.
  std::mt19937 rng(12345);
  const uint32_t lo = n / 4, hi = n - n / 4;
  const size_t steps = 20000;
  std::vector<uint32_t> walk(steps);
  double walk_indices = 0, target_indices = 0;
  {
    int64_t s = (int64_t(lo) + hi) / 2;
    uint32_t previous = uint32_t(s);
    for (size_t i = 0; i < steps; ++i) {
      const int64_t step = int64_t(1 + rng() % 64) * (rng() & 1 ? 1 : -1);
      s += step;
      if (s < int64_t(lo)) s = 2 * int64_t(lo) - s;
      if (s > int64_t(hi)) s = 2 * int64_t(hi) - s;
      s = std::min<int64_t>(std::max<int64_t>(s, lo), hi);
      walk[i] = uint32_t(s);
      walk_indices += written(previous, walk[i]);
      target_indices += 3.0 * playback.triangles_at(walk[i]);
      previous = walk[i];
    }
  }
  std::vector<double> tw;
  for (int r = 0; r <= runs; ++r) {
    playback.set_split_count((lo + hi) / 2);
    const auto t0 = Clock::now();
    for (size_t i = 0; i < steps; ++i) playback.set_split_count(walk[i]);
    const auto t1 = Clock::now();
    checksum = mix(checksum, playback.triangle_count());
    if (r > 0) tw.push_back(seconds(t0, t1));
  }
  const Timing walk_t = summarize(tw);
  print_case("walk +-1..64", walk_t, double(steps), walk_indices, memcpy_rate);

  // The engine's alternative per change: copy the target level's whole index buffer.
  const size_t level_count = size_t(target_indices / steps + 0.5);
  const int level_reps = std::max(1, int(20000000 / (level_count + 1)));
  const Timing lc = time_memcpy(full, copy, level_count, level_reps, runs, checksum);
  const double per_change = walk_t.median / steps;
  std::printf("  %-14s %9d copies %11zu indices  median %9.3f ms per copy (min %.3f, max %.3f)  %7.1f M indices/s\n",
              "memcpy level", level_reps, level_count, lc.median * 1e3, lc.min * 1e3, lc.max * 1e3,
              double(level_count) / lc.median * 1e-6);
  std::printf("  walk: %.2f us per level change (%.0f indices) vs %.2f us to memcpy the target level's %zu indices: "
              "%.4f of the copy (%.0fx less time)\n",
              per_change * 1e6, walk_indices / steps, lc.median * 1e6, level_count, per_change / lc.median,
              lc.median / per_change);

  // (c) Random jumps anywhere in [0, n].
  const size_t jumps = 200;
  std::vector<uint32_t> jump(jumps);
  double jump_indices = 0;
  uint32_t previous = n / 2;
  for (size_t i = 0; i < jumps; ++i) {
    jump[i] = uint32_t(uint64_t(rng()) * (uint64_t(n) + 1) >> 32);
    jump_indices += written(previous, jump[i]);
    previous = jump[i];
  }
  std::vector<double> tj;
  for (int r = 0; r <= runs; ++r) {
    playback.set_split_count(n / 2);
    const auto t0 = Clock::now();
    for (size_t i = 0; i < jumps; ++i) playback.set_split_count(jump[i]);
    const auto t1 = Clock::now();
    checksum = mix(checksum, playback.triangle_count());
    if (r > 0) tj.push_back(seconds(t0, t1));
  }
  print_case("random jumps", summarize(tj), double(jumps), jump_indices, memcpy_rate);

  // The buffer after all these moves matches a fresh playback at the same level.
  std::vector<uint32_t> fresh_indices(indices.size());
  std::vector<float> fresh_floats(floats.size()), fresh_weights(weights.size());
  std::vector<uint16_t> fresh_joints(joints.size());
  PlaybackBuffers fresh_buffers{fresh_indices, fresh_floats, fresh_joints, fresh_weights};
  ProgressivePlayback fresh;
  bool same = fresh.reset(view, fresh_buffers) == Status::kOk;
  fresh.set_split_count(playback.split_count());
  const uint32_t v = playback.vertex_count();
  for (uint32_t m = 0; m < view.material_count && same; ++m) {
    const size_t begin = size_t(view.material_offsets[m]) * 3, count = size_t(playback.material_triangle_count(m)) * 3;
    same = std::equal(&indices[begin], &indices[begin] + count, &fresh_indices[begin]);
  }
  if (config.vertex_data)
    same = same && std::equal(floats.begin(), floats.begin() + size_t(v) * view.float_stride, fresh_floats.begin()) &&
           std::equal(joints.begin(), joints.begin() + size_t(v) * view.influence_count, fresh_joints.begin()) &&
           std::equal(weights.begin(), weights.begin() + size_t(v) * view.influence_count, fresh_weights.begin());
  std::printf("  buffers after the moves equal a fresh playback at level %u: %s\n", playback.split_count(),
              same ? "yes" : "NO");
  if (!same) std::exit(1);
}

// A 24-entry level table at log-uniform triangle counts from the base to the full mesh.
std::vector<LevelError> level_table(const ProgressiveMeshData& data) {
  const ProgressiveMeshView view = data.view();
  std::vector<uint32_t> indices(size_t(view.triangle_count()) * 3);
  ProgressivePlayback playback;
  if (playback.reset(view, PlaybackBuffers{indices, {}, {}, {}}) != Status::kOk) return {};
  const double base = playback.triangles_at(0), full = view.triangle_count();
  std::vector<LevelError> table;
  for (int i = 0; i < 24; ++i) {
    const double t = base * std::pow(full / base, i / 23.0);
    const uint32_t s = i == 0 ? 0 : i == 23 ? view.split_count : playback.splits_for_triangles(uint32_t(t + 0.5));
    if (!table.empty() && s <= table.back().splits) continue;
    table.push_back({s, playback.triangles_at(s), playback.error_at(s)});
  }
  return table;
}

void bench_select(const std::vector<LevelError>& table, size_t count, int runs, uint64_t& checksum) {
  const LodCamera camera;  // 1 rad vertical field of view, 1080 pixels
  const float threshold = 1.0f, hysteresis = 0.1f;
  std::mt19937 rng(777);
  std::vector<float> distances(count);
  std::vector<uint32_t> current(count), out(count), reference(count);
  const uint32_t max_splits = table.back().splits;
  for (size_t i = 0; i < count; ++i) {
    distances[i] = 0.5f * std::pow(1000.0f, unit(rng));  // 0.5 .. 500 m
    current[i] = uint32_t(uint64_t(rng()) * (uint64_t(max_splits) + 1) >> 32);
  }
  const int reps = std::max(1, int(1000000 / count));

  // Seconds per instance of the batch call and of select_splits per instance, and how many differ.
  auto measure = [&](const char* name) {
    std::vector<double> tb, ts;
    for (int r = 0; r <= runs; ++r) {
      auto t0 = Clock::now();
      for (int k = 0; k < reps; ++k) (void)select_splits_batch(table, camera, threshold, hysteresis, distances, current, out);
      auto t1 = Clock::now();
      checksum = mix(checksum, out[size_t(r) * 7919 % count]);
      if (r > 0) tb.push_back(seconds(t0, t1) / (double(reps) * count));
      t0 = Clock::now();
      for (int k = 0; k < reps; ++k)
        for (size_t i = 0; i < count; ++i)
          reference[i] = select_splits(table, allowed_error(distances[i], camera, threshold), current[i], hysteresis);
      t1 = Clock::now();
      checksum = mix(checksum, reference[size_t(r) * 7919 % count]);
      if (r > 0) ts.push_back(seconds(t0, t1) / (double(reps) * count));
    }
    size_t mismatches = 0, changed = 0;
    uint64_t sum = 0;
    for (size_t i = 0; i < count; ++i) {
      mismatches += out[i] != reference[i];
      changed += out[i] != current[i];
      sum += out[i];
    }
    checksum = mix(checksum, sum);
    const Timing b = summarize(tb), c = summarize(ts);
    std::printf("  %8zu instances  %-7s batch     median %6.2f ns/instance (min %.2f, max %.2f)  %6.1f M instances/s  "
                "%7.3f ms/frame\n",
                count, name, b.median * 1e9, b.min * 1e9, b.max * 1e9, 1e-6 / b.median, b.median * count * 1e3);
    std::printf("  %8zu instances  %-7s per-call  median %6.2f ns/instance (min %.2f, max %.2f)  %6.1f M instances/s  "
                "%7.3f ms/frame\n",
                count, name, c.median * 1e9, c.min * 1e9, c.max * 1e9, 1e-6 / c.median, c.median * count * 1e3);
    std::printf("  %8zu instances  %-7s batch == per-call for every instance: %s (%zu differ); %zu change level\n",
                count, name, mismatches == 0 ? "yes" : "NO", mismatches, changed);
  };
  measure("random");  // current levels uniform over the splits: about every instance changes
  // Steady: the current levels are last frame's selection at the same distances.
  for (int frame = 0; frame < 2; ++frame) {
    if (select_splits_batch(table, camera, threshold, hysteresis, distances, current, out) != Status::kOk) return;
    current = out;
  }
  measure("steady");
}

}  // namespace

// Section 3: decoding the bake's stream whole, in 64 KiB pieces, one thread.
void bench_decode(const ProgressiveMeshData& data, const char* name, int runs, uint64_t& checksum) {
  PlodMeshSource mesh;
  mesh.name = name;
  mesh.node = name;
  mesh.data = &data;
  std::vector<uint8_t> bytes;
  std::string message;
  if (write_plod({}, {mesh}, PlodWriteOptions{}, &bytes, &message) != Status::kOk) {
    std::printf("write_plod failed: %s\n", message.c_str());
    return;
  }
  std::vector<double> times;
  for (int r = 0; r <= runs; ++r) {
    const auto t0 = Clock::now();
    PlodDecoder d;
    for (size_t at = 0; at < bytes.size(); at += 65536)
      if (d.feed(bytes.data() + at, std::min<size_t>(65536, bytes.size() - at)) != Status::kOk) break;
    const double t = seconds(t0, Clock::now());
    if (!d.complete()) {
      std::printf("decode failed: %s\n", d.message().c_str());
      return;
    }
    checksum = mix(checksum, d.splits_received(0));
    if (r > 0) times.push_back(t);
  }
  const Timing t = bench::summarize(times);
  const double tris = double(data.view().triangle_count());
  std::printf("decode %s: %zu bytes, %.0f triangles, %.4f s (%.4f-%.4f): %.1f M triangles/s, %.0f MB/s\n", name,
              bytes.size(), tris, t.median, t.min, t.max, tris / t.median * 1e-6, double(bytes.size()) / t.median * 1e-6);
}

int main(int argc, char** argv) {
  const size_t resolution = argc > 1 ? size_t(std::atoi(argv[1])) : 150;
  const int runs = std::max(1, argc > 2 ? std::atoi(argv[2]) : 7);
  const size_t instances = std::max(1, argc > 3 ? std::atoi(argv[3]) : 1000000);
  std::printf("machine: %s, %u hardware threads\n", cpu_model().c_str(), std::thread::hardware_concurrency());

  const ProceduralRig figure = make_figure(FigureOptions{resolution, 3});
  SkinningPoses poses;
  std::string error;
  if (!sample_table_poses(figure, 32, &poses, &error)) return 1;
  std::printf("figure resolution %zu: %zu vertices, %zu triangles, %zu poses, %d runs (median, min, max)\n",
              resolution, figure.mesh.vertex_count(), figure.mesh.triangle_count(), poses.pose_count, runs);

  uint64_t checksum = 0xcbf29ce484222325ull;
  std::vector<LevelError> table;
  for (const Config config : {Config{Placement::kSubset, false}, Config{Placement::kOptimal, true}}) {
    ProgressiveMeshData data;
    SkinnedMesh level;
    SimplifyJob job;
    job.mesh = &figure.mesh;
    job.poses = &poses;
    job.options.method = Method::kDsd;
    job.options.placement = config.placement;
    job.options.target_triangle_count = 0;
    job.out_mesh = &level;
    job.out_progressive = &data;
    const auto t0 = Clock::now();
    std::string message;
    if (job.run(&message) != Status::kOk || data.view().validate() != Status::kOk) {
      std::printf("bake failed: %s\n", message.c_str());
      return 1;
    }
    std::printf("\nbake %s %s to a progressive mesh: %.1f s\n", to_string(job.options.method),
                to_string(config.placement), seconds(t0, Clock::now()));
    bench_playback(data, config, runs, checksum);
    bench_decode(data, to_string(config.placement), runs, checksum);
    if (table.empty()) table = level_table(data);
  }

  std::printf("\nLOD selection: %zu-entry table from the dsd subset bake (splits/triangles/error):", table.size());
  for (size_t i = 0; i < table.size(); ++i)
    std::printf("%s%u/%u/%.3g", i % 6 ? "  " : "\n  ", table[i].splits, table[i].triangles, double(table[i].error));
  std::printf("\n  distances log-uniform 0.5 .. 500 m, 1 pixel threshold, 0.1 hysteresis, vertical fov 1 rad, "
              "1080 pixels; per-call = select_splits(allowed_error(d)) per instance\n");
  std::vector<size_t> counts{100000};
  if (instances != 100000) counts.push_back(instances);
  for (size_t count : counts) bench_select(table, count, runs, checksum);

  std::printf("\nchecksum %016llx\n", static_cast<unsigned long long>(checksum));
  return 0;
}
