// SPDX-License-Identifier: MIT
#include "stream_export.h"

#include "poselod/offline/plod_writer.h"

namespace poselod {

bool encode_stream(const tinygltf::Model& model, const ImportedScene& scene, const std::vector<std::string>& names,
                   const std::vector<double>& error_scales, const std::vector<const SkinningPoses*>& poses,
                   const std::vector<ProgressiveMeshData>& progressive, const std::vector<std::vector<LevelError>>& levels,
                   uint32_t chunk_bytes, const PlodQuantization& quantization, std::vector<uint8_t>* out,
                   std::string* error) {
  if (names.size() != scene.meshes.size() || error_scales.size() != scene.meshes.size() || poses.size() != scene.meshes.size()) {
    *error = "internal error: one name, error scale and pose set per mesh expected";
    return false;
  }
  std::vector<PlodSkinSource> skins;
  for (const Skin& skin : scene.skeleton.skins) {
    PlodSkinSource s;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      s.joints.push_back(scene.skeleton.nodes[skin.joints[j]].name);
      float m[16];
      skin.inverse_bind[j].to_column_major(m);
      s.inverse_bind.insert(s.inverse_bind.end(), m, m + 16);
    }
    skins.push_back(std::move(s));
  }
  std::vector<PlodMeshSource> meshes;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const MeshSource& src = scene.meshes[i];
    PlodMeshSource m;
    m.name = names[i];
    if (src.node >= 0) m.node = model.nodes[size_t(src.node)].name;
    m.skin = src.skin;
    m.data = &progressive[i];
    m.levels = levels[i];
    m.error_scale = error_scales[i];
    m.bounds = plod_bounds(progressive[i], poses[i]);
    m.poses = poses[i];
    meshes.push_back(std::move(m));
  }
  PlodWriteOptions options;
  options.chunk_bytes = chunk_bytes;
  options.quantization = quantization;
  std::string message;
  if (write_plod(skins, meshes, options, out, &message) != Status::kOk) {
    *error = "cannot write the stream: " + message;
    return false;
  }
  return true;
}

}  // namespace poselod
