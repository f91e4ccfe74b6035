// SPDX-License-Identifier: MIT
// The character made of parts (tools/procedural/character_parts.h) and how the bake treats it:
// every kind of part written back as it was, the body's pieces joined without a crack, and the
// rigid props following their joints in the measure's poses.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/shared_borders.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "measure/posed_scene.h"
#include "measure/test_poses.h"
#include "poselod/offline/welded_mesh.h"
#include "procedural/character_parts.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

const tinygltf::Model& character(CharacterParts* parts) {
  static CharacterParts p;
  static const tinygltf::Model m = [] {
    tinygltf::Model out;
    std::string error;
    REQUIRE(make_parts_character(FigureOptions{40, 2}, 40, &out, &p, &error));
    return out;
  }();
  *parts = p;
  return m;
}

int mesh_named(const tinygltf::Model& m, const std::string& name) {
  for (size_t i = 0; i < m.meshes.size(); ++i)
    if (m.meshes[i].name == name) return int(i);
  return -1;
}

int node_of_mesh(const tinygltf::Model& m, int mesh) {
  for (size_t n = 0; n < m.nodes.size(); ++n)
    if (m.nodes[n].mesh == mesh) return int(n);
  return -1;
}

int parent_of(const tinygltf::Model& m, int node) {
  for (size_t n = 0; n < m.nodes.size(); ++n)
    for (int c : m.nodes[n].children)
      if (c == node) return int(n);
  return -1;
}

size_t border_edges(const SkinnedMesh& g) { return weld_mesh(g).border_edges.size() / 2; }

}  // namespace

TEST_CASE("make_parts_character builds a body in pieces with eyes, teeth, hair cards, shells and props",
          "[tools][procedural][budget]") {
  CharacterParts parts;
  const tinygltf::Model& m = character(&parts);
  CHECK(parts.body.size() >= 20);
  CHECK(parts.closed.size() == 14);
  CHECK(parts.cards.size() == 1);
  CHECK(parts.rigid == std::vector<std::string>{"helmet", "sword"});
  const ImportedScene scene = test::import_model(m);
  REQUIRE(scene.meshes.size() == parts.body.size() + 17);
  std::map<std::string, const MeshSource*> by_name;
  for (const MeshSource& s : scene.meshes) by_name[m.meshes[size_t(s.mesh)].name] = &s;
  // The closed parts and the props have no open border.
  for (const std::vector<std::string>* group : {&parts.closed, &parts.rigid}) {
    for (const std::string& name : *group) {
      CAPTURE(name);
      REQUIRE(by_name.count(name));
      CHECK(border_edges(by_name[name]->geometry) == 0);
      CHECK(by_name[name]->geometry.triangle_count() >= 12);
    }
  }
  // The cards are two-sided: each side its own vertices (at the same positions), the back's
  // triangles reversed; the weld keeps the sides apart, each a strip with open borders.
  const SkinnedMesh& cards = by_name["hair_cards"]->geometry;
  const WeldedMesh welded_cards = weld_mesh(cards);
  CHECK(welded_cards.point_count == cards.vertex_count());
  CHECK(welded_cards.border_edge_triangle.size() == 16 * 2 * 10);  // 10 border edges per side
  CHECK(cards.triangle_count() == 16 * 2 * 8);
  // Skinned parts to one joint with weight 1; the props static, parented to Head and RightHand.
  for (const std::string& name : parts.closed) CHECK(by_name[name]->skin == 0);
  for (const std::string& name : parts.rigid) CHECK(by_name[name]->skin < 0);
  const int helmet = node_of_mesh(m, mesh_named(m, "helmet")), sword = node_of_mesh(m, mesh_named(m, "sword"));
  CHECK(m.nodes[size_t(parent_of(m, helmet))].name == "Head");
  CHECK(m.nodes[size_t(parent_of(m, sword))].name == "RightHand");
  // In the bind pose the helmet sits over the head and the sword starts at the hand.
  TestPose bind;
  bind.bind = true;
  const PosedGeometry g = pose_scene(scene, bind);
  double helmet_low = HUGE_VAL, sword_x = 0;
  size_t sword_n = 0;
  for (size_t t = 0; t < g.triangle_count(); ++t) {
    const std::string& name = m.meshes[size_t(scene.meshes[g.triangle_mesh[t]].mesh)].name;
    for (int c = 0; c < 3; ++c) {
      const float* p = &g.positions[size_t(g.indices[t * 3 + size_t(c)]) * 3];
      if (name == "helmet") helmet_low = std::min(helmet_low, double(p[1]));
      if (name == "sword") sword_x += p[0], ++sword_n;
    }
  }
  CHECK(helmet_low == Approx(1.74).margin(0.01));
  CHECK(sword_x / double(sword_n) == Approx(-0.76).margin(0.01));
  // The body's pieces meet: shared borders between them only.
  const SharedBorders borders = find_shared_borders(scene);
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const std::string& name = m.meshes[size_t(scene.meshes[i].mesh)].name;
    const bool body = std::find(parts.body.begin(), parts.body.end(), name) != parts.body.end();
    CAPTURE(name);
    CHECK((borders.counts[i] > 0) == body);
  }
}

