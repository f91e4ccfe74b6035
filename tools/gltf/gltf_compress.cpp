// SPDX-License-Identifier: MIT
#include "gltf_compress.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>
#include <vector>

#include "gltf_accessors.h"
#include "gltf_quantize.h"
#include "nlohmann/json.hpp"
#include "poselod/playback/impl/crc32.h"

namespace poselod {
namespace {

constexpr const char* kMeshopt = "EXT_meshopt_compression";
constexpr const char* kQuantization = "KHR_mesh_quantization";
// tinygltf writes neither buffers' nor buffer views' extensions, but it writes their extras: the
// extensions and the fallback buffer's length go there under these keys, and
// mend_compressed_json() moves them where glTF wants them.
constexpr const char* kFallbackLength = "poselod_fallback_byte_length";
constexpr const char* kExtensions = "poselod_extensions";

tinygltf::Value extras_with_extension(const char* name, tinygltf::Value::Object ext) {
  tinygltf::Value::Object extensions, extras;
  extensions[name] = tinygltf::Value(std::move(ext));
  extras[kExtensions] = tinygltf::Value(std::move(extensions));
  return tinygltf::Value(std::move(extras));
}

// What a use of an accessor turns it into.
enum class Role {
  kCopy, kPosition, kTargetPosition, kNormal, kTangent, kUnit, kWeights, kJoints, kIndices, kInverseBind, kRotation,
  kVector  // animation translations and scales
};

// One use of an accessor: what it is written as, and what that needs.
struct Use {
  Role role = Role::kCopy;
  int target = 0;          // the buffer view's target (vertex attributes, indices, none)
  int skin = -1;           // kPosition, kTargetPosition, kInverseBind: the skin whose grid applies
  int weights = -1;        // kJoints: the float WEIGHTS accessor whose quantized zeros they follow
  bool triangles = false;  // kIndices: of a triangle list (the codec's TRIANGLES mode)

  auto key() const { return std::make_tuple(int(role), target, skin, weights, triangles); }
};

struct Grid : PositionGrid {  // a skin's position grid, if its meshes have float positions
  bool used = false;
};

// `v` (elements of `nc` values) in the order `order` gives (new element -> old), if any.
template <class T>
void reorder(std::vector<T>* v, int nc, const std::vector<uint32_t>* order) {
  if (!order) return;
  std::vector<T> r(order->size() * size_t(nc));
  for (size_t e = 0; e < order->size(); ++e) std::copy_n(&(*v)[size_t((*order)[e]) * size_t(nc)], nc, &r[e * size_t(nc)]);
  v->swap(r);
}

// A new accessor's elements, tightly laid out at `stride` bytes each.
struct Elements {
  std::vector<unsigned char> bytes;
  size_t count = 0, stride = 0;
  const char* filter = nullptr;  // EXT_meshopt_compression's filter the bytes are in (compression only)
};

struct NewView {
  Elements data;
  int target = 0;
  bool vertex = false, triangles = false;  // a vertex attribute; indices of a triangle list
};

void put(std::vector<unsigned char>* b, const void* p, size_t n) {
  const unsigned char* c = static_cast<const unsigned char*>(p);
  b->insert(b->end(), c, c + n);
}

void pad(std::vector<unsigned char>* b, size_t to) {
  while (b->size() % to) b->push_back(0);
}

class Rewriter {
 public:
  Rewriter(const tinygltf::Model& in, const GltfCompression& o) : in_(in), o_(o) {}

  const tinygltf::Model& in_;
  const GltfCompression& o_;
  std::vector<Grid> grids;  // per skin
  std::vector<tinygltf::Accessor> accessors;
  std::vector<NewView> views;
  std::map<std::pair<int, decltype(Use().key())>, int> done;  // (old accessor, use) -> new accessor
  // Primitives reordered for the codecs: each vertex accessor's new order (new vertex -> old),
  // each index accessor's new indices.
  std::map<int, std::vector<uint32_t>> order, indices;
  // An accessor's type, layout and the CRC-32 of its bytes -> the accessors made with them.
  std::map<std::string, std::vector<int>> by_content;
  std::string error;

