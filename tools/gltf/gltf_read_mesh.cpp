// SPDX-License-Identifier: MIT
// Reading one glTF mesh (gltf_read_mesh.h): which primitives are triangles and the union of their
// attributes, then, primitive by primitive, positions, attribute values, joints and weights, and
// triangles, merged into one SkinnedMesh.
#include "gltf_read_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "gltf_accessors.h"

namespace poselod {
namespace internal {

std::string mesh_label(const tinygltf::Model& model, int mesh) {
  const std::string& name = model.meshes[size_t(mesh)].name;
  return "mesh " + std::to_string(mesh) + (name.empty() ? "" : " '" + name + "'");
}

}  // namespace internal

namespace {

using internal::mesh_label;

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

AttributeKind kind_of(const std::string& name, const AttributeFormat& f) {
  if (name == "NORMAL") return AttributeKind::kNormal;
  if (name == "TANGENT") return AttributeKind::kTangent;
  if (starts_with(name, "TEXCOORD_") || starts_with(name, "COLOR_")) return AttributeKind::kGeneric;
  if (f.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT && !f.normalized) return AttributeKind::kDiscrete;
  return AttributeKind::kGeneric;
}

// What a mesh's warnings count over its primitives.
struct InfluenceCounts {
  size_t renormalized = 0;  // vertices whose weights did not sum to one
  size_t capped = 0;        // influences past the eighth of their vertex
};

// ---- the triangle primitives and the union of their attributes ----

// Records the formats of primitive P's attributes and morph targets in SLOT, and the component
// count (at most 4) of each attribute but POSITION, JOINTS_n and WEIGHTS_n in COMPONENTS (a
// target's as "TARGETk/NAME"); EIGHT when the primitive has JOINTS_1.
bool read_slot_formats(const tinygltf::Model& model, const tinygltf::Primitive& prim, size_t p, const std::string& label,
                       PrimitiveSlot* slot, std::map<std::string, uint32_t>* components, bool* eight, std::string* error) {
  for (const auto& kv : prim.attributes) {
    if (kv.second < 0 || size_t(kv.second) >= model.accessors.size()) {
      *error = label + " primitive " + std::to_string(p) + " attribute " + kv.first + " refers to a missing accessor";
      return false;
    }
    const tinygltf::Accessor& a = model.accessors[size_t(kv.second)];
    slot->attributes[kv.first] = {a.componentType, a.normalized, a.type};
    if (kv.first == "JOINTS_1") *eight = true;
    if (kv.first == "POSITION" || starts_with(kv.first, "JOINTS_") || starts_with(kv.first, "WEIGHTS_")) continue;
    uint32_t& c = (*components)[kv.first];
    c = std::max<uint32_t>(c, uint32_t(std::min(component_count(a.type), 4)));
  }
  for (size_t t = 0; t < prim.targets.size(); ++t) {
    std::map<std::string, AttributeFormat> target;
    for (const auto& kv : prim.targets[t]) {
      if (kv.second < 0 || size_t(kv.second) >= model.accessors.size()) {
        *error = label + " primitive " + std::to_string(p) + " morph target " + std::to_string(t) +
                 " refers to a missing accessor";
        return false;
      }
      const tinygltf::Accessor& a = model.accessors[size_t(kv.second)];
      target[kv.first] = {a.componentType, a.normalized, a.type};
      uint32_t& c = (*components)["TARGET" + std::to_string(t) + "/" + kv.first];
      c = std::max<uint32_t>(c, uint32_t(std::min(component_count(a.type), 4)));
    }
    slot->targets.push_back(std::move(target));
  }
  return true;
}

// One slot in OUT per triangle primitive with a POSITION (the others go to
// OUT->untouched_primitives, one without POSITION with a warning), and the union of their
// attributes (read_slot_formats).
bool find_triangle_slots(const tinygltf::Model& model, const tinygltf::Mesh& mesh, const std::string& label,
                         ImportedScene* scene, MeshSource* out, std::map<std::string, uint32_t>* components, bool* eight,
                         std::string* error) {
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const int mode = prim.mode == -1 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) {
      *error = label + " primitive " + std::to_string(p) + " has mode " + std::to_string(prim.mode) +
               ", which glTF does not define (0 to 6)";
      return false;
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      out->untouched_primitives.push_back(int(p));
      continue;
    }
    if (!prim.attributes.count("POSITION")) {
      scene->warnings.push_back(label + " primitive " + std::to_string(p) + " has no POSITION; left as it is");
      out->untouched_primitives.push_back(int(p));
      continue;
    }
    PrimitiveSlot slot;
    slot.primitive = int(p);
    slot.mode = mode;
    if (!read_slot_formats(model, prim, p, label, &slot, components, eight, error)) return false;
    out->slots.push_back(std::move(slot));
  }
  return true;
}

