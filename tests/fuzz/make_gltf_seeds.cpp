// SPDX-License-Identifier: MIT
// Writes the seed corpus of the glTF import fuzzer: small valid files from the procedural rigs.
//
//   make_gltf_seeds <directory>    (created if missing; the seeds in it are overwritten)
//
//  - leg.glb: the skinned, animated leg (one skin, inverse bind matrices, an animation clip);
//  - leg.gltf: the same as JSON with the buffer in a base64 data URI;
//  - figure.glb: the procedural figure at its smallest resolution (a humanoid skeleton, clips);
//  - leg_static.glb: the leg with its skin, joints and animation removed (a static mesh).
// Exits 1 with a message on stderr if a seed cannot be made or grows past the size cap.
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "gltf/gltf_io.h"
#include "procedural/procedural_gltf.h"

using namespace poselod;

namespace {

constexpr size_t kMaxSeedBytes = 96 * 1024;  // keeps the fuzzer fast

bool write(const tinygltf::Model& m, const std::string& path) {
  std::string bytes, error;
  if (!serialize_gltf(m, path, &bytes, &error) || !write_file_atomic(path, bytes, &error)) {
    std::fprintf(stderr, "make_gltf_seeds: %s\n", error.c_str());
    return false;
  }
  if (bytes.size() > kMaxSeedBytes) {
    std::fprintf(stderr, "make_gltf_seeds: %s is %zu bytes, over the cap of %zu\n", path.c_str(), bytes.size(),
                 kMaxSeedBytes);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_gltf_seeds <directory>\n");
    return 2;
  }
  const std::string dir = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::string error;
  LegOptions lo;
  lo.rings = 5;
  lo.segments = 5;
  tinygltf::Model leg;
  if (!rig_to_gltf(make_leg(lo), &leg, &error)) {
    std::fprintf(stderr, "make_gltf_seeds: leg: %s\n", error.c_str());
    return 1;
  }
  FigureOptions fo;
  fo.resolution = 16;
  fo.smoothing_iterations = 1;
  tinygltf::Model figure;
  if (!rig_to_gltf(make_figure(fo), &figure, &error)) {
    std::fprintf(stderr, "make_gltf_seeds: figure: %s\n", error.c_str());
    return 1;
  }
  tinygltf::Model still = leg;
  still.skins.clear();
  still.animations.clear();
  for (tinygltf::Node& n : still.nodes) n.skin = -1;
  for (tinygltf::Mesh& m : still.meshes)
    for (tinygltf::Primitive& p : m.primitives) {
      p.attributes.erase("JOINTS_0");
      p.attributes.erase("WEIGHTS_0");
    }
  const bool ok = write(leg, dir + "/leg.glb") && write(leg, dir + "/leg.gltf") && write(figure, dir + "/figure.glb") &&
                  write(still, dir + "/leg_static.glb");
  return ok ? 0 : 1;
}
