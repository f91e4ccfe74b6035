// SPDX-License-Identifier: MIT
#include "gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "gltf_accessors.h"
#include "gltf_io.h"
#include "poselod/offline/influences.h"

namespace poselod {
namespace {

constexpr int kNewBuffer = -1;  // buffer index of views that live in AccessorWriter bytes

// Extensions known not to refer to accessors or buffer views by index (or handled here). MSFT_lod
// refers to nodes and materials, which are never renumbered (new ones are only appended).
bool extension_is_safe(const std::string& name) {
  static const char* kSafe[] = {"KHR_materials_", "KHR_texture_transform", "KHR_lights_punctual", "KHR_texture_basisu",
                                "EXT_texture_webp", "EXT_texture_avif", "KHR_mesh_quantization", "KHR_materials_variants",
                                "KHR_xmp", "KHR_animation_pointer", "EXT_lights_image_based", "MSFT_lod"};
  for (const char* s : kSafe)
    if (name.rfind(s, 0) == 0) return true;
  return false;
}

std::string sniff_mime(const std::vector<unsigned char>& b, const std::string& uri) {
  if (b.size() >= 8 && std::memcmp(b.data(), "\x89PNG", 4) == 0) return "image/png";
  if (b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8) return "image/jpeg";
  if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0)
    return "image/webp";
  if (b.size() >= 12 && std::memcmp(b.data() + 4, "ftypavif", 8) == 0) return "image/avif";
  if (b.size() >= 12 && std::memcmp(b.data(), "\xabKTX 20", 7) == 0) return "image/ktx2";
  const size_t dot = uri.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : uri.substr(dot + 1);
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  return "application/octet-stream";
}

int weight_type_max(int component_type) {
  return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 255
         : component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 65535
                                                                     : 0;
}

// Per-face normals (or tangents, from TEXCOORD_0 when there is one) of a flat-shaded slot:
// `order` lists the output vertices' mesh vertices, three per triangle, in triangle order.
void flat_frames(const SkinnedMesh& mesh, const std::vector<uint32_t>& order,
                 bool normals, uint32_t nc, std::vector<float>* values) {
  const VertexAttribute* uv = nullptr;
  for (const VertexAttribute& a : mesh.attributes)
    if (a.name == "TEXCOORD_0" && a.component_count >= 2) uv = &a;
  for (size_t i = 0; i + 2 < order.size(); i += 3) {
    const uint32_t v[3] = {order[i], order[i + 1], order[i + 2]};
    const double e1[3] = {double(mesh.x[v[1]]) - mesh.x[v[0]], double(mesh.y[v[1]]) - mesh.y[v[0]],
                          double(mesh.z[v[1]]) - mesh.z[v[0]]};
    const double e2[3] = {double(mesh.x[v[2]]) - mesh.x[v[0]], double(mesh.y[v[2]]) - mesh.y[v[0]],
                          double(mesh.z[v[2]]) - mesh.z[v[0]]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c = len > 0 ? c / len : 0.0;
    double out[4] = {n[0], n[1], n[2], 1.0};
    if (!normals) {
      // Tangent along increasing u: t = (dv2 e1 - dv1 e2) / det, made orthogonal to n.
      double t[3] = {e1[0], e1[1], e1[2]}, w = 1.0;
      if (uv) {
        const float* a = &uv->values[size_t(v[0]) * uv->component_count];
        const float* b = &uv->values[size_t(v[1]) * uv->component_count];
        const float* c = &uv->values[size_t(v[2]) * uv->component_count];
        const double du1 = b[0] - a[0], dv1 = b[1] - a[1], du2 = c[0] - a[0], dv2 = c[1] - a[1];
        const double det = du1 * dv2 - du2 * dv1;
        if (std::fabs(det) > 1e-20) {
          for (int k = 0; k < 3; ++k) t[k] = (dv2 * e1[k] - dv1 * e2[k]) / det;
          double bt[3];
          for (int k = 0; k < 3; ++k) bt[k] = (du1 * e2[k] - du2 * e1[k]) / det;
          const double cx[3] = {n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]};
          w = (cx[0] * bt[0] + cx[1] * bt[1] + cx[2] * bt[2]) < 0 ? -1.0 : 1.0;
        }
      }
      const double d = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
      for (int k = 0; k < 3; ++k) t[k] -= d * n[k];
      const double tl = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
      for (int k = 0; k < 3; ++k) out[k] = tl > 0 ? t[k] / tl : (k == 0 ? 1.0 : 0.0);
      out[3] = w;
    }
    for (size_t k = 0; k < 3; ++k)
      for (uint32_t c = 0; c < nc; ++c) (*values)[(i + k) * nc + c] = float(out[c]);
  }
}

// ---- write_mesh's steps ----

// The output vertices of one slot (mesh vertices in `order`) and its triangles (`indices`, three
// per triangle, into `order`).
struct SlotVertices {
  std::vector<uint32_t> order, indices;
};

// The slot's vertices in their order in the mesh (the input's order, maybe cache-optimized); a
// flat-shaded slot gets three vertices per triangle again, in triangle order.
SlotVertices gather_slot_vertices(const SkinnedMesh& mesh, size_t si, bool flat_shaded) {
  const size_t nt = mesh.triangle_count();
  SlotVertices sv;
  std::vector<uint32_t>& order = sv.order;
  std::vector<uint32_t>& indices = sv.indices;
  std::vector<uint32_t> remap(mesh.vertex_count(), ~0u);
  if (flat_shaded) {
    for (size_t t = 0; t < nt; ++t)
      if (mesh.materials[t] == si)
        for (int k = 0; k < 3; ++k) {
          indices.push_back(uint32_t(order.size()));
          order.push_back(mesh.indices[t * 3 + size_t(k)]);
        }
  } else {
    for (size_t t = 0; t < nt; ++t)
      if (mesh.materials[t] == si)
        for (int k = 0; k < 3; ++k) remap[mesh.indices[t * 3 + size_t(k)]] = 0;
    for (uint32_t v = 0; v < remap.size(); ++v)
      if (remap[v] == 0) {
        remap[v] = uint32_t(order.size());
        order.push_back(v);
      }
    for (size_t t = 0; t < nt; ++t)
      if (mesh.materials[t] == si)
        for (int k = 0; k < 3; ++k) indices.push_back(remap[mesh.indices[t * 3 + size_t(k)]]);
  }
  return sv;
}

// The input primitive of the slot (material, extensions, extras) as triangles, without its
// attributes, with one empty morph target per target of the slot.
tinygltf::Primitive start_primitive(const tinygltf::Mesh& in_mesh, const PrimitiveSlot& slot) {
  tinygltf::Primitive prim = in_mesh.primitives[size_t(slot.primitive)];
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes.clear();
  prim.targets.assign(slot.targets.size(), {});
  return prim;
}

void write_positions(const SkinnedMesh& mesh, const std::vector<uint32_t>& order, tinygltf::Model* out,
                     AccessorWriter* writer, tinygltf::Primitive* prim) {
  const size_t nv = order.size();
  std::vector<float> pos(nv * 3);
  for (size_t i = 0; i < nv; ++i) {
    pos[i * 3] = mesh.x[order[i]];
    pos[i * 3 + 1] = mesh.y[order[i]];
    pos[i * 3 + 2] = mesh.z[order[i]];
  }
  prim->attributes["POSITION"] =
      writer->add_floats(out, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false, true, TINYGLTF_TARGET_ARRAY_BUFFER);
}

// Where a mesh attribute goes in the slot's primitive: an attribute, or ("TARGETn/NAME") attribute
// NAME of morph target n; `format` is null when the slot has no such attribute.
struct AttributePlace {
  const AttributeFormat* format = nullptr;
  bool is_target = false;
  size_t target = 0;
  std::string name;
};

AttributePlace find_attribute_place(const PrimitiveSlot& slot, const VertexAttribute& a) {
  AttributePlace place;
  const size_t slash = a.name.find('/');
  place.is_target = a.name.rfind("TARGET", 0) == 0 && slash != std::string::npos;
  place.name = a.name;
  if (place.is_target) {
    place.target = size_t(std::stoul(a.name.substr(6, slash - 6)));
    place.name = a.name.substr(slash + 1);
    if (place.target >= slot.targets.size()) return place;
    auto it = slot.targets[place.target].find(place.name);
    if (it != slot.targets[place.target].end()) place.format = &it->second;
  } else {
    auto it = slot.attributes.find(a.name);
    if (it != slot.attributes.end()) place.format = &it->second;
  }
  return place;
}

// Every vertex attribute and morph target attribute the slot had, in the mesh's attribute order:
// floats, except discrete attributes in their own component type; a flat-shaded slot's normals
// and tangents per face.
void write_attributes(const SkinnedMesh& mesh, const PrimitiveSlot& slot, const std::vector<uint32_t>& order,
                      tinygltf::Model* out, AccessorWriter* writer, tinygltf::Primitive* prim) {
  const size_t nv = order.size();
  for (const VertexAttribute& a : mesh.attributes) {
    const AttributePlace place = find_attribute_place(slot, a);
    if (!place.format) continue;
    const AttributeFormat* format = place.format;
    const uint32_t nc = std::min<uint32_t>(a.component_count, uint32_t(component_count(format->type)));
    std::vector<float> values(nv * nc);
    for (size_t i = 0; i < nv; ++i)
      for (uint32_t c = 0; c < nc; ++c) values[i * nc + c] = a.values[size_t(order[i]) * a.component_count + c];
    if (slot.flat_shaded && !place.is_target && (a.kind == AttributeKind::kNormal || a.kind == AttributeKind::kTangent))
      flat_frames(mesh, order, a.kind == AttributeKind::kNormal, nc, &values);
    int component = TINYGLTF_COMPONENT_TYPE_FLOAT;
    bool normalized = false;
    if (a.kind == AttributeKind::kDiscrete) {
      component = format->component_type;
      normalized = format->normalized;
    }
    const int index = writer->add_floats(out, values, format->type, component, normalized,
                                         place.is_target && place.name == "POSITION", TINYGLTF_TARGET_ARRAY_BUFFER);
    if (place.is_target)
      prim->targets[place.target][place.name] = index;
    else
      prim->attributes[a.name] = index;
  }
}

// JOINTS_n and WEIGHTS_n for every set of four influences the slot had: joints in their own type
// (unsigned short when one is past 255), weights in theirs, quantized so that they sum to one.
void write_influences(const SkinnedMesh& mesh, const PrimitiveSlot& slot, const std::vector<uint32_t>& order,
                      tinygltf::Model* out, AccessorWriter* writer, tinygltf::Primitive* prim) {
  if (mesh.influence_count == 0) return;
  const size_t nv = order.size();
  uint32_t max_joint = 0;
  for (size_t i = 0; i < nv; ++i)
    for (uint32_t s = 0; s < mesh.influence_count; ++s) max_joint = std::max<uint32_t>(max_joint, mesh.joints[s][order[i]]);
  for (uint32_t set = 0; set < mesh.influence_count / 4; ++set) {
    const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
    auto jf = slot.attributes.find(jn);
    auto wf = slot.attributes.find(wn);
    if (jf == slot.attributes.end() || wf == slot.attributes.end()) continue;
    int jtype = jf->second.component_type;
    if (max_joint > 255) jtype = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    std::vector<uint32_t> joints(nv * 4);
    std::vector<float> weights(nv * 4);
    const int wmax = weight_type_max(wf->second.component_type);
    for (size_t i = 0; i < nv; ++i) {
      const uint32_t v = order[i];
      float w[kMaxInfluences];
      for (uint32_t s = 0; s < mesh.influence_count; ++s) w[s] = mesh.weights[s][v];
      uint32_t q[kMaxInfluences];
      if (wmax > 0) quantize_weights(w, mesh.influence_count, uint32_t(wmax), q);
      for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t s = set * 4 + k;
        joints[i * 4 + k] = w[s] > 0 ? mesh.joints[s][v] : 0;
        weights[i * 4 + k] = wmax > 0 ? float(q[s]) / float(wmax) : w[s];
      }
    }
    prim->attributes[jn] = writer->add_uints(out, joints, TINYGLTF_TYPE_VEC4, jtype, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim->attributes[wn] = writer->add_floats(out, weights, TINYGLTF_TYPE_VEC4, wf->second.component_type,
                                              wf->second.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT, false,
                                              TINYGLTF_TARGET_ARRAY_BUFFER);
  }
}

// The triangles, as unsigned shorts when every vertex index fits.
void write_indices(const SlotVertices& sv, tinygltf::Model* out, AccessorWriter* writer, tinygltf::Primitive* prim) {
  const int itype = sv.order.size() <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  prim->indices = writer->add_uints(out, sv.indices, TINYGLTF_TYPE_SCALAR, itype, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
}

// New primitives for one simplified mesh, written into out->meshes[dest]: one per slot that kept
// triangles, then the untouched (point and line) primitives.
bool write_mesh(const tinygltf::Model& input, const MeshSource& source, const SkinnedMesh& mesh, size_t dest,
                tinygltf::Model* out, AccessorWriter* writer, std::string* error, std::vector<std::string>* warnings) {
  const tinygltf::Mesh& in_mesh = input.meshes[size_t(source.mesh)];
  std::vector<tinygltf::Primitive> primitives;
  for (size_t si = 0; si < source.slots.size(); ++si) {
    const PrimitiveSlot& slot = source.slots[si];
    const SlotVertices sv = gather_slot_vertices(mesh, si, slot.flat_shaded);
    if (sv.indices.empty()) {
      warnings->push_back("mesh " + std::to_string(source.mesh) + " primitive " + std::to_string(slot.primitive) +
                          " lost all its triangles and was dropped");
      continue;
    }
    tinygltf::Primitive prim = start_primitive(in_mesh, slot);
    write_positions(mesh, sv.order, out, writer, &prim);
    write_attributes(mesh, slot, sv.order, out, writer, &prim);
    write_influences(mesh, slot, sv.order, out, writer, &prim);
    write_indices(sv, out, writer, &prim);
    primitives.push_back(std::move(prim));
  }
  for (int p : source.untouched_primitives) primitives.push_back(in_mesh.primitives[size_t(p)]);
  if (primitives.empty()) {
    *error = "mesh " + std::to_string(source.mesh) + " has no triangles left after simplification";
    return false;
  }
  out->meshes[dest].primitives = std::move(primitives);
  return true;
}

// ---- pack_buffers' steps ----

void warn_unknown_extensions(const tinygltf::Model& model, std::vector<std::string>* warnings) {
  for (const std::string& ext : model.extensionsUsed)
    if (!extension_is_safe(ext))
      warnings->push_back("extension " + printable_text(ext, 80) +
                          " is kept as it is; if it refers to accessors or buffer views by index, check the output");
}

// Referenced accessors. Parts of the file the import did not read (morph targets, unused
// samplers, other meshes' primitives, instancing) can refer to accessors that do not exist:
// that is an error here, before any index is remapped.
bool find_used_accessors(const tinygltf::Model& model, std::vector<uint8_t>* used, std::string* error) {
  std::vector<uint8_t>& used_accessor = *used;
  used_accessor.assign(model.accessors.size(), 0);
  std::string bad_reference;
  auto use_accessor = [&](int a, const std::string& where) {
    if (a >= 0 && size_t(a) < used_accessor.size())
      used_accessor[size_t(a)] = 1;
    else if (a >= 0 && bad_reference.empty())
      bad_reference = where + " refers to accessor " + std::to_string(a) + ", which does not exist";
  };
  for (size_t mi = 0; mi < model.meshes.size(); ++mi)
    for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi) {
      const tinygltf::Primitive& p = model.meshes[mi].primitives[pi];
      const std::string where = "mesh " + std::to_string(mi) + " primitive " + std::to_string(pi);
      for (const auto& kv : p.attributes) use_accessor(kv.second, where + " " + kv.first);
      for (const auto& t : p.targets)
        for (const auto& kv : t) use_accessor(kv.second, where + " morph target " + kv.first);
      use_accessor(p.indices, where + " indices");
    }
  for (size_t i = 0; i < model.skins.size(); ++i)
    use_accessor(model.skins[i].inverseBindMatrices, "skin " + std::to_string(i));
  for (size_t i = 0; i < model.animations.size(); ++i)
    for (const tinygltf::AnimationSampler& s : model.animations[i].samplers) {
      use_accessor(s.input, "animation " + std::to_string(i));
      use_accessor(s.output, "animation " + std::to_string(i));
    }
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& n = model.nodes[i];
    auto it = n.extensions.find("EXT_mesh_gpu_instancing");
    if (it == n.extensions.end() || !it->second.Has("attributes")) continue;
    const tinygltf::Value& attrs = it->second.Get("attributes");
    for (const std::string& key : attrs.Keys())
      use_accessor(attrs.Get(key).GetNumberAsInt(), "node " + std::to_string(i) + " EXT_mesh_gpu_instancing");
  }
  if (!bad_reference.empty()) {
    *error = bad_reference;
    return false;
  }
  return true;
}

