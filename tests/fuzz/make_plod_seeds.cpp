// SPDX-License-Identifier: MIT
// Writes the seed corpus of the PlodDecoder fuzzer: a few small valid `.plod` streams baked from
// the procedural rigs, with small SPLITS chunks so every seed has many chunks; each as a stream
// (played by other tests) and in raw form, its payloads uncompressed (the fuzz corpus,
// plod_raw_form.h).
//
//   make_plod_seeds <directory> <raw-form directory>   (created if missing; seeds overwritten)
//
//  - leg_static_subset.plod: a tiny static leg, static method and subset placement (no vertex
//    updates, flags bit 0 set), a level table;
//  - leg_pose_optimal.plod: a tiny skinned leg with knee-flex poses, pose method and optimal
//    placement (vertex updates), one 2-joint skin;
//  - two_legs.plod: both legs as two meshes, their SPLITS chunks interleaved, one skin;
//  - leg_materials.plod: the skinned leg with three materials and an empty material region.
// Exits 1 with a message on stderr if a bake or a write fails or a seed grows past the size cap.
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "plod_raw_form.h"
#include "poselod/offline/plod_writer.h"
#include "poselod/offline/pose_model.h"
#include "poselod/offline/pose_model.h"
#include "poselod/offline/pose_set.h"
#include "poselod/offline/simplify_job.h"
#include "procedural/procedural_rig.h"

using namespace poselod;

namespace {

constexpr size_t kMaxSeedBytes = 32 * 1024;  // keeps the fuzzer fast

bool fail(const std::string& what) {
  std::fprintf(stderr, "make_plod_seeds: %s\n", what.c_str());
  return false;
}

bool sample(const ProceduralRig& rig, const PoseModel& model, size_t count, SkinningPoses* out) {
  std::string message;
  if (!sample_poses(rig, model, count, out, &message)) return fail("pose sampling of " + rig.name + ": " + message);
  return true;
}

bool bake(const ProceduralRig& rig, const SkinningPoses& poses, Method method, Placement placement,
          ProgressiveMeshData* out) {
  SkinnedMesh level;
  SimplifyJob job;
  job.mesh = &rig.mesh;
  job.poses = &poses;
  job.options.method = method;
  job.options.placement = placement;
  job.out_mesh = &level;
  job.out_progressive = out;
  std::string message;
  if (job.run(&message) != Status::kOk) return fail("bake of " + rig.name + ": " + message);
  if (out->split_count < 4) return fail("bake of " + rig.name + ": too few splits");
  return true;
}

PlodSkinSource skin_of(const ProceduralRig& rig) {
  PlodSkinSource skin;
  for (uint32_t j = 0; j < rig.mesh.joint_count; ++j) {
    skin.joints.push_back(j < rig.skeleton.nodes.size() ? rig.skeleton.nodes[j].name : "joint" + std::to_string(j));
    for (int k = 0; k < 16; ++k) skin.inverse_bind.push_back(k % 5 == 0 ? 1.0f : 0.0f);
  }
  return skin;
}

// A level table from the base to the full mesh, error non-increasing.
std::vector<LevelError> levels_of(const ProgressiveMeshData& d) {
  const uint32_t n = d.split_count;
  return {{0, d.view().base_triangle_count(), 0.25f}, {n / 3, 0, 0.1f}, {2 * n / 3, 0, 0.02f}, {n, 0, 0.0f}};
}

bool write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return fail("cannot create " + path);
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) return fail("cannot write " + path);
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
  return true;
}

