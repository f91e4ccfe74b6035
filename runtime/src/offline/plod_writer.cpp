// SPDX-License-Identifier: MIT
#include "poselod/offline/plod_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>

#include <zstd.h>

#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/impl/plod_codec.h"
#include "poselod/playback/plod_decoder.h"

namespace poselod {
namespace {

constexpr uint32_t kNoMesh = 0xFFFFFFFFu;
constexpr size_t kMaxString = 4096;

// Little-endian appender; strings and the fixed fields of MESH, LEVELS and SKINS stay 4-byte
// aligned, the sections of BASE and SPLITS are bytes.
struct Bytes {
  std::vector<uint8_t> b;

  void u8(uint8_t v) { b.push_back(v); }
  void u16(uint16_t v) {
    b.push_back(uint8_t(v));
    b.push_back(uint8_t(v >> 8));
  }
  void u32(uint32_t v) {
    const uint8_t le[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    b.insert(b.end(), le, le + 4);
  }
  void f32(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    u32(u);
  }
  void varint(uint32_t v) { plod_put_varint(&b, v); }
  void pad() {
    while (b.size() % 4) b.push_back(0);
  }
  void string(const std::string& s) {
    u32(uint32_t(s.size()));
    b.insert(b.end(), s.begin(), s.end());
    pad();
  }
  void words(const uint32_t* p, size_t n) {
    for (size_t i = 0; i < n; ++i) u32(p[i]);
  }
  void words(const float* p, size_t n) {
    for (size_t i = 0; i < n; ++i) f32(p[i]);
  }
  // A section: its byte length, then its bytes.
  void section(const Bytes& s) {
    u32(uint32_t(s.b.size()));
    b.insert(b.end(), s.b.begin(), s.b.end());
  }
  // A section of 16-bit values (written with u16()) as two byte planes: every low byte, then every
  // high byte.
  void planes(const Bytes& s) {
    const size_t n = s.b.size() / 2;
    u32(uint32_t(s.b.size()));
    for (size_t i = 0; i < n; ++i) b.push_back(s.b[2 * i]);
    for (size_t i = 0; i < n; ++i) b.push_back(s.b[2 * i + 1]);
  }
};

struct Chunk {
  uint32_t type, mesh;
  std::vector<uint8_t> payload;
};

Status invalid(std::string* out_message, const std::string& message) {
  if (out_message) *out_message = message;
  return Status::kInvalidArgument;
}

std::vector<uint8_t> mesh_payload(const PlodMeshSource& m, const PlodVertexCode& code, float quantization_error) {
  const ProgressiveMeshData& d = *m.data;
  Bytes w;
  w.string(m.name);
  w.string(m.node);
  w.u32(uint32_t(m.skin));
  w.u32(d.vertex_count);
  w.u32(d.base_vertex_count);
  w.u32(d.material_offsets[d.material_count]);
  w.u32(d.material_count);
  w.u32(d.split_count);
  w.u32(d.float_stride);
  w.u32(d.influence_count);
  w.u32(d.joint_count);
  w.u32(uint32_t(d.layout.size()));
  for (const VertexAttribute& a : d.layout) {
    w.string(a.name);
    w.u32(uint32_t(a.kind) | a.component_count << 8);
  }
  w.words(d.material_offsets.data(), d.material_offsets.size());
  w.u32(uint32_t(d.added_triangle_slots.size()));
  w.u32(uint32_t(d.corner_index.size()));
  w.u32(uint32_t(d.update_vertex.size()));
  w.f32(float(m.error_scale));
  const std::array<float, 4> b = m.bounds[3] >= 0 ? m.bounds : plod_bounds(d, nullptr);
  for (float x : b) w.f32(x);
  // Version 3: the quantization error and the vertex code.
  w.f32(quantization_error);
  w.u32(code.position_bits);
  w.u32(code.weight_bits);
  w.words(code.origin, 3);
  w.f32(code.step);
  for (const PlodAttributeCode& a : code.attributes) {
    w.u32(uint32_t(a.encoding) | uint32_t(a.bits) << 8);
    if (a.encoding != PlodEncoding::kGrid) continue;
    for (uint32_t k = 0; k < a.components; ++k) {
      w.f32(a.lo[k]);
      w.f32(a.step[k]);
    }
  }
  return w.b;
}

std::vector<uint8_t> levels_payload(const std::vector<LevelError>& levels, float quantization_error) {
  Bytes w;
  w.u32(uint32_t(levels.size()));
  for (const LevelError& e : levels) {
    w.u32(e.splits);
    w.u32(e.triangles);
    // Rounded up: the stored error bounds the measured one plus the quantization's.
    const float sum = float(double(e.error) + double(quantization_error));
    w.f32(double(sum) < double(e.error) + double(quantization_error) ? std::nextafter(sum, HUGE_VALF) : sum);
  }
  return w.b;
}

// Writes a mesh's BASE and SPLITS payloads (plod_format.md, version 3), keeping the state a
// reader has after each split: each vertex's current lanes and influences, the index buffer and
// the corner rings. Splits are encoded in order, one chunk after the other.
class MeshEncoder {
 public:
  MeshEncoder(const ProgressiveMeshData& d, const PlodVertexCode& code, bool rings) : d_(d), code_(code), use_rings_(rings) {
    const size_t n = d.vertex_count, slots = d.influence_count;
    lanes_.assign(n * code.lanes, 0);
    joints_.assign(n * slots, 0);
    weights_.assign(n * slots, 0);
    ib_.assign(size_t(d.material_offsets[d.material_count]) * 3, 0);
    rings_.reset(n, ib_.size());
    wide_joints_ = d.joint_count > 256;
    scratch_.resize(code.lanes);
  }

