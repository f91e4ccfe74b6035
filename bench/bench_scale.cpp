// SPDX-License-Identifier: MIT
// Bake cost against meshoptimizer, side by side in one run, on the same files and targets:
//
//  1. Inputs: the procedural figure written as .glb at rising resolution (--sizes, triangle
//     counts), and the shared models when their folder exists (--models).
//  2. Per input, each in its own child process (so each has its own peak memory):
//     - meshopt: load the .glb, weld it as the bake does, and time meshopt_simplify to 10% of
//       the welded triangles (Debian libmeshoptimizer), positions only, no error limit;
//     - poselod optimal / subset: the whole `poselod bake IN --ratio 0.1 --method pose --poses P
//       --stream OUT.plod` (run_bake, the command's own code), i.e. load, pose sampling, weld,
//       quadrics, collapse down to the base mesh with the log, progressive mesh, level-error
//       table, stream encode and the glTF write, with the per-phase times from its JSON report;
//     - simplify only: SimplifyJob with the pose method to 10% (weld, quadrics, collapse; no log,
//       stream or level errors), the like-for-like part of the comparison;
//     Warm-up, then the median (min, max) of --runs runs. Peak memory is the child's VmHWM (reset
//     through /proc/self/clear_refs when it starts) over its first bake, so it includes the
//     loaded file; for meshopt, the loaded and welded input plus meshopt_simplify's own memory.
//  3. The quadric phase alone on the figure (--quadric-size): 1, 8, 32, 128 poses x 1 and 2
//     threads, with poses x points per second.
//  4. The character's budget against --per-mesh (--multipart, on by default): the multi-part
//     characters of bench_quality (figure_parts; Xbot_pieces when the models are there; their
//     uncut versions), each baked as the command does by default (dsd, --ratio 0.1) under the
//     character's budget and with --per-mesh, with and without --stream, each bake its own
//     process and the configurations taking turns run by run: median whole-command seconds,
//     triangles reached, collapses and peak memory.
//
// The ratio lines compare the bake without load and write (what meshopt_simplify's time covers
// is the simplification alone) and the whole command.
//
//   bench_scale [--sizes 50000,200000,800000,3000000] [--runs 5] [--poses 32] [--threads 0]
//               [--models ../shared/models] [--dir /tmp/poselod-bench] [--quadric-size 200000]
//               [--multipart 1|0|only]   (only: section 4 alone)
#include <meshoptimizer.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_common.h"
#include "bake/bake_command.h"
#include "poses/pose_setup.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "poselod/offline/quadric_accumulate_job.h"
#include "poselod/offline/simplify_job.h"
#include "poselod/offline/skinning_poses.h"
#include "poselod/offline/welded_mesh.h"
#include "procedural/procedural_gltf.h"
#include "procedural/procedural_rig.h"
#include "quality_cases.h"

#ifndef POSELOD_BUILD_TYPE
#define POSELOD_BUILD_TYPE "unknown"
#endif

using namespace poselod;
using bench::Timing;
using bench::summarize;
using bench::cpu_model;
using bench::Clock;
using bench::seconds;

namespace {

// kB from a /proc/self/status line ("VmHWM", "VmRSS").
double status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':') return std::atof(line.c_str() + n + 1);
  return 0;
}

void reset_peak() {
  std::ofstream("/proc/self/clear_refs") << "5";
}

// Runs `task` in a child process and returns what it printed to its pipe (one JSON object).
nlohmann::json in_child(const std::function<nlohmann::json()>& task) {
  int fds[2];
  if (pipe(fds) != 0) {
    std::perror("pipe");
    std::exit(1);
  }
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    reset_peak();
    nlohmann::json j;
    try {
      j = task();
    } catch (const std::exception& e) {
      j = {{"error", e.what()}};
    }
    const std::string s = j.dump();
    const char* p = s.data();
    size_t left = s.size();
    while (left > 0) {
      const ssize_t w = write(fds[1], p, left);
      if (w <= 0) break;
      p += w;
      left -= size_t(w);
    }
    close(fds[1]);
    std::fflush(stdout);
    _exit(0);
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t r; (r = read(fds[0], buf, sizeof(buf))) > 0;) out.append(buf, size_t(r));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || out.empty())
    return {{"error", "child process failed (status " + std::to_string(status) + ")"}};
  return nlohmann::json::parse(out);
}

