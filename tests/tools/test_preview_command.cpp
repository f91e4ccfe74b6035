// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"
#include "support/test_support.h"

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