  std::vector<uint8_t> base() {
    const ProgressiveMeshData& d = d_;
    const size_t slots = d.influence_count;
    Bytes w, indices, records, joints, weights;
    w.words(d.base_triangle_counts.data(), d.base_triangle_counts.size());
    uint32_t last = 0;
    for (uint32_t i : d.base_indices) {
      indices.varint(plod_zigzag32(int32_t(i - last)));
      last = i;
    }
    for (uint32_t v = 0; v < d.base_vertex_count; ++v) {
      enter(v, &d.vertex_floats[size_t(v) * d.float_stride], v > 0 ? v - 1 : kNone, &records);
      if (slots) influences(v, &d.vertex_joints[v * slots], &d.vertex_weights[v * slots], kNone, &joints, &weights);
    }
    w.section(indices);
    w.planes(records);
    w.section(joints);
    w.section(weights);
    // The reader's index buffer and rings at the base.
    size_t t = 0;
    for (uint32_t m = 0; m < d.material_count; ++m) {
      counts_[m] = d.base_triangle_counts[m];
      for (uint32_t k = 0; k < d.base_triangle_counts[m]; ++k, ++t)
        for (uint32_t c = 0; c < 3; ++c) set_corner((d.material_offsets[m] + k) * 3 + c, d.base_indices[t * 3 + c], false);
    }
    return w.b;
  }