struct Input {
  std::string name, path;
};

// The figure whose triangle count is closest to `target` (about 4.96 * resolution^2), as .glb.
nlohmann::json write_figure(size_t target, const std::string& path) {
  const size_t guess = size_t(std::llround(std::sqrt(double(target) / 4.96)));
  ProceduralRig rig = make_figure(FigureOptions{std::max<size_t>(guess, 16), 3});
  std::string error;
  if (!write_rig_gltf(rig, path, &error)) return {{"error", error}};
  return {{"triangles", rig.mesh.triangle_count()}, {"resolution", guess}};
}

bool load_scene(const std::string& path, ImportedScene* scene, std::string* error) {
  tinygltf::Model model;
  std::vector<std::string> warnings;
  if (!load_gltf(path, &model, error, &warnings)) return false;
  return import_scene(model, scene, error);
}

nlohmann::json task_meshopt(const Input& in, int runs) {
  const auto t0 = Clock::now();
  ImportedScene scene;
  std::string error;
  if (!load_scene(in.path, &scene, &error)) return {{"error", error}};
  const double load = seconds(t0, Clock::now());
  // Every mesh welded as the bake welds it; meshoptimizer gets the points and point triangles.
  struct Prepared {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    size_t points;
  };
  std::vector<Prepared> meshes;
  size_t welded_triangles = 0;
  for (const MeshSource& m : scene.meshes) {
    const WeldedMesh w = weld_mesh(m.geometry);
    Prepared p;
    p.points = w.point_count;
    for (size_t i = 0; i < w.point_count; ++i) p.positions.insert(p.positions.end(), {w.x[i], w.y[i], w.z[i]});
    p.indices = w.triangle_points;
    welded_triangles += w.triangle_count();
    meshes.push_back(std::move(p));
  }
  const double loaded_kb = status_kb("VmRSS");
  reset_peak();
  std::vector<double> t;
  size_t out_triangles = 0;
  std::vector<uint32_t> result;
  for (int r = 0; r <= runs; ++r) {
    const auto a = Clock::now();
    out_triangles = 0;
    for (const Prepared& p : meshes) {
      result.resize(p.indices.size());
      const size_t target = size_t(std::llround(0.1 * double(p.indices.size() / 3))) * 3;
      float err = 0;
      const size_t n = meshopt_simplify(result.data(), p.indices.data(), p.indices.size(), p.positions.data(), p.points,
                                        3 * sizeof(float), target, 1e9f, 0, &err);
      out_triangles += n / 3;
    }
    if (r > 0) t.push_back(seconds(a, Clock::now()));
  }
  const Timing s = summarize(t);
  return {{"load", load},
          {"median", s.median},
          {"min", s.min},
          {"max", s.max},
          {"triangles_in", welded_triangles},
          {"triangles_out", out_triangles},
          {"peak_kb", status_kb("VmHWM")},
          {"loaded_kb", loaded_kb}};
}

