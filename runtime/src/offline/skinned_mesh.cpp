// SPDX-License-Identifier: MIT
#include "poselod/offline/skinned_mesh.h"

#include "internal/invalid.h"

#include <cmath>
#include <string>

namespace poselod {
Status SkinnedMesh::validate(std::string* out_message) const {
  const size_t n = x.size();
  if (y.size() != n || z.size() != n) return internal::invalid(out_message, "position streams differ in size");
  if (indices.size() != materials.size() * 3)
    return internal::invalid(out_message, "index count is not 3 times the material count");
  for (size_t v = 0; v < n; ++v) {
    if (!std::isfinite(x[v]) || !std::isfinite(y[v]) || !std::isfinite(z[v]))
      return internal::invalid(out_message, "vertex " + std::to_string(v) + " has a NaN or infinite position");
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= n)
      return internal::invalid(out_message, "index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
                                   " is out of range (" + std::to_string(n) + " vertices)");
  }
  if (influence_count != 0 && influence_count != 4 && influence_count != 8)
    return internal::invalid(out_message, "influence_count must be 0, 4 or 8");
  for (uint32_t s = 0; s < kMaxInfluences; ++s) {
    const size_t expected = s < influence_count ? n : 0;
    if (joints[s].size() != expected || weights[s].size() != expected)
      return internal::invalid(out_message, "influence slot " + std::to_string(s) + " has the wrong size");
  }
  if (influence_count > 0) {
    for (size_t v = 0; v < n; ++v) {
      float sum = 0;
      for (uint32_t s = 0; s < influence_count; ++s) {
        const float w = weights[s][v];
        if (!std::isfinite(w) || w < 0)
          return internal::invalid(out_message, "vertex " + std::to_string(v) + " has a negative or non-finite weight");
        if (w > 0 && joints[s][v] >= joint_count)
          return internal::invalid(out_message, "vertex " + std::to_string(v) + " uses joint " + std::to_string(joints[s][v]) +
                                       " but the skin has " + std::to_string(joint_count) + " joints");
        sum += w;
      }
      if (!(sum > 0)) return internal::invalid(out_message, "vertex " + std::to_string(v) + " has all-zero weights");
    }
  }
  for (const VertexAttribute& a : attributes) {
    if (a.component_count == 0 || a.component_count > 4)
      return internal::invalid(out_message, "attribute " + a.name + " has " + std::to_string(a.component_count) + " components");
    if (a.values.size() != n * a.component_count)
      return internal::invalid(out_message, "attribute " + a.name + " has the wrong number of values");
  }
  return Status::kOk;
}

}  // namespace poselod