// The stream into `dir` (for the tests that play it) and its raw form into `raw_dir` (the fuzz
// corpus, plod_raw_form.h).
bool write(const std::string& dir, const std::string& raw_dir, const char* name, const std::vector<PlodSkinSource>& skins,
           const std::vector<PlodMeshSource>& meshes, uint32_t chunk_bytes) {
  std::vector<uint8_t> bytes;
  std::string message;
  PlodWriteOptions options;
  options.chunk_bytes = chunk_bytes;
  if (write_plod(skins, meshes, options, &bytes, &message) != Status::kOk)
    return fail(std::string("writing ") + name + ": " + message);
  const std::vector<uint8_t> raw = fuzz::to_raw_form(bytes);
  if (raw.size() > kMaxSeedBytes) return fail(std::string(name) + " is " + std::to_string(raw.size()) + " bytes in raw form");
  return write_file(dir + "/" + name, bytes) && write_file(raw_dir + "/" + name, raw);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_plod_seeds <directory> <raw-form directory>\n");
    return 2;
  }
  const std::string dir = argv[1], raw_dir = argv[2];
  for (const std::string& d : {dir, raw_dir}) {
    std::error_code error;
    std::filesystem::create_directories(d, error);
    if (error) {
      fail("cannot create " + d + ": " + error.message());
      return 1;
    }
  }

  LegOptions lo;
  lo.rings = 6;
  lo.segments = 6;
  const ProceduralRig leg = make_leg(lo);
  ProgressiveMeshData leg_subset;
  if (!bake(leg, SkinningPoses::make_bind_pose(leg.mesh.joint_count), Method::kStatic, Placement::kSubset, &leg_subset))
    return 1;
  PlodMeshSource static_leg;
  static_leg.name = "leg";
  static_leg.node = "Leg";
  static_leg.data = &leg_subset;
  static_leg.levels = levels_of(leg_subset);
  if (!write(dir, raw_dir, "leg_static_subset.plod", {}, {static_leg}, 96)) return 1;

  // Knee flexion in [0, 90] degrees, backwards; the thigh stays.
  lo.rings = 8;
  const ProceduralRig bent_leg = make_leg(lo);
  PoseModel knee = fixed_pose_model(bent_leg.skeleton);
  knee.joints[1].flex = ParamDistribution::box(0.0, 1.5707963267948966);
  knee.joints[1].flex_toward = BodyDirection::kBack;
  SkinningPoses knee_poses;
  ProgressiveMeshData leg_optimal;
  if (!sample(bent_leg, knee, 8, &knee_poses) ||
      !bake(bent_leg, knee_poses, Method::kPose, Placement::kOptimal, &leg_optimal))
    return 1;
  if (leg_optimal.update_vertex.empty()) {
    fail("the optimal leg has no vertex updates");
    return 1;
  }
  PlodMeshSource skinned_leg;
  skinned_leg.name = "bent leg";
  skinned_leg.node = "BentLeg";
  skinned_leg.skin = 0;
  skinned_leg.data = &leg_optimal;
  skinned_leg.levels = levels_of(leg_optimal);
  if (!write(dir, raw_dir, "leg_pose_optimal.plod", {skin_of(bent_leg)}, {skinned_leg}, 160)) return 1;

  // Both legs, interleaved; the static one has no skin.
  if (!write(dir, raw_dir, "two_legs.plod", {skin_of(bent_leg)}, {skinned_leg, static_leg}, 128)) return 1;

  // Three materials in bands along the leg and an unused one (an empty region) between them.
  ProceduralRig banded = bent_leg;
  const size_t triangles = banded.mesh.materials.size();
  for (size_t t = 0; t < triangles; ++t) {
    const uint32_t band = uint32_t(t * 3 / triangles);
    banded.mesh.materials[t] = band == 0 ? 0 : band + 1;
  }
  ProgressiveMeshData banded_optimal;
  if (!bake(banded, knee_poses, Method::kPose, Placement::kOptimal, &banded_optimal)) return 1;
  if (banded_optimal.material_count != 4) {
    fail("the banded leg has " + std::to_string(banded_optimal.material_count) + " materials");
    return 1;
  }
  PlodMeshSource banded_leg = skinned_leg;
  banded_leg.name = "banded leg";
  banded_leg.data = &banded_optimal;
  banded_leg.levels = levels_of(banded_optimal);
  if (!write(dir, raw_dir, "leg_materials.plod", {skin_of(banded)}, {banded_leg}, 160)) return 1;
  return 0;
}