nlohmann::json task_poselod(const Input& in, Placement placement, int runs, size_t poses, int threads,
                            const std::string& dir) {
  BakeOptions o;
  o.input = in.path;
  o.output = dir + "/" + in.name + "_bake.glb";
  o.stream = dir + "/" + in.name + "_bake.plod";
  o.report = dir + "/" + in.name + "_bake.json";
  o.ratio = 0.1;
  o.max_error = HUGE_VAL;  // no error ceiling, as meshopt_simplify runs without an error limit
  o.method = Method::kPose;
  o.placement = placement;
  o.poses.pose_count = poses;
  o.threads = threads;
  o.quiet = true;
  std::vector<nlohmann::json> reports;
  std::vector<double> wall;
  double peak_kb = 0;  // the first bake's, in a fresh process like the command's (later runs
                       // inherit what Embree and the allocator keep cached)
  for (int r = 0; r <= runs; ++r) {
    const auto a = Clock::now();
    if (run_bake(o) != 0) return {{"error", "bake failed"}};
    const double w = seconds(a, Clock::now());
    if (r == 0) peak_kb = status_kb("VmHWM");
    std::ifstream f(o.report);
    nlohmann::json j = nlohmann::json::parse(f);
    if (r > 0) {
      reports.push_back(j);
      wall.push_back(w);
    }
  }
  nlohmann::json out;
  const char* phases[] = {"load",        "pose_sampling", "weld",          "quadrics", "collapse",
                          "progressive", "level_errors",  "stream_encode", "write",    "total"};
  for (const char* ph : phases) {
    std::vector<double> v;
    for (const nlohmann::json& j : reports) v.push_back(j["seconds"][ph].get<double>());
    const Timing s = summarize(v);
    out["phases"][ph] = {{"median", s.median}, {"min", s.min}, {"max", s.max}};
  }
  // The bake without load and write, per run (then the median of those sums).
  std::vector<double> core;
  for (const nlohmann::json& j : reports) {
    const nlohmann::json& s = j["seconds"];
    core.push_back(s["total"].get<double>() - s["load"].get<double>() - s["write"].get<double>());
  }
  const Timing c = summarize(core), w = summarize(wall);
  out["core"] = {{"median", c.median}, {"min", c.min}, {"max", c.max}};
  out["wall"] = {{"median", w.median}, {"min", w.min}, {"max", w.max}};
  const nlohmann::json& last = reports.back();
  out["triangles_in"] = last["triangles"]["before"];
  out["triangles_out"] = last["triangles"]["after"];
  size_t collapses = 0;
  for (const nlohmann::json& m : last["meshes"]) collapses += m["levels"].back()["splits"].get<size_t>();
  out["collapses"] = collapses;
  out["points"] = 0;
  for (const nlohmann::json& m : last["meshes"]) out["points"] = out["points"].get<size_t>() + m["points"].get<size_t>();
  out["stream_bytes"] = last["stream"]["bytes"];
  out["peak_kb"] = peak_kb;
  return out;
}

// One bake of a multi-part character as the command does it by default (dsd, --ratio 0.1), under
// the character's budget or --per-mesh, with or without --stream, in this (fresh) process: its
// wall seconds, peak memory, triangles and collapses.
nlohmann::json task_budget(const Input& in, bool per_mesh, bool stream, int threads, const std::string& dir) {
  BakeOptions o;
  o.input = in.path;
  const std::string stem = dir + "/" + in.name + (per_mesh ? "_per_mesh" : "_character") + (stream ? "_stream" : "");
  o.output = stem + ".glb";
  if (stream) o.stream = stem + ".plod";
  o.report = stem + ".json";
  o.ratio = 0.1;  // the default error ceiling (none with --per-mesh) does not bind at 10% on these
  o.per_mesh = per_mesh;
  o.threads = threads;
  o.quiet = true;
  const auto a = Clock::now();
  if (run_bake(o) != 0) return {{"error", "bake failed"}};
  const double wall = seconds(a, Clock::now());
  std::ifstream f(o.report);
  const nlohmann::json j = nlohmann::json::parse(f);
  size_t collapses = 0;
  for (const nlohmann::json& m : j["meshes"]) collapses += m["collapses"].get<size_t>();
  return {{"wall", wall},
          {"peak_kb", status_kb("VmHWM")},
          {"meshes", j["meshes"].size()},
          {"triangles_in", j["triangles"]["before"]},
          {"triangles_out", j["triangles"]["after"]},
          {"collapse", j["seconds"]["collapse"]},
          {"quadrics", j["seconds"]["quadrics"]},
          {"level_errors", j["seconds"]["level_errors"]},
          {"collapses", collapses}};
}

