// SPDX-License-Identifier: MIT
// bake --lods (glTF LOD chain with MSFT_lod), bake --stream (.plod) and inspect.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "poselod/playback/lod_select.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/offline/plod_writer.h"
#include "procedural/procedural_gltf.h"
#include "procedural/procedural_rig.h"
#include "support/progressive_support.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

TEST_CASE("bake --lods writes a glTF LOD chain linked with MSFT_lod", "[tools][bake][lods]") {
  const std::string dir = test::temp_dir("bake_lods");
  const std::string in = test::write_figure(dir, 32);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/lods.glb", "--lods", "0.5,0.25,0.1,0.03", "--report",
                             dir + "/r.json", "--quiet"},
                            &output) == 0);
  const tinygltf::Model a = test::load_model(in), b = test::load_model(dir + "/lods.glb");
  REQUIRE(std::count(b.extensionsUsed.begin(), b.extensionsUsed.end(), "MSFT_lod") == 1);
  CHECK(std::count(b.extensionsRequired.begin(), b.extensionsRequired.end(), "MSFT_lod") == 0);
  // LOD0 is the input, unchanged: same nodes first, same mesh geometry.
  REQUIRE(b.nodes.size() == a.nodes.size() + 4);
  REQUIRE(b.meshes.size() == a.meshes.size() + 4);
  for (size_t n = 0; n < a.nodes.size(); ++n) CHECK(b.nodes[n].name == a.nodes[n].name);
  const size_t full = test::mesh_triangles(a, 0);
  CHECK(test::mesh_triangles(b, 0) == full);
  CHECK(b.accessors[size_t(b.meshes[0].primitives[0].attributes.at("POSITION"))].count ==
        a.accessors[size_t(a.meshes[0].primitives[0].attributes.at("POSITION"))].count);

  size_t base = a.nodes.size();
  for (size_t n = 0; n < a.nodes.size(); ++n) {
    const tinygltf::Node& node = b.nodes[n];
    if (node.mesh < 0) {
      CHECK(node.extensions.count("MSFT_lod") == 0);
      continue;
    }
    REQUIRE(node.extensions.count("MSFT_lod") == 1);
    const tinygltf::Value& ids = node.extensions.at("MSFT_lod").Get("ids");
    REQUIRE(ids.ArrayLen() == 4);
    const tinygltf::Value& cover = node.extras.Get("MSFT_screencoverage");
    REQUIRE(cover.ArrayLen() == 5);
    double previous = 1000.0;
    const double ratios[] = {0.5, 0.25, 0.1, 0.03};
    size_t previous_triangles = full;
    for (int k = 0; k < 4; ++k) {
      const int id = ids.Get(k).GetNumberAsInt();
      REQUIRE(id >= int(a.nodes.size()));
      REQUIRE(id < int(b.nodes.size()));
      CHECK(id == int(base++));
      const tinygltf::Node& lod = b.nodes[size_t(id)];
      CHECK(lod.skin == node.skin);  // one skeleton and skin for every level
      CHECK(lod.mesh >= int(a.meshes.size()));
      CHECK(lod.children.empty());
      const size_t t = test::mesh_triangles(b, lod.mesh);
      CHECK(t <= size_t(std::llround(ratios[k] * double(full))));
      CHECK(t >= size_t(0.9 * ratios[k] * double(full)));
      CHECK(t < previous_triangles);
      previous_triangles = t;
      // Skinned: joints and weights on every level.
      CHECK(b.meshes[size_t(lod.mesh)].primitives[0].attributes.count("JOINTS_0") == 1);
      CHECK(b.meshes[size_t(lod.mesh)].primitives[0].attributes.count("WEIGHTS_0") == 1);
      const double c = cover.Get(k).GetNumberAsDouble();
      CHECK(c > 0.0);
      CHECK(c <= previous);
      previous = c;
    }
    CHECK(cover.Get(4).GetNumberAsDouble() == 0.0);
  }
  // LOD nodes sit outside the hierarchy: loaders without MSFT_lod draw only LOD0.
  std::set<int> reachable;
  std::vector<int> stack(b.scenes[0].nodes.begin(), b.scenes[0].nodes.end());
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    reachable.insert(n);
    for (int c : b.nodes[size_t(n)].children) stack.push_back(c);
  }
  for (size_t n = a.nodes.size(); n < b.nodes.size(); ++n) CHECK(reachable.count(int(n)) == 0);
  // The chain imports as a valid skinned scene (LOD0 only), and the report gives each level's error.
  ImportedScene scene;
  std::string error;
  REQUIRE(import_scene(b, &scene, &error));
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  const nlohmann::json& lods = r["meshes"][0]["lods"];
  REQUIRE(lods.size() == 5);
  int mesh_node = -1;
  for (size_t n = 0; n < a.nodes.size(); ++n)
    if (b.nodes[n].mesh == 0) mesh_node = int(n);
  REQUIRE(mesh_node >= 0);
  for (size_t k = 1; k < 5; ++k) {
    CHECK(lods[k]["error"] >= lods[k - 1]["error"]);
    CHECK(lods[k]["triangles"] == test::mesh_triangles(b, b.nodes[a.nodes.size() + k - 1].mesh));
    // The coverage from which level k-1 is drawn is 2 R px / (e_k H): the share of the viewport
    // height the bounding sphere's diameter covers when level k's error is 1 pixel on a
    // 1080-pixel viewport (made non-increasing).
    const double radius = r["meshes"][0]["bounding_radius"], e = lods[k]["error"];
    const double c = 2.0 * radius * 1.0 / (e * 1080.0);
    CHECK(double(lods[k - 1]["min_screen_coverage"]) <= c * (1 + 1e-9));
    if (k == 1) CHECK(double(lods[0]["min_screen_coverage"]) == Approx(c));
    CHECK(double(lods[k]["min_screen_coverage"]) ==
          b.nodes[size_t(mesh_node)].extras.Get("MSFT_screencoverage").Get(int(k)).GetNumberAsDouble());
  }
  // Each level's measured error is also in the file, next to the coverages (0 for the full mesh).
  const tinygltf::Value& errors = b.nodes[size_t(mesh_node)].extras.Get("poselod_lod_errors");
  REQUIRE(errors.ArrayLen() == 5);
  for (size_t k = 0; k < 5; ++k) CHECK(errors.Get(int(k)).GetNumberAsDouble() == double(lods[k]["error"]));
  CHECK(errors.Get(0).GetNumberAsDouble() == 0.0);
  CHECK(errors.Get(4).GetNumberAsDouble() > 0.0);
}