  int add_view(Elements e, int target, bool vertex, bool triangles) {
    views.push_back({std::move(e), target, vertex, triangles});
    return int(views.size() - 1);
  }

  // The accessor `old` as `use` says.
  int map(int old, const Use& use) {
    const auto key = std::make_pair(old, use.key());
    const auto it = done.find(key);
    if (it != done.end()) return it->second;
    int made = make(old, use);
    if (made < 0) return made;
    // An accessor with the same elements as one made before is that one (files that repeat a UV
    // set or share data between meshes).
    const tinygltf::Accessor& a = accessors[size_t(made)];
    const NewView& v = views[size_t(a.bufferView)];
    const std::string sig = std::to_string(a.componentType) + "/" + std::to_string(a.type) + "/" +
                            std::to_string(a.normalized) + "/" + std::to_string(v.data.stride) + "/" +
                            (v.data.filter ? v.data.filter : "") + "/" + std::to_string(v.target) + "/" +
                            std::to_string(v.triangles) + "/" + std::to_string(v.data.bytes.size()) + "/" +
                            std::to_string(crc32(v.data.bytes.data(), v.data.bytes.size()));
    std::vector<int>& same = by_content[sig];
    for (int other : same) {
      const tinygltf::Accessor& b = accessors[size_t(other)];
      if (a.minValues == b.minValues && a.maxValues == b.maxValues && v.data.bytes == views[size_t(b.bufferView)].data.bytes) {
        views.pop_back();
        accessors.pop_back();
        return done[key] = other;
      }
    }
    same.push_back(made);
    return done[key] = made;
  }