// Section 4: the character's budget against --per-mesh on the multi-part characters. The modes
// take turns run by run (each bake its own process), so a busy spell of the machine falls on all
// of them; the first round is a warm-up.
int run_multipart(const std::string& models, const std::string& dir, int runs, int threads) {
  const std::string work = dir + "/multipart";
  if (std::system(("mkdir -p '" + work + "'").c_str()) != 0) return 1;
  const nlohmann::json made = in_child([&]() -> nlohmann::json {
    std::vector<quality::ModelCase> c;
    std::string n, e;
    if (!quality::list_cases(work, models, "figure_parts,Xbot_pieces", &c, &n, &e)) return {{"error", e}};
    nlohmann::json list = nlohmann::json::array();
    for (const quality::ModelCase& m : c)
      if (m.multipart) list.push_back({{"name", m.name}, {"path", m.path}, {"uncut", m.uncut_path}});
    return {{"cases", list}, {"notes", n}};
  });
  if (made.contains("error")) {
    std::fprintf(stderr, "multipart: %s\n", made["error"].get<std::string>().c_str());
    return 1;
  }
  std::printf("\nThe character's budget against --per-mesh (dsd, --ratio 0.1; whole command, median seconds "
              "(min-max) of %d runs taking turns; peak MB):\n\n", runs);
  if (!made["notes"].get<std::string>().empty()) std::printf("%s", made["notes"].get<std::string>().c_str());
  std::printf("| input | meshes | triangles | mode | glTF s | triangles out | collapses | collapse s | quadrics s | "
              "peak MB | --stream s | level errors s | peak MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> ratios;
  struct Config {
    Input in;
    bool per_mesh, stream;
  };
  for (const nlohmann::json& c : made["cases"]) {
    const Input cut{c["name"], c["path"]}, uncut{c["name"].get<std::string>() + "_uncut", c["uncut"]};
    std::vector<Config> configs;
    for (const Input* in : {&cut, &uncut})
      for (bool pm : {false, true})
        for (bool stream : {false, true})
          configs.push_back({*in, pm, stream});
    std::vector<std::vector<nlohmann::json>> results(configs.size());
    for (int r = 0; r <= runs; ++r)
      for (size_t k = 0; k < configs.size(); ++k) {
        const Config& cf = configs[k];
        nlohmann::json j = in_child([&] { return task_budget(cf.in, cf.per_mesh, cf.stream, threads, dir); });
        if (j.contains("error")) {
          std::fprintf(stderr, "%s: %s\n", cf.in.name.c_str(), j["error"].get<std::string>().c_str());
          return 1;
        }
        if (r > 0) results[k].push_back(std::move(j));
      }
    auto med = [&](size_t k, const char* key) {
      std::vector<double> v;
      for (const nlohmann::json& j : results[k]) v.push_back(j[key].get<double>());
      return summarize(v);
    };
    double wall[2][2][2] = {};  // [uncut][per_mesh][stream]
    for (size_t k = 0; k + 1 < configs.size(); k += 2) {  // glTF then --stream of one input and mode
      const Config& cf = configs[k];
      const nlohmann::json& g = results[k].back();
      const Timing tg = med(k, "wall"), ts = med(k + 1, "wall");
      std::printf("| %s | %zu | %zu | %s | %.3f (%.3f-%.3f) | %zu | %zu | %.3f | %.3f | %.0f | %.3f (%.3f-%.3f) | %.3f | %.0f |\n",
                  cf.in.name.c_str(), g["meshes"].get<size_t>(), g["triangles_in"].get<size_t>(),
                  cf.per_mesh ? "per-mesh" : "character", tg.median, tg.min, tg.max, g["triangles_out"].get<size_t>(),
                  g["collapses"].get<size_t>(), med(k, "collapse").median, med(k, "quadrics").median,
                  med(k, "peak_kb").median / 1024, ts.median, ts.min, ts.max, med(k + 1, "level_errors").median,
                  med(k + 1, "peak_kb").median / 1024);
      const bool u = cf.in.name != cut.name;
      wall[u][cf.per_mesh][0] = tg.median, wall[u][cf.per_mesh][1] = ts.median;
    }
    // The cut character's ratio includes joining its pieces (the uncut rows have nothing to join):
    // the uncut one's is the global order alone, on the same meshes in both modes.
    char b[300];
    std::snprintf(b, sizeof(b), "%s: character / per-mesh %.2fx (glTF), %.2fx (--stream); uncut, the same meshes in "
                  "both modes: %.2fx, %.2fx", cut.name.c_str(), wall[0][0][0] / wall[0][1][0],
                  wall[0][0][1] / wall[0][1][1], wall[1][0][0] / wall[1][1][0], wall[1][0][1] / wall[1][1][1]);
    ratios.push_back(b);
    std::fflush(stdout);
  }
  std::printf("\n");
  for (const std::string& l : ratios) std::printf("- %s\n", l.c_str());
  return 0;
}

// Like for like with meshopt_simplify: the pose method's simplification alone (weld, quadrics
// over the sampled poses, collapse) to 10%, no collapse log, stream or level errors.
nlohmann::json task_simplify_only(const Input& in, int runs, size_t pose_count) {
  ImportedScene scene;
  std::string error;
  if (!load_scene(in.path, &scene, &error)) return {{"error", error}};
  PoseSetupOptions po;
  po.pose_count = pose_count;
  PoseSetup poses;
  if (!setup_poses(scene.skeleton, scene.clips, po, &poses, &error)) return {{"error", error}};
  std::vector<SkinningPoses> skin(scene.meshes.size());
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    if (scene.meshes[i].skin >= 0) skin[i] = skinning_poses(scene.skeleton, size_t(scene.meshes[i].skin), poses.poses);
  std::vector<double> t;
  for (int r = 0; r <= runs; ++r) {
    const auto a = Clock::now();
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
      const MeshSource& src = scene.meshes[i];
      SkinnedMesh out;
      SimplifyJob job;
      job.mesh = &src.geometry;
      job.poses = src.skin >= 0 ? &skin[i] : nullptr;
      job.options.method = src.skin >= 0 ? Method::kPose : Method::kStatic;
      job.options.target_triangle_count = size_t(std::llround(0.1 * double(src.geometry.triangle_count())));
      job.options.influence_cap = src.skin >= 0 ? src.geometry.influence_count : 1;
      job.out_mesh = &out;
      if (job.run(&error) != Status::kOk) return {{"error", error}};
    }
    if (r > 0) t.push_back(seconds(a, Clock::now()));
  }
  const Timing s = summarize(t);
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"peak_kb", status_kb("VmHWM")}};
}