// Referenced buffer views: those of the used accessors (sparse ones' too) and of the images, each
// reference checked to name a view that exists.
bool find_used_views(const tinygltf::Model& model, const std::vector<uint8_t>& used_accessor, std::vector<uint8_t>* used,
                     std::string* error) {
  std::vector<uint8_t>& used_view = *used;
  used_view.assign(model.bufferViews.size(), 0);
  auto use_view = [&](int v) {
    if (v >= 0 && size_t(v) < used_view.size()) used_view[size_t(v)] = 1;
  };
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    if (!used_accessor[i]) continue;
    const tinygltf::Accessor& a = model.accessors[i];
    use_view(a.bufferView);
    if (a.sparse.isSparse) {
      use_view(a.sparse.indices.bufferView);
      use_view(a.sparse.values.bufferView);
    }
  }
  for (size_t i = 0; i < model.images.size(); ++i) {
    const int v = model.images[i].bufferView;
    if (v >= int(model.bufferViews.size())) {
      *error = "image " + std::to_string(i) + " refers to buffer view " + std::to_string(v) + ", which does not exist";
      return false;
    }
    use_view(v);
  }
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    if (!used_accessor[i]) continue;
    const tinygltf::Accessor& a = model.accessors[i];
    for (int v : {a.bufferView, a.sparse.isSparse ? a.sparse.indices.bufferView : -1,
                  a.sparse.isSparse ? a.sparse.values.bufferView : -1})
      if (v >= int(model.bufferViews.size())) {
        *error = "accessor " + std::to_string(i) + " refers to buffer view " + std::to_string(v) + ", which does not exist";
        return false;
      }
  }
  return true;
}

