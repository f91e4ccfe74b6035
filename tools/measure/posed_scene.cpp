// SPDX-License-Identifier: MIT
#include "posed_scene.h"

#include <cmath>
#include <unordered_map>

namespace poselod {

std::vector<Affine3> pose_globals(const ImportedScene& scene, const TestPose& pose) {
  const Skeleton& sk = scene.skeleton;
  std::vector<Affine3> locals(sk.nodes.size()), globals;
  bool same_nodes = pose.names.size() == sk.nodes.size();
  for (size_t n = 0; same_nodes && n < sk.nodes.size(); ++n) same_nodes = pose.names[n] == sk.nodes[n].name;
  std::unordered_map<std::string, size_t> by_name;
  if (!same_nodes)
    for (size_t i = 0; i < pose.names.size(); ++i) by_name.emplace(pose.names[i], i);
  for (size_t n = 0; n < sk.nodes.size(); ++n) {
    if (pose.bind) {
      locals[n] = sk.bind_local(n);
    } else {
      size_t r = n;
      if (!same_nodes) {
        auto it = by_name.find(sk.nodes[n].name);
        r = it != by_name.end() ? it->second : pose.names.size();
      }
      const bool given = r < pose.names.size() && (pose.given.empty() || pose.given[r]);
      locals[n] = given ? pose.locals[r] : sk.nodes[n].rest_matrix;
    }
  }
  sk.globals_from_locals(locals, &globals);
  return globals;
}

PosedGeometry pose_scene(const ImportedScene& scene, const TestPose& pose) {
  const std::vector<Affine3> g = pose_globals(scene, pose);
  PosedGeometry out;
  for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const MeshSource& src = scene.meshes[mi];
    const SkinnedMesh& mesh = src.geometry;
    const uint32_t base = uint32_t(out.positions.size() / 3);
    std::vector<Affine3> k;
    if (src.skin >= 0) {
      const Skin& skin = scene.skeleton.skins[size_t(src.skin)];
      k.resize(skin.joints.size());
      for (size_t j = 0; j < skin.joints.size(); ++j) k[j] = g[skin.joints[j]] * skin.inverse_bind[j];
    }
    const Affine3 node = src.node >= 0 ? g[size_t(src.node)] : Affine3::identity();
    for (size_t v = 0; v < mesh.vertex_count(); ++v) {
      const double p[3] = {mesh.x[v], mesh.y[v], mesh.z[v]};
      double q[3];
      if (src.skin >= 0 && mesh.influence_count > 0) {
        Affine3 m;
        for (auto& row : m.m)
          for (double& e : row) e = 0;
        for (uint32_t s = 0; s < mesh.influence_count; ++s) {
          const double w = mesh.weights[s][v];
          if (w == 0) continue;
          const Affine3& kj = k[mesh.joints[s][v]];
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m.m[r][c] += w * kj.m[r][c];
        }
        m.apply(p, q);
      } else {
        node.apply(p, q);
      }
      for (double c : q) out.positions.push_back(float(c));
    }
    for (uint32_t i : mesh.indices) out.indices.push_back(base + i);
    out.triangle_mesh.insert(out.triangle_mesh.end(), mesh.triangle_count(), uint32_t(mi));
  }
  return out;
}

double bind_bounds(const ImportedScene& scene, float out_min[3], float out_max[3]) {
  TestPose bind;
  bind.bind = true;
  const PosedGeometry geometry = pose_scene(scene, bind);
  for (int k = 0; k < 3; ++k) out_min[k] = HUGE_VALF, out_max[k] = -HUGE_VALF;
  for (size_t i = 0; i < geometry.positions.size(); ++i) {
    out_min[i % 3] = std::min(out_min[i % 3], geometry.positions[i]);
    out_max[i % 3] = std::max(out_max[i % 3], geometry.positions[i]);
  }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += double(out_max[k] - out_min[k]) * double(out_max[k] - out_min[k]);
  return std::sqrt(d);
}

}  // namespace poselod