nlohmann::json task_load_only(const Input& in) {
  ImportedScene scene;
  std::string error;
  if (!load_scene(in.path, &scene, &error)) return {{"error", error}};
  return {{"peak_kb", status_kb("VmHWM")}};
}

// The quadric phase alone: poses x threads.
nlohmann::json task_quadrics(size_t target, int runs) {
  const size_t guess = size_t(std::llround(std::sqrt(double(target) / 4.96)));
  const ProceduralRig figure = make_figure(FigureOptions{std::max<size_t>(guess, 16), 3});
  const WeldedMesh welded = weld_mesh(figure.mesh);
  nlohmann::json rows = nlohmann::json::array();
  for (size_t pose_count : {size_t(1), size_t(8), size_t(32), size_t(128)}) {
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
      SkinningPoses poses;
      std::string error;
      if (!sample_table_poses(figure, pose_count, &poses, &error)) return {{"error", error}};
      std::vector<double> t;
      std::vector<QuadricStreams> out;
      for (int r = 0; r <= runs; ++r) {
        QuadricAccumulateJob job = QuadricAccumulateJob::from_welded(welded);
        job.fold_weight = 1.0f;
        job.poses = &poses;
        job.out = &out;
        const auto a = Clock::now();
        if (job.run() != Status::kOk) return {{"error", "quadric job failed"}};
        if (r > 0) t.push_back(seconds(a, Clock::now()));
      }
      const Timing s = summarize(t);
      rows.push_back({{"poses", pose_count}, {"threads", threads}, {"median", s.median}, {"min", s.min}, {"max", s.max}});
    }
  }
  return {{"triangles", welded.triangle_count()}, {"points", welded.point_count}, {"rows", rows}};
}

std::vector<size_t> parse_sizes(const std::string& s) {
  std::vector<size_t> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(size_t(std::atoll(item.c_str())));
  return out;
}