// The geometry's influence slots (4, or 8 when a primitive has JOINTS_1; none for a static mesh),
// joint count and attributes, each of the kind its name and (last slot's) format give.
void declare_attributes(const std::map<std::string, uint32_t>& components, bool skinned, bool eight, size_t skin_joints,
                        MeshSource* out) {
  SkinnedMesh& g = out->geometry;
  g.influence_count = skinned ? (eight ? 8 : 4) : 0;
  g.joint_count = uint32_t(skin_joints);
  for (const auto& kv : components) {
    VertexAttribute a;
    a.name = kv.first;
    a.component_count = kv.second;
    AttributeFormat f;
    for (const PrimitiveSlot& s : out->slots) {
      auto it = s.attributes.find(kv.first);
      if (it != s.attributes.end()) f = it->second;
    }
    a.kind = starts_with(kv.first, "TARGET") ? AttributeKind::kGeneric : kind_of(kv.first, f);
    g.attributes.push_back(std::move(a));
  }
}

// ---- one primitive's vertices ----

// Appends the primitive's positions to G (all finite), its vertex range to SLOT, and their number
// to *COUNT.
bool read_positions(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                    PrimitiveSlot* slot, SkinnedMesh* g, size_t* count, std::string* error) {
  std::vector<float> pos;
  int nc = 0;
  if (!read_accessor_floats(model, prim.attributes.at("POSITION"), {TINYGLTF_TYPE_VEC3}, &pos, &nc, error)) {
    *error = where + " POSITION: " + *error;
    return false;
  }
  const size_t nv = pos.size() / 3, base = g->x.size();
  slot->first_vertex = uint32_t(base);
  slot->vertex_count = uint32_t(nv);
  for (size_t v = 0; v < nv; ++v) {
    if (!std::isfinite(pos[v * 3]) || !std::isfinite(pos[v * 3 + 1]) || !std::isfinite(pos[v * 3 + 2])) {
      *error = where + ": vertex " + std::to_string(v) + " has a NaN or infinite position";
      return false;
    }
    g->x.push_back(pos[v * 3]);
    g->y.push_back(pos[v * 3 + 1]);
    g->z.push_back(pos[v * 3 + 2]);
  }
  *count = nv;
  return true;
}

// The accessor of the geometry's attribute NAME in PRIM ("TARGETk/NAME": in its morph target k),
// or -1 when the primitive has none.
int attribute_accessor(const tinygltf::Primitive& prim, const std::string& name) {
  int accessor = -1;
  const size_t slash = name.find('/');
  if (starts_with(name, "TARGET") && slash != std::string::npos) {
    const size_t t = size_t(std::stoul(name.substr(6, slash - 6)));
    if (t < prim.targets.size()) {
      auto it = prim.targets[t].find(name.substr(slash + 1));
      if (it != prim.targets[t].end()) accessor = it->second;
    }
  } else {
    auto it = prim.attributes.find(name);
    if (it != prim.attributes.end()) accessor = it->second;
  }
  return accessor;
}