TEST_CASE("bake --stream writes a .plod that decodes to the bake's progressive mesh", "[tools][bake][stream]") {
  const std::string dir = test::temp_dir("bake_stream");
  const std::string in = test::write_figure(dir, 32);
  std::string output;
  for (const char* threads : {"1", "2"})
    REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/t" + threads + ".glb", "--stream", dir + "/t" + threads + ".plod",
                               "--lods", "0.3,0.05", "--threads", threads, "--report", dir + "/r.json", "--quiet",
                               "--stream-chunk", "4096"},
                              &output) == 0);
  // Byte-identical for any thread count.
  const std::string bytes = test::read_file(dir + "/t1.plod");
  CHECK(bytes == test::read_file(dir + "/t2.plod"));
  CHECK(test::read_file(dir + "/t1.glb") == test::read_file(dir + "/t2.glb"));

  PlodDecoder d;
  REQUIRE(d.feed(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()) == Status::kOk);
  REQUIRE(d.complete());
  CHECK(d.chunks_received() > 20);  // small chunks
  const tinygltf::Model a = test::load_model(in);
  REQUIRE(d.skins().size() == a.skins.size());
  REQUIRE(d.skins()[0].joints.size() == a.skins[0].joints.size());
  for (size_t j = 0; j < a.skins[0].joints.size(); ++j)
    CHECK(d.skins()[0].joints[j] == a.nodes[size_t(a.skins[0].joints[j])].name);
  REQUIRE(d.mesh_count() == 1);
  const PlodMeshInfo& info = d.mesh_info(0);
  CHECK(info.name == a.meshes[0].name);
  CHECK(info.skin == 0);
  CHECK(info.triangle_count == test::mesh_triangles(a, 0));
  const ProgressiveMeshView v = d.view(0);
  REQUIRE(v.validate() == Status::kOk);
  CHECK(v.base_triangle_count() < 100);
  // The level table is the report's, measured, monotone, ending at the full mesh, each error with
  // the quantization's added (small: the 14-bit grid and 8-bit weights, over the sampled poses).
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  const nlohmann::json& levels = r["meshes"][0]["levels"];
  CHECK(info.quantization_error > 0);
  CHECK(info.quantization_error < 1e-3f * info.bounds[3]);
  REQUIRE(info.levels.size() == levels.size());
  for (size_t l = 0; l < info.levels.size(); ++l) {
    CHECK(info.levels[l].splits == levels[l]["splits"]);
    const double sum = float(levels[l]["error"]) + double(info.quantization_error);
    CHECK(info.levels[l].error >= sum);
    CHECK(info.levels[l].error <= sum * (1 + 1e-6));
  }
  CHECK(info.levels.back().splits == v.split_count);
  CHECK(info.levels.back().error == info.quantization_error);
  CHECK(info.levels.size() >= 15);
  // The LOD levels are measured levels of the same table.
  for (const auto& lod : r["meshes"][0]["lods"]) {
    if (lod["level"] == 0) continue;
    CHECK(std::any_of(info.levels.begin(), info.levels.end(), [&](const LevelError& e) {
      return e.triangles == lod["triangles"] && e.error >= float(lod["error"]) + info.quantization_error &&
             e.error <= (float(lod["error"]) + info.quantization_error) * (1 + 1e-6);
    }));
  }
  // Playback reaches every level the table names.
  std::vector<uint32_t> indices(size_t(v.triangle_count()) * 3);
  std::vector<float> floats(size_t(v.vertex_count) * v.float_stride);
  ProgressivePlayback p;
  REQUIRE(p.reset(v, {indices, floats, {}, {}}) == Status::kOk);
  for (const LevelError& e : info.levels) {
    p.set_split_count(e.splits);
    CHECK(p.triangle_count() == e.triangles);
  }
  // The stream inspects clean.
  REQUIRE(test::run_poselod({"inspect", dir + "/t1.plod"}, &output) == 0);
  CHECK(output.find("stream valid") != std::string::npos);
  CHECK(output.find("levels (pose-aware error") != std::string::npos);
  CHECK(output.find("splits (error)") != std::string::npos);  // SPLITS rows: their splits and error
  // ... read from the decompressed payloads: the first SPLITS row starts at split 0.
  const size_t row = output.find(" SPLITS ");
  REQUIRE(row != std::string::npos);
  const std::string first_row = output.substr(row, output.find('\n', row) - row);
  CHECK(first_row.find(" ok ") != std::string::npos);
  CHECK(first_row.find(" 0..") != std::string::npos);
  CHECK(output.find("uncompressed)") != std::string::npos);
  CHECK(output.find("bounding sphere over the sampled poses: centre (") != std::string::npos);
  CHECK(output.find(a.meshes[0].name) != std::string::npos);
}