  // Appends split s to the chunk being built.
  void split(uint32_t s) {
    const ProgressiveMeshData& d = d_;
    const size_t stride = d.float_stride, slots = d.influence_count;
    const uint32_t v0 = d.split_vertex_offsets[s], v1 = d.split_vertex_offsets[s + 1];
    const uint32_t t0 = d.split_triangle_offsets[s], t1 = d.split_triangle_offsets[s + 1];
    const uint32_t c0 = d.split_corner_offsets[s], c1 = d.split_corner_offsets[s + 1];
    const uint32_t u0 = d.split_update_offsets[s], u1 = d.split_update_offsets[s + 1];
    counts_s_.varint(v1 - v0);
    counts_s_.varint(t1 - t0);
    counts_s_.varint(c1 - c0);
    counts_s_.varint(u1 - u0);
    const uint32_t first_new = d.base_vertex_count + v0;
    for (uint32_t k = v0; k < v1; ++k) {
      const uint32_t v = d.base_vertex_count + k, parent = d.vertex_parent[k];
      parents_s_.varint(v - parent);
      enter(v, &d.vertex_floats[size_t(v) * stride], parent, &records_s_);
      if (slots) influences(v, &d.vertex_joints[size_t(v) * slots], &d.vertex_weights[size_t(v) * slots], parent, &joints_s_, &weights_s_);
    }
    // Playback's order: the added triangles, the corners, the updates.
    for (uint32_t t = t0; t < t1; ++t) {
      const uint32_t slot = d.added_triangle_slots[t];
      uint32_t m = 0;
      while (m + 1 < d.material_count && d.material_offsets[m + 1] <= slot) ++m;
      if (d.material_count > 1) materials_s_.u8(uint8_t(m));
      ++counts_[m];
      const uint32_t* tri = &d.added_triangle_indices[size_t(t) * 3];
      triangle(tri, first_new, d.base_vertex_count + v1);
      for (uint32_t c = 0; c < 3; ++c) set_corner(slot * 3 + c, tri[c], false);
    }
    for (uint32_t k = c0; k < c1; ++k) {
      const uint32_t corner = d.corner_index[k], fine = d.corner_fine[k];
      corners_s_.varint(plod_zigzag32(int32_t(fine - first_new)));
      uint32_t place = PlodCornerRings::kNone;
      if (use_rings_ && fine >= d.base_vertex_count && fine - d.base_vertex_count < d.vertex_parent.size())
        place = rings_.place(d.vertex_parent[fine - d.base_vertex_count], corner);
      if (place != PlodCornerRings::kNone) {
        corners_s_.varint(place + 1);
      } else {
        corners_s_.varint(0);
        corners_s_.varint(corner);
      }
      set_corner(corner, fine, true);
    }
    const uint32_t parent0 = v1 > v0 ? d.vertex_parent[v0] : kNone;
    for (uint32_t k = u0; k < u1; ++k) {
      const uint32_t v = d.update_vertex[k];
      update_vertices_s_.varint(v == parent0 ? 0 : 1 + plod_zigzag32(int32_t(v - first_new)));
      enter(v, &d.update_fine_floats[size_t(k) * stride], v, &update_records_s_);
      if (slots)
        influences(v, &d.update_fine_joints[size_t(k) * slots], &d.update_fine_weights[size_t(k) * slots], v, &update_joints_s_,
                   &update_weights_s_);
    }
    // Non-increasing 16-bit errors as differences, the chunk's first against kPlodErrorStart.
    const uint16_t e = plod_encode_error(d.split_error[s]);
    errors_s_.varint(uint32_t(last_error_ - e));
    last_error_ = e;
  }

  size_t pending_bytes() {
    size_t n = 8;
    for (const Bytes* b : sections()) n += 4 + b->b.size();
    return n;
  }

  // The SPLITS payload of the splits appended since the last call.
  std::vector<uint8_t> take(uint32_t first, uint32_t count) {
    last_error_ = kPlodErrorStart;
    Bytes w;
    w.u32(first);
    w.u32(count);
    for (Bytes* b : sections()) {
      if (b == &records_s_ || b == &update_records_s_) w.planes(*b);
      else w.section(*b);
      b->b.clear();
    }
    return w.b;
  }

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  // The SPLITS sections in the order plod_format.md gives (kPlodSplitSections of them).
  std::array<Bytes*, kPlodSplitSections> sections() {
    return {&counts_s_,  &parents_s_,         &records_s_,        &joints_s_,        &weights_s_,
            &materials_s_, &triangles_s_,     &triangle_refs_s_,  &corners_s_,       &update_vertices_s_,
            &update_records_s_, &update_joints_s_, &update_weights_s_, &errors_s_};
  }

