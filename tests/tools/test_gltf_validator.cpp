// SPDX-License-Identifier: MIT
// Every glTF the tool writes passes the Khronos glTF-Validator (npm gltf-validator, installed into
// tests/validator by scripts/run-tests) with zero errors: one level per method, a .gltf (JSON with
// a data URI), a static mesh, a glTF LOD chain (MSFT_lod), and the shared characters when present.
// Skips with a message when node or the validator package is missing.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "gltf/gltf_io.h"
#include "procedural/character_parts.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

const std::string kValidatorDir = POSELOD_SOURCE_DIR "/tests/validator";

// Runs validate.mjs on the files; the exit code and everything it printed.
int validate(const std::vector<std::string>& files, std::string* output) {
  std::string cmd = "node '" + kValidatorDir + "/validate.mjs'";
  for (const std::string& f : files) cmd += " '" + f + "'";
  return test::run_shell(cmd + " 2>&1", output);
}

bool validator_missing(std::string* why) {
  if (test::run_shell("node --version 2>/dev/null", nullptr) != 0) {
    *why = "node is not installed";
    return true;
  }
  if (!test::file_exists(kValidatorDir + "/node_modules/gltf-validator/package.json")) {
    *why = "gltf-validator is not installed (npm ci --prefix tests/validator; scripts/run-tests does it)";
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("Every glTF the bake writes passes the Khronos glTF-Validator with zero errors", "[tools][validator]") {
  std::string why;
  if (validator_missing(&why)) {
    WARN("skipped: " << why);
    return;
  }
  const std::string dir = test::temp_dir("validator");
  const std::string in = test::write_figure(dir, 40);
  std::string error, output;
  REQUIRE(save_gltf(test::leg_model(6, 6), dir + "/leg.glb", &error));
  // The leg without its skin: a static mesh.
  tinygltf::Model still = test::leg_model(6, 6);
  still.skins.clear();
  still.animations.clear();
  for (tinygltf::Node& n : still.nodes) n.skin = -1;
  for (tinygltf::Primitive& p : still.meshes[0].primitives) {
    p.attributes.erase("JOINTS_0");
    p.attributes.erase("WEIGHTS_0");
  }
  REQUIRE(save_gltf(still, dir + "/still.glb", &error));
  // A character of parts (pieces joined, props, small pieces left out at 1%).
  tinygltf::Model parts_model;
  CharacterParts parts;
  REQUIRE(make_parts_character(FigureOptions{40, 2}, 40, &parts_model, &parts, &error));
  REQUIRE(save_gltf(parts_model, dir + "/parts.glb", &error));

  const std::vector<std::vector<std::string>> bakes = {
      {in, "-o", dir + "/dsd.glb", "--ratio", "0.2"},
      {in, "-o", dir + "/pose_subset.glb", "--method", "pose", "--placement", "subset", "--ratio", "0.1"},
      {in, "-o", dir + "/static.glb", "--method", "static", "--ratio", "0.3"},
      {in, "-o", dir + "/figure.gltf", "--method", "pose", "--ratio", "0.2"},
      {in, "-o", dir + "/lods.glb", "--method", "pose", "--lods", "0.5,0.25,0.1,0.03"},
      {in, "-o", dir + "/streamed.glb", "--method", "pose", "--stream", dir + "/streamed.plod"},
      {dir + "/still.glb", "-o", dir + "/still_out.glb", "--ratio", "0.4"},
      {dir + "/leg.glb", "-o", dir + "/leg_lods.glb", "--method", "pose", "--lods", "0.6,0.3"},
      {dir + "/parts.glb", "-o", dir + "/parts_out.glb", "--ratio", "0.01"},
      {dir + "/parts.glb", "-o", dir + "/parts_lods.glb", "--lods", "0.3,0.05,0.01"},  // 1%: studs left out
      // Quantized and compressed (KHR_mesh_quantization, EXT_meshopt_compression).
      {in, "-o", dir + "/dsd_q.glb", "--ratio", "0.2", "--quantize"},
      {in, "-o", dir + "/dsd_c.glb", "--ratio", "0.2", "--compress"},
      {in, "-o", dir + "/figure_c.gltf", "--ratio", "0.2", "--compress"},
      {in, "-o", dir + "/lods_c.glb", "--lods", "0.5,0.25,0.1,0.03", "--compress"},
      {dir + "/still.glb", "-o", dir + "/still_c.glb", "--ratio", "0.4", "--compress"},
      {dir + "/parts.glb", "-o", dir + "/parts_lods_c.glb", "--lods", "0.3,0.05", "--compress"},
  };
  std::vector<std::string> outputs = {in, dir + "/parts.glb"};  // the procedural inputs themselves, too
  for (const std::vector<std::string>& b : bakes) {
    std::vector<std::string> args = {"bake"};
    args.insert(args.end(), b.begin(), b.end());
    args.push_back("--quiet");
    CAPTURE(b[2]);
    REQUIRE(test::run_poselod(args, &output) == 0);
    outputs.push_back(b[2]);
  }
  const int code = validate(outputs, &output);
  INFO(output);
  CHECK(code == 0);
  CHECK(output.find(" 0 errors, 0 warnings") != std::string::npos);
  for (const std::string& f : outputs) {
    CAPTURE(f);
    CHECK(output.find(f + ": 0 errors, 0 warnings") != std::string::npos);
  }
  CHECK(output.find("lods.glb: 0 errors, 0 warnings, ") != std::string::npos);
  CHECK(output.find("extensions MSFT_lod") != std::string::npos);

  // The validator does catch errors: an accessor whose max is wrong.
  tinygltf::Model broken = test::load_model(dir + "/static.glb");
  broken.accessors[size_t(broken.meshes[0].primitives[0].attributes.at("POSITION"))].maxValues = {-1e6, -1e6, -1e6};
  REQUIRE(save_gltf(broken, dir + "/broken.glb", &error));
  CHECK(validate({dir + "/broken.glb"}, &output) == 1);
  CHECK(output.find("error ACCESSOR_MAX_MISMATCH") != std::string::npos);
}

TEST_CASE("The shared characters' bakes and LOD chains pass the validator with no errors", "[tools][validator][models]") {
  std::string why;
  const std::string models = test::shared_models();
  if (models.empty() || validator_missing(&why)) {
    WARN("skipped: " << (models.empty() ? std::string("../shared/models is absent") : why));
    return;
  }
  const std::string dir = test::temp_dir("validator_models");
  std::vector<std::string> outputs;
  for (const char* name : {"Soldier", "Xbot", "Ely", "FoxClassic"}) {
    CAPTURE(name);
    std::string output;
    const std::string in = models + "/" + name + ".glb";
    const std::string single = dir + "/" + name + ".glb", lods = dir + "/" + name + "_lods.glb";
    REQUIRE(test::run_poselod({"bake", in, "-o", single, "--method", "pose", "--poses", "8", "--quiet"}, &output) == 0);
    REQUIRE(test::run_poselod({"bake", in, "-o", lods, "--method", "pose", "--poses", "8", "--lods", "0.5,0.1", "--quiet"},
                              &output) == 0);
    const std::string compressed = dir + "/" + name + "_lods_c.glb";
    REQUIRE(test::run_poselod({"bake", in, "-o", compressed, "--method", "pose", "--poses", "8", "--lods", "0.5,0.1",
                               "--compress", "--quiet"},
                              &output) == 0);
    outputs.push_back(single);
    outputs.push_back(lods);
    outputs.push_back(compressed);
  }
  std::string output;
  const int code = validate(outputs, &output);
  INFO(output);
  CHECK(code == 0);
  for (const std::string& f : outputs) {
    CAPTURE(f);
    CHECK(output.find(f + ": 0 errors") != std::string::npos);
  }
}