TEST_CASE("bake --stream-*-bits choose the stream's quantization, and its error follows", "[tools][bake][stream]") {
  const std::string dir = test::temp_dir("bake_stream_bits");
  const std::string in = test::write_figure(dir, 16);
  std::string output;
  float error[2] = {0, 0};
  for (int coarse = 0; coarse < 2; ++coarse) {
    std::vector<std::string> args = {"bake", in, "-o", dir + "/o.glb", "--stream", dir + "/s.plod", "--quiet"};
    if (coarse) args.insert(args.end(), {"--stream-position-bits", "10", "--stream-normal-bits", "6", "--stream-attribute-bits", "8",
                                         "--stream-weight-bits", "8"});
    REQUIRE(test::run_poselod(args, &output) == 0);
    const std::string bytes = test::read_file(dir + "/s.plod");
    PlodDecoder d;
    REQUIRE(d.feed(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()) == Status::kOk);
    REQUIRE(d.complete());
    const PlodVertexCode& code = d.mesh_info(0).vertex_code;
    CHECK(code.position_bits == (coarse ? 10u : 14u));
    CHECK(code.weight_bits == (coarse ? 8u : 12u));
    for (const PlodAttributeCode& a : code.attributes) {
      if (a.encoding == PlodEncoding::kOctahedral || a.encoding == PlodEncoding::kOctahedralSign) CHECK(a.bits == (coarse ? 6 : 10));
      if (a.encoding == PlodEncoding::kGrid) CHECK(a.bits == (coarse ? 8 : 12));
    }
    error[coarse] = d.mesh_info(0).quantization_error;
    // The full mesh's level error is the quantization's.
    CHECK(d.mesh_info(0).levels.back().error == error[coarse]);
  }
  CHECK(error[1] > 4 * error[0]);  // a 16x coarser grid and 8-bit weights
}