  // An added triangle: its form and the third vertex's place in the parent's ring when it has a
  // new vertex of the split, that vertex's parent and a vertex around the parent (the first such
  // naming, corners and places in order), else its three indices.
  void triangle(const uint32_t* tri, uint32_t first_new, uint32_t end_vertex) {
    const ProgressiveMeshData& d = d_;
    for (uint8_t form = 0; use_rings_ && form < kPlodTriangleExplicit; ++form) {
      uint32_t cn, cp, co;
      plod_triangle_form(form, &cn, &cp, &co);
      const uint32_t n = tri[cn];
      if (n < first_new || n >= end_vertex || tri[cp] != d.vertex_parent[n - d.base_vertex_count]) continue;
      for (uint32_t k = 0; k < kPlodRingPlaces; ++k) {
        const uint32_t corner = rings_.at(tri[cp], k);
        if (corner == PlodCornerRings::kNone) break;
        for (uint32_t b = 0; b < 2; ++b)
          if (ib_[corner / 3 * 3 + (corner % 3 + 1 + b) % 3] == tri[co]) {
            triangles_s_.u8(form);
            triangle_refs_s_.varint(n - first_new);
            triangle_refs_s_.varint(2 * k + b);
            return;
          }
      }
    }
    triangles_s_.u8(kPlodTriangleExplicit);
    for (uint32_t c = 0; c < 3; ++c) triangle_refs_s_.varint(plod_zigzag32(int32_t(tri[c] - first_new)));
  }

  // Vertex v takes `floats`: its lanes, as residuals against `pred`'s current lanes (none: 0).
  void enter(uint32_t v, const float* floats, uint32_t pred, Bytes* out) {
    const uint32_t n = code_.lanes;
    code_.encode(floats, scratch_.data());
    for (uint32_t k = 0; k < n; ++k) out->u16(plod_zigzag16(scratch_[k], pred == kNone ? 0 : lanes_[size_t(pred) * n + k]));
    std::copy(scratch_.begin(), scratch_.end(), lanes_.begin() + ptrdiff_t(size_t(v) * n));
  }

  void influences(uint32_t v, const uint16_t* joints, const float* weights, uint32_t pred, Bytes* jout, Bytes* wout) {
    const size_t slots = d_.influence_count;
    uint16_t q[8];
    plod_encode_weights(weights, uint32_t(slots), code_.weight_total(), q);
    for (size_t k = 0; k < slots; ++k) {
      const uint16_t pj = pred == kNone ? 0 : joints_[pred * slots + k];
      const uint16_t pw = pred == kNone ? 0 : weights_[pred * slots + k];
      if (wide_joints_) jout->u16(uint16_t(joints[k] - pj));
      else jout->u8(uint8_t(joints[k] - pj));
      if (code_.weight_bits > 8) wout->u16(uint16_t(q[k] - pw));
      else wout->u8(uint8_t(q[k] - pw));
    }
    for (size_t k = 0; k < slots; ++k) {
      joints_[v * slots + k] = joints[k];
      weights_[v * slots + k] = q[k];
    }
  }

  void set_corner(uint32_t corner, uint32_t vertex, bool live) {
    if (live) rings_.remove(ib_[corner], corner);
    ib_[corner] = vertex;
    rings_.add(vertex, corner);
  }