// Every attribute's values for the primitive's NV vertices from BASE: its own, widened with 0 (a
// fourth component 1), or 0 where it has none (a missing colour: white).
bool read_attribute_values(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                           size_t base, size_t nv, SkinnedMesh* g, std::string* error) {
  for (VertexAttribute& a : g->attributes) {
    std::vector<float> values;
    int anc = 0;
    const int accessor = attribute_accessor(prim, a.name);
    a.values.resize((base + nv) * a.component_count, 0.0f);
    if (accessor < 0) {
      if (starts_with(a.name, "COLOR_"))  // a missing colour is white
        std::fill(a.values.begin() + long(base * a.component_count), a.values.end(), 1.0f);
      continue;
    }
    if (!read_accessor_floats(model, accessor,
                              {TINYGLTF_TYPE_SCALAR, TINYGLTF_TYPE_VEC2, TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                              &values, &anc, error)) {
      *error = where + " " + a.name + ": " + *error;
      return false;
    }
    if (values.size() / size_t(anc) != nv) {
      *error = where + ": " + a.name + " has " + std::to_string(values.size() / size_t(anc)) + " elements for " +
               std::to_string(nv) + " vertices";
      return false;
    }
    for (size_t v = 0; v < nv; ++v)
      for (uint32_t c = 0; c < a.component_count; ++c)
        a.values[(base + v) * a.component_count + c] =
            c < uint32_t(anc) ? values[v * size_t(anc) + c] : (c == 3 ? 1.0f : 0.0f);
  }
  return true;
}

// ---- one primitive's joints and weights ----

// Influence K of a set (SLOT = set * 4 + K) of geometry vertex VERTEX: in its slot, or past the
// mesh's slots in place of the weakest kept one when it is stronger.
void keep_influence(uint32_t slot, uint32_t j, float w, size_t vertex, SkinnedMesh* g, InfluenceCounts* counts) {
  if (slot < g->influence_count) {
    g->joints[slot][vertex] = w > 0 ? uint16_t(j) : 0;
    g->weights[slot][vertex] = w;
    return;
  }
  // Past the eighth influence: it takes the place of the weakest kept one if stronger.
  uint32_t weakest = 0;
  for (uint32_t s = 1; s < g->influence_count; ++s)
    if (g->weights[s][vertex] < g->weights[weakest][vertex]) weakest = s;
  if (w > 0) ++counts->capped;
  if (w > g->weights[weakest][vertex]) {
    g->joints[weakest][vertex] = uint16_t(j);
    g->weights[weakest][vertex] = w;
  }
}

// The primitive's JOINTS_SET/WEIGHTS_SET (JN, WN) for its NV vertices from BASE: finite,
// non-negative weights, each weighted joint in the skin's SKIN_JOINTS.
bool read_influence_set(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                        uint32_t set, const std::string& jn, const std::string& wn, size_t base, size_t nv,
                        size_t skin_joints, SkinnedMesh* g, InfluenceCounts* counts, std::string* error) {
  std::vector<uint32_t> joints;
  std::vector<float> weights;
  int jc = 0, wc = 0;
  if (!read_accessor_uints(model, prim.attributes.at(jn), {TINYGLTF_TYPE_VEC4}, &joints, &jc, error) ||
      !read_accessor_floats(model, prim.attributes.at(wn), {TINYGLTF_TYPE_VEC4}, &weights, &wc, error)) {
    *error = where + " " + jn + "/" + wn + ": " + *error;
    return false;
  }
  if (joints.size() != nv * 4 || weights.size() != nv * 4) {
    *error = where + ": " + jn + "/" + wn + " do not have one element per vertex";
    return false;
  }
  for (size_t v = 0; v < nv; ++v)
    for (uint32_t k = 0; k < 4; ++k) {
      const float w = weights[v * 4 + k];
      const uint32_t j = joints[v * 4 + k];
      if (!std::isfinite(w) || w < 0) {
        *error = where + ": vertex " + std::to_string(v) + " has a negative or non-finite weight";
        return false;
      }
      if (w > 0 && j >= skin_joints) {
        *error = where + ": vertex " + std::to_string(v) + " uses joint " + std::to_string(j) + " but the skin has " +
                 std::to_string(skin_joints) + " joints";
        return false;
      }
      keep_influence(set * 4 + k, j, w, base + v, g, counts);
    }
  return true;
}

// The influence slots of the primitive's NV vertices from BASE, from its JOINTS_n/WEIGHTS_n sets
// (read_influence_set); a skinned primitive without JOINTS_0/WEIGHTS_0 is an error.
bool read_influences(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                     size_t base, size_t nv, size_t skin_joints, SkinnedMesh* g, InfluenceCounts* counts,
                     std::string* error) {
  for (uint32_t s = 0; s < g->influence_count; ++s) {
    g->joints[s].resize(base + nv, 0);
    g->weights[s].resize(base + nv, 0.0f);
  }
  // Every JOINTS_n/WEIGHTS_n set the primitive has (glTF allows any number); past the
  // mesh's eight slots only the strongest influences stay.
  uint32_t sets = g->influence_count / 4;
  while (prim.attributes.count("JOINTS_" + std::to_string(sets)) && prim.attributes.count("WEIGHTS_" + std::to_string(sets)))
    ++sets;
  for (uint32_t set = 0; set < sets; ++set) {
    const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
    const bool has_j = prim.attributes.count(jn) > 0, has_w = prim.attributes.count(wn) > 0;
    if (!has_j || !has_w) {
      if (set == 0) {
        *error = where + " is skinned (its node has a skin) but has no " + (has_j ? wn : jn);
        return false;
      }
      continue;
    }
    if (!read_influence_set(model, prim, where, set, jn, wn, base, nv, skin_joints, g, counts, error)) return false;
  }
  return true;
}

// The weights of each of the NV vertices from BASE scaled to sum to one where they do not (within
// 2e-3); all-zero weights are an error.
bool normalize_weights(const std::string& where, size_t base, size_t nv, SkinnedMesh* g, InfluenceCounts* counts,
                       std::string* error) {
  for (size_t v = 0; v < nv; ++v) {
    double sum = 0;
    for (uint32_t s = 0; s < g->influence_count; ++s) sum += g->weights[s][base + v];
    if (!(sum > 0)) {
      *error = where + ": vertex " + std::to_string(v) + " has all-zero weights";
      return false;
    }
    if (std::fabs(sum - 1.0) > 2e-3) {
      ++counts->renormalized;
      for (uint32_t s = 0; s < g->influence_count; ++s) g->weights[s][base + v] = float(g->weights[s][base + v] / sum);
    }
  }
  return true;
}

// ---- one primitive's triangles ----

// Triangle corner list of a primitive (indices or implicit), strips and fans converted.
bool triangle_corners(const tinygltf::Model& model, const tinygltf::Primitive& prim, size_t vertex_count,
                      const std::string& where, std::vector<uint32_t>* out, std::string* error) {
  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    int nc = 0;
    if (!read_accessor_uints(model, prim.indices, {TINYGLTF_TYPE_SCALAR}, &idx, &nc, error)) {
      *error = where + " indices: " + *error;
      return false;
    }
    for (size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] >= vertex_count) {
        *error = where + ": index " + std::to_string(idx[i]) + " at position " + std::to_string(i) +
                 " is out of range (" + std::to_string(vertex_count) + " vertices)";
        return false;
      }
    }
  } else {
    idx.resize(vertex_count);
    for (size_t i = 0; i < vertex_count; ++i) idx[i] = uint32_t(i);
  }
  out->clear();
  if (prim.mode == TINYGLTF_MODE_TRIANGLES || prim.mode == -1) {
    if (idx.size() % 3 != 0) {
      *error = where + ": " + std::to_string(idx.size()) + " triangle indices is not a multiple of 3";
      return false;
    }
    *out = std::move(idx);
  } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      if (i % 2 == 0)
        out->insert(out->end(), {idx[i], idx[i + 1], idx[i + 2]});
      else
        out->insert(out->end(), {idx[i + 1], idx[i], idx[i + 2]});
    }
  } else {  // fan
    for (size_t i = 1; i + 1 < idx.size(); ++i) out->insert(out->end(), {idx[0], idx[i], idx[i + 1]});
  }
  return true;
}

