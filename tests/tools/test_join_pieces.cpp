// SPDX-License-Identifier: MIT
// Joining the pieces of a character for the bake (tools/bake/join_pieces.h): which meshes join,
// what the joined mesh locks, and that cutting a joined mesh gives every piece back.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "bake/join_pieces.h"
#include "bake/shared_borders.h"
#include "gltf/gltf_import.h"
#include "procedural/procedural_rig.h"
#include "gltf/gltf_io.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {


void check_same(const SkinnedMesh& a, const SkinnedMesh& b) {
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.z == b.z);
  REQUIRE(a.influence_count == b.influence_count);
  CHECK(a.joint_count == b.joint_count);
  for (uint32_t s = 0; s < a.influence_count; ++s) {
    CHECK(a.joints[s] == b.joints[s]);
    CHECK(a.weights[s] == b.weights[s]);
  }
  REQUIRE(a.attributes.size() == b.attributes.size());
  for (size_t k = 0; k < a.attributes.size(); ++k) {
    CHECK(a.attributes[k].name == b.attributes[k].name);
    CHECK(a.attributes[k].values == b.attributes[k].values);
  }
  CHECK(a.indices == b.indices);
  CHECK(a.materials == b.materials);
}

}  // namespace

TEST_CASE("join_pieces joins the pieces of one skin that meet, and cutting the joined mesh gives them back",
          "[tools][budget][borders]") {
  size_t pieces = 0;
  const tinygltf::Model m = test::figure_in_pieces(&pieces);
  ImportedScene scene = test::import_model(m);
  const ImportedScene original = test::import_model(m);
  SharedBorders borders = find_shared_borders(scene);
  JoinedPieces joins;
  REQUIRE(join_pieces(&scene, &borders, &joins));
  REQUIRE(scene.meshes.size() == 1);  // every piece meets another: one mesh
  REQUIRE(joins.members.size() == 1);
  REQUIRE(joins.members[0].size() == pieces);
  REQUIRE(joins.file.meshes.size() == pieces);
  const SkinnedMesh& joined = scene.meshes[0].geometry;
  CHECK(joined.triangle_count() == original.triangle_count());
  CHECK(scene.meshes[0].slots.size() == pieces);
  CHECK(bake_mesh_name(m, scene, joins, 0).rfind(m.meshes[0].name + " + " + m.meshes[1].name, 0) == 0);
  // The shared borders welded: nothing left on an open border, so nothing locked for them; each
  // piece's largest triangle is locked (3 vertices each at least).
  CHECK(borders.counts == std::vector<size_t>{0});
  const std::vector<uint8_t> open = open_border_vertices(joined);
  CHECK(std::count(open.begin(), open.end(), 1) == 0);
  CHECK(size_t(std::count(borders.locked[0].begin(), borders.locked[0].end(), 1)) >= 3 * pieces);
  // Cut back: every piece exactly as imported.
  const std::vector<SkinnedMesh> cut = split_joined(joined, joins, 0);
  REQUIRE(cut.size() == pieces);
  for (size_t i = 0; i < pieces; ++i) {
    CAPTURE(i);
    check_same(cut[i], original.meshes[i].geometry);
  }
}

TEST_CASE("join_pieces leaves apart the meshes that cannot share one vertex layout or space",
          "[tools][budget][borders]") {
  size_t pieces = 0;
  tinygltf::Model m = test::figure_in_pieces(&pieces);
  // Piece 1 without its UVs: another layout; it stays a mesh of its own, its shared border locked.
  for (tinygltf::Primitive& p : m.meshes[1].primitives) p.attributes.erase("TEXCOORD_0");
  ImportedScene scene = test::import_model(m);
  SharedBorders borders = find_shared_borders(scene);
  const size_t piece1_border = borders.counts[1];
  REQUIRE(piece1_border > 0);
  JoinedPieces joins;
  REQUIRE(join_pieces(&scene, &borders, &joins));
  size_t alone = 0;
  for (size_t k = 0; k < joins.members.size(); ++k)
    if (joins.members[k] == std::vector<uint32_t>{1}) {
      alone = k;
      CHECK(borders.counts[k] == piece1_border);
    }
  REQUIRE(alone > 0);
  // The pieces it separated from the rest are joined among themselves.
  size_t members = 0;
  for (const auto& g : joins.members) members += g.size();
  CHECK(members == pieces);
  CHECK(joins.members.size() < pieces);

  // A whole figure: nothing to join, nothing changed.
  ImportedScene whole = test::import_model(test::rig_model(make_figure(FigureOptions{40, 2})));
  SharedBorders none = find_shared_borders(whole);
  JoinedPieces nothing;
  CHECK_FALSE(join_pieces(&whole, &none, &nothing));
  CHECK_FALSE(nothing.joined());
  CHECK(whole.meshes.size() == 1);
}

TEST_CASE("bake: joined pieces and a piece left apart are written back as the file's meshes",
          "[tools][bake][budget][borders]") {
  size_t pieces = 0;
  tinygltf::Model m = test::figure_in_pieces(&pieces);
  for (tinygltf::Primitive& p : m.meshes[1].primitives) p.attributes.erase("TEXCOORD_0");
  const std::string dir = test::temp_dir("join_pieces_bake");
  std::string error, output;
  REQUIRE(save_gltf(m, dir + "/in.glb", &error));
  REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", dir + "/out.glb", "--ratio", "0.1", "--quiet", "--report",
                             dir + "/r.json"},
                            &output) == 0);
  const tinygltf::Model out = test::load_model(dir + "/out.glb");
  REQUIRE(out.meshes.size() == m.meshes.size());
  size_t triangles = 0;
  for (size_t i = 0; i < m.meshes.size(); ++i) {
    CAPTURE(i);
    CHECK(out.meshes[i].name == m.meshes[i].name);
    REQUIRE(out.meshes[i].primitives.size() == m.meshes[i].primitives.size());
    std::set<std::string> a, b;
    for (const auto& [name, accessor] : m.meshes[i].primitives[0].attributes) a.insert(name);
    for (const auto& [name, accessor] : out.meshes[i].primitives[0].attributes) b.insert(name);
    CHECK(a == b);  // each piece keeps its own attributes
    const size_t t = test::mesh_triangles(out, int(i));
    CHECK(t > 0);
    CHECK(t < test::mesh_triangles(m, int(i)));
    triangles += t;
  }
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    CHECK(out.nodes[n].mesh == m.nodes[n].mesh);
    CHECK(out.nodes[n].skin == m.nodes[n].skin);
  }
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["triangles"]["after"] == triangles);
  CHECK(r["budget"]["reached_target"] == true);
  // The piece left apart is reported on its own with its locked border; the others as joined.
  size_t listed = 0;
  bool alone = false;
  for (const auto& mesh : r["meshes"]) {
    if (mesh.contains("pieces")) {
      listed += mesh["pieces"].size();
      continue;
    }
    ++listed;
    if (mesh["name"] != m.meshes[1].name) continue;
    alone = true;
    CHECK(mesh["shared_border_vertices"].get<size_t>() > 0);
  }
  CHECK(alone);
  CHECK(listed == pieces);
}