  const ProgressiveMeshData& d_;
  const PlodVertexCode& code_;
  std::vector<uint16_t> lanes_, joints_, scratch_, weights_;
  std::vector<uint32_t> ib_;
  PlodCornerRings rings_;
  uint32_t counts_[256] = {};
  bool wide_joints_ = false, use_rings_ = true;
  uint16_t last_error_ = kPlodErrorStart;
  Bytes counts_s_, parents_s_, records_s_, joints_s_, weights_s_, materials_s_, triangles_s_, triangle_refs_s_, corners_s_,
      update_vertices_s_,
      update_records_s_, update_joints_s_, update_weights_s_, errors_s_;
};

Status check_mesh(const PlodMeshSource& m, size_t mesh, size_t skin_count, std::string* out_message) {
  const std::string what = "mesh " + std::to_string(mesh) + " '" + m.name + "': ";
  if (!m.data) return invalid(out_message, what + "no progressive mesh");
  const ProgressiveMeshData& d = *m.data;
  if (m.name.size() > kMaxString || m.node.size() > kMaxString) return invalid(out_message, what + "name too long");
  if (m.skin < -1 || (m.skin >= 0 && size_t(m.skin) >= skin_count)) return invalid(out_message, what + "skin out of range");
  const float stored_scale = float(m.error_scale);  // as the MESH chunk holds it (NaN fails the first test)
  if (!(stored_scale > 0) || !std::isfinite(stored_scale))
    return invalid(out_message, what + "error scale is not positive and finite");
  for (float b : m.bounds)
    if (!std::isfinite(b)) return invalid(out_message, what + "bounding sphere is not finite");
  if (d.layout.size() > 64) return invalid(out_message, what + "more than 64 attributes");
  uint32_t stride = 3;
  for (const VertexAttribute& a : d.layout) {
    if (a.name.size() > kMaxString || a.component_count < 1 || a.component_count > 4)
      return invalid(out_message, what + "attribute '" + a.name + "' cannot be stored");
    stride += a.component_count;
  }
  if (stride != d.float_stride) return invalid(out_message, what + "layout does not match the float stride");
  if (d.material_count < 1 || d.material_count > 256) return invalid(out_message, what + "material count not in 1..256");
  if (d.view().validate() != Status::kOk) return invalid(out_message, what + "progressive mesh does not validate");
  if (m.poses && d.influence_count > 0 && (m.poses->validate() != Status::kOk || m.poses->joint_count < d.joint_count))
    return invalid(out_message, what + "poses do not validate or do not cover the mesh's joints");
  if (!valid_level_table(m.levels, d.split_count, d.material_offsets[d.material_count]))
    return invalid(out_message, what + "level table not ordered (splits increasing, error non-increasing)");
  return Status::kOk;
}

void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}

}  // namespace

std::array<float, 4> plod_bounds(const ProgressiveMeshData& d, const SkinningPoses* poses) {
  const uint32_t stride = d.float_stride, slots = d.influence_count;
  // Every position the data holds (as vertices enter, and every update), with its influences.
  struct Source {
    const std::vector<float>& floats;
    const std::vector<uint16_t>& joints;
    const std::vector<float>& weights;
  };
  const Source sources[2] = {{d.vertex_floats, d.vertex_joints, d.vertex_weights},
                             {d.update_fine_floats, d.update_fine_joints, d.update_fine_weights}};
  const bool skinned = poses && poses->pose_count > 0 && slots > 0;
  const size_t pose_count = skinned ? poses->pose_count : 1;
  const auto visit = [&](const auto& f) {
    for (const Source& src : sources)
      for (size_t v = 0; (v + 1) * stride <= src.floats.size(); ++v) {
        const float* p = &src.floats[v * stride];
        for (size_t k = 0; k < pose_count; ++k) {
          if (!skinned) {
            f(double(p[0]), double(p[1]), double(p[2]));
            continue;
          }
          double m[12];
          poses->blend(k, &src.joints[v * slots], &src.weights[v * slots], slots, m);
          f(m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3], m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
            m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]);
        }
      }
  };
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  visit([&](double x, double y, double z) {
    const double q[3] = {x, y, z};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  });
  if (!(lo[0] <= hi[0])) return {0, 0, 0, 0};
  const double c[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  double r2 = 0;
  visit([&](double x, double y, double z) {
    r2 = std::max(r2, (x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) + (z - c[2]) * (z - c[2]));
  });
  return {float(c[0]), float(c[1]), float(c[2]), std::nextafter(float(std::sqrt(r2) * (1 + 1e-6)), HUGE_VALF)};
}

