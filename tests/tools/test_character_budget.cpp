// SPDX-License-Identifier: MIT
// The character-wide budget of `poselod bake` (tools/bake/character_budget.h) on files of several
// meshes: the target is the file's, the meshes end at about one error, --per-mesh keeps each
// mesh's own share, and a mesh that cannot go further is named.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "procedural/procedural_rig.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

using test::rig_model;

namespace {

// The figure (its own skin) and a leg (another skin) in one file: two pieces of one character
// whose triangles are spread very unevenly for their size.
tinygltf::Model figure_and_leg() {
  tinygltf::Model m = rig_model(make_figure(FigureOptions{40, 2}));
  LegOptions leg;
  leg.rings = 60;
  leg.segments = 32;
  test::merge_models(&m, rig_model(make_leg(leg)));
  return m;
}

struct Baked {
  nlohmann::json report;
  std::string output;  // what the command printed
  tinygltf::Model model;
};

Baked bake(const tinygltf::Model& in, const std::string& name, const std::vector<std::string>& extra) {
  const std::string dir = test::temp_dir("budget_" + name);
  std::string error;
  REQUIRE(save_gltf(in, dir + "/in.glb", &error));
  std::vector<std::string> args = {"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--report", dir + "/r.json",
                                   "--threads", "2"};
  args.insert(args.end(), extra.begin(), extra.end());
  Baked b;
  const int rc = test::run_poselod(args, &b.output);
  INFO(b.output);
  REQUIRE(rc == 0);
  b.report = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  std::vector<std::string> warnings;
  REQUIRE(load_gltf(dir + "/out.glb", &b.model, &error, &warnings));
  ImportedScene scene;
  REQUIRE(import_scene(b.model, &scene, &error));  // the output is valid input again
  return b;
}

size_t triangles(const tinygltf::Model& m) {
  size_t n = 0;
  for (size_t i = 0; i < m.meshes.size(); ++i) n += test::mesh_triangles(m, int(i));
  return n;
}

// Largest over smallest per-mesh error of a report.
double error_spread(const nlohmann::json& report, const char* field) {
  double lo = HUGE_VAL, hi = 0;
  for (const auto& mesh : report["meshes"]) {
    const double e = mesh[field].get<double>();
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  return lo > 0 ? hi / lo : HUGE_VAL;
}

// The leg and, next to it, a static mesh of 200 separate triangles (each its own piece: nothing
// can collapse).
tinygltf::Model leg_and_scattered() {
  tinygltf::Model in = rig_model(make_leg());
  std::vector<float> positions, indices;
  for (int t = 0; t < 200; ++t) {
    const float x = 0.3f + 0.02f * float(t % 20), y = 0.02f * float(t / 20);
    static const float kCorners[3][2] = {{0, 0}, {0.01f, 0}, {0, 0.01f}};
    for (const auto& c : kCorners) {
      positions.insert(positions.end(), {x + c[0], y + c[1], 0.0f});
      indices.push_back(float(indices.size()));
    }
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = test::add_accessor(&in, positions, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  in.accessors.back().minValues = {0.3, 0.0, 0.0};
  in.accessors.back().maxValues = {0.69, 0.19, 0.0};
  prim.indices = test::add_accessor(&in, indices, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false);
  tinygltf::Mesh scattered;
  scattered.name = "scattered";
  scattered.primitives.push_back(prim);
  in.meshes.push_back(scattered);
  tinygltf::Node node;
  node.mesh = int(in.meshes.size() - 1);
  in.nodes.push_back(node);
  in.scenes[size_t(in.defaultScene < 0 ? 0 : in.defaultScene)].nodes.push_back(int(in.nodes.size() - 1));

  return in;
}

}  // namespace

TEST_CASE("bake: the target is the character's, and its meshes end at about one error", "[tools][bake][budget]") {
  const tinygltf::Model in = figure_and_leg();
  const size_t before = triangles(in);
  for (double ratio : {0.1, 0.03}) {
    const Baked c = bake(in, "character", {"--ratio", std::to_string(ratio)});
    const size_t target = size_t(std::llround(ratio * double(before)));
    INFO("ratio " << ratio << ", target " << target);
    CHECK(c.report["budget"]["mode"] == "character");
    CHECK(c.report["budget"]["target_triangles"] == target);
    CHECK(c.report["budget"]["reached_target"] == true);
    const size_t after = c.report["triangles"]["after"];
    CHECK(after == triangles(c.model));
    CHECK(after <= target);
    CHECK(double(after) >= 0.98 * double(target));
    size_t sum = 0;
    for (const auto& mesh : c.report["meshes"]) {
      CHECK(mesh["stop"] == "budget");
      CHECK(mesh["error_scale"] == Approx(1.0));
      sum += mesh["triangles"]["after"].get<size_t>();
    }
    CHECK(sum == after);

    // Each mesh to its own share: the same total, the errors far apart.
    const Baked p = bake(in, "per_mesh", {"--ratio", std::to_string(ratio), "--per-mesh"});
    CHECK(p.report["budget"]["mode"] == "per_mesh");
    const double character_spread = error_spread(c.report, "error");
    const double per_mesh_spread = error_spread(p.report, "max_error");
    INFO("per-mesh errors max/min: character " << character_spread << ", per mesh " << per_mesh_spread);
    CHECK(per_mesh_spread > 2.0);
    CHECK(character_spread < 1.5);
    CHECK(character_spread < 0.5 * per_mesh_spread);
    // The worst mesh's error: the shared budget spends the triangles where they count.
    double worst_c = 0, worst_p = 0;
    for (const auto& mesh : c.report["meshes"]) worst_c = std::max(worst_c, mesh["error"].get<double>());
    for (const auto& mesh : p.report["meshes"]) worst_p = std::max(worst_p, mesh["max_error"].get<double>());
    CHECK(worst_c < worst_p);
  }
}

TEST_CASE("bake: the character's budget gives the same bytes for any thread count", "[tools][bake][budget]") {
  const tinygltf::Model in = figure_and_leg();
  const std::string a = test::temp_dir("budget_threads_1"), b = test::temp_dir("budget_threads_2");
  std::string error, output;
  REQUIRE(save_gltf(in, a + "/in.glb", &error));
  for (const std::string& dir : {a, b}) {
    const std::string threads = dir == a ? "1" : "2";
    REQUIRE(test::run_poselod({"bake", a + "/in.glb", "-o", dir + "/out.glb", "--ratio", "0.05", "--stream",
                               dir + "/out.plod", "--threads", threads, "--quiet"},
                              &output) == 0);
  }
  CHECK(test::read_file(a + "/out.glb") == test::read_file(b + "/out.glb"));
  CHECK(test::read_file(a + "/out.plod") == test::read_file(b + "/out.plod"));
}

TEST_CASE("bake: --max-error holds for every mesh of the character", "[tools][bake][budget]") {
  const tinygltf::Model in = figure_and_leg();
  const Baked free = bake(in, "limit_free", {"--ratio", "0.03"});
  double worst = 0;
  for (const auto& mesh : free.report["meshes"]) worst = std::max(worst, mesh["error"].get<double>());
  REQUIRE(worst > 0);
  const double limit = 0.5 * worst;
  const Baked c = bake(in, "limit", {"--ratio", "0.03", "--max-error", std::to_string(limit)});
  CHECK(c.report["budget"]["reached_target"] == false);
  bool limited = false;
  for (const auto& mesh : c.report["meshes"]) {
    CHECK(mesh["error"].get<double>() <= limit * (1 + 1e-6));
    limited |= mesh["stop"] == "error_limit";
  }
  CHECK(limited);
  CHECK(c.report["triangles"]["after"].get<size_t>() > free.report["triangles"]["after"].get<size_t>());
}

TEST_CASE("bake: a mesh that cannot be simplified is named when the character stops short", "[tools][bake][budget]") {
  const tinygltf::Model in = leg_and_scattered();
  const size_t before = triangles(in);
  const Baked c = bake(in, "floor", {"--ratio", "0.05"});
  CHECK(c.report["budget"]["reached_target"] == false);
  CHECK(c.report["triangles"]["after"].get<size_t>() > size_t(0.05 * double(before)));
  const auto& meshes = c.report["meshes"];
  REQUIRE(meshes.size() == 2);
  // The leg is not taken to its base for a target no level reaches: it gets about its share.
  const size_t leg = meshes[0]["triangles"]["before"];
  CHECK(meshes[0]["stop"] == "budget");
  CHECK(double(meshes[0]["triangles"]["after"].get<size_t>()) == Approx(0.05 * double(leg)).epsilon(0.1));
  CHECK(meshes[1]["name"] == "scattered");
  CHECK(meshes[1]["triangles"]["after"] == 200);
  const std::string stop = meshes[1]["stop"];
  CHECK((stop == "floor" || stop == "locked"));
  CHECK(c.output.find("(1 mesh is at its simplest level)") != std::string::npos);
  CHECK(c.output.find("'scattered' (200 triangles, no valid collapse left") != std::string::npos);
}

TEST_CASE("bake: LOD levels and the stream follow the character's budget", "[tools][bake][budget][lods]") {
  const tinygltf::Model in = figure_and_leg();
  const size_t before = triangles(in);
  const std::string dir = test::temp_dir("budget_lods");
  const Baked c = bake(in, "lods", {"--lods", "0.3,0.1", "--stream", dir + "/out.plod"});
  const std::vector<double> ratios = {0.3, 0.1};
  for (size_t k = 0; k < ratios.size(); ++k) {
    size_t sum = 0;
    for (const auto& mesh : c.report["meshes"]) sum += mesh["lods"][k + 1]["triangles"].get<size_t>();
    const double target = ratios[k] * double(before);
    INFO("level " << k + 1 << ": " << sum << " triangles for " << target);
    CHECK(double(sum) <= target + 1);
    CHECK(double(sum) >= 0.98 * target);
  }
  CHECK(test::file_exists(dir + "/out.plod"));
}

TEST_CASE("bake: a mesh's error counts in world units", "[tools][bake][budget]") {
  // Two copies of the leg, one drawn four times as large (its root joint scaled in the rest
  // pose): its errors count four times as much, so it keeps more of its triangles.
  tinygltf::Model in = rig_model(make_leg());
  tinygltf::Model big = rig_model(make_leg());
  REQUIRE(big.skins.size() == 1);
  big.nodes[size_t(big.skins[0].joints[0])].scale = {4.0, 4.0, 4.0};
  test::merge_models(&in, big);
  const Baked c = bake(in, "world_units", {"--ratio", "0.1"});
  const auto& meshes = c.report["meshes"];
  REQUIRE(meshes.size() == 2);
  CHECK(meshes[0]["error_scale"].get<double>() == Approx(1.0));
  CHECK(meshes[1]["error_scale"].get<double>() == Approx(4.0));
  CHECK(meshes[1]["triangles"]["after"].get<size_t>() > meshes[0]["triangles"]["after"].get<size_t>());
  CHECK(meshes[1]["error"].get<double>() <= 1.5 * meshes[0]["error"].get<double>());
}

TEST_CASE("bake: a LOD level that would repeat the finer one is not written", "[tools][bake][budget][lods]") {
  const tinygltf::Model in = leg_and_scattered();
  const Baked c = bake(in, "duplicate_levels", {"--lods", "0.5,0.2,0.1"});
  const auto& meshes = c.report["meshes"];
  REQUIRE(meshes.size() == 2);
  // The scattered triangles cannot change: every level would be LOD 0 again.
  const auto& scattered = meshes[1]["lods"];
  REQUIRE(scattered.size() == 4);
  for (size_t k = 1; k < 4; ++k) {
    CHECK(scattered[k]["duplicate"] == true);
    CHECK(scattered[k]["triangles"] == 200);
    CHECK_FALSE(scattered[k].contains("min_screen_coverage"));
  }
  CHECK(c.output.find("'scattered' LOD1: the same 200 triangles as LOD0, not written") != std::string::npos);
  // The leg's levels are all written, each smaller than the one before.
  const auto& leg = meshes[0]["lods"];
  for (size_t k = 1; k < leg.size(); ++k) {
    CHECK_FALSE(leg[k].contains("duplicate"));
    CHECK(leg[k]["triangles"].get<size_t>() < leg[k - 1]["triangles"].get<size_t>());
  }
  // In the file: the leg's three levels, none for the scattered mesh (no MSFT_lod on its node).
  size_t level_meshes = 0;
  for (const tinygltf::Mesh& m : c.model.meshes) level_meshes += m.name.find("_LOD") != std::string::npos;
  CHECK(level_meshes == 3);
  for (const tinygltf::Node& n : c.model.nodes)
    if (n.mesh >= 0 && c.model.meshes[size_t(n.mesh)].name == "scattered") CHECK(n.extensions.count("MSFT_lod") == 0);
}