// The single buffer the packed model has, its views, and where each input view went (-1: dropped).
struct PackedViews {
  std::vector<unsigned char> data;
  std::vector<int> view_remap;
  std::vector<tinygltf::BufferView> views;
};

// New single buffer: kept input views (each from a 16-byte boundary), then the appended bytes (the
// views in them, buffer kNewBuffer, moved past the kept ones), padded to 4 bytes.
bool pack_views(const tinygltf::Model& model, const std::vector<uint8_t>& used_view,
                const std::vector<unsigned char>& appended, PackedViews* out, std::string* error) {
  std::vector<unsigned char>& data = out->data;
  std::vector<int>& view_remap = out->view_remap;
  std::vector<tinygltf::BufferView>& views = out->views;
  view_remap.assign(model.bufferViews.size(), -1);
  std::vector<size_t> appended_views;
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    if (!used_view[i]) continue;
    tinygltf::BufferView v = model.bufferViews[i];
    if (v.buffer == kNewBuffer) {
      appended_views.push_back(views.size());
    } else {
      if (v.buffer < 0 || size_t(v.buffer) >= model.buffers.size() ||
          v.byteOffset > model.buffers[size_t(v.buffer)].data.size() ||
          v.byteLength > model.buffers[size_t(v.buffer)].data.size() - v.byteOffset) {
        *error = "buffer view " + std::to_string(i) + " runs past the end of its buffer";
        return false;
      }
      while (data.size() % 16) data.push_back(0);
      const unsigned char* src = model.buffers[size_t(v.buffer)].data.data() + v.byteOffset;
      const size_t offset = data.size();
      data.insert(data.end(), src, src + v.byteLength);
      v.byteOffset = offset;
      v.buffer = 0;
    }
    view_remap[i] = int(views.size());
    views.push_back(v);
  }
  while (data.size() % 16) data.push_back(0);
  const size_t base = data.size();
  data.insert(data.end(), appended.begin(), appended.end());
  for (size_t k : appended_views) {
    views[k].byteOffset += base;
    views[k].buffer = 0;
  }
  while (data.size() % 4) data.push_back(0);
  return true;
}