Status write_plod(const std::vector<PlodSkinSource>& skins, const std::vector<PlodMeshSource>& meshes,
                  const PlodWriteOptions& options, std::vector<uint8_t>* out, std::string* out_message) {
  out->clear();
  if (meshes.size() > 1024 || skins.size() > 1024) return invalid(out_message, "more than 1024 meshes or skins");
  if (options.compression_level < 1 || options.compression_level > 19)
    return invalid(out_message, "compression level " + std::to_string(options.compression_level) + " is not in 1..19");
  for (size_t i = 0; i < skins.size(); ++i) {
    if (skins[i].inverse_bind.size() != skins[i].joints.size() * 16 || skins[i].joints.size() > 65536)
      return invalid(out_message, "skin " + std::to_string(i) + ": inverse bind matrices do not match the joints");
    for (const std::string& j : skins[i].joints)
      if (j.size() > kMaxString) return invalid(out_message, "skin " + std::to_string(i) + ": joint name too long");
    for (float f : skins[i].inverse_bind)
      if (!std::isfinite(f)) return invalid(out_message, "skin " + std::to_string(i) + ": inverse bind matrix not finite");
  }
  if (!options.quantization.valid()) return invalid(out_message, "quantization bits out of range");
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Status s = check_mesh(meshes[i], i, skins.size(), out_message);
    if (s != Status::kOk) return s;
  }

  std::vector<Chunk> chunks;
  {
    Bytes w;
    for (const PlodSkinSource& skin : skins) {
      w.u32(uint32_t(skin.joints.size()));
      for (const std::string& j : skin.joints) w.string(j);
      w.words(skin.inverse_bind.data(), skin.inverse_bind.size());
    }
    chunks.push_back({uint32_t(PlodChunk::kSkins), kNoMesh, std::move(w.b)});
  }
  // Every mesh: its vertex code and quantization error, its MESH, LEVELS and BASE chunks, and its
  // splits cut into chunks by encoded size (at least one split each).
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> ranges(meshes.size());
  std::vector<std::vector<std::vector<uint8_t>>> split_payloads(meshes.size());
  // One position grid for every mesh: pieces that meet quantize to the same points.
  std::array<float, 6> box = {HUGE_VALF, HUGE_VALF, HUGE_VALF, -HUGE_VALF, -HUGE_VALF, -HUGE_VALF};
  for (const PlodMeshSource& m : meshes) {
    const std::array<float, 6> b = plod_position_box(*m.data);
    for (size_t k = 0; k < 3; ++k) box[k] = std::min(box[k], b[k]), box[k + 3] = std::max(box[k + 3], b[k + 3]);
  }
  for (size_t i = 0; i < meshes.size(); ++i) {
    const ProgressiveMeshData& d = *meshes[i].data;
    const PlodVertexCode code = plod_vertex_code(d, options.quantization, box);
    const float quantization_error = [&] {
      const double e = plod_quantization_error(d, code, meshes[i].poses);
      const float f = float(e);
      return double(f) < e ? std::nextafter(f, HUGE_VALF) : f;
    }();
    chunks.push_back({uint32_t(PlodChunk::kMesh), uint32_t(i), mesh_payload(meshes[i], code, quantization_error)});
    chunks.push_back({uint32_t(PlodChunk::kLevels), uint32_t(i), levels_payload(meshes[i].levels, quantization_error)});
    MeshEncoder encoder(d, code, options.ring_connectivity);
    chunks.push_back({uint32_t(PlodChunk::kBase), uint32_t(i), encoder.base()});
    uint32_t first = 0;
    size_t target = std::min(options.first_chunk_bytes, options.chunk_bytes);
    for (uint32_t s = 0; s < d.split_count; ++s) {
      encoder.split(s);
      if (s + 1 == d.split_count || encoder.pending_bytes() >= target) {
        ranges[i].push_back({first, s + 1 - first});
        split_payloads[i].push_back(encoder.take(first, s + 1 - first));
        first = s + 1;
        target = std::min<size_t>(target * 2, options.chunk_bytes);
      }
    }
  }
  // Largest error first (see plod_writer.h): each chunk's key, then the merge.
  std::vector<std::vector<double>> keys(meshes.size());
  for (size_t i = 0; i < meshes.size(); ++i) {
    const ProgressiveMeshData& d = *meshes[i].data;
    double later = 0;  // the largest error from split s to the end
    std::vector<double> from(d.split_count);
    for (uint32_t s = d.split_count; s-- > 0;) {
      const double e = double(d.split_error[s]);
      later = std::max(later, std::isfinite(e) ? e : 0.0);
      from[s] = later * meshes[i].error_scale;
    }
    for (const auto& range : ranges[i]) keys[i].push_back(from[range.first]);
  }
  std::vector<size_t> next(meshes.size(), 0);
  for (;;) {
    size_t best = SIZE_MAX;
    for (size_t i = 0; i < meshes.size(); ++i)
      if (next[i] < ranges[i].size() && (best == SIZE_MAX || keys[i][next[i]] > keys[best][next[best]])) best = i;
    if (best == SIZE_MAX) break;
    chunks.push_back({uint32_t(PlodChunk::kSplits), uint32_t(best), std::move(split_payloads[best][next[best]++])});
  }
  chunks.push_back({uint32_t(PlodChunk::kEnd), kNoMesh, {}});

  // Every payload but END's becomes its size and one zstd frame (plod_format.md); the same input
  // and level give the same frame.
  uint64_t max_raw = 0;
  {
    const std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> cctx(ZSTD_createCCtx(), ZSTD_freeCCtx);
    if (!cctx) return invalid(out_message, "cannot create the compression context");
    std::vector<uint8_t> frame;
    for (Chunk& c : chunks) {
      if (c.type == uint32_t(PlodChunk::kEnd)) continue;
      max_raw = std::max<uint64_t>(max_raw, c.payload.size());
      frame.resize(4 + ZSTD_compressBound(c.payload.size()));
      const size_t z = ZSTD_compressCCtx(cctx.get(), frame.data() + 4, frame.size() - 4, c.payload.data(), c.payload.size(),
                                         options.compression_level);
      if (ZSTD_isError(z)) return invalid(out_message, std::string("zstd: ") + ZSTD_getErrorName(z));
      put_u32(frame.data(), uint32_t(c.payload.size()));
      frame.resize(4 + z);
      c.payload.swap(frame);
    }
  }

  uint64_t total = kPlodHeaderBytes, max_chunk = 0;
  for (const Chunk& c : chunks) {
    total += kPlodChunkHeaderBytes + ((c.payload.size() + 3) & ~size_t(3));
    max_chunk = std::max<uint64_t>(max_chunk, c.payload.size());
  }
  if (total > 0xFFFFFFFFull || max_chunk > (1u << 30) || max_raw > (1u << 30))
    return invalid(out_message, "stream larger than 4 GiB");

  std::vector<uint8_t>& o = *out;
  o.assign(kPlodHeaderBytes, 0);
  std::memcpy(o.data(), "PLOD", 4);
  bool subset = true;
  for (const PlodMeshSource& m : meshes) subset &= m.data->update_vertex.empty();
  o[4] = uint8_t(kPlodVersion);
  o[5] = uint8_t(kPlodVersion >> 8);
  o[6] = subset ? 1 : 0;
  put_u32(&o[8], kPlodHeaderBytes);
  put_u32(&o[12], uint32_t(meshes.size()));
  put_u32(&o[16], uint32_t(skins.size()));
  put_u32(&o[20], uint32_t(chunks.size()));
  put_u32(&o[24], uint32_t(max_chunk));
  put_u32(&o[28], uint32_t(total));
  put_u32(&o[32], uint32_t(max_raw));
  put_u32(&o[kPlodHeaderBytes - 4], crc32(o.data(), kPlodHeaderBytes - 4));
  o.reserve(size_t(total));
  for (const Chunk& c : chunks) {
    uint8_t h[kPlodChunkHeaderBytes];
    put_u32(h, c.type);
    put_u32(h + 4, c.mesh);
    put_u32(h + 8, uint32_t(c.payload.size()));
    put_u32(h + 12, crc32(c.payload.data(), c.payload.size()));
    o.insert(o.end(), h, h + kPlodChunkHeaderBytes);
    o.insert(o.end(), c.payload.begin(), c.payload.end());
    while (o.size() % 4) o.push_back(0);
  }
  return Status::kOk;
}

}  // namespace poselod
