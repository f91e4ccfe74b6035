// SPDX-License-Identifier: MIT
// The bake's error ceiling (tools/bake/character_budget.h, choose_ceiling): by default no collapse
// costs more than a fraction of the character's size, so a mesh with a part that cannot be
// simplified stops short, saying why, instead of collapsing its other limbs away.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/bake_command.h"
#include "gltf/gltf_io.h"
#include "procedural/procedural_rig.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

// The figure without its skin (one static mesh) whose head cannot be simplified: every head
// corner gets a UV of its own, so each head point has a wedge per triangle and is locked.
tinygltf::Model figure_with_locked_head() {
  tinygltf::Model m = test::rig_model(make_figure(FigureOptions{40, 2}));
  for (tinygltf::Node& n : m.nodes) n.skin = -1;
  m.skins.clear();
  for (tinygltf::Mesh& mesh : m.meshes)
    for (tinygltf::Primitive& p : mesh.primitives) p.attributes.erase("JOINTS_0"), p.attributes.erase("WEIGHTS_0");
  test::expand_indices(&m);  // one vertex per corner (identical corners weld again in the bake)
  tinygltf::Primitive& p = m.meshes[0].primitives[0];
  const std::vector<float> pos = test::accessor_values(m, p.attributes.at("POSITION"));
  std::vector<float> uv = test::accessor_values(m, p.attributes.at("TEXCOORD_0"));
  float top = -HUGE_VALF, bottom = HUGE_VALF;
  for (size_t v = 0; v < pos.size() / 3; ++v) top = std::max(top, pos[v * 3 + 1]), bottom = std::min(bottom, pos[v * 3 + 1]);
  const float neck = top - 0.12f * (top - bottom);
  for (size_t t = 0; t < pos.size() / 9; ++t) {
    bool head = true;
    for (size_t c = 0; c < 3; ++c) head &= pos[(t * 3 + c) * 3 + 1] > neck;
    if (!head) continue;
    for (size_t c = 0; c < 3; ++c) {
      uv[(t * 3 + c) * 2] = 10.0f + float(t);  // a UV no other corner has
      uv[(t * 3 + c) * 2 + 1] = float(c);
    }
  }
  const tinygltf::Accessor& a = m.accessors[size_t(p.attributes.at("TEXCOORD_0"))];
  p.attributes["TEXCOORD_0"] = test::add_accessor(&m, uv, a.type, a.componentType, a.normalized);
  return m;
}

// The bind-pose Hausdorff distance of `candidate` to `reference`, as a fraction of the diagonal.
double hausdorff(const std::string& reference, const std::string& candidate, const std::string& json) {
  std::string output;
  REQUIRE(test::run_poselod({"measure", reference, candidate, "--json", json, "--quiet"}, &output) == 0);
  return nlohmann::json::parse(test::read_file(json))["aggregate"]["hausdorff_max_rel"].get<double>();
}

}  // namespace

TEST_CASE("bake: the default error ceiling stops a mesh short instead of collapsing its limbs away",
          "[tools][bake][budget]") {
  const std::string dir = test::temp_dir("error_ceiling");
  std::string error, output;
  const std::string in = dir + "/in.glb";
  REQUIRE(save_gltf(figure_with_locked_head(), in, &error));

  // Default: the ceiling holds; the warning says what going on would cost and how to lift it.
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/def.glb", "--ratio", "0.02", "--report", dir + "/def.json"},
                            &output) == 0);
  const nlohmann::json def = nlohmann::json::parse(test::read_file(dir + "/def.json"));
  const double diagonal = def["budget"]["diagonal"].get<double>();
  CHECK(diagonal > 0);
  CHECK(def["budget"]["max_error"].get<double>() == Approx(kDefaultMaxErrorRelative * diagonal));
  CHECK(def["meshes"][0]["locked_points"].get<size_t>() > 100);  // the head
  CHECK(def["meshes"][0]["reached_target"] == false);
  CHECK(def["meshes"][0]["max_error"].get<double>() <= kDefaultMaxErrorRelative * diagonal);
  CHECK(output.find("the next collapse would cost an error of") != std::string::npos);
  CHECK(output.find("above the error ceiling") != std::string::npos);
  CHECK(output.find("--max-error inf lifts it") != std::string::npos);

  // Lifted: the body pays for the head, and the measured distance shows what is lost.
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/inf.glb", "--ratio", "0.02", "--max-error", "inf", "--report",
                             dir + "/inf.json", "--quiet"},
                            &output) == 0);
  const nlohmann::json inf = nlohmann::json::parse(test::read_file(dir + "/inf.json"));
  CHECK(inf["budget"]["max_error"].is_null());
  CHECK(inf["triangles"]["after"].get<size_t>() < def["triangles"]["after"].get<size_t>());
  CHECK(inf["meshes"][0]["max_error"].get<double>() > kDefaultMaxErrorRelative * diagonal);
  const double kept = hausdorff(in, dir + "/def.glb", dir + "/m_def.json");
  const double lost = hausdorff(in, dir + "/inf.glb", dir + "/m_inf.json");
  CAPTURE(kept, lost);
  CHECK(kept < lost);

  // A tighter relative ceiling stops sooner; the two ceiling options exclude each other.
  REQUIRE(test::run_poselod({"bake", in, "-o", dir + "/tight.glb", "--ratio", "0.02", "--max-error-relative", "0.005",
                             "--report", dir + "/tight.json", "--quiet"},
                            &output) == 0);
  const nlohmann::json tight = nlohmann::json::parse(test::read_file(dir + "/tight.json"));
  CHECK(tight["budget"]["max_error"].get<double>() == Approx(0.005 * diagonal));
  CHECK(tight["triangles"]["after"].get<size_t>() > def["triangles"]["after"].get<size_t>());
  CHECK(tight["meshes"][0]["max_error"].get<double>() <= 0.005 * diagonal);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/x.glb", "--max-error", "0.1", "--max-error-relative", "0.01"},
                          &output) == 2);
  CHECK(output.find("give one of them") != std::string::npos);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/x.glb", "--max-error-relative", "0"}, &output) == 2);
  CHECK(output.find("needs a positive number or inf") != std::string::npos);
  CHECK(test::run_poselod({"bake", in, "-o", dir + "/x.glb", "--max-error", "-1"}, &output) == 2);
  CHECK(output.find("needs a non-negative number or inf") != std::string::npos);
  CHECK_FALSE(test::file_exists(dir + "/x.glb"));
}