  int make(int old, const Use& use) {
    const Role role = use.role;
    const int target = use.target;
    if (old < 0 || size_t(old) >= in_.accessors.size()) {
      error = "accessor " + std::to_string(old) + " does not exist";
      return -1;
    }
    const tinygltf::Accessor& a = in_.accessors[size_t(old)];
    if (role == Role::kIndices && indices.count(old)) return make_indices(old, target);
    tinygltf::Accessor out;
    out.name = a.name;
    out.type = a.type;
    out.extras = a.extras;
    const int nc = component_count(a.type);
    Elements e;
    e.count = a.count;
    const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    std::vector<float> f;
    int components = 0;
    const auto it_order = order.find(old);
    const std::vector<uint32_t>* reorder = it_order == order.end() ? nullptr : &it_order->second;
    if (reorder) e.count = reorder->size();
    // Reads the floats, in the new order if the primitive was reordered.
    const auto read_floats = [&]() {
      if (!read_accessor_floats(in_, old, {a.type}, &f, &components, &error)) return false;
      poselod::reorder(&f, nc, reorder);
      return true;
    };
    // Quantized forms of float data (gltf_quantize.h); anything else is copied in its own type.
    const int skin = use.skin;
    const bool grid = skin >= 0 && size_t(skin) < grids.size() && grids[size_t(skin)].used;
    const bool direction = (role == Role::kNormal && nc == 3) || (role == Role::kTangent && nc == 4);
    QuantizedElements qe;
    bool quantized = true;
    if (role == Role::kInverseBind && grid && !(is_float && a.type == TINYGLTF_TYPE_MAT4)) {
      error = "inverse bind matrices of skin " + std::to_string(skin) + " are not float 4x4 matrices";
      return -1;
    }
    if (!is_float) {
      quantized = false;
    } else if (role == Role::kPosition && grid && nc == 3) {
      if (!read_floats()) return -1;
      qe = grid_positions(f, grids[size_t(skin)]);
    } else if (role == Role::kTargetPosition && grid && nc == 3) {
      if (!read_floats()) return -1;
      qe = grid_position_deltas(f, grids[size_t(skin)].step);
    } else if (direction && o_.quantize) {
      if (!read_floats()) return -1;
      qe = unit_vectors(f, nc, o_.compress);
    } else if (role == Role::kRotation && o_.compress && nc == 4) {
      if (!read_floats()) return -1;
      qe = quaternions(f);
    } else if (role == Role::kVector && o_.compress && (nc == 3 || nc == 4)) {
      if (!read_floats()) return -1;
      qe = exponent_vectors(f, nc);
      qe.min = a.minValues, qe.max = a.maxValues;
    } else if (role == Role::kUnit && o_.quantize && nc >= 2 && nc <= 4) {
      if (!read_floats()) return -1;
      quantized = unit_range_values(f, nc, &qe);
    } else if (role == Role::kWeights && o_.quantize && nc == 4) {
      if (!read_floats()) return -1;
      qe = skin_weights(f);
    } else if (role == Role::kInverseBind && grid) {
      if (!read_floats()) return -1;
      qe = grid_inverse_binds(f, grids[size_t(skin)]);
    } else {
      quantized = false;
    }
    if (quantized) {
      e.bytes = std::move(qe.bytes);
      e.stride = qe.stride;
      e.filter = qe.filter;
      out.componentType = qe.component_type;
      out.normalized = qe.normalized;
      out.minValues = qe.min;
      out.maxValues = qe.max;
    } else {
      // As it was, densely: floats as floats, integers in their own type (normalized ones too).
      out.componentType = a.componentType;
      out.normalized = a.normalized;
      out.minValues = a.minValues;
      out.maxValues = a.maxValues;
      const int cs = component_size(a.componentType);
      if (cs == 0 || nc == 0) {
        error = "accessor " + std::to_string(old) + " has an unknown type";
        return -1;
      }
      const size_t size = size_t(nc) * size_t(cs);
      e.stride = target == TINYGLTF_TARGET_ARRAY_BUFFER ? (size + 3) / 4 * 4 : size;
      if (is_float) {
        if (!read_floats()) return -1;
        for (size_t v = 0; v < e.count; ++v) {
          put(&e.bytes, &f[v * size_t(nc)], size);
          for (size_t k = size; k < e.stride; ++k) e.bytes.push_back(0);
        }
        if (reorder && !a.minValues.empty()) {  // bounds of the vertices kept
          out.minValues.assign(size_t(nc), HUGE_VAL);
          out.maxValues.assign(size_t(nc), -HUGE_VAL);
          for (size_t i = 0; i < f.size(); ++i) {
            out.minValues[i % size_t(nc)] = std::min(out.minValues[i % size_t(nc)], double(f[i]));
            out.maxValues[i % size_t(nc)] = std::max(out.maxValues[i % size_t(nc)], double(f[i]));
          }
        }
      } else if (a.normalized) {
        if (!read_floats()) return -1;
        const bool is_signed = a.componentType == TINYGLTF_COMPONENT_TYPE_BYTE || a.componentType == TINYGLTF_COMPONENT_TYPE_SHORT;
        const double scale = cs == 1 ? (is_signed ? 127.0 : 255.0) : (is_signed ? 32767.0 : 65535.0);
        if (reorder) out.minValues.clear(), out.maxValues.clear();
        for (size_t v = 0; v < e.count; ++v) {
          for (int k = 0; k < nc; ++k) {
            const long q = std::lround(double(f[v * size_t(nc) + size_t(k)]) * scale);
            const uint16_t q16 = uint16_t(int16_t(q));
            if (cs == 1) e.bytes.push_back(uint8_t(int8_t(q)));
            else put(&e.bytes, &q16, 2);
          }
          for (size_t k = size; k < e.stride; ++k) e.bytes.push_back(0);
        }
      } else {
        std::vector<uint32_t> u;
        if (!read_accessor_uints(in_, old, {a.type}, &u, &components, &error)) return -1;
        if (reorder) {
          poselod::reorder(&u, nc, reorder);
          out.minValues.clear(), out.maxValues.clear();
        }
        // Joints whose weight the quantization made 0 become joint 0, as glTF asks.
        const int wa = use.weights;
        if (role == Role::kJoints && wa >= 0 && nc == 4 && in_.accessors[size_t(wa)].count == a.count) {
          std::vector<float> wf;
          int wc = 0;
          if (!read_accessor_floats(in_, wa, {TINYGLTF_TYPE_VEC4}, &wf, &wc, &error)) return -1;
          for (size_t v = 0; v < e.count; ++v) {
            uint16_t q[4];
            quantize_weights(&wf[size_t(reorder ? (*reorder)[v] : v) * 4], q);
            for (int k = 0; k < 4; ++k)
              if (q[k] == 0) u[v * 4 + size_t(k)] = 0;
          }
          out.minValues.clear(), out.maxValues.clear();
        }
        for (size_t v = 0; v < e.count; ++v) {
          for (int k = 0; k < nc; ++k) {
            const uint32_t x = u[v * size_t(nc) + size_t(k)];
            const uint16_t x16 = uint16_t(x);
            if (cs == 1) e.bytes.push_back(uint8_t(x));
            else if (cs == 2) put(&e.bytes, &x16, 2);
            else put(&e.bytes, &x, 4);
          }
          for (size_t k = size; k < e.stride; ++k) e.bytes.push_back(0);
        }
      }
    }
    const bool vertex = target == TINYGLTF_TARGET_ARRAY_BUFFER;
    out.count = e.count;
    out.bufferView = add_view(std::move(e), target, vertex, role == Role::kIndices && use.triangles);
    out.byteOffset = 0;
    accessors.push_back(out);
    return int(accessors.size() - 1);
  }