// At least 95% of the corners carry their own face's normal (and no vertex is shared by faces
// with different normals): the primitive is flat shaded.
bool is_flat_shaded(const SkinnedMesh& g, const std::vector<uint32_t>& corners, uint32_t base) {
  const VertexAttribute* normal = nullptr;
  for (const VertexAttribute& a : g.attributes)
    if (a.kind == AttributeKind::kNormal && a.component_count == 3) normal = &a;
  if (!normal || corners.empty()) return false;
  size_t flat = 0;
  for (size_t t = 0; t < corners.size() / 3; ++t) {
    const uint32_t v[3] = {base + corners[t * 3], base + corners[t * 3 + 1], base + corners[t * 3 + 2]};
    const double e1[3] = {double(g.x[v[1]]) - g.x[v[0]], double(g.y[v[1]]) - g.y[v[0]], double(g.z[v[1]]) - g.z[v[0]]};
    const double e2[3] = {double(g.x[v[2]]) - g.x[v[0]], double(g.y[v[2]]) - g.y[v[0]], double(g.z[v[2]]) - g.z[v[0]]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      const float* vn = &normal->values[size_t(v[k]) * 3];
      if ((vn[0] * n[0] + vn[1] * n[1] + vn[2] * n[2]) / len > 0.999) ++flat;
    }
  }
  return double(flat) >= 0.95 * double(corners.size());
}

