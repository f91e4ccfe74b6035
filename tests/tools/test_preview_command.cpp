// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/gltf_edit.h"
#include "support/test_support.h"

// Third-party single-header PNG reader, from /usr/include (a system directory, so its warnings
// stay quiet); static, so that it cannot clash with another copy.
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

using namespace poselod;

TEST_CASE("preview renders files side by side in chosen poses and colourings", "[tools][preview]") {
  const std::string dir = test::temp_dir("preview_cli");
  std::string error, output;
  LegOptions lo;
  lo.rings = 12;
  lo.segments = 8;
  REQUIRE(write_rig_gltf(make_leg(lo), dir + "/leg.glb", &error));
  REQUIRE(test::run_poselod({"bake", dir + "/leg.glb", "-o", dir + "/lod.glb", "--ratio", "0.3", "--quiet"}, &output) == 0);
  for (const char* color : {"flat", "area", "random", "error"}) {
    CAPTURE(color);
    const std::string png = dir + "/" + color + ".png";
    REQUIRE(test::run_poselod({"preview", dir + "/leg.glb", png, "--compare", dir + "/lod.glb", "--pose", "bind", "--pose",
                               "Bend@1.0", "--pose", "sampled:2", "--color", color, "--size", "64x96", "--edges"},
                              &output) == 0);
    const std::string bytes = test::read_file(png);
    REQUIRE(bytes.size() > 100);
    CHECK(bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    // 2 columns of 64 and 3 rows of 96 pixels: the IHDR chunk says so.
    auto be32 = [&](size_t at) {
      return (uint32_t(uint8_t(bytes[at])) << 24) | (uint32_t(uint8_t(bytes[at + 1])) << 16) |
             (uint32_t(uint8_t(bytes[at + 2])) << 8) | uint32_t(uint8_t(bytes[at + 3]));
    };
    CHECK(be32(16) == 128);
    CHECK(be32(20) == 288);
  }
  // Bad pose specs and missing files are clear errors, and nothing is written.
  CHECK(test::run_poselod({"preview", dir + "/leg.glb", dir + "/x.png", "--pose", "Nope@1.0"}, &output) == 1);
  CHECK(output.find("Nope") != std::string::npos);
  CHECK(test::run_poselod({"preview", dir + "/leg.glb", dir + "/x.png", "--pose", "sampled:x"}, &output) == 1);
  CHECK(test::run_poselod({"preview", dir + "/missing.glb", dir + "/x.png"}, &output) == 1);
  CHECK_FALSE(test::file_exists(dir + "/x.png"));
  CHECK(test::run_poselod({"preview", dir + "/leg.glb"}, &output) == 2);
}

namespace {

// A decoded RGB picture.
struct Picture {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

Picture read_png(const std::string& path) {
  Picture p;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &p.width, &p.height, &channels, 3);
  REQUIRE(data != nullptr);
  p.rgb.assign(data, data + size_t(p.width) * size_t(p.height) * 3);
  stbi_image_free(data);
  return p;
}

// Pixels of a panel's lower 60% (below the caption), but for its first column (the line between
// panels), that differ from its bottom-right corner pixel (the background, outside the framed
// bounds' margin).
size_t drawn_pixels(const Picture& p, int panel_width, int panel_height, int column, int row) {
  const int x0 = column * panel_width, y0 = row * panel_height;
  const unsigned char* bg = &p.rgb[(size_t(y0 + panel_height - 1) * size_t(p.width) + size_t(x0 + panel_width - 1)) * 3];
  size_t n = 0;
  for (int y = y0 + panel_height * 2 / 5; y < y0 + panel_height; ++y)
    for (int x = x0 + 1; x < x0 + panel_width; ++x) {
      const unsigned char* c = &p.rgb[(size_t(y) * size_t(p.width) + size_t(x)) * 3];
      n += c[0] != bg[0] || c[1] != bg[1] || c[2] != bg[2] ? 1 : 0;
    }
  return n;
}

}  // namespace

TEST_CASE("preview draws a skinned file quantized as gltfpack does where its original is", "[tools][preview][quantized]") {
  const std::string dir = test::temp_dir("preview_quantized");
  std::string error, output;
  tinygltf::Model original = test::leg_model(12, 8), quantized = original;
  int mesh_node = -1;
  for (size_t i = 0; i < quantized.nodes.size(); ++i)
    if (quantized.nodes[i].skin >= 0) mesh_node = int(i);
  REQUIRE(mesh_node >= 0);
  test::quantize_positions(&quantized, mesh_node, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false);
  REQUIRE(save_gltf(original, dir + "/leg.glb", &error));
  REQUIRE(save_gltf(quantized, dir + "/quantized.glb", &error));
  const int w = 96, h = 160;
  const std::string size = std::to_string(w) + "x" + std::to_string(h);
  // Original and quantized side by side, bind pose and bent; then the quantized file alone (its
  // own bind pose frames the camera).
  REQUIRE(test::run_poselod({"preview", dir + "/leg.glb", dir + "/both.png", "--compare", dir + "/quantized.glb", "--pose",
                             "bind", "--pose", "Bend@1.0", "--size", size},
                            &output) == 0);
  CHECK(output.empty());  // the same joints: no warning
  REQUIRE(test::run_poselod({"preview", dir + "/quantized.glb", dir + "/alone.png", "--size", size}, &output) == 0);
  const Picture both = read_png(dir + "/both.png"), alone = read_png(dir + "/alone.png");
  REQUIRE(both.width == 2 * w);
  REQUIRE(both.height == 2 * h);
  for (int row = 0; row < 2; ++row) {
    CAPTURE(row);
    const size_t reference = drawn_pixels(both, w, h, 0, row), candidate = drawn_pixels(both, w, h, 1, row);
    CHECK(reference > size_t(w * h) / 20);  // the leg fills a good part of the panel
    CHECK(double(candidate) == Approx(double(reference)).epsilon(0.02));
  }
  CHECK(double(drawn_pixels(alone, w, h, 0, 0)) == Approx(double(drawn_pixels(both, w, h, 0, 0))).epsilon(0.02));
}

TEST_CASE("preview checks the picture's name and folder before loading anything", "[tools][preview][output-safety]") {
  const std::string dir = test::temp_dir("preview_output");
  std::string error, output;
  REQUIRE(save_gltf(test::leg_model(8, 6), dir + "/leg.glb", &error));
  CHECK(test::run_poselod({"preview", dir + "/leg.glb", dir + "/leg.jpg"}, &output) == 1);
  CHECK(output == "poselod: error: " + dir + "/leg.jpg: preview writes .png files, not .jpg\n");
  CHECK(test::run_poselod({"preview", dir + "/leg.glb", dir + "/leg.glb"}, &output) == 1);
  CHECK(output == "poselod: error: " + dir + "/leg.glb: preview writes .png files, not .glb\n");
  CHECK(test::run_poselod({"preview", dir + "/missing.glb", dir + "/no/x.png"}, &output) == 1);
  CHECK(output == "poselod: error: " + dir + "/no/x.png: the folder '" + dir + "/no' does not exist\n");
  CHECK(test::list_dir(dir) == std::vector<std::string>{"leg.glb"});
}

TEST_CASE("preview warns when the first file's poses cannot reach a compared file's joints", "[tools][preview]") {
  const std::string dir = test::temp_dir("preview_joints");
  std::string error, output;
  tinygltf::Model leg = test::leg_model(8, 6), renamed = leg;
  const std::vector<int> joints = renamed.skins[0].joints;
  renamed.nodes[size_t(joints[0])].name = "other_" + renamed.nodes[size_t(joints[0])].name;
  REQUIRE(save_gltf(leg, dir + "/leg.glb", &error));
  REQUIRE(save_gltf(renamed, dir + "/renamed.glb", &error));
  REQUIRE(test::run_poselod({"preview", dir + "/leg.glb", dir + "/p.png", "--compare", dir + "/renamed.glb", "--pose", "Bend@1.0",
                             "--size", "32x48"},
                            &output) == 0);
  CHECK(output == "poselod: warning: only " + std::to_string(joints.size() - 1) + " of the " + std::to_string(joints.size()) +
                      " joints of " + dir + "/renamed.glb match a joint of " + dir +
                      "/leg.glb by name; the others keep their rest transforms in the posed rows\n");
  // The bind pose alone needs no joint in common.
  REQUIRE(test::run_poselod({"preview", dir + "/leg.glb", dir + "/p.png", "--compare", dir + "/renamed.glb", "--size", "32x48"},
                            &output) == 0);
  CHECK(output.empty());
}