  // A reordered primitive's indices: 16 bits when its vertices allow, else 32.
  int make_indices(int old, int target) {
    const std::vector<uint32_t>& idx = indices[old];
    uint32_t top = 0;
    for (uint32_t i : idx) top = std::max(top, i);
    tinygltf::Accessor out;
    out.name = in_.accessors[size_t(old)].name;
    out.type = TINYGLTF_TYPE_SCALAR;
    out.componentType = top < 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    Elements e;
    e.count = idx.size();
    e.stride = top < 65535 ? 2 : 4;
    for (uint32_t i : idx) {
      const uint16_t i16 = uint16_t(i);
      if (e.stride == 2) put(&e.bytes, &i16, 2);
      else put(&e.bytes, &i, 4);
    }
    out.count = e.count;
    out.bufferView = add_view(std::move(e), target, false, true);
    accessors.push_back(out);
    return int(accessors.size() - 1);
  }
};

// Orders each triangle primitive for the codecs, as gltfpack does: triangles for the vertex cache
// (meshopt_optimizeVertexCache), then vertices in the order the triangles first use them
// (meshopt_optimizeVertexFetchRemap; vertices no triangle uses are dropped). Only primitives
// whose vertex accessors no other primitive uses, all of one count, and whose indices are theirs.
bool plan_orders(const tinygltf::Model& m, Rewriter* w, std::string* error) {
  std::map<int, int> uses;
  for (const tinygltf::Mesh& mesh : m.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      for (const auto& [k, a] : p.attributes) ++uses[a];
      for (const auto& t : p.targets)
        for (const auto& [k, a] : t) ++uses[a];
      if (p.indices >= 0) ++uses[p.indices];
    }
  for (const tinygltf::Mesh& mesh : m.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES || p.indices < 0 || uses[p.indices] != 1) continue;
      std::vector<int> vertex_accessors;
      for (const auto& [k, a] : p.attributes) vertex_accessors.push_back(a);
      for (const auto& t : p.targets)
        for (const auto& [k, a] : t) vertex_accessors.push_back(a);
      bool own = !vertex_accessors.empty();
      size_t count = 0;
      for (int a : vertex_accessors) {
        if (a < 0 || size_t(a) >= m.accessors.size() || uses[a] != 1) own = false;
        else if (count == 0) count = m.accessors[size_t(a)].count;
        else if (m.accessors[size_t(a)].count != count) own = false;
      }
      if (!own || count == 0) continue;
      std::vector<uint32_t> idx;
      int nc = 0;
      if (!read_accessor_uints(m, p.indices, {TINYGLTF_TYPE_SCALAR}, &idx, &nc, error)) return false;
      if (idx.size() % 3 != 0) continue;
      bool in_range = true;
      for (uint32_t i : idx) in_range = in_range && i < count;
      if (!in_range) continue;
      std::vector<uint32_t> cached(idx.size()), remap(count);
      meshopt_optimizeVertexCache(cached.data(), idx.data(), idx.size(), count);
      const size_t kept = meshopt_optimizeVertexFetchRemap(remap.data(), cached.data(), cached.size(), count);
      std::vector<uint32_t> new_to_old(kept);
      for (size_t v = 0; v < count; ++v)
        if (remap[v] != ~0u) new_to_old[remap[v]] = uint32_t(v);
      for (uint32_t& i : cached) i = remap[i];
      w->indices[p.indices] = std::move(cached);
      for (int a : vertex_accessors) w->order[a] = new_to_old;
    }
  return true;
}

// Which semantic of a primitive's attribute is which role.
Role role_of(const std::string& semantic) {
  if (semantic == "POSITION") return Role::kPosition;
  if (semantic == "NORMAL") return Role::kNormal;
  if (semantic == "TANGENT") return Role::kTangent;
  if (semantic.rfind("TEXCOORD_", 0) == 0 || semantic.rfind("COLOR_", 0) == 0) return Role::kUnit;
  if (semantic.rfind("WEIGHTS_", 0) == 0) return Role::kWeights;
  return Role::kCopy;
}

void add_extension(std::vector<std::string>* list, const char* name) {
  if (std::find(list->begin(), list->end(), name) == list->end()) list->push_back(name);
}

}  // namespace

