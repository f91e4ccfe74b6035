// SPDX-License-Identifier: MIT
// How a character's meshes share the area samples of their measured level errors
// (tools/bake/level_samples.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "bake/level_samples.h"
#include "bake/shared_borders.h"
#include "procedural/character_parts.h"
#include "support/gltf_edit.h"

using namespace poselod;

namespace {

// Mesh i's drawn area, summed here from its triangles' corners as the file draws them.
double area_of(const ImportedScene& scene, size_t i) {
  const std::vector<double> p = drawn_positions(scene, i);
  const std::vector<uint32_t>& idx = scene.meshes[i].geometry.indices;
  double a = 0;
  for (size_t t = 0; t < idx.size(); t += 3) {
    double e[2][3];
    for (int k = 0; k < 3; ++k) {
      e[0][k] = p[idx[t + 1] * 3 + size_t(k)] - p[idx[t] * 3 + size_t(k)];
      e[1][k] = p[idx[t + 2] * 3 + size_t(k)] - p[idx[t] * 3 + size_t(k)];
    }
    const double c[3] = {e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                         e[0][0] * e[1][1] - e[0][1] * e[1][0]};
    a += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  }
  return a;
}

size_t index_of(const ImportedScene& scene, const tinygltf::Model& m, const std::string& name) {
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    if (m.meshes[size_t(scene.meshes[i].mesh)].name == name) return i;
  FAIL("no mesh " << name);
  return 0;
}

}  // namespace

TEST_CASE("level samples: one mesh keeps them all", "[tools][bake][levels]") {
  const ImportedScene scene = test::import_model(test::leg_model(12, 8));
  REQUIRE(scene.meshes.size() == 1);
  CHECK(level_sample_counts(scene, 3000) == std::vector<size_t>{3000});
}

TEST_CASE("level samples: a character's meshes share them by drawn area, each at least the floor",
          "[tools][bake][levels]") {
  tinygltf::Model m;
  CharacterParts parts;
  std::string error;
  REQUIRE(make_parts_character(FigureOptions{40, 2}, 40, &m, &parts, &error));
  const ImportedScene scene = test::import_model(m);
  const std::vector<size_t> counts = level_sample_counts(scene, 3000);
  REQUIRE(counts.size() == scene.meshes.size());
  double total = 0;
  for (size_t i = 0; i < scene.meshes.size(); ++i) total += area_of(scene, i);
  size_t above_floor = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    CAPTURE(i);
    CHECK(counts[i] >= kMinLevelSamples);
    CHECK(counts[i] <= 3000);
    // Its share of the 3000, rounded, unless the floor lifts it.
    const double share = 3000.0 * area_of(scene, i) / total;
    if (share >= double(kMinLevelSamples)) {
      CHECK(std::fabs(double(counts[i]) - share) <= 0.5 + 1e-9);
      above_floor += counts[i];
    } else {
      CHECK(counts[i] == kMinLevelSamples);
    }
  }
  CHECK(above_floor <= 3000 + counts.size());  // the shares add up to the one-mesh count
  // Mirrored twins get the same; a stud (small) gets the floor; the largest piece the most.
  CHECK(counts[index_of(scene, m, "eye_L")] == counts[index_of(scene, m, "eye_R")]);
  CHECK(counts[index_of(scene, m, "stud_0")] == kMinLevelSamples);
  const size_t largest = size_t(std::max_element(counts.begin(), counts.end()) - counts.begin());
  for (size_t i = 0; i < counts.size(); ++i) CHECK(area_of(scene, i) <= area_of(scene, largest) * (1 + 1e-12));
}