// The used accessors, in order, on the packed views; ACC_REMAP gets where each input accessor
// went (-1: dropped).
std::vector<tinygltf::Accessor> kept_accessors(const tinygltf::Model& model, const std::vector<uint8_t>& used_accessor,
                                               const std::vector<int>& view_remap, std::vector<int>* acc_remap) {
  acc_remap->assign(model.accessors.size(), -1);
  std::vector<tinygltf::Accessor> accessors;
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    if (!used_accessor[i]) continue;
    tinygltf::Accessor a = model.accessors[i];
    if (a.bufferView >= 0) a.bufferView = view_remap[size_t(a.bufferView)];
    if (a.sparse.isSparse) {
      a.sparse.indices.bufferView = view_remap[size_t(a.sparse.indices.bufferView)];
      a.sparse.values.bufferView = view_remap[size_t(a.sparse.values.bufferView)];
    }
    (*acc_remap)[i] = int(accessors.size());
    accessors.push_back(std::move(a));
  }
  return accessors;
}

// Every accessor index in the model (primitives, morph targets, skins, animation samplers,
// EXT_mesh_gpu_instancing) renumbered by ACC_REMAP.
void remap_accessor_references(const std::vector<int>& acc_remap, tinygltf::Model* model) {
  auto remap_accessor = [&](int& a) {
    if (a >= 0) a = size_t(a) < acc_remap.size() ? acc_remap[size_t(a)] : -1;
  };
  for (tinygltf::Mesh& m : model->meshes)
    for (tinygltf::Primitive& p : m.primitives) {
      for (auto& kv : p.attributes) remap_accessor(kv.second);
      for (auto& t : p.targets)
        for (auto& kv : t) remap_accessor(kv.second);
      remap_accessor(p.indices);
    }
  for (tinygltf::Skin& s : model->skins) remap_accessor(s.inverseBindMatrices);
  for (tinygltf::Animation& a : model->animations)
    for (tinygltf::AnimationSampler& s : a.samplers) {
      remap_accessor(s.input);
      remap_accessor(s.output);
    }
  for (tinygltf::Node& n : model->nodes) {
    auto it = n.extensions.find("EXT_mesh_gpu_instancing");
    if (it == n.extensions.end() || !it->second.Has("attributes")) continue;
    tinygltf::Value::Object ext = it->second.Get<tinygltf::Value::Object>();
    tinygltf::Value::Object attrs = ext["attributes"].Get<tinygltf::Value::Object>();
    for (auto& kv : attrs) {
      int a = kv.second.GetNumberAsInt();
      remap_accessor(a);
      kv.second = tinygltf::Value(a);
    }
    ext["attributes"] = tinygltf::Value(attrs);
    it->second = tinygltf::Value(ext);
  }
}