std::string human(size_t n) {
  char b[32];
  if (n >= 1000000)
    std::snprintf(b, sizeof(b), "%.1fM", double(n) / 1e6);
  else
    std::snprintf(b, sizeof(b), "%zuK", (n + 500) / 1000);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<size_t> sizes = {50000, 200000, 800000, 3000000};
  int runs = 5;
  size_t poses = 32, quadric_size = 200000;
  int threads = 0;
  bool multipart = true, multipart_only = false;
  std::string models = "../shared/models", dir = "/tmp/poselod-bench";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sizes") sizes = parse_sizes(next());
    else if (a == "--runs") runs = std::max(1, std::atoi(next().c_str()));
    else if (a == "--poses") poses = size_t(std::atoll(next().c_str()));
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--models") models = next();
    else if (a == "--dir") dir = next();
    else if (a == "--quadric-size") quadric_size = size_t(std::atoll(next().c_str()));
    else if (a == "--multipart") {
      const std::string v = next();
      multipart_only = v == "only";
      multipart = multipart_only || std::atoi(v.c_str()) != 0;
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (std::system(("mkdir -p '" + dir + "'").c_str()) != 0) return 1;
  std::printf("machine: %s, %u hardware threads; build %s; meshoptimizer %d.%d; poselod threads %s; %d runs "
              "after a warm-up; %zu poses\n",
              cpu_model().c_str(), std::thread::hardware_concurrency(), POSELOD_BUILD_TYPE,
              MESHOPTIMIZER_VERSION / 1000, MESHOPTIMIZER_VERSION % 1000 / 10,
              threads > 0 ? std::to_string(threads).c_str() : "all", runs, poses);

  if (multipart_only) return run_multipart(models, dir, runs, threads);
  std::vector<Input> inputs;
  for (const char* m : {"Soldier", "Xbot", "Ely", "FoxClassic"}) {
    const std::string path = models + "/" + m + ".glb";
    if (std::ifstream(path).good()) inputs.push_back({m, path});
  }
  if (inputs.empty()) std::printf("(shared models not found in %s: procedural figures only)\n", models.c_str());
  for (size_t n : sizes) {
    Input in{"figure_" + human(n), dir + "/figure_" + human(n) + ".glb"};
    const nlohmann::json j = in_child([&] { return write_figure(n, in.path); });
    if (j.contains("error")) {
      std::fprintf(stderr, "%s: %s\n", in.name.c_str(), j["error"].get<std::string>().c_str());
      return 1;
    }
    inputs.push_back(in);
  }

  std::printf("\n| input | triangles | meshopt_simplify 10%% s | poselod optimal bake s | x mo | subset bake s | x mo | "
              "optimal command s | x mo | peak MB mo / optimal / subset / load | x mo | bytes/tri mo / optimal |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> phase_lines, target_lines;
  for (const Input& in : inputs) {
    const nlohmann::json mo = in_child([&] { return task_meshopt(in, runs); });
    const nlohmann::json po = in_child([&] { return task_poselod(in, Placement::kOptimal, runs, poses, threads, dir); });
    const nlohmann::json ps = in_child([&] { return task_poselod(in, Placement::kSubset, runs, poses, threads, dir); });
    const nlohmann::json lo = in_child([&] { return task_load_only(in); });
    const nlohmann::json so = in_child([&] { return task_simplify_only(in, runs, poses); });
    for (const nlohmann::json* j : {&mo, &po, &ps, &lo, &so})
      if (j->contains("error")) {
        std::fprintf(stderr, "%s: %s\n", in.name.c_str(), (*j)["error"].get<std::string>().c_str());
        return 1;
      }
    const double m = mo["median"], bo = po["core"]["median"], bs = ps["core"]["median"], wo = po["wall"]["median"];
    const double mk = mo["peak_kb"], ok = po["peak_kb"], sk = ps["peak_kb"], lk = lo["peak_kb"];
    const double tris = mo["triangles_in"];
    std::printf("| %s | %.0f | %.3f (%.3f-%.3f) | %.3f (%.3f-%.3f) | %.1f | %.3f (%.3f-%.3f) | %.1f | %.3f | %.1f | "
                "%.0f / %.0f / %.0f / %.0f | %.2f | %.0f / %.0f |\n",
                in.name.c_str(), tris, m, mo["min"].get<double>(), mo["max"].get<double>(), bo,
                po["core"]["min"].get<double>(), po["core"]["max"].get<double>(), bo / m, bs,
                ps["core"]["min"].get<double>(), ps["core"]["max"].get<double>(), bs / m, wo, wo / m, mk / 1024,
                ok / 1024, sk / 1024, lk / 1024, ok / mk, (mk - double(mo["loaded_kb"])) * 1024 / tris,
                (ok - lk) * 1024 / tris);
    for (const nlohmann::json* j : {&po, &ps}) {
      std::string line = in.name + (j == &po ? " optimal" : " subset") + ":";
      char b[160];
      for (auto it = (*j)["phases"].begin(); it != (*j)["phases"].end(); ++it) {
        std::snprintf(b, sizeof(b), " %s %.3f", it.key().c_str(), it.value()["median"].get<double>());
        line += b;
      }
      const double col = (*j)["phases"]["collapse"]["median"];
      std::snprintf(b, sizeof(b), "; %zu collapses (%.0f k/s); stream %zu bytes; %zu -> %zu triangles at 10%%",
                    (*j)["collapses"].get<size_t>(), double((*j)["collapses"].get<size_t>()) / col * 1e-3,
                    (*j)["stream_bytes"].get<size_t>(), (*j)["triangles_in"].get<size_t>(),
                    (*j)["triangles_out"].get<size_t>());
      line += b;
      phase_lines.push_back(line);
    }
    {
      // The target lines, per input: bake time and peak memory against meshoptimizer,
      // the quadric phase's share of the bake.
      const double quad = po["phases"]["quadrics"]["median"], levels = po["phases"]["level_errors"]["median"];
      const double levels_s = ps["phases"]["level_errors"]["median"];
      const double simplify = so["median"];
      char b[400];
      std::snprintf(b, sizeof(b), "| %s | %.0f | %.1f / %.1f | %.1f / %.1f | %.3f s, %.1f | %.2f | %.2f | %.0f / %.0f |",
                    in.name.c_str(), tris, bo / m, bs / m, (bo - levels) / m, (bs - levels_s) / m, simplify,
                    simplify / m, quad / bo, ok / mk, ok * 1024 / tris, mk * 1024 / tris);
      target_lines.push_back(b);
    }
    phase_lines.push_back(in.name + " meshopt: load " + std::to_string(mo["load"].get<double>()) + " s, " +
                          std::to_string(mo["triangles_in"].get<size_t>()) + " -> " +
                          std::to_string(mo["triangles_out"].get<size_t>()) + " triangles");
    std::fflush(stdout);
  }
  std::printf("\nPhases (median seconds):\n");
  for (const std::string& l : phase_lines) std::printf("- %s\n", l.c_str());

  std::printf("\nTargets (bake = everything but load and write, 32 poses, full stream; targets: bake <= 1.5 x mo at "
              "200K-3M, quadrics <= 0.25 of the bake, peak <= 2 x mo):\n\n");
  std::printf("| input | triangles | bake x mo optimal / subset | without level errors | simplify to 10%% only, x mo | "
              "quadric share | peak x mo | peak bytes/tri poselod / mo |\n|---|---|---|---|---|---|---|---|\n");
  for (const std::string& l : target_lines) std::printf("%s\n", l.c_str());

  if (quadric_size > 0) {
    const nlohmann::json q = in_child([&] { return task_quadrics(quadric_size, runs); });
    if (q.contains("error")) {
      std::fprintf(stderr, "quadrics: %s\n", q["error"].get<std::string>().c_str());
      return 1;
    }
    const double points = q["points"];
    std::printf("\nQuadric phase alone, figure %s triangles, %.0f points:\n\n", human(q["triangles"].get<size_t>()).c_str(), points);
    std::printf("| poses | threads | median s (min-max) | M poses x points / s | s per pose |\n|---|---|---|---|---|\n");
    for (const nlohmann::json& r : q["rows"]) {
      const double med = r["median"], p = r["poses"];
      std::printf("| %.0f | %d | %.4f (%.4f-%.4f) | %.1f | %.5f |\n", p, r["threads"].get<int>(), med,
                  r["min"].get<double>(), r["max"].get<double>(), p * points / med * 1e-6, med / p);
    }
  }
  if (multipart) return run_multipart(models, dir, runs, threads);
  return 0;
}
