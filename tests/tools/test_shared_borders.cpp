// SPDX-License-Identifier: MIT
// Pieces of one character that meet along open borders (a body exported as separate meshes)
// stay joined at every level of every output: under the character's budget the bake joins them
// and collapses both sides of a border together (tools/bake/join_pieces.h); with --per-mesh it
// locks the borders they share (tools/bake/shared_borders.h).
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
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/progressive_mesh.h"
#include "procedural/procedural_rig.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

using Position = std::tuple<float, float, float>;


// The pieces drawn together are closed, as the uncut figure is: every edge on the open border of
// one piece (two positions used by one of its triangles) lies on the border of another, and
// wherever pieces have a vertex at one bind position, every pose skins them to one place (within
// `tolerance`). Returns the number of such vertex pairs compared.
size_t check_closed(const std::vector<SkinnedMesh>& pieces, const std::vector<SkinningPoses>& poses, double tolerance) {
  using Edge = std::pair<Position, Position>;
  std::map<Edge, size_t> border;  // border edge -> pieces it borders
  for (const SkinnedMesh& g : pieces) {
    std::map<Edge, size_t> uses;
    for (size_t t = 0; t < g.triangle_count(); ++t)
      for (int c = 0; c < 3; ++c) {
        const uint32_t a = g.indices[t * 3 + size_t(c)], b = g.indices[t * 3 + size_t(c + 1) % 3];
        Position pa{g.x[a], g.y[a], g.z[a]}, pb{g.x[b], g.y[b], g.z[b]};
        if (pb < pa) std::swap(pa, pb);
        ++uses[{pa, pb}];
      }
    for (const auto& [e, n] : uses)
      if (n == 1) ++border[e];
  }
  size_t open = 0;
  for (const auto& [e, n] : border) open += n < 2;
  CHECK(open == 0);
  size_t compared = 0;
  double worst = 0;
  for (const SkinningPoses& pose : poses) {
    std::map<Position, std::vector<double>> first;  // where the first piece with it draws each position
    for (const SkinnedMesh& g : pieces) {
      const std::vector<double> p = test::skin(g, pose);
      for (size_t v = 0; v < g.vertex_count(); ++v) {
        const auto seen = first.emplace(Position{g.x[v], g.y[v], g.z[v]}, std::vector<double>{p[v * 3], p[v * 3 + 1], p[v * 3 + 2]});
        if (seen.second) continue;
        double d = 0;
        for (int k = 0; k < 3; ++k) d += (seen.first->second[size_t(k)] - p[v * 3 + size_t(k)]) * (seen.first->second[size_t(k)] - p[v * 3 + size_t(k)]);
        worst = std::max(worst, std::sqrt(d));
        ++compared;
      }
    }
  }
  CHECK(worst <= tolerance);
  return compared;
}

// The meshes the default scene draws, with each MSFT_lod base node showing its level `level`
// (0: the base meshes; a node with fewer levels, its repeated levels not written, shows its last).
std::vector<SkinnedMesh> drawn_level(tinygltf::Model m, size_t level) {
  if (level > 0)
    for (tinygltf::Node& n : m.nodes) {
      const auto it = n.extensions.find("MSFT_lod");
      if (it == n.extensions.end()) continue;
      const tinygltf::Value& ids = it->second.Get("ids");
      REQUIRE(ids.ArrayLen() >= 1);
      n.mesh = m.nodes[size_t(ids.Get(int(std::min(level, ids.ArrayLen()) - 1)).GetNumberAsInt())].mesh;
    }
  std::vector<SkinnedMesh> out;
  for (MeshSource& s : test::import_model(m).meshes) out.push_back(std::move(s.geometry));
  return out;
}

