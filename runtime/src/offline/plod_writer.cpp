// SPDX-License-Identifier: MIT
#include "poselod/offline/plod_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>

#include <zstd.h>

#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/plod_decoder.h"

namespace poselod {
namespace {

constexpr uint32_t kNoMesh = 0xFFFFFFFFu;
constexpr size_t kMaxString = 4096;

// Little-endian appender; every array ends 4-byte aligned.
struct Bytes {
  std::vector<uint8_t> b;

  void u32(uint32_t v) {
    const uint8_t le[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    b.insert(b.end(), le, le + 4);
  }
  void f32(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    u32(u);
  }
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
  void halves(const uint16_t* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      b.push_back(uint8_t(p[i]));
      b.push_back(uint8_t(p[i] >> 8));
    }
    pad();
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

std::vector<uint8_t> mesh_payload(const PlodMeshSource& m) {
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
  return w.b;
}

std::vector<uint8_t> levels_payload(const std::vector<LevelError>& levels) {
  Bytes w;
  w.u32(uint32_t(levels.size()));
  for (const LevelError& e : levels) {
    w.u32(e.splits);
    w.u32(e.triangles);
    w.f32(e.error);
  }
  return w.b;
}

std::vector<uint8_t> base_payload(const ProgressiveMeshData& d) {
  Bytes w;
  const size_t bv = d.base_vertex_count, slots = d.influence_count;
  w.words(d.base_triangle_counts.data(), d.base_triangle_counts.size());
  w.words(d.base_indices.data(), d.base_indices.size());
  w.words(d.vertex_floats.data(), bv * d.float_stride);
  w.halves(d.vertex_joints.data(), bv * slots);
  w.words(d.vertex_weights.data(), bv * slots);
  return w.b;
}

// Payload bytes split s adds to a SPLITS chunk (halves padding aside).
size_t split_bytes(const ProgressiveMeshData& d, uint32_t s) {
  const size_t stride = d.float_stride, slots = d.influence_count;
  const size_t nv = d.split_vertex_offsets[s + 1] - d.split_vertex_offsets[s];
  const size_t nt = d.split_triangle_offsets[s + 1] - d.split_triangle_offsets[s];
  const size_t nc = d.split_corner_offsets[s + 1] - d.split_corner_offsets[s];
  const size_t nu = d.split_update_offsets[s + 1] - d.split_update_offsets[s];
  return 16 + nv * (4 + stride * 4 + slots * 6) + nt * 16 + nc * 8 + nu * (4 + stride * 4 + slots * 6) + 4;
}

std::vector<uint8_t> splits_payload(const ProgressiveMeshData& d, uint32_t first, uint32_t count) {
  Bytes w;
  w.u32(first);
  w.u32(count);
  const uint32_t end = first + count;
  for (uint32_t s = first; s < end; ++s) {
    w.u32(d.split_vertex_offsets[s + 1] - d.split_vertex_offsets[s]);
    w.u32(d.split_triangle_offsets[s + 1] - d.split_triangle_offsets[s]);
    w.u32(d.split_corner_offsets[s + 1] - d.split_corner_offsets[s]);
    w.u32(d.split_update_offsets[s + 1] - d.split_update_offsets[s]);
  }
  const size_t stride = d.float_stride, slots = d.influence_count, bv = d.base_vertex_count;
  const size_t v0 = d.split_vertex_offsets[first], v1 = d.split_vertex_offsets[end];
  const size_t t0 = d.split_triangle_offsets[first], t1 = d.split_triangle_offsets[end];
  const size_t c0 = d.split_corner_offsets[first], c1 = d.split_corner_offsets[end];
  const size_t u0 = d.split_update_offsets[first], u1 = d.split_update_offsets[end];
  w.words(d.vertex_parent.data() + v0, v1 - v0);
  w.words(d.vertex_floats.data() + (bv + v0) * stride, (v1 - v0) * stride);
  w.halves(d.vertex_joints.data() + (bv + v0) * slots, (v1 - v0) * slots);
  w.words(d.vertex_weights.data() + (bv + v0) * slots, (v1 - v0) * slots);
  w.words(d.added_triangle_slots.data() + t0, t1 - t0);
  w.words(d.added_triangle_indices.data() + t0 * 3, (t1 - t0) * 3);
  // The coarse side of corners and updates is what the level before holds: readers rebuild it.
  w.words(d.corner_index.data() + c0, c1 - c0);
  w.words(d.corner_fine.data() + c0, c1 - c0);
  w.words(d.update_vertex.data() + u0, u1 - u0);
  w.words(d.update_fine_floats.data() + u0 * stride, (u1 - u0) * stride);
  w.halves(d.update_fine_joints.data() + u0 * slots, (u1 - u0) * slots);
  w.words(d.update_fine_weights.data() + u0 * slots, (u1 - u0) * slots);
  w.words(d.split_error.data() + first, count);
  return w.b;
}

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
  // Every mesh's splits, cut by size.
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> ranges(meshes.size());
  for (size_t i = 0; i < meshes.size(); ++i) {
    const ProgressiveMeshData& d = *meshes[i].data;
    chunks.push_back({uint32_t(PlodChunk::kMesh), uint32_t(i), mesh_payload(meshes[i])});
    chunks.push_back({uint32_t(PlodChunk::kLevels), uint32_t(i), levels_payload(meshes[i].levels)});
    chunks.push_back({uint32_t(PlodChunk::kBase), uint32_t(i), base_payload(d)});
    uint32_t first = 0;
    size_t bytes = 8, target = std::min(options.first_chunk_bytes, options.chunk_bytes);
    for (uint32_t s = 0; s < d.split_count; ++s) {
      const size_t b = split_bytes(d, s);
      if (s > first && bytes + b > target) {
        ranges[i].push_back({first, s - first});
        first = s;
        bytes = 8;
        target = std::min<size_t>(target * 2, options.chunk_bytes);
      }
      bytes += b;
    }
    if (d.split_count > first) ranges[i].push_back({first, d.split_count - first});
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
    const auto& range = ranges[best][next[best]++];
    chunks.push_back({uint32_t(PlodChunk::kSplits), uint32_t(best), splits_payload(*meshes[best].data, range.first, range.second)});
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