TEST_CASE("bake: a character of parts keeps every part, its props static on their joints",
          "[tools][bake][budget]") {
  CharacterParts parts;
  const tinygltf::Model& m = character(&parts);
  const std::string dir = test::temp_dir("character_parts");
  std::string error, output;
  REQUIRE(save_gltf(m, dir + "/in.glb", &error));
  const ImportedScene source = test::import_model(m);
  for (const char* ratio : {"0.1", "0.03"}) {
    CAPTURE(ratio);
    const std::string out = dir + "/out_" + ratio + ".glb";
    // --keep-pieces: every part is written (leaving small pieces out has its own test below).
    REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", out, "--ratio", ratio, "--keep-pieces", "--quiet",
                               "--report", out + ".json"},
                              &output) == 0);
    const tinygltf::Model baked = test::load_model(out);
    REQUIRE(baked.meshes.size() == m.meshes.size());
    REQUIRE(baked.nodes.size() == m.nodes.size());
    for (size_t n = 0; n < m.nodes.size(); ++n) {
      CHECK(baked.nodes[n].mesh == m.nodes[n].mesh);
      CHECK(baked.nodes[n].skin == m.nodes[n].skin);
      CHECK(baked.nodes[n].children == m.nodes[n].children);
    }
    const ImportedScene result = test::import_model(baked);
    REQUIRE(result.meshes.size() == source.meshes.size());
    size_t triangles = 0;
    for (size_t i = 0; i < result.meshes.size(); ++i) {
      CAPTURE(m.meshes[size_t(result.meshes[i].mesh)].name);
      CHECK(result.meshes[i].geometry.triangle_count() > 0);
      CHECK(result.meshes[i].geometry.triangle_count() <= source.meshes[i].geometry.triangle_count());
      triangles += result.meshes[i].geometry.triangle_count();
    }
    const nlohmann::json r = nlohmann::json::parse(test::read_file(out + ".json"));
    CHECK(r["triangles"]["after"] == triangles);
    // The two-sided cards simplify like any sheet (flat strips: both sides to a quad per card).
    for (const auto& mesh : r["meshes"])
      if (mesh["name"] == "hair_cards") {
        CHECK(mesh["locked_points"] == 0);
        CHECK(mesh["triangles"]["after"].get<size_t>() <= 16 * 2 * 2);
      }
    const size_t target = r["budget"]["target_triangles"].get<size_t>();
    if (r["budget"]["reached_target"] == true) {
      CHECK(triangles <= target);
      CHECK(double(triangles) >= 0.98 * double(target));
    } else {
      // Short of the target: the warning names what holds the triangles.
      bool named = false;
      for (const auto& w : r["warnings"]) named |= w.get<std::string>().find("stopped at") != std::string::npos;
      CHECK(named);
    }
    // Every mesh reports why it is at its level.
    for (const auto& mesh : r["meshes"]) CHECK_FALSE(mesh["stop"].get<std::string>().empty());
  }
}