// The model's accessors, views and buffers replaced by the packed ones (the one buffer keeps the
// first input buffer's name and extras; none when it is empty).
void replace_buffers(std::vector<tinygltf::Accessor> accessors, PackedViews packed, tinygltf::Model* model) {
  model->accessors = std::move(accessors);
  model->bufferViews = std::move(packed.views);
  tinygltf::Buffer buffer;
  buffer.data = std::move(packed.data);
  if (!model->buffers.empty()) {
    buffer.name = model->buffers[0].name;
    buffer.extras = model->buffers[0].extras;
  }
  model->buffers.clear();
  if (!buffer.data.empty()) model->buffers.push_back(std::move(buffer));
}

}  // namespace

bool pack_buffers(tinygltf::Model* model, const std::vector<unsigned char>& appended, std::string* error,
                  std::vector<std::string>* warnings) {
  warn_unknown_extensions(*model, warnings);
  std::vector<uint8_t> used_accessor, used_view;
  if (!find_used_accessors(*model, &used_accessor, error)) return false;
  if (!find_used_views(*model, used_accessor, &used_view, error)) return false;
  PackedViews packed;
  if (!pack_views(*model, used_view, appended, &packed, error)) return false;
  std::vector<int> acc_remap;
  std::vector<tinygltf::Accessor> accessors = kept_accessors(*model, used_accessor, packed.view_remap, &acc_remap);
  remap_accessor_references(acc_remap, model);
  for (tinygltf::Image& img : model->images)
    if (img.bufferView >= 0) img.bufferView = packed.view_remap[size_t(img.bufferView)];
  replace_buffers(std::move(accessors), std::move(packed), model);
  return true;
}