// Every stream mesh at `splits[i]` splits as a SkinnedMesh (positions and influences).
std::vector<SkinnedMesh> stream_level(const PlodDecoder& d, const std::vector<uint32_t>& splits) {
  std::vector<SkinnedMesh> out;
  for (uint32_t i = 0; i < d.mesh_count(); ++i) {
    const ProgressiveMeshView v = d.view(i);
    std::vector<uint32_t> indices(size_t(v.triangle_count()) * 3);
    std::vector<float> floats(size_t(v.vertex_count) * v.float_stride);
    std::vector<uint16_t> joints(size_t(v.vertex_count) * v.influence_count);
    std::vector<float> weights(joints.size());
    ProgressivePlayback p;
    REQUIRE(p.reset(v, {indices, floats, joints, weights}) == Status::kOk);
    p.set_split_count(splits[i]);
    SkinnedMesh g;
    g.influence_count = v.influence_count;
    g.joint_count = v.joint_count;
    for (uint32_t k = 0; k < p.vertex_count(); ++k) {
      g.x.push_back(floats[size_t(k) * v.float_stride]);
      g.y.push_back(floats[size_t(k) * v.float_stride + 1]);
      g.z.push_back(floats[size_t(k) * v.float_stride + 2]);
      for (uint32_t s = 0; s < v.influence_count; ++s) {
        g.joints[s].push_back(joints[size_t(k) * v.influence_count + s]);
        g.weights[s].push_back(weights[size_t(k) * v.influence_count + s]);
      }
    }
    for (uint32_t m = 0; m < v.material_count; ++m)
      for (uint32_t t = 0; t < p.material_triangle_count(m); ++t)
        for (int c = 0; c < 3; ++c) g.indices.push_back(indices[(size_t(v.material_offsets[m]) + t) * 3 + size_t(c)]);
    g.materials.assign(g.indices.size() / 3, 0);
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace

TEST_CASE("split_mesh_by_joint cuts the figure into pieces that meet along open borders", "[tools][budget][borders]") {
  const tinygltf::Model whole = test::rig_model(make_figure(FigureOptions{40, 2}));
  size_t pieces = 0;
  const tinygltf::Model m = test::figure_in_pieces(&pieces);
  CHECK(pieces >= 12);
  CHECK(m.meshes.size() == pieces);
  size_t triangles = 0;
  for (size_t i = 0; i < m.meshes.size(); ++i) triangles += test::mesh_triangles(m, int(i));
  CHECK(triangles == test::mesh_triangles(whole, 0));
  const SharedBorders borders = find_shared_borders(test::import_model(m));
  size_t with_shared = 0;
  for (size_t c : borders.counts) with_shared += c > 0;
  CHECK(with_shared == pieces);  // every piece meets another
  // The whole figure has no border, so nothing is shared with itself.
  const SharedBorders one = find_shared_borders(test::import_model(whole));
  CHECK(one.counts == std::vector<size_t>{0});
}

TEST_CASE("bake: pieces that meet stay joined at every level of every output, in every pose",
          "[tools][bake][budget][borders]") {
  size_t pieces = 0;
  const tinygltf::Model in = test::figure_in_pieces(&pieces);
  const ImportedScene source = test::import_model(in);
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
  // The bind pose and frames of the clip.
  std::vector<SkinningPoses> poses = {SkinningPoses::make_bind_pose(source.skeleton.skins[0].joints.size())};
  for (double t : {0.25, 0.5, 0.75})
    poses.push_back(test::pose_from_clip(source.skeleton, source.clips[0], t * source.clips[0].duration()));
  const double tolerance = 1e-6 * diagonal;
  CHECK(check_closed(drawn_level(in, 0), poses, tolerance) > 100);  // the cut figure itself

  std::map<std::string, size_t> locked_after;  // --per-mesh's triangles per ratio
  for (const bool per_mesh : {true, false}) {
    CAPTURE(per_mesh);
    const std::string tag = per_mesh ? "locked" : "joined";
    for (const char* ratio : {"0.1", "0.02"}) {
      CAPTURE(ratio);
      const std::string out = dir + "/" + tag + "_" + ratio + ".glb";
      std::vector<std::string> args = {"bake", dir + "/in.glb", "-o", out, "--ratio", ratio, "--quiet", "--report", out + ".json"};
      if (per_mesh) args.push_back("--per-mesh");
      REQUIRE(test::run_poselod(args, &output) == 0);
      const std::vector<SkinnedMesh> result = drawn_level(test::load_model(out), 0);
      REQUIRE(result.size() == pieces);  // every mesh kept, as its own mesh
      CHECK(check_closed(result, poses, tolerance) > 50);
      const nlohmann::json report = nlohmann::json::parse(test::read_file(out + ".json"));
      size_t after = 0;
      for (const MeshSource& s : test::import_model(test::load_model(out)).meshes) after += s.geometry.triangle_count();
      CHECK(report["triangles"]["after"] == after);
      if (per_mesh) {
        locked_after[ratio] = after;
        continue;
      }
      // Joined: one mesh in the report listing every piece, at the character's target.
      REQUIRE(report["meshes"].size() == 1);
      const nlohmann::json& joined = report["meshes"][0];
      REQUIRE(joined["pieces"].size() == pieces);
      size_t piece_sum = 0;
      for (size_t i = 0; i < pieces; ++i) {
        CHECK(joined["pieces"][i]["name"] == in.meshes[i].name);
        CHECK(joined["pieces"][i]["triangles"]["after"].get<size_t>() >= 1);
        piece_sum += joined["pieces"][i]["triangles"]["after"].get<size_t>();
      }
      CHECK(piece_sum == after);
      // Borders that collapse go further than locked ones: the target at 10%, and at 2% (151
      // triangles for 21 pieces, each keeping its largest triangle and the points where three
      // pieces meet) fewer triangles than with the borders locked.
      if (std::string(ratio) == "0.1") CHECK(report["budget"]["reached_target"] == true);
      CHECK(after < locked_after[ratio]);
    }
    // The LOD chain's levels and the stream's.
    const std::string out = dir + "/" + tag + "_chain.glb", stream = dir + "/" + tag + ".plod";
    std::vector<std::string> args = {"bake", dir + "/in.glb", "-o", out, "--lods", "0.3,0.05", "--stream", stream, "--quiet"};
    if (per_mesh) args.push_back("--per-mesh");
    REQUIRE(test::run_poselod(args, &output) == 0);
    const tinygltf::Model chain = test::load_model(out);
    for (size_t level = 1; level <= 2; ++level) {
      CAPTURE(level);
      const std::vector<SkinnedMesh> drawn = drawn_level(chain, level);
      REQUIRE(drawn.size() == pieces);
      CHECK(check_closed(drawn, poses, tolerance) > 0);
    }
    const std::string bytes = test::read_file(stream);
    PlodDecoder d;
    REQUIRE(d.feed(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()) == Status::kOk);
    REQUIRE(d.complete());
    if (!per_mesh) {
      // One stream mesh for the joined pieces, their primitives its materials.
      REQUIRE(d.mesh_count() == 1);
      CHECK(d.mesh_info(0).name.find(in.meshes[0].name + " + " + in.meshes[1].name) == 0);
      CHECK(d.view(0).material_count == pieces);
    }
    REQUIRE(d.mesh_count() >= 1);
    // Every level the table names (per-mesh: each mesh at its level of the same index).
    for (size_t l = 0; l < d.mesh_info(0).levels.size(); l += 3) {
      std::vector<uint32_t> splits;
      for (uint32_t i = 0; i < d.mesh_count(); ++i) {
        const std::vector<LevelError>& levels = d.mesh_info(i).levels;
        splits.push_back(levels[std::min(l, levels.size() - 1)].splits);
      }
      CAPTURE(l);
      check_closed(stream_level(d, splits), poses, tolerance);
    }
  }
}
