// SPDX-License-Identifier: MIT
// The real characters in ../shared/models (not part of the repository): each method and
// placement at 10% and 3% must load back with every joint, reach the target within 2%, and keep
// the skin valid. Skips with a message when the folder is absent.
#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>

#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "support/test_support.h"

using namespace poselod;

TEST_CASE("Soldier and Xbot bake with every method and placement", "[tools][models]") {
  const std::string models = test::shared_models();
  if (models.empty()) {
    WARN("skipped: ../shared/models is absent");
    return;
  }
  const std::string dir = test::temp_dir("shared_models");
  for (const char* name : {"Soldier", "Xbot"}) {
    const std::string in = models + "/" + name + ".glb";
    tinygltf::Model input;
    std::string error;
    std::vector<std::string> warnings;
    REQUIRE(load_gltf(in, &input, &error, &warnings));
    for (const char* method : {"pose", "static", "dsd"}) {
      for (const char* placement : {"optimal", "subset"}) {
        for (const char* ratio : {"0.1", "0.03"}) {
          CAPTURE(name, method, placement, ratio);
          const std::string out = dir + "/" + name + "_" + method + "_" + placement + "_" + ratio + ".glb";
          std::string output;
          // Without the error ceiling (its own test: test_error_ceiling.cpp), every method reaches the target.
          REQUIRE(test::run_poselod({"bake", in, "-o", out, "--ratio", ratio, "--method", method, "--placement",
                                     placement, "--max-error", "inf", "--quiet", "--report", out + ".json"},
                                    &output) == 0);
          tinygltf::Model result;
          REQUIRE(load_gltf(out, &result, &error, &warnings));
          ImportedScene scene;
          REQUIRE(import_scene(result, &scene, &error));
          REQUIRE(result.nodes.size() == input.nodes.size());
          for (size_t i = 0; i < input.nodes.size(); ++i) CHECK(result.nodes[i].name == input.nodes[i].name);
          CHECK(result.skins[0].joints == input.skins[0].joints);
          CHECK(result.animations.size() == input.animations.size());
          const nlohmann::json r = nlohmann::json::parse(test::read_file(out + ".json"));
          // Both characters have two meshes: the target is the character's (character_budget.h).
          CHECK(r["budget"]["mode"] == "character");
          const double target = r["budget"]["target_triangles"].get<double>();
          const double after = r["triangles"]["after"].get<double>();
          CHECK(after <= target);
          CHECK(after >= 0.98 * target);
        }
      }
    }
  }
}

TEST_CASE("Every shared model bakes a progressive stream and a LOD chain that load back", "[tools][models]") {
  const std::string models = test::shared_models();
  if (models.empty()) {
    WARN("skipped: ../shared/models is absent");
    return;
  }
  const std::string dir = test::temp_dir("shared_streams");
  for (const char* name : {"Soldier", "Xbot", "Ely", "FoxClassic"}) {
    CAPTURE(name);
    const std::string in = models + "/" + name + ".glb", out = dir + "/" + name + "_lods.glb";
    const std::string stream = dir + "/" + name + ".plod";
    std::string output;
    REQUIRE(test::run_poselod({"bake", in, "-o", out, "--method", "pose", "--lods", "0.5,0.1,0.03", "--stream", stream,
                               "--quiet"},
                              &output) == 0);
    // The stream decodes completely (every chunk's checksum, every split validated).
    REQUIRE(test::run_poselod({"inspect", stream}, &output) == 0);
    CHECK(output.find("stream valid") != std::string::npos);
    tinygltf::Model result;
    std::string error;
    std::vector<std::string> warnings;
    REQUIRE(load_gltf(out, &result, &error, &warnings));
    ImportedScene scene;
    REQUIRE(import_scene(result, &scene, &error));
  }
}