// The primitive's triangles appended to G with material id SI; a flat-shaded one (is_flat_shaded)
// has its NORMAL and TANGENT values zeroed.
bool add_triangles(const tinygltf::Model& model, const tinygltf::Primitive& prim, size_t si, const std::string& where,
                   size_t base, size_t nv, PrimitiveSlot* slot, SkinnedMesh* g, std::string* error) {
  std::vector<uint32_t> corners;
  if (!triangle_corners(model, prim, nv, where, &corners, error)) return false;
  for (uint32_t c : corners) g->indices.push_back(uint32_t(base) + c);
  g->materials.insert(g->materials.end(), corners.size() / 3, uint32_t(si));
  slot->flat_shaded = is_flat_shaded(*g, corners, uint32_t(base));
  if (slot->flat_shaded) {
    for (VertexAttribute& a : g->attributes)
      if (a.kind == AttributeKind::kNormal || a.kind == AttributeKind::kTangent)
        std::fill(a.values.begin() + long(base * a.component_count), a.values.begin() + long((base + nv) * a.component_count),
                  0.0f);
  }
  return true;
}

// ---- the mesh ----

// Slot SI's primitive appended to OUT's geometry: positions, attribute values, joints and weights
// (SKINNED) and triangles.
bool read_slot(const tinygltf::Model& model, const tinygltf::Mesh& mesh, const std::string& label, size_t si,
               bool skinned, size_t skin_joints, MeshSource* out, InfluenceCounts* counts, std::string* error) {
  PrimitiveSlot& slot = out->slots[si];
  SkinnedMesh& g = out->geometry;
  const tinygltf::Primitive& prim = mesh.primitives[size_t(slot.primitive)];
  const std::string where = label + " primitive " + std::to_string(slot.primitive);
  const size_t base = g.x.size();
  size_t nv = 0;
  if (!read_positions(model, prim, where, &slot, &g, &nv, error)) return false;
  if (!read_attribute_values(model, prim, where, base, nv, &g, error)) return false;
  if (skinned) {
    if (!read_influences(model, prim, where, base, nv, skin_joints, &g, counts, error)) return false;
    if (!normalize_weights(where, base, nv, &g, counts, error)) return false;
  }
  return add_triangles(model, prim, si, where, base, nv, &slot, &g, error);
}

// The mesh's warnings (influences capped, weights renormalized), and the merged geometry
// validated.
bool finish_mesh(const std::string& label, const InfluenceCounts& counts, const SkinnedMesh& g, ImportedScene* scene,
                 std::string* error) {
  if (counts.capped > 0)
    scene->warnings.push_back(label + ": " + std::to_string(counts.capped) +
                              " influences past the eighth of their vertex; the eight strongest of each vertex kept");
  if (counts.renormalized > 0)
    scene->warnings.push_back(label + ": " + std::to_string(counts.renormalized) +
                              " vertices had weights that do not sum to one; renormalized");
  std::string message;
  if (g.validate(&message) != Status::kOk) {
    *error = label + ": " + message;
    return false;
  }
  return true;
}

}  // namespace

namespace internal {

bool read_mesh(const tinygltf::Model& model, int mesh_index, int skin_index, ImportedScene* scene, MeshSource* out,
               std::string* error) {
  const tinygltf::Mesh& mesh = model.meshes[size_t(mesh_index)];
  const std::string label = mesh_label(model, mesh_index);
  out->mesh = mesh_index;
  out->skin = skin_index;
  const size_t skin_joints = skin_index >= 0 ? scene->skeleton.skins[size_t(skin_index)].joints.size() : 0;

  std::map<std::string, uint32_t> components;  // attribute -> component count, over the slots
  bool eight = false;
  if (!find_triangle_slots(model, mesh, label, scene, out, &components, &eight, error)) return false;
  if (out->slots.empty()) return true;

  const bool skinned = skin_index >= 0;
  declare_attributes(components, skinned, eight, skin_joints, out);
  InfluenceCounts counts;
  for (size_t si = 0; si < out->slots.size(); ++si)
    if (!read_slot(model, mesh, label, si, skinned, skin_joints, out, &counts, error)) return false;
  return finish_mesh(label, counts, out->geometry, scene, error);
}

}  // namespace internal
}  // namespace poselod
