// SPDX-License-Identifier: MIT
// libFuzzer target over the glTF import path: tinygltf's parser (.glb container and JSON), the
// project's load checks (load_gltf_memory: external resources refused, compression refused), the
// memory estimate the bake checks first, and import_scene (every accessor read through the checked
// readers of gltf_accessors, skins, hierarchy, animation clips). Whatever the import accepts must
// be a mesh that validates and whose welded topology builds, and the export of the file with its
// meshes written back (every kept buffer view, image, accessor and extension carried over) must
// either fail with a message or give bytes that load again; violations trap, and the sanitizers
// catch any access out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bake/memory_budget.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "poselod/offline/welded_mesh.h"

using namespace poselod;

namespace {

#define FUZZ_CHECK(cond)          \
  do {                            \
    if (!(cond)) __builtin_trap(); \
  } while (0)

// What the bake would accept before importing (its --max-memory check), kept small for the fuzzer.
constexpr uint64_t kImportLimit = uint64_t(256) << 20;
constexpr size_t kMaxWeldedTriangles = size_t(1) << 18;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tinygltf::Model model;
  std::string error;
  std::vector<std::string> warnings;
  if (!load_gltf_memory(data, size, "input", &model, &error, &warnings)) {
    FUZZ_CHECK(!error.empty());
    return 0;
  }
  if (import_bytes_estimate(model) > kImportLimit) return 0;  // the bake refuses these before import
  ImportedScene scene;
  if (!import_scene(model, &scene, &error)) {
    FUZZ_CHECK(!error.empty());
    return 0;
  }
  FUZZ_CHECK(scene.in_scene.size() == model.nodes.size());
  std::vector<SkinnedMesh> same;  // the export path, with every mesh written back unsimplified
  for (const MeshSource& m : scene.meshes) {
    same.push_back(m.geometry);
    FUZZ_CHECK(m.geometry.validate(&error) == Status::kOk);
    FUZZ_CHECK(m.mesh >= 0 && size_t(m.mesh) < model.meshes.size());
    FUZZ_CHECK(m.skin < int(model.skins.size()));
    if (m.geometry.triangle_count() <= kMaxWeldedTriangles) {
      const WeldedMesh w = weld_mesh(m.geometry);
      FUZZ_CHECK(w.triangle_count() <= m.geometry.triangle_count());
      for (uint32_t p : w.triangle_points) FUZZ_CHECK(p < w.point_count);
    }
  }
  tinygltf::Model out;
  std::vector<std::string> export_warnings;
  if (export_scene(model, scene, same, &out, &error, &export_warnings)) {
    std::string bytes;
    FUZZ_CHECK(serialize_gltf(out, "out.glb", &bytes, &error));
    tinygltf::Model again;  // what we write, we can read
    FUZZ_CHECK(load_gltf_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "output", &again, &error,
                                &export_warnings));
  } else {
    FUZZ_CHECK(!error.empty());
  }
  return 0;
}