TEST_CASE("bake: small closed pieces are left out only when that costs less than the character's error",
          "[tools][bake][budget]") {
  CharacterParts parts;
  const tinygltf::Model& m = character(&parts);
  const std::string dir = test::temp_dir("character_parts_removed");
  std::string error, output;
  REQUIRE(save_gltf(m, dir + "/in.glb", &error));
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--ratio", "0.01", "--report",
                             dir + "/out.json"},
                            &output) == 0);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/out.json"));
  std::vector<std::string> removed;
  double end_error = 0;  // the largest error of a mesh kept
  for (const auto& mesh : r["meshes"]) {
    if (mesh.value("removed", false)) {
      removed.push_back(mesh["name"]);
      CHECK(mesh["stop"] == "removed");
      CHECK(mesh["triangles"]["after"] == 0);
    } else {
      end_error = std::max(end_error, mesh["error"].get<double>());
    }
  }
  REQUIRE_FALSE(removed.empty());
  for (const auto& mesh : r["meshes"])
    if (mesh.value("removed", false)) CHECK(mesh["removal_error"].get<double>() <= end_error);
  for (const std::string& name : removed) {
    CAPTURE(name);
    CHECK(std::find(parts.closed.begin(), parts.closed.end(), name) != parts.closed.end());  // closed pieces only
  }
  CHECK(output.find("small closed piece") != std::string::npos);
  CHECK(output.find("--keep-pieces keeps them") != std::string::npos);
  // In the file: the meshes are gone, their nodes stay without mesh or skin, the rest is whole.
  const tinygltf::Model out = test::load_model(dir + "/out.glb");
  CHECK(out.meshes.size() + removed.size() == m.meshes.size());
  REQUIRE(out.nodes.size() == m.nodes.size());
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const int mesh = m.nodes[n].mesh;
    if (mesh < 0) continue;
    const std::string& name = m.meshes[size_t(mesh)].name;
    CAPTURE(name);
    const bool gone = std::find(removed.begin(), removed.end(), name) != removed.end();
    if (gone) {
      CHECK(out.nodes[n].mesh == -1);
      CHECK(out.nodes[n].skin == -1);
    } else {
      REQUIRE(out.nodes[n].mesh >= 0);
      CHECK(out.meshes[size_t(out.nodes[n].mesh)].name == name);
      CHECK(out.nodes[n].skin == m.nodes[n].skin);
    }
  }
  // --keep-pieces: nothing left out.
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/kept.glb", "--ratio", "0.01", "--keep-pieces",
                             "--quiet", "--report", dir + "/kept.json"},
                            &output) == 0);
  const nlohmann::json k = nlohmann::json::parse(test::read_file(dir + "/kept.json"));
  for (const auto& mesh : k["meshes"]) CHECK_FALSE(mesh.contains("removed"));
  CHECK(test::load_model(dir + "/kept.glb").meshes.size() == m.meshes.size());
}

TEST_CASE("bake: a LOD chain leaves small closed pieces out of the levels whose error passes their size",
          "[tools][bake][budget][lod]") {
  CharacterParts parts;
  const tinygltf::Model& m = character(&parts);
  const std::string dir = test::temp_dir("character_parts_lod_removed");
  std::string error, output;
  REQUIRE(save_gltf(m, dir + "/in.glb", &error));
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/chain.glb", "--lods", "0.1,0.01,0.005",
                             "--report", dir + "/chain.json"},
                            &output) == 0);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/chain.json"));
  const tinygltf::Model out = test::load_model(dir + "/chain.glb");
  // Per level: the largest error of a mesh drawn there.
  std::vector<double> level_error(4, 0.0);
  for (const auto& mesh : r["meshes"])
    for (const auto& lod : mesh["lods"])
      if (!lod.value("removed", false)) {
        const size_t k = lod["level"];
        level_error[k] = std::max(level_error[k], lod["error"].get<double>() * mesh["error_scale"].get<double>());
      }
  std::vector<std::string> removed;
  for (const auto& mesh : r["meshes"]) {
    const std::string name = mesh["name"];
    CAPTURE(name);
    bool gone = false;
    double previous = 0;
    for (const auto& lod : mesh["lods"]) {
      const double e = lod["error"];
      CHECK(e >= previous);  // the errors never decrease towards the coarse end
      previous = e;
      if (!lod.value("removed", false)) {
        CHECK_FALSE(gone);  // once left out, left out at every coarser level
        continue;
      }
      gone = true;
      CHECK(lod["triangles"] == 0);
      // Left out only where not drawing it costs less than the level's error elsewhere.
      CHECK(mesh["removal_error"].get<double>() <= level_error[lod["level"].get<size_t>()] * (1 + 1e-6));
      CHECK(std::find(parts.closed.begin(), parts.closed.end(), name) != parts.closed.end());
    }
    if (gone) removed.push_back(name);
  }
  REQUIRE_FALSE(removed.empty());
  CHECK(output.find("left out (a small closed piece") != std::string::npos);
  // In the file: the piece's chain has a level node that draws nothing (no mesh, no skin), and
  // the finer levels are drawn.
  for (const std::string& name : removed) {
    CAPTURE(name);
    const int node = node_of_mesh(out, mesh_named(out, name));
    REQUIRE(node >= 0);
    const tinygltf::Value& ids = out.nodes[size_t(node)].extensions.at("MSFT_lod").Get("ids");
    REQUIRE(ids.ArrayLen() >= 1);
    const int last = ids.Get(int(ids.ArrayLen()) - 1).GetNumberAsInt();
    CHECK(out.nodes[size_t(last)].mesh == -1);
    CHECK(out.nodes[size_t(last)].skin == -1);
    if (ids.ArrayLen() > 1) CHECK(out.nodes[size_t(ids.Get(0).GetNumberAsInt())].mesh >= 0);
  }
  // --keep-pieces: every level draws every mesh.
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/kept.glb", "--lods", "0.1,0.01,0.005",
                             "--keep-pieces", "--quiet", "--report", dir + "/kept.json"},
                            &output) == 0);
  const nlohmann::json k = nlohmann::json::parse(test::read_file(dir + "/kept.json"));
  for (const auto& mesh : k["meshes"])
    for (const auto& lod : mesh["lods"]) CHECK_FALSE(lod.contains("removed"));
}

