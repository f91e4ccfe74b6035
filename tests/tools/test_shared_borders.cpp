// SPDX-License-Identifier: MIT
// Pieces of one character that meet along open borders (a body exported as separate meshes)
// stay joined at every level: the bake locks the borders they share (tools/bake/shared_borders.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/shared_borders.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "procedural/piece_split.h"
#include "procedural/procedural_rig.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

using Position = std::tuple<float, float, float>;

ImportedScene import(const tinygltf::Model& m) {
  ImportedScene scene;
  std::string error;
  REQUIRE(import_scene(m, &scene, &error));
  return scene;
}

// The figure cut into a piece per dominant joint, every piece its own mesh.
tinygltf::Model figure_in_pieces(size_t* pieces) {
  tinygltf::Model m = test::rig_model(make_figure(FigureOptions{40, 2}));
  std::string error;
  REQUIRE(split_mesh_by_joint(&m, m.scenes[0].nodes.empty() ? 0 : [&] {
    for (size_t n = 0; n < m.nodes.size(); ++n)
      if (m.nodes[n].mesh >= 0) return int(n);
    return 0;
  }(), 40, pieces, &error));
  return m;
}

}  // namespace

TEST_CASE("split_mesh_by_joint cuts the figure into pieces that meet along open borders", "[tools][budget][borders]") {
  const tinygltf::Model whole = test::rig_model(make_figure(FigureOptions{40, 2}));
  size_t pieces = 0;
  const tinygltf::Model m = figure_in_pieces(&pieces);
  CHECK(pieces >= 12);
  CHECK(m.meshes.size() == pieces);
  size_t triangles = 0;
  for (size_t i = 0; i < m.meshes.size(); ++i) triangles += test::mesh_triangles(m, int(i));
  CHECK(triangles == test::mesh_triangles(whole, 0));
  const SharedBorders borders = find_shared_borders(import(m));
  size_t with_shared = 0;
  for (size_t c : borders.counts) with_shared += c > 0;
  CHECK(with_shared == pieces);  // every piece meets another
  // The whole figure has no border, so nothing is shared with itself.
  const SharedBorders one = find_shared_borders(import(whole));
  CHECK(one.counts == std::vector<size_t>{0});
}

TEST_CASE("bake: pieces that meet stay joined at every level, in every pose", "[tools][bake][budget][borders]") {
  size_t pieces = 0;
  const tinygltf::Model in = figure_in_pieces(&pieces);
  const ImportedScene source = import(in);
  const SharedBorders borders = find_shared_borders(source);
  const std::string dir = test::temp_dir("shared_borders");
  std::string error, output;
  REQUIRE(save_gltf(in, dir + "/in.glb", &error));
  double diagonal = 0;
  {
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (const MeshSource& s : source.meshes)
      for (size_t v = 0; v < s.geometry.vertex_count(); ++v) {
        const double p[3] = {s.geometry.x[v], s.geometry.y[v], s.geometry.z[v]};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
      }
    diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
  }
  for (const char* ratio : {"0.1", "0.02"}) {
    CAPTURE(ratio);
    const std::string out = dir + "/out_" + ratio + ".glb";
    REQUIRE(test::run_poselod({"bake", dir + "/in.glb", "-o", out, "--ratio", ratio, "--quiet", "--report", out + ".json"},
                              &output) == 0);
    const nlohmann::json report = nlohmann::json::parse(test::read_file(out + ".json"));
    for (size_t i = 0; i < pieces; ++i) CHECK(report["meshes"][i]["shared_border_vertices"] == borders.counts[i]);
    tinygltf::Model baked;
    std::vector<std::string> warnings;
    REQUIRE(load_gltf(out, &baked, &error, &warnings));
    const ImportedScene result = import(baked);
    REQUIRE(result.meshes.size() == pieces);
    // In the bind pose and in frames of the clip: every shared border vertex is still in each
    // piece that had it, and the pieces' copies are skinned to the same place.
    std::vector<SkinningPoses> poses = {SkinningPoses::make_bind_pose(result.skeleton.skins[0].joints.size())};
    for (double t : {0.25, 0.5, 0.75})
      poses.push_back(test::pose_from_clip(result.skeleton, result.clips[0], t * result.clips[0].duration()));
    size_t compared = 0;
    double worst = 0;
    for (const SkinningPoses& pose : poses) {
      std::vector<std::map<Position, std::vector<double>>> posed(pieces);
      for (size_t i = 0; i < pieces; ++i) {
        const SkinnedMesh& g = result.meshes[i].geometry;
        const std::vector<double> p = test::skin(g, pose);
        for (size_t v = 0; v < g.vertex_count(); ++v) posed[i][{g.x[v], g.y[v], g.z[v]}] = {p[v * 3], p[v * 3 + 1], p[v * 3 + 2]};
      }
      std::map<Position, std::vector<double>> first;  // where the first piece with it draws each shared vertex
      for (size_t i = 0; i < pieces; ++i) {
        const SkinnedMesh& g = source.meshes[i].geometry;
        for (size_t v = 0; v < g.vertex_count(); ++v) {
          if (!borders.locked[i][v]) continue;
          const Position key{g.x[v], g.y[v], g.z[v]};
          const auto it = posed[i].find(key);
          REQUIRE(it != posed[i].end());  // kept
          const auto seen = first.emplace(key, it->second);
          if (seen.second) continue;
          double d = 0;
          for (int k = 0; k < 3; ++k) d += (seen.first->second[k] - it->second[k]) * (seen.first->second[k] - it->second[k]);
          worst = std::max(worst, std::sqrt(d));
          ++compared;
        }
      }
    }
    CHECK(compared > 100);
    CHECK(worst <= 1e-6 * diagonal);
  }
}