bool compress_gltf(tinygltf::Model* model, const GltfCompression& options, std::string* error) {
  if (!options.quantize && !options.compress) return true;
  GltfCompression o = options;
  o.quantize = true;  // compression always comes with quantization
  if (o.position_bits < 8 || o.position_bits > 16) {
    *error = "position bits must be in 8..16";
    return false;
  }
  tinygltf::Model& m = *model;
  if (m.buffers.size() > 1) {
    *error = "cannot compress a glTF with more than one buffer";
    return false;
  }
  // Every view must be one an accessor or an image uses: those are the ones rewritten.
  std::vector<uint8_t> known(m.bufferViews.size(), 0);
  for (const tinygltf::Accessor& a : m.accessors) {
    if (a.bufferView >= 0 && size_t(a.bufferView) < known.size()) known[size_t(a.bufferView)] = 1;
    if (a.sparse.isSparse) {
      for (int v : {a.sparse.indices.bufferView, a.sparse.values.bufferView})
        if (v >= 0 && size_t(v) < known.size()) known[size_t(v)] = 1;
    }
  }
  for (const tinygltf::Image& im : m.images)
    if (im.bufferView >= 0 && size_t(im.bufferView) < known.size()) known[size_t(im.bufferView)] = 2;
  for (size_t v = 0; v < known.size(); ++v)
    if (!known[v]) {
      *error = "cannot compress: buffer view " + std::to_string(v) + " is used by neither an accessor nor an image";
      return false;
    }

  Rewriter w(m, o);
  if (o.compress && !plan_orders(m, &w, error)) return false;
  // The skin each mesh is drawn with (-2: none, or more than one), and each skin's grid over the
  // positions of the meshes drawn only with it.
  std::vector<int> skin_of(m.meshes.size(), -1);
  std::vector<uint8_t> seen(m.meshes.size(), 0);
  for (const tinygltf::Node& n : m.nodes) {
    if (n.mesh < 0 || size_t(n.mesh) >= m.meshes.size()) continue;
    const size_t i = size_t(n.mesh);
    skin_of[i] = !seen[i] ? n.skin : (skin_of[i] == n.skin ? n.skin : -2);
    seen[i] = 1;
  }
  w.grids.assign(m.skins.size(), Grid());
  for (size_t s = 0; s < m.skins.size(); ++s) {
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    bool any = false, all_float = true;
    for (size_t i = 0; i < m.meshes.size(); ++i) {
      if (skin_of[i] != int(s)) continue;
      for (const tinygltf::Primitive& p : m.meshes[i].primitives) {
        const auto it = p.attributes.find("POSITION");
        if (it == p.attributes.end()) continue;
        std::vector<float> f;
        int nc = 0;
        if (it->second < 0 || size_t(it->second) >= m.accessors.size() ||
            m.accessors[size_t(it->second)].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
          all_float = false;
          continue;
        }
        if (!read_accessor_floats(m, it->second, {TINYGLTF_TYPE_VEC3}, &f, &nc, error)) return false;
        for (size_t k = 0; k < f.size(); ++k) lo[k % 3] = std::min(lo[k % 3], double(f[k])), hi[k % 3] = std::max(hi[k % 3], double(f[k]));
        any = any || !f.empty();
      }
    }
    Grid& g = w.grids[s];
    if (!any || !all_float) continue;
    const double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    for (int k = 0; k < 3; ++k) g.origin[k] = lo[k];
    g.bits = o.position_bits;
    g.step = side > 0 ? side / double((1 << o.position_bits) - 1) : 1.0;
    g.used = true;
  }
  // Every use, remapped.
  std::vector<tinygltf::Mesh> meshes = m.meshes;
  for (size_t i = 0; i < meshes.size(); ++i)
    for (tinygltf::Primitive& p : meshes[i].primitives) {
      const int skin = skin_of[i] >= 0 ? skin_of[i] : -1;
      const std::map<std::string, int> attributes = p.attributes;  // as in the input, for pairing
      for (auto& [semantic, index] : p.attributes) {
        Use use;
        use.role = role_of(semantic);
        use.target = TINYGLTF_TARGET_ARRAY_BUFFER;
        if (use.role == Role::kPosition) use.skin = skin;
        // JOINTS_n with its float WEIGHTS_n: zero weights after quantization take joint 0.
        if (semantic.rfind("JOINTS_", 0) == 0) {
          const auto it = attributes.find("WEIGHTS_" + semantic.substr(7));
          if (it != attributes.end() && it->second >= 0 && size_t(it->second) < m.accessors.size() &&
              m.accessors[size_t(it->second)].componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            use.role = Role::kJoints, use.weights = it->second;
        }
        index = w.map(index, use);
        if (index < 0) return *error = w.error, false;
      }
      for (auto& target : p.targets)
        for (auto& [semantic, index] : target) {
          Use use;
          use.target = TINYGLTF_TARGET_ARRAY_BUFFER;
          if (semantic == "POSITION") use.role = Role::kTargetPosition, use.skin = skin;
          index = w.map(index, use);
          if (index < 0) return *error = w.error, false;
        }
      if (p.indices >= 0) {
        Use use;
        use.role = Role::kIndices;
        use.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
        use.triangles = p.mode == TINYGLTF_MODE_TRIANGLES;
        p.indices = w.map(p.indices, use);
        if (p.indices < 0) return *error = w.error, false;
      }
    }
  std::vector<tinygltf::Skin> skins = m.skins;
  for (size_t s = 0; s < skins.size(); ++s) {
    if (skins[s].inverseBindMatrices < 0 && w.grids[s].used) {
      *error = "skin " + std::to_string(s) + " has no inverse bind matrices to carry the position grid";
      return false;
    }
    if (skins[s].inverseBindMatrices >= 0) {
      Use use;
      use.role = Role::kInverseBind;
      use.skin = int(s);
      skins[s].inverseBindMatrices = w.map(skins[s].inverseBindMatrices, use);
      if (skins[s].inverseBindMatrices < 0) return *error = w.error, false;
    }
  }
  std::vector<tinygltf::Animation> animations = m.animations;
  for (tinygltf::Animation& a : animations) {
    // Per sampler, the paths of the channels that use it: 1 rotation, 2 translation or scale, 4 other.
    std::vector<uint8_t> rotation(a.samplers.size(), 0);
    for (const tinygltf::AnimationChannel& c : a.channels)
      if (c.sampler >= 0 && size_t(c.sampler) < rotation.size())
        rotation[size_t(c.sampler)] |= c.target_path == "rotation" ? 1 : c.target_path == "translation" || c.target_path == "scale" ? 2 : 4;
    for (size_t k = 0; k < a.samplers.size(); ++k) {
      tinygltf::AnimationSampler& s = a.samplers[k];
      s.input = w.map(s.input, Use());
      // CUBICSPLINE outputs hold tangents, which are not unit quaternions.
      const bool quat = rotation[k] == 1 && s.interpolation != "CUBICSPLINE";
      Use use;
      use.role = quat ? Role::kRotation : rotation[k] == 2 ? Role::kVector : Role::kCopy;
      s.output = w.map(s.output, use);
      if (s.input < 0 || s.output < 0) return *error = w.error, false;
    }
  }
  // Every accessor must have been reached through a known use.
  std::vector<uint8_t> reached(m.accessors.size(), 0);
  for (const auto& [key, made] : w.done) reached[size_t(key.first)] = 1;
  for (size_t a = 0; a < reached.size(); ++a)
    if (!reached[a]) {
      *error = "cannot compress: accessor " + std::to_string(a) + " is used by something other than meshes, skins and animations";
      return false;
    }

  // Data of one kind (vertex attributes, triangle lists, other data), stride and filter goes into
  // one view, its accessors at offsets in it: fewer views, a smaller JSON.
  {
    std::map<std::tuple<size_t, std::string, int, bool, bool>, int> group;  // (stride, filter, target, vertex, triangles)
    std::vector<NewView> merged;
    std::vector<int> view_of(w.views.size());
    std::vector<size_t> offset_of(w.views.size(), 0);
    for (size_t v = 0; v < w.views.size(); ++v) {
      NewView& nv = w.views[v];
      // Index data that is not a triangle list stays alone (no codec mode joins it).
      if (nv.target == TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER && !nv.triangles) {
        view_of[v] = int(merged.size());
        merged.push_back(std::move(nv));
        continue;
      }
      const auto key = std::make_tuple(nv.data.stride, std::string(nv.data.filter ? nv.data.filter : ""), nv.target, nv.vertex,
                                       nv.triangles);
      auto it = group.find(key);
      if (it == group.end()) {
        it = group.emplace(key, int(merged.size())).first;
        NewView empty;
        empty.data.stride = nv.data.stride;
        empty.data.filter = nv.data.filter;
        empty.target = nv.target;
        empty.vertex = nv.vertex;
        empty.triangles = nv.triangles;
        merged.push_back(std::move(empty));
      }
      Elements& g = merged[size_t(it->second)].data;
      view_of[v] = it->second;
      offset_of[v] = g.bytes.size();
      g.bytes.insert(g.bytes.end(), nv.data.bytes.begin(), nv.data.bytes.end());
      g.count += nv.data.count;
    }
    for (tinygltf::Accessor& a : w.accessors) {
      a.byteOffset = offset_of[size_t(a.bufferView)];
      a.bufferView = view_of[size_t(a.bufferView)];
    }
    w.views = std::move(merged);
  }

  // The new buffer: each view coded (or as it is), then the images' bytes.
  std::vector<unsigned char> bin;
  size_t fallback = 0;
  std::vector<tinygltf::BufferView> views;
  meshopt_encodeIndexVersion(1);
  for (NewView& v : w.views) {
    tinygltf::BufferView bv;
    bv.target = v.target;
    const Elements& e = v.data;
    const size_t length = e.count * e.stride;
    bool coded = false;
    if (o.compress && e.count > 0) {
      std::vector<unsigned char> out;
      std::string mode;
      if (v.triangles && e.count % 3 == 0 && (e.stride == 2 || e.stride == 4)) {
        std::vector<uint32_t> idx(e.count);
        for (size_t k = 0; k < e.count; ++k) {
          if (e.stride == 2) {
            uint16_t x;
            std::memcpy(&x, &e.bytes[k * 2], 2);
            idx[k] = x;
          } else {
            std::memcpy(&idx[k], &e.bytes[k * 4], 4);
          }
        }
        out.resize(meshopt_encodeIndexBufferBound(e.count, e.count));
        out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), e.count));
        mode = "TRIANGLES";
      } else if (e.stride % 4 == 0 && e.stride <= 256) {
        out.resize(meshopt_encodeVertexBufferBound(e.count, e.stride));
        out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), e.bytes.data(), e.count, e.stride));
        mode = "ATTRIBUTES";
      }
      if (!out.empty()) {
        pad(&bin, 4);
        tinygltf::Value::Object ext;
        ext["buffer"] = tinygltf::Value(0);
        ext["byteOffset"] = tinygltf::Value(int(bin.size()));
        ext["byteLength"] = tinygltf::Value(int(out.size()));
        ext["byteStride"] = tinygltf::Value(int(e.stride));
        ext["count"] = tinygltf::Value(int(e.count));
        ext["mode"] = tinygltf::Value(mode);
        if (e.filter) ext["filter"] = tinygltf::Value(std::string(e.filter));
        bv.extras = extras_with_extension(kMeshopt, std::move(ext));
        bin.insert(bin.end(), out.begin(), out.end());
        fallback = (fallback + 3) / 4 * 4;
        bv.buffer = 1;
        bv.byteOffset = fallback;
        bv.byteLength = length;
        fallback += length;
        coded = true;
      }
    }
    if (!coded) {
      pad(&bin, 4);
      bv.buffer = 0;
      bv.byteOffset = bin.size();
      bv.byteLength = length;
      bin.insert(bin.end(), e.bytes.begin(), e.bytes.end());
    }
    if (v.vertex) bv.byteStride = e.stride;
    views.push_back(bv);
  }
  std::vector<tinygltf::Image> images = m.images;
  for (tinygltf::Image& im : images) {
    if (im.bufferView < 0) continue;
    const tinygltf::BufferView& old = m.bufferViews[size_t(im.bufferView)];
    if (old.buffer < 0 || size_t(old.buffer) >= m.buffers.size() || old.byteOffset + old.byteLength > m.buffers[size_t(old.buffer)].data.size()) {
      *error = "image '" + im.name + "' has a buffer view outside its buffer";
      return false;
    }
    pad(&bin, 4);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = bin.size();
    bv.byteLength = old.byteLength;
    const unsigned char* src = m.buffers[size_t(old.buffer)].data.data() + old.byteOffset;
    bin.insert(bin.end(), src, src + old.byteLength);
    views.push_back(bv);
    im.bufferView = int(views.size() - 1);
  }
  pad(&bin, 4);

  tinygltf::Buffer main;
  main.data = std::move(bin);
  if (!m.buffers.empty()) main.name = m.buffers[0].name;
  m.buffers.assign(1, main);
  if (fallback > 0) {
    tinygltf::Buffer fb;
    tinygltf::Value::Object ext;
    ext["fallback"] = tinygltf::Value(true);
    fb.extras = extras_with_extension(kMeshopt, std::move(ext));
    fb.extras.Get<tinygltf::Value::Object>()[kFallbackLength] = tinygltf::Value(int((fallback + 3) / 4 * 4));
    m.buffers.push_back(fb);
    add_extension(&m.extensionsUsed, kMeshopt);
    add_extension(&m.extensionsRequired, kMeshopt);
  }
  m.bufferViews = std::move(views);
  m.accessors = std::move(w.accessors);
  m.meshes = std::move(meshes);
  m.skins = std::move(skins);
  m.animations = std::move(animations);
  m.images = std::move(images);
  add_extension(&m.extensionsUsed, kQuantization);
  add_extension(&m.extensionsRequired, kQuantization);
  return true;
}

bool mend_compressed_json(std::string* json_text, int indent) {
  if (json_text->find(kExtensions) == std::string::npos) return false;
  nlohmann::json doc = nlohmann::json::parse(*json_text, nullptr, false);
  if (doc.is_discarded()) return false;
  bool changed = false;
  for (const char* list : {"buffers", "bufferViews"}) {
    if (!doc.contains(list) || !doc[list].is_array()) continue;
    for (nlohmann::json& b : doc[list]) {
      if (!b.contains("extras") || !b["extras"].is_object()) continue;
      nlohmann::json& extras = b["extras"];
      if (extras.contains(kExtensions) && extras[kExtensions].is_object()) {
        for (auto it = extras[kExtensions].begin(); it != extras[kExtensions].end(); ++it) b["extensions"][it.key()] = it.value();
        extras.erase(kExtensions);
        changed = true;
      }
      if (extras.contains(kFallbackLength)) {  // a fallback buffer: its length, and no data
        b["byteLength"] = extras[kFallbackLength];
        b.erase("uri");
        extras.erase(kFallbackLength);
      }
      if (extras.empty()) b.erase("extras");
    }
  }
  if (changed) *json_text = doc.dump(indent);
  return changed;
}

}  // namespace poselod