namespace {

// Embeds URI images, then packs every buffer view into one buffer: the views `writer` made (the
// ones after the input's) are placed from its bytes.
bool finish_model(const tinygltf::Model& input, AccessorWriter* writer, tinygltf::Model* model, std::string* error,
                  std::vector<std::string>* warnings) {
  // Embed URI images; drop the decoded copy tinygltf kept for buffer-view images.
  for (tinygltf::Image& img : model->images) {
    if (img.bufferView < 0 && !img.image.empty()) {
      if (img.mimeType.empty()) img.mimeType = sniff_mime(img.image, img.uri);
      img.bufferView = writer->add_bytes(model, img.image.data(), img.image.size());
      img.uri.clear();
    } else if (img.bufferView < 0 && !img.uri.empty()) {
      warnings->push_back("image '" + img.uri + "' could not be read; its URI is kept as it is");
    }
    img.image.clear();
    img.as_is = false;
  }
  // Views created by the writer live in its bytes until pack_buffers places them.
  for (size_t v = input.bufferViews.size(); v < model->bufferViews.size(); ++v) model->bufferViews[v].buffer = kNewBuffer;
  return pack_buffers(model, writer->bytes(), error, warnings);
}

// Leaves out the meshes marked in `drop`: the nodes drawing them lose their mesh and skin, the
// other meshes' indices follow.
void drop_meshes(const std::vector<uint8_t>& drop, tinygltf::Model* model) {
  if (std::find(drop.begin(), drop.end(), 1) == drop.end()) return;
  std::vector<int> index(model->meshes.size(), -1);
  std::vector<tinygltf::Mesh> kept;
  for (size_t m = 0; m < model->meshes.size(); ++m)
    if (!drop[m]) index[m] = int(kept.size()), kept.push_back(std::move(model->meshes[m]));
  model->meshes = std::move(kept);
  for (tinygltf::Node& n : model->nodes) {
    if (n.mesh < 0 || size_t(n.mesh) >= index.size()) continue;
    n.mesh = index[size_t(n.mesh)];
    if (n.mesh < 0) n.skin = -1;
  }
}

}  // namespace