TEST_CASE("inspect names what is wrong with a stream", "[tools][inspect]") {
  const std::string dir = test::temp_dir("inspect");
  const std::string in = test::write_figure(dir, 24);
  std::string output;
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--stream", dir + "/s.plod", "--quiet"}, &output) == 0);
  const std::string bytes = test::read_file(dir + "/s.plod");
  test::write_file(dir + "/cut.plod", bytes.substr(0, bytes.size() / 2));
  CHECK(test::run_poselod({"inspect", dir + "/cut.plod"}, &output) == 1);
  CHECK(output.find("truncated") != std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() / 3] = char(flipped[bytes.size() / 3] ^ 0x10);
  test::write_file(dir + "/flip.plod", flipped);
  CHECK(test::run_poselod({"inspect", dir + "/flip.plod"}, &output) == 1);
  CHECK(output.find("checksum") != std::string::npos);
  CHECK(output.find("MISMATCH") != std::string::npos);
  CHECK(test::run_poselod({"inspect", in}, &output) == 1);
  CHECK(output.find("not a .plod") != std::string::npos);
  CHECK(test::run_poselod({"inspect", dir + "/missing.plod"}, &output) == 1);
  CHECK(output.find("cannot open") != std::string::npos);
  CHECK(test::run_poselod({"inspect"}, &output) == 2);
  CHECK(test::run_poselod({"inspect", dir + "/s.plod", "--quiet"}, &output) == 0);
  CHECK(output.empty());
}

TEST_CASE("bake --lods and --stream reject bad usage and write nothing on failure", "[tools][bake][bad-input]") {
  const std::string dir = test::temp_dir("bake_lods_bad");
  const std::string in = test::write_figure(dir, 16);
  std::string output;
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--lods", "0.5,0.7"}, &output) == 2);
  CHECK(output.find("decreasing") != std::string::npos);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--lods", "1.5"}, &output) == 2);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--lods", "0.5,,0.1"}, &output) == 2);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--stream", dir + "/o.glb"}, &output) == 2);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--lod-pixels", "0"}, &output) == 2);
  for (const char* bad : {"--stream-position-bits=17", "--stream-normal-bits=1", "--stream-weight-bits=7",
                          "--stream-attribute-bits=0"}) {
    CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--stream", dir + "/s.plod", bad}, &output) == 2);
    CHECK(output.find(std::string(bad).substr(0, std::string(bad).find('='))) != std::string::npos);
    CHECK(output.find("needs an integer") != std::string::npos);
  }
  // The stream cannot be written: neither output appears.
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/o.glb", "--stream", dir + "/no/such/dir/s.plod"}, &output) == 1);
  CHECK(output.find("s.plod") != std::string::npos);
  CHECK(!test::file_exists(dir + "/o.glb"));
  for (const std::string& f : test::list_dir(dir)) CHECK(f.find(".tmp-") == std::string::npos);
}

TEST_CASE("The stream's bounding sphere holds the mesh in every sampled pose, and no more", "[tools][stream]") {
  const ProceduralRig figure = make_figure(FigureOptions{12, 1});
  const SkinningPoses poses = test::table_poses(figure, 8);
  const test::Baked b = test::bake(figure.mesh, poses, Method::kPose, Placement::kOptimal, 0);
  const std::array<float, 4> sphere = plod_bounds(b.data, &poses);
  const ProgressiveMeshData& d = b.data;
  const uint32_t stride = d.float_stride, slots = d.influence_count;
  REQUIRE(slots > 0);
  double farthest = 0;
  for (size_t v = 0; v < d.vertex_count; ++v) {
    const float* p = &d.vertex_floats[v * stride];
    for (size_t k = 0; k < poses.pose_count; ++k) {
      double m[12];  // skinned as glTF does: the weighted sum of the joints' matrices
      for (double& x : m) x = 0;
      for (uint32_t s = 0; s < slots; ++s)
        for (int e = 0; e < 12; ++e)
          m[e] += double(d.vertex_weights[v * slots + s]) * double(poses.matrix(k, d.vertex_joints[v * slots + s])[e]);
      double q[3];
      for (int r = 0; r < 3; ++r) q[r] = m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3] - sphere[r];
      farthest = std::max(farthest, std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
    }
  }
  CHECK(farthest <= double(sphere[3]) * (1 + 1e-6));
  CHECK(farthest >= double(sphere[3]) * 0.9);  // updates may reach a little further than the vertices
  // Static (no poses): around the positions as stored.
  const std::array<float, 4> still = plod_bounds(d, nullptr);
  CHECK(still[3] > 0);
  CHECK(still[3] != sphere[3]);  // the poses move the figure: another sphere
}
