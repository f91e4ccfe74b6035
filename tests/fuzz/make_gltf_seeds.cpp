// SPDX-License-Identifier: MIT
// Writes the seed corpus of the glTF import fuzzer: small valid files from the procedural rigs.
//
//   make_gltf_seeds <directory>    (created if missing; the seeds in it are overwritten)
//
//  - leg.glb: the skinned, animated leg (one skin, inverse bind matrices, an animation clip);
//  - leg.gltf: the same as JSON with the buffer in a base64 data URI;
//  - figure.glb: the procedural figure at its smallest resolution (a humanoid skeleton, clips);
//  - leg_static.glb: the leg with its skin, joints and animation removed (a static mesh);
//  - leg_morph.glb: the leg with one morph target (a swelling of its cross-section) and a clip
//    "Swell" that animates its weight from 0 to 1 (also the viewer's browser test input).
// Exits 1 with a message on stderr if a seed cannot be made or grows past the size cap.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "gltf/gltf_accessors.h"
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

// Appends floats to buffer 0 as a new view and float accessor with min/max (AccessorWriter,
// continuing the buffer's bytes); its index.
int add_floats(tinygltf::Model* m, const std::vector<float>& values, int type) {
  AccessorWriter writer;
  writer.bytes() = std::move(m->buffers[0].data);
  const int index = writer.add_floats(m, values, type, TINYGLTF_COMPONENT_TYPE_FLOAT, false, true, 0);
  m->buffers[0].data = std::move(writer.bytes());
  return index;
}

// The leg with a morph target that swells its cross-section by half (the axis of its longest
// extent kept) and a clip that animates the target's weight from 0 to 1 over a second.
bool add_swell(tinygltf::Model* m, std::string* error) {
  if (m->meshes.size() != 1 || m->meshes[0].primitives.size() != 1) return *error = "one primitive expected", false;
  tinygltf::Primitive& prim = m->meshes[0].primitives[0];
  const tinygltf::Accessor& pa = m->accessors[size_t(prim.attributes.at("POSITION"))];
  const tinygltf::BufferView& pv = m->bufferViews[size_t(pa.bufferView)];
  const size_t stride = pv.byteStride ? pv.byteStride : 12;
  std::vector<float> p(pa.count * 3);
  for (size_t v = 0; v < pa.count; ++v)
    std::memcpy(&p[v * 3], m->buffers[size_t(pv.buffer)].data.data() + pv.byteOffset + pa.byteOffset + v * stride, 12);
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = 0; i < p.size(); ++i) lo[i % 3] = std::min(lo[i % 3], p[i]), hi[i % 3] = std::max(hi[i % 3], p[i]);
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  std::vector<float> delta(p.size());
  for (size_t i = 0; i < p.size(); ++i) delta[i] = int(i % 3) == axis ? 0.0f : 0.5f * (p[i] - 0.5f * (lo[i % 3] + hi[i % 3]));
  prim.targets = {{{"POSITION", add_floats(m, delta, TINYGLTF_TYPE_VEC3)}}};
  m->meshes[0].weights = {0.0};
  int node = -1;
  for (size_t n = 0; n < m->nodes.size(); ++n)
    if (m->nodes[n].mesh == 0) node = int(n);
  tinygltf::Animation swell;
  swell.name = "Swell";
  tinygltf::AnimationSampler sampler;
  sampler.input = add_floats(m, {0.0f, 1.0f}, TINYGLTF_TYPE_SCALAR);
  sampler.output = add_floats(m, {0.0f, 1.0f}, TINYGLTF_TYPE_SCALAR);
  sampler.interpolation = "LINEAR";
  swell.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = node;
  channel.target_path = "weights";
  swell.channels.push_back(channel);
  m->animations = {swell};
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
  tinygltf::Model morph = leg;
  if (!add_swell(&morph, &error)) {
    std::fprintf(stderr, "make_gltf_seeds: leg_morph: %s\n", error.c_str());
    return 1;
  }
  const bool ok = write(leg, dir + "/leg.glb") && write(leg, dir + "/leg.gltf") && write(figure, dir + "/figure.glb") &&
                  write(still, dir + "/leg_static.glb") && write(morph, dir + "/leg_morph.glb");
  return ok ? 0 : 1;
}
