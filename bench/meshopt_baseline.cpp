// SPDX-License-Identifier: MIT
#include "meshopt_baseline.h"

#include <meshoptimizer.h>

#include <cmath>

namespace poselod {

std::string meshopt_version() {
  return std::to_string(MESHOPTIMIZER_VERSION / 1000) + "." + std::to_string(MESHOPTIMIZER_VERSION % 1000 / 10);
}

void meshopt_simplify_scene(const ImportedScene& scene, double ratio, std::vector<SkinnedMesh>* out) {
  out->clear();
  for (const MeshSource& src : scene.meshes) {
    const SkinnedMesh& in = src.geometry;
    const size_t nv = in.vertex_count();
    std::vector<float> positions(nv * 3);
    for (size_t v = 0; v < nv; ++v) {
      positions[v * 3] = in.x[v];
      positions[v * 3 + 1] = in.y[v];
      positions[v * 3 + 2] = in.z[v];
    }
    const size_t target = size_t(std::llround(ratio * double(in.triangle_count())));
    std::vector<unsigned int> result(in.indices.size());
    float result_error = 0;
    result.resize(meshopt_simplify(result.data(), in.indices.data(), in.indices.size(), positions.data(), nv,
                                   3 * sizeof(float), target * 3, 1e9f, 0, &result_error));
    if (result.empty()) result = in.indices;  // a mesh it would remove whole (a small closed piece) stays whole
    // Vertex subset in input order, and the primitive slot of each triangle from its vertices.
    std::vector<uint32_t> slot_of(nv, 0), remap(nv, ~0u), order;
    for (size_t s = 0; s < src.slots.size(); ++s)
      for (uint32_t v = src.slots[s].first_vertex; v < src.slots[s].first_vertex + src.slots[s].vertex_count; ++v)
        slot_of[v] = uint32_t(s);
    for (unsigned int v : result) remap[v] = 0;
    for (uint32_t v = 0; v < nv; ++v)
      if (remap[v] == 0) {
        remap[v] = uint32_t(order.size());
        order.push_back(v);
      }
    SkinnedMesh m;
    m.influence_count = in.influence_count;
    m.joint_count = in.joint_count;
    for (uint32_t v : order) {
      m.x.push_back(in.x[v]);
      m.y.push_back(in.y[v]);
      m.z.push_back(in.z[v]);
    }
    for (uint32_t s = 0; s < in.influence_count; ++s)
      for (uint32_t v : order) {
        m.joints[s].push_back(in.joints[s][v]);
        m.weights[s].push_back(in.weights[s][v]);
      }
    for (const VertexAttribute& a : in.attributes) {
      VertexAttribute b = a;
      b.values.clear();
      for (uint32_t v : order)
        b.values.insert(b.values.end(), a.values.begin() + long(v * a.component_count),
                        a.values.begin() + long((v + 1) * a.component_count));
      m.attributes.push_back(std::move(b));
    }
    for (size_t t = 0; t < result.size() / 3; ++t) {
      for (int k = 0; k < 3; ++k) m.indices.push_back(remap[result[t * 3 + size_t(k)]]);
      m.materials.push_back(slot_of[result[t * 3]]);
    }
    out->push_back(std::move(m));
  }

}

}  // namespace poselod