TEST_CASE("measure: a static prop under a joint moves rigidly with it in every pose", "[tools][measure][budget]") {
  CharacterParts parts;
  const ImportedScene scene = test::import_model(character(&parts));
  const AnimationClip& walk = scene.clips[0];
  std::vector<TestPose> poses;
  TestPose bind;
  bind.bind = true;
  poses.push_back(bind);
  for (double t : {0.2, 0.45, 0.7}) poses.push_back(clip_pose(scene, walk, t * walk.duration()));
  // The sword's vertices: their distances to each other stay (rigid), and the hand moves them.
  std::vector<std::vector<double>> sword;
  for (const TestPose& pose : poses) {
    const PosedGeometry g = pose_scene(scene, pose);
    std::vector<double> p;
    std::vector<uint8_t> seen(g.positions.size() / 3, 0);
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
      if (scene.meshes[i].skin >= 0) continue;
      if (scene.skeleton.nodes[size_t(scene.meshes[i].node)].name != "sword") continue;
      for (size_t t = 0; t < g.triangle_count(); ++t)
        if (g.triangle_mesh[t] == i)
          for (int c = 0; c < 3; ++c) {
            const uint32_t v = g.indices[t * 3 + size_t(c)];
            if (seen[v]) continue;
            seen[v] = 1;
            p.insert(p.end(), {g.positions[v * 3], g.positions[v * 3 + 1], g.positions[v * 3 + 2]});
          }
    }
    sword.push_back(p);
  }
  REQUIRE(sword[0].size() >= 3 * 8);
  double moved = 0, stretched = 0;
  for (size_t k = 1; k < sword.size(); ++k) {
    REQUIRE(sword[k].size() == sword[0].size());
    for (size_t a = 0; a < sword[0].size(); a += 3) {
      moved = std::max(moved, std::hypot(sword[k][a] - sword[0][a], sword[k][a + 1] - sword[0][a + 1], sword[k][a + 2] - sword[0][a + 2]));
      for (size_t b = a + 3; b < sword[0].size(); b += 3) {
        const double d0 = std::hypot(sword[0][a] - sword[0][b], sword[0][a + 1] - sword[0][b + 1], sword[0][a + 2] - sword[0][b + 2]);
        const double dk = std::hypot(sword[k][a] - sword[k][b], sword[k][a + 1] - sword[k][b + 1], sword[k][a + 2] - sword[k][b + 2]);
        stretched = std::max(stretched, std::fabs(dk - d0));
      }
    }
  }
  CHECK(moved > 0.05);        // the walk swings the arm
  CHECK(stretched < 1e-4);    // rigidly
}