bool export_scene(const tinygltf::Model& input, const ImportedScene& scene, const std::vector<SkinnedMesh>& simplified,
                  tinygltf::Model* out, std::string* error, std::vector<std::string>* warnings,
                  const std::vector<uint8_t>* removed) {
  if (simplified.size() != scene.meshes.size() || (removed && removed->size() != scene.meshes.size())) {
    *error = "internal error: one simplified mesh per imported mesh expected";
    return false;
  }
  tinygltf::Model model = input;
  AccessorWriter writer;
  std::vector<uint8_t> drop(model.meshes.size(), 0);
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    if (removed && (*removed)[i]) {
      drop[size_t(scene.meshes[i].mesh)] = 1;
      continue;
    }
    if (!write_mesh(input, scene.meshes[i], simplified[i], size_t(scene.meshes[i].mesh), &model, &writer, error, warnings))
      return false;
  }
  drop_meshes(drop, &model);
  if (!finish_model(input, &writer, &model, error, warnings)) return false;
  *out = std::move(model);
  return true;
}

bool export_lod_chain(const tinygltf::Model& input, const ImportedScene& scene,
                      const std::vector<std::vector<SkinnedMesh>>& lods, const std::vector<std::vector<double>>& coverage,
                      const std::vector<std::vector<double>>& errors, tinygltf::Model* out, std::string* error,
                      std::vector<std::string>* warnings) {
  if (lods.size() != scene.meshes.size() || coverage.size() != scene.meshes.size() || errors.size() != scene.meshes.size()) {
    *error = "internal error: one LOD list per imported mesh expected";
    return false;
  }
  tinygltf::Model model = input;
  AccessorWriter writer;
  const size_t input_nodes = model.nodes.size();
  bool any = false;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const MeshSource& src = scene.meshes[i];
    if (lods[i].empty()) continue;
    if (coverage[i].size() != lods[i].size() + 1 || errors[i].size() != lods[i].size() + 1) {
      *error = "internal error: one screen coverage and one error per level expected";
      return false;
    }
    std::vector<int> lod_meshes;  // -1: the level draws nothing
    for (size_t k = 0; k < lods[i].size(); ++k) {
      if (lods[i][k].triangle_count() == 0) {
        lod_meshes.push_back(-1);
        continue;
      }
      const size_t dest = model.meshes.size();
      model.meshes.push_back(input.meshes[size_t(src.mesh)]);
      tinygltf::Mesh& m = model.meshes.back();
      m.name = (m.name.empty() ? "mesh" + std::to_string(src.mesh) : m.name) + "_LOD" + std::to_string(k + 1);
      if (!write_mesh(input, src, lods[i][k], dest, &model, &writer, error, warnings)) return false;
      lod_meshes.push_back(int(dest));
    }
    tinygltf::Value::Array cover;
    for (double c : coverage[i]) cover.push_back(tinygltf::Value(c));
    tinygltf::Value::Array level_errors;
    for (double e : errors[i]) level_errors.push_back(tinygltf::Value(e));
    // Every node of the default scene that instances the mesh gets its chain of detached LOD nodes
    // (outside the hierarchy, so loaders without MSFT_lod draw only the full mesh).
    for (size_t n = 0; n < input_nodes; ++n) {
      if (model.nodes[n].mesh != src.mesh || n >= scene.in_scene.size() || !scene.in_scene[n]) continue;
      tinygltf::Value::Array ids;
      for (size_t k = 0; k < lod_meshes.size(); ++k) {
        tinygltf::Node lod;
        const tinygltf::Node& base = model.nodes[n];
        lod.name = (base.name.empty() ? "node" + std::to_string(n) : base.name) + "_LOD" + std::to_string(k + 1);
        lod.mesh = lod_meshes[k];
        lod.skin = lod.mesh >= 0 ? base.skin : -1;
        lod.translation = base.translation;
        lod.rotation = base.rotation;
        lod.scale = base.scale;
        lod.matrix = base.matrix;
        if (lod.mesh >= 0) lod.weights = base.weights;
        ids.push_back(tinygltf::Value(int(model.nodes.size())));
        model.nodes.push_back(std::move(lod));
      }
      tinygltf::Node& base = model.nodes[n];
      tinygltf::Value::Object ext;
      ext["ids"] = tinygltf::Value(ids);
      base.extensions["MSFT_lod"] = tinygltf::Value(ext);
      if (base.extras.IsObject() || base.extras.Type() == tinygltf::NULL_TYPE) {
        tinygltf::Value::Object extras = base.extras.IsObject() ? base.extras.Get<tinygltf::Value::Object>()
                                                                : tinygltf::Value::Object();
        extras["MSFT_screencoverage"] = tinygltf::Value(cover);
        extras["poselod_lod_errors"] = tinygltf::Value(level_errors);
        base.extras = tinygltf::Value(extras);
      } else {
        warnings->push_back("node '" + base.name + "' has extras that are not an object; MSFT_screencoverage and poselod_lod_errors not written");
      }
      any = true;
    }
  }
  if (any && std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "MSFT_lod") == model.extensionsUsed.end())
    model.extensionsUsed.push_back("MSFT_lod");
  if (!finish_model(input, &writer, &model, error, warnings)) return false;
  *out = std::move(model);
  return true;
}

}  // namespace poselod
