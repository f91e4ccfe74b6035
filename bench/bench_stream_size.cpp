// SPDX-License-Identifier: MIT
// What a `.plod` stream's arrays spend their bytes on (each chunk decompressed), and what they
// would weigh with their attributes
// quantized, each split predicted from the vertex it splits from, and the arrays entropy-coded
// with zstd or with meshoptimizer's vertex and index codecs: the measurements behind stream
// format versions 2 and 3; then what version 3 writes, by part against gltfpack's meshes and
// skins, and how soon a reader can draw (written_breakdown); with --gltfpack also the --compress
// glTF outputs (the 10% bake and a four-level LOD chain) against gltfpack -cc of the source. Each character is baked as a user would (`poselod bake IN -o OUT --stream
// OUT.plod`, defaults), the stream decoded with PlodDecoder, and its arrays re-encoded here:
//
//  - positions on a grid over the mesh's box, one step for the three axes (--position-bits, 16;
//    the step is reported against the base level's error);
//  - normals and tangents octahedral (--oct-bits per component, 12; a tangent's w as a sign);
//    other float attributes over their range (--generic-bits, 16); weights 8 bits summing to 255,
//    joints 8 bits when the skin has at most 256 joints;
//  - a split's new vertices and its updated vertices as residuals against the vertex's data at
//    the level before the split (its parent's, or its own before the update), which a reader has;
//  - connectivity: vertex parents as their distance back from the new vertex, triangle indices
//    relative to the split's first new vertex, triangle slots as material ids, moved corners as
//    offsets among the new vertices; the one-ring alternative (each moved corner named by its
//    place among its coarse vertex's triangles) is given as the bits it would take;
//  - every such stream coded with zstd (level 19) and, where it is a sequence of fixed-size
//    records, with meshopt_encodeVertexBuffer (and meshopt_encodeIndexBuffer for the base
//    triangles), alone and followed by zstd.
//
// Nothing here is the format: it is what the format's choices are made from (bench/RESULTS.md,
// "Stream size"). Optionally, `--gltfpack CMD` runs `CMD -i IN -o OUT -cc` on each source for the
// size to beat.
//
//   bench_stream_size [--models DIR] [--dir /tmp/poselod-stream] [--only MULTIPART,...]
//                     [--position-bits 16] [--oct-bits 12] [--generic-bits 16]
//                     [--gltfpack "node .../gltfpack/cli.js"]
// (--only: which multi-part characters to make besides the leg, the figure and the models found;
// figure_parts by default.)
#include <meshoptimizer.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "bake/bake_command.h"
#include "bench_common.h"
#include "nlohmann/json.hpp"
#include "poselod/playback/plod_decoder.h"
#include "quality_cases.h"

using namespace poselod;

namespace {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

size_t zstd_size(const void* data, size_t n) {
  if (n == 0) return 0;
  std::vector<uint8_t> out(ZSTD_compressBound(n));
  const size_t r = ZSTD_compress(out.data(), out.size(), data, n, 19);
  return ZSTD_isError(r) ? n : r;
}

// A byte stream of the re-encoded stream, with how its records are laid out (record_bytes 0: not
// records, zstd only).
struct Part {
  std::vector<uint8_t> bytes;
  size_t record_bytes = 0;
  template <class T>
  void put(T v) {
    const uint8_t* p = reinterpret_cast<const uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void pad_record(size_t start) {  // zero-pad the record begun at `start` to record_bytes
    while (bytes.size() - start < record_bytes) bytes.push_back(0);
  }
};

struct Coded {
  size_t raw = 0, zstd = 0, meshopt = 0, meshopt_zstd = 0;  // meshopt 0: not records
  size_t best() const {
    size_t b = std::min(raw, zstd);
    if (meshopt) b = std::min(b, std::min(meshopt, meshopt_zstd));
    return b;
  }
};

Coded code(const Part& p) {
  Coded c;
  c.raw = p.bytes.size();
  c.zstd = zstd_size(p.bytes.data(), p.bytes.size());
  if (p.record_bytes > 0 && p.record_bytes % 4 == 0 && p.record_bytes <= 256 && !p.bytes.empty()) {
    const size_t count = p.bytes.size() / p.record_bytes;
    std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(count, p.record_bytes));
    c.meshopt = meshopt_encodeVertexBuffer(out.data(), out.size(), p.bytes.data(), count, p.record_bytes);
    c.meshopt_zstd = zstd_size(out.data(), c.meshopt);
  }
  return c;
}

uint32_t zigzag(int32_t v) { return (uint32_t(v) << 1) ^ uint32_t(v >> 31); }

void put_varint(Part* p, uint32_t v) {
  while (v >= 0x80) {
    p->bytes.push_back(uint8_t(v | 0x80));
    v >>= 7;
  }
  p->bytes.push_back(uint8_t(v));
}

// Octahedral mapping of a unit vector to two values in [-1, 1].
void octahedral(const float* n, float* uv) {
  const float s = std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]);
  float x = s > 0 ? n[0] / s : 1, y = s > 0 ? n[1] / s : 0;
  if (n[2] < 0) {
    const float ox = (1 - std::fabs(y)) * (x >= 0 ? 1.f : -1.f), oy = (1 - std::fabs(x)) * (y >= 0 ? 1.f : -1.f);
    x = ox, y = oy;
  }
  uv[0] = x, uv[1] = y;
}

// A vertex's floats quantized to integers: position on the box grid, the attributes by kind.
struct Quantizer {
  uint32_t stride = 3;
  std::vector<PlodAttribute> attributes;
  float lo[256], hi[256];
  int position_bits = 16, generic_bits = 16, oct_bits = 12;
  size_t quantized_count() const {  // integers per vertex
    size_t n = 3;
    for (const PlodAttribute& a : attributes)
      n += a.kind == 1 ? 2 : a.kind == 2 ? 3 : a.component_count;
    return n;
  }
  void fit(const ProgressiveMeshView& v) {
    for (uint32_t k = 0; k < stride; ++k) lo[k] = HUGE_VALF, hi[k] = -HUGE_VALF;
    auto grow = [&](span<const float> f) {
      for (size_t i = 0; i < f.size(); ++i) {
        const uint32_t k = uint32_t(i % stride);
        lo[k] = std::min(lo[k], f[i]), hi[k] = std::max(hi[k], f[i]);
      }
    };
    grow(v.vertex_floats);
    grow(v.update_fine_floats);
    // One grid for the three axes (a cube over the longest side), as gltfpack does.
    const float side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-20f});
    for (int k = 0; k < 3; ++k) hi[k] = lo[k] + side;
  }
  double position_step() const { return double(hi[0] - lo[0]) / ((1 << position_bits) - 1); }
  static int32_t grid(float x, float a, float b, int bits) {
    const float t = b > a ? (x - a) / (b - a) : 0.f;
    return int32_t(std::lround(std::clamp(t, 0.f, 1.f) * float((1 << bits) - 1)));
  }
  static int32_t snorm(float x, int bits) {
    return int32_t(std::lround(std::clamp(x, -1.f, 1.f) * float((1 << (bits - 1)) - 1)));
  }
  void quantize(const float* f, int32_t* q) const {
    size_t o = 0;
    for (int k = 0; k < 3; ++k) q[o++] = grid(f[k], lo[k], hi[k], position_bits);
    uint32_t c = 3;
    for (const PlodAttribute& a : attributes) {
      if (a.kind == 1 || a.kind == 2) {
        float uv[2];
        octahedral(f + c, uv);
        q[o++] = snorm(uv[0], oct_bits), q[o++] = snorm(uv[1], oct_bits);
        if (a.kind == 2) q[o++] = a.component_count > 3 && f[c + 3] < 0 ? -1 : 1;
      } else if (a.kind == 3) {
        for (uint32_t k = 0; k < a.component_count; ++k) q[o++] = int32_t(f[c + k]);
      } else {
        for (uint32_t k = 0; k < a.component_count; ++k) q[o++] = grid(f[c + k], lo[c + k], hi[c + k], generic_bits);
      }
      c += a.component_count;
    }
  }
};

// Weights to 8 bits summing to 255 (largest remainders get the rounding).
void quantize_weights(const float* w, uint32_t n, uint8_t* out) {
  float sum = 0;
  for (uint32_t k = 0; k < n; ++k) sum += w[k];
  int total = 0;
  float rest[8];
  for (uint32_t k = 0; k < n; ++k) {
    const float x = sum > 0 ? w[k] / sum * 255.f : (k == 0 ? 255.f : 0.f);
    out[k] = uint8_t(std::floor(x));
    rest[k] = x - out[k];
    total += out[k];
  }
  while (total < 255) {
    uint32_t best = 0;
    for (uint32_t k = 1; k < n; ++k)
      if (rest[k] > rest[best]) best = k;
    ++out[best], rest[best] = -1, ++total;
  }
}

// The parts of one stream, as the version 1 file lays them out and re-encoded.
struct Breakdown {
  std::map<std::string, size_t> v1;     // bytes of each part in the version 1 payloads
  std::map<std::string, Part> parts;     // re-encoded streams, by name ("part/array")
  double onering_bits = 0;               // moved corners named in their coarse vertex's one-ring
  size_t corners = 0;
  double triangle_bits = 0;                         // added triangles named from the parent's one-ring
  size_t triangle_escapes = 0;                      // whose third vertex is not around the parent
  size_t corners_from_parent = 0;                   // moved corners whose coarse vertex is the fine one's parent
  size_t tri_corners[3] = {0, 0, 0};                // added triangles' corners: a new vertex, a parent, other
  double position_step = 0, base_error = 0;  // the largest mesh's grid step and base error
};

void put_residual_records(Part* p, const int32_t* q, const int32_t* pred, size_t n) {
  const size_t start = p->bytes.size();
  for (size_t k = 0; k < n; ++k) p->put(int16_t(std::clamp(q[k] - pred[k], -32768, 32767)));
  p->pad_record(start);
}

struct Bits {
  int position = 16, generic = 16, oct = 12;
};

void analyse_mesh(const PlodDecoder& dec, uint32_t m, const Bits& bits, Breakdown* b) {
  const PlodMeshInfo& info = dec.mesh_info(m);
  const ProgressiveMeshView v = dec.view(m);
  const uint32_t stride = v.float_stride, inf = v.influence_count;
  const uint32_t attr_floats = stride - 3;
  // Version 1 sizes by part.
  const size_t updates = v.update_vertex.size();
  const size_t all_vertices = v.vertex_count + updates;
  b->v1["positions"] += all_vertices * 3 * 4;
  b->v1["attributes"] += all_vertices * attr_floats * 4;
  b->v1["skin"] += all_vertices * inf * (2 + 4);
  b->v1["connectivity"] += (v.base_indices.size() + v.vertex_parent.size() + v.added_triangle_slots.size() +
                            v.added_triangle_indices.size() + v.corner_index.size() + v.corner_fine.size() + updates) * 4 +
                           v.material_count * 4;
  b->v1["split records"] += size_t(v.split_count) * (16 + 4);  // 4 counts and the error

  Quantizer qz;
  qz.stride = stride;
  qz.attributes = info.attributes;
  qz.position_bits = bits.position, qz.generic_bits = bits.generic, qz.oct_bits = bits.oct;
  qz.fit(v);
  if (!info.levels.empty() && double(info.levels.front().error) >= b->base_error) {
    b->base_error = info.levels.front().error;
    b->position_step = qz.position_step();
  }
  const size_t nq = qz.quantized_count();
  const size_t pos_record = 8, attr_record = ((nq - 3) * 2 + 3) / 4 * 4;
  Part& base_pos = b->parts["positions/base"];
  Part& base_attr = b->parts["attributes/base"];
  Part& split_pos = b->parts["positions/split residuals"];
  Part& split_attr = b->parts["attributes/split residuals"];
  Part& upd_pos = b->parts["positions/update residuals"];
  Part& upd_attr = b->parts["attributes/update residuals"];
  Part& upd_pos_m = b->parts["positions/update residuals, mirrored"];
  Part& upd_attr_m = b->parts["attributes/update residuals, mirrored"];
  upd_pos_m.record_bytes = pos_record, upd_attr_m.record_bytes = attr_record;
  base_pos.record_bytes = split_pos.record_bytes = upd_pos.record_bytes = pos_record;
  base_attr.record_bytes = split_attr.record_bytes = upd_attr.record_bytes = attr_record;
  Part& base_skin = b->parts["skin/base"];
  Part& split_skin = b->parts["skin/split residuals"];
  const bool joints8 = v.joint_count <= 256;
  const size_t skin_record = ((joints8 ? 1 : 2) * inf + inf + 3) / 4 * 4;
  base_skin.record_bytes = split_skin.record_bytes = skin_record;

  // The reader's state: each vertex's quantized data at the current level.
  std::vector<int32_t> cur(size_t(v.vertex_count) * nq, 0);
  std::vector<uint8_t> cur_w(size_t(v.vertex_count) * inf), cur_j(size_t(v.vertex_count) * inf);
  std::vector<int32_t> q(nq), zero(nq, 0), mirror(nq);
  auto put_skin = [&](Part* p, const uint16_t* joints, const uint8_t* w, const uint8_t* pj, const uint8_t* pw) {
    const size_t start = p->bytes.size();
    for (uint32_t k = 0; k < inf; ++k) {
      const uint32_t j = joints[k];
      if (joints8) p->put(uint8_t(pj ? uint8_t(j) - pj[k] : j));
      else p->put(uint16_t(j));
    }
    for (uint32_t k = 0; k < inf; ++k) p->put(uint8_t(pw ? uint8_t(w[k] - pw[k]) : w[k]));
    p->pad_record(start);
  };
  auto enter = [&](uint32_t vert, const float* f, const uint16_t* joints, const float* weights, Part* pos, Part* attr,
                   Part* skin, int64_t parent) {
    qz.quantize(f, q.data());
    const int32_t* pred = parent >= 0 ? &cur[size_t(parent) * nq] : zero.data();
    put_residual_records(pos, q.data(), pred, 3);
    if (nq > 3) put_residual_records(attr, q.data() + 3, pred + 3, nq - 3);
    std::copy(q.begin(), q.end(), cur.begin() + ptrdiff_t(size_t(vert) * nq));
    if (inf) {
      uint8_t w8[8], j8[8];
      quantize_weights(weights, inf, w8);
      for (uint32_t k = 0; k < inf; ++k) j8[k] = uint8_t(joints[k]);
      put_skin(skin, joints, w8, parent >= 0 ? &cur_j[size_t(parent) * inf] : nullptr,
               parent >= 0 ? &cur_w[size_t(parent) * inf] : nullptr);
      std::copy(w8, w8 + inf, cur_w.begin() + ptrdiff_t(size_t(vert) * inf));
      std::copy(j8, j8 + inf, cur_j.begin() + ptrdiff_t(size_t(vert) * inf));
    }
  };
  for (uint32_t i = 0; i < v.base_vertex_count; ++i)
    enter(i, &v.vertex_floats[size_t(i) * stride], inf ? &v.vertex_joints[size_t(i) * inf] : nullptr,
          inf ? &v.vertex_weights[size_t(i) * inf] : nullptr, &base_pos, &base_attr, &base_skin, -1);

  // Base triangles: meshopt's index codec against zstd of 16/32-bit indices.
  Part& base_tris = b->parts["connectivity/base triangles"];
  std::vector<uint32_t> idx(v.base_indices.begin(), v.base_indices.end());
  for (uint32_t i : idx) {
    if (v.base_vertex_count <= 65536) base_tris.put(uint16_t(i));
    else base_tris.put(i);
  }
  if (!idx.empty()) {
    std::vector<uint8_t> out(meshopt_encodeIndexBufferBound(idx.size(), v.base_vertex_count));
    const size_t n = meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), idx.size());
    b->parts["connectivity/base triangles (meshopt index codec)"].bytes.insert(
        b->parts["connectivity/base triangles (meshopt index codec)"].bytes.end(), out.begin(), out.begin() + ptrdiff_t(n));
  }

  // Valence of every vertex at the current level (triangles using it), for the one-ring bits.
  std::vector<uint32_t> valence(v.vertex_count, 0);
  std::vector<std::vector<uint32_t>> around(v.vertex_count);  // each vertex's corners (slot * 3 + corner)
  auto unlink = [&](uint32_t vert, uint32_t corner) {
    std::vector<uint32_t>& a = around[vert];
    const auto it = std::find(a.begin(), a.end(), corner);
    if (it != a.end()) *it = a.back(), a.pop_back();
  };
  std::vector<uint32_t> ib(v.index_buffer_size(), 0);
  {
    size_t t = 0;
    for (uint32_t mat = 0; mat < v.material_count; ++mat)
      for (uint32_t k = 0; k < v.base_triangle_counts[mat]; ++k, ++t)
        for (int c = 0; c < 3; ++c) {
          const uint32_t slot = v.material_offsets[mat] + k;
          ib[size_t(slot) * 3 + c] = v.base_indices[t * 3 + c];
          ++valence[v.base_indices[t * 3 + c]];
          around[v.base_indices[t * 3 + c]].push_back(slot * 3 + uint32_t(c));
        }
  }
  Part& parents = b->parts["connectivity/vertex parents"];
  Part& tris = b->parts["connectivity/split triangles"];
  Part& slots = b->parts["connectivity/triangle materials"];
  Part& corner_fine = b->parts["connectivity/corner fine vertices"];
  Part& corner_abs = b->parts["connectivity/corner positions (as version 1)"];
  Part& upd_vert = b->parts["connectivity/updated vertices"];
  Part& counts = b->parts["split records/counts"];
  Part& errors = b->parts["split records/errors"];
  float last_error = v.split_count ? v.split_error[0] : 0;
  for (uint32_t s = 0; s < v.split_count; ++s) {
    const uint32_t v0 = v.split_vertex_offsets[s], v1 = v.split_vertex_offsets[s + 1];
    const uint32_t t0 = v.split_triangle_offsets[s], t1 = v.split_triangle_offsets[s + 1];
    const uint32_t c0 = v.split_corner_offsets[s], c1 = v.split_corner_offsets[s + 1];
    const uint32_t u0 = v.split_update_offsets[s], u1 = v.split_update_offsets[s + 1];
    put_varint(&counts, v1 - v0), put_varint(&counts, t1 - t0), put_varint(&counts, c1 - c0), put_varint(&counts, u1 - u0);
    // Errors as their log ratio to the previous split's, 16 bits.
    const float e = v.split_error[s];
    const double r = last_error > 0 && e > 0 ? std::log2(double(last_error) / double(e)) : 0;
    errors.put(uint16_t(std::clamp(std::lround(r * 4096), 0L, 65535L)));
    last_error = e;
    const uint32_t first_new = v.base_vertex_count + v0;
    // Corners first (the coarse side: the reader knows it), for the one-ring bits.
    for (uint32_t c = c0; c < c1; ++c) {
      const uint32_t coarse = ib[v.corner_index[c]];
      const uint32_t fine = v.corner_fine[c];
      if (fine >= v.base_vertex_count && coarse == v.vertex_parent[fine - v.base_vertex_count]) ++b->corners_from_parent;
      b->onering_bits += std::log2(double(std::max(valence[coarse], 2u)));
      ++b->corners;
      corner_abs.put(v.corner_index[c]);
      put_varint(&corner_fine, v.corner_fine[c] - std::min(v.corner_fine[c], first_new));
    }
    for (uint32_t k = v0; k < v1; ++k) {
      const uint32_t vert = v.base_vertex_count + k, parent = v.vertex_parent[k];
      put_varint(&parents, vert - parent);
      enter(vert, &v.vertex_floats[size_t(vert) * stride], inf ? &v.vertex_joints[size_t(vert) * inf] : nullptr,
            inf ? &v.vertex_weights[size_t(vert) * inf] : nullptr, &split_pos, &split_attr, &split_skin, parent);
    }
    for (uint32_t u = u0; u < u1; ++u) {
      const uint32_t vert = v.update_vertex[u];
      // Mostly the parent of the split's first new vertex: 0 then, else its distance + 1.
      const bool is_parent = v1 > v0 && vert == v.vertex_parent[v0];
      put_varint(&upd_vert, is_parent ? 0 : 1 + zigzag(int32_t(first_new) - int32_t(vert)));
      qz.quantize(&v.update_fine_floats[size_t(u) * stride], q.data());
      const int32_t* pred = &cur[size_t(vert) * nq];
      put_residual_records(&upd_pos, q.data(), pred, 3);
      if (nq > 3) put_residual_records(&upd_attr, q.data() + 3, pred + 3, nq - 3);
      // The collapse put the coarse vertex between the two it merged: predict the updated one as
      // the new vertex mirrored through the coarse data (the parent's, for the first new vertex).
      if (is_parent) {
        const int32_t* nv = &cur[size_t(v.base_vertex_count + v0) * nq];
        for (size_t k = 0; k < nq; ++k) mirror[k] = 2 * pred[k] - nv[k];
      } else {
        std::copy(pred, pred + nq, mirror.begin());
      }
      put_residual_records(&upd_pos_m, q.data(), mirror.data(), 3);
      if (nq > 3) put_residual_records(&upd_attr_m, q.data() + 3, mirror.data() + 3, nq - 3);
      std::copy(q.begin(), q.end(), cur.begin() + ptrdiff_t(size_t(vert) * nq));
      if (inf) {
        uint8_t w8[8];
        quantize_weights(&v.update_fine_weights[size_t(u) * inf], inf, w8);
        put_skin(&split_skin, &v.update_fine_joints[size_t(u) * inf], w8, &cur_j[size_t(vert) * inf], &cur_w[size_t(vert) * inf]);
        std::copy(w8, w8 + inf, cur_w.begin() + ptrdiff_t(size_t(vert) * inf));
        for (uint32_t k = 0; k < inf; ++k) cur_j[size_t(vert) * inf + k] = uint8_t(v.update_fine_joints[size_t(u) * inf + k]);
      }
    }
    // Each added triangle named at the coarse level: which corner is the new vertex and which the
    // parent (a rotation and a flip: log2(6) bits), and the third vertex as a corner of one of the
    // parent's triangles (its place, and which of the two other corners), else an escape.
    for (uint32_t t = t0; t < t1; ++t) {
      uint32_t parent = UINT32_MAX, other = UINT32_MAX;
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = v.added_triangle_indices[size_t(t) * 3 + c];
        if (i >= first_new) continue;
        bool is_parent = false;
        for (uint32_t k = v0; k < v1; ++k) is_parent = is_parent || v.vertex_parent[k] == i;
        if (is_parent && parent == UINT32_MAX) parent = i;
        else other = i;
      }
      bool found = false;
      if (parent != UINT32_MAX && other != UINT32_MAX)
        for (uint32_t corner : around[parent]) {
          const uint32_t tri = corner / 3;
          found = found || ib[tri * 3] == other || ib[tri * 3 + 1] == other || ib[tri * 3 + 2] == other;
        }
      b->triangle_bits += std::log2(6.0);
      if (found) b->triangle_bits += std::log2(double(std::max<size_t>(around[parent].size(), 2))) + 1;
      else b->triangle_bits += 32, ++b->triangle_escapes;
    }
    // Apply the split to the index buffer and valences.
    for (uint32_t c = c0; c < c1; ++c) {
      --valence[ib[v.corner_index[c]]];
      unlink(ib[v.corner_index[c]], v.corner_index[c]);
      ib[v.corner_index[c]] = v.corner_fine[c];
      ++valence[v.corner_fine[c]];
      around[v.corner_fine[c]].push_back(v.corner_index[c]);
    }
    for (uint32_t t = t0; t < t1; ++t) {
      const uint32_t slot = v.added_triangle_slots[t];
      uint32_t mat = 0;
      while (mat + 1 < v.material_count && v.material_offsets[mat + 1] <= slot) ++mat;
      if (v.material_count > 1) slots.put(uint8_t(mat));
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = v.added_triangle_indices[size_t(t) * 3 + c];
        bool parent = false;
        for (uint32_t k = v0; k < v1; ++k) parent = parent || v.vertex_parent[k] == i;
        ++b->tri_corners[i >= first_new ? 0 : parent ? 1 : 2];
        put_varint(&tris, zigzag(int32_t(first_new) - int32_t(i)));
        ib[size_t(slot) * 3 + c] = i;
        ++valence[i];
        around[i].push_back(slot * 3 + uint32_t(c));
      }
    }
  }
}

// The stream as version 1 laid it out: the header, then each chunk header with its payload
// decompressed (its arrays, uncompressed).
std::vector<uint8_t> uncompressed(const std::vector<uint8_t>& f) {
  std::vector<uint8_t> out(f.begin(), f.begin() + std::min<ptrdiff_t>(48, ptrdiff_t(f.size())));
  size_t at = 48;
  while (at + 16 <= f.size()) {
    uint32_t n;
    std::memcpy(&n, &f[at + 8], 4);
    if (at + 16 + n > f.size()) break;
    out.insert(out.end(), f.begin() + ptrdiff_t(at), f.begin() + ptrdiff_t(at + 16));
    if (n >= 4) {
      uint32_t raw;
      std::memcpy(&raw, &f[at + 16], 4);
      const size_t start = out.size();
      out.resize(start + raw);
      const size_t got = ZSTD_decompress(out.data() + start, raw, &f[at + 20], n - 4);
      if (ZSTD_isError(got)) out.resize(start);
      while (out.size() % 4) out.push_back(0);
    }
    at += 16 + ((size_t(n) + 3) & ~size_t(3));
  }
  return out;
}

// The bytes of a .glb's buffer views that its meshes (attributes, indices, morph targets) and
// skins (inverse bind matrices) use, each counted once, compressed size where the view is
// EXT_meshopt_compression's: what a stream without images or clips is to be compared with. By
// part, each view counted where its first user puts it: positions (POSITION), skin (JOINTS_n,
// WEIGHTS_n, inverse bind matrices), connectivity (indices), other attributes (the rest, morph
// targets included).
size_t mesh_bytes(const std::vector<uint8_t>& glb, size_t* file_bytes, std::map<std::string, size_t>* by_part) {
  *file_bytes = glb.size();
  if (glb.size() < 20) return 0;
  uint32_t json_len;
  std::memcpy(&json_len, glb.data() + 12, 4);
  if (20 + size_t(json_len) > glb.size()) return 0;
  const nlohmann::json j = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_len, nullptr, false);
  if (j.is_discarded()) return 0;
  std::vector<std::pair<size_t, std::string>> accessors;  // accessor, part
  const auto list = [&](const nlohmann::json& o, const char* key) -> const nlohmann::json& {
    static const nlohmann::json none;
    return o.is_object() && o.contains(key) ? o[key] : none;
  };
  const auto add_all = [&](const nlohmann::json& o, bool target) {  // every value of an object of accessor indices
    if (!o.is_object()) return;
    for (auto it = o.begin(); it != o.end(); ++it) {
      const std::string& k = it.key();
      const std::string part = target ? "other attributes"
                               : k == "POSITION" ? "positions"
                               : k.rfind("JOINTS_", 0) == 0 || k.rfind("WEIGHTS_", 0) == 0 ? "skin"
                                                                                        : "other attributes";
      accessors.push_back({it->get<size_t>(), part});
    }
  };
  const nlohmann::json& meshes = list(j, "meshes");
  for (size_t m = 0; m < meshes.size(); ++m) {
    const nlohmann::json& prims = list(meshes[m], "primitives");
    for (size_t p = 0; p < prims.size(); ++p) {
      add_all(list(prims[p], "attributes"), false);
      if (prims[p].contains("indices")) accessors.push_back({prims[p]["indices"].get<size_t>(), "connectivity"});
      const nlohmann::json& targets = list(prims[p], "targets");
      for (size_t t = 0; t < targets.size(); ++t) add_all(targets[t], true);
    }
  }
  const nlohmann::json& skins = list(j, "skins");
  for (size_t k = 0; k < skins.size(); ++k)
    if (skins[k].contains("inverseBindMatrices")) accessors.push_back({skins[k]["inverseBindMatrices"].get<size_t>(), "skin"});
  std::map<size_t, std::string> views;  // view -> part of its first user
  for (const auto& [a, part] : accessors)
    if (a < j["accessors"].size() && j["accessors"][a].contains("bufferView"))
      views.insert({j["accessors"][a]["bufferView"].get<size_t>(), part});
  size_t n = 0;
  for (const auto& [v, part] : views) {
    const auto& bv = j["bufferViews"][v];
    const nlohmann::json& ext = list(bv, "extensions");
    const size_t bytes = ext.contains("EXT_meshopt_compression") ? ext["EXT_meshopt_compression"]["byteLength"].get<size_t>()
                                                                 : bv["byteLength"].get<size_t>();
    n += bytes;
    if (by_part) (*by_part)[part] += bytes;
  }
  return n;
}

// ---- the stream as version 3 writes it ----

uint32_t le32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, &b[at], 4);
  return v;
}

// What the stream's stored bytes go to: each BASE and SPLITS chunk decompressed, its sections
// grouped into parts (record lanes split into positions and the other attributes) and each part
// zstd-coded alone per chunk; the chunk's stored bytes are then shared out in proportion. MESH,
// LEVELS, SKINS and END chunks, chunk headers and the header are "tables and chunk headers".
// Also when the bases and the 10% levels become drawable: the bytes received when every mesh has
// its base, and when every mesh has the splits of its level with 10% of its triangles.
struct Written {
  std::map<std::string, double> parts;  // stored bytes by part
  size_t base_bytes = 0, ten_percent_bytes = 0, meshes = 0;
};

Written written_breakdown(const std::vector<uint8_t>& f, const PlodDecoder& whole) {
  Written w;
  w.meshes = whole.mesh_count();
  static const char* kSplitParts[kPlodSplitSections] = {"split records", "connectivity", "records", "skin", "skin", "connectivity", "connectivity",
                                        "connectivity", "connectivity", "connectivity", "records", "skin", "skin", "split records"};
  std::vector<uint32_t> ten(whole.mesh_count(), 0);  // splits of each mesh's 10% level
  for (uint32_t m = 0; m < whole.mesh_count(); ++m) {
    const ProgressiveMeshView v = whole.view(m);
    const uint32_t target = uint32_t(std::ceil(0.1 * v.triangle_count()));
    uint32_t s = 0;
    while (s < v.split_count && v.triangles_at(s) < target) ++s;
    ten[m] = s;
  }
  PlodDecoder d;
  (void)d.feed(f.data(), 48);
  size_t at = 48;
  bool bases = false, tens = false;
  while (at + 16 <= f.size()) {
    const uint32_t type = le32(f, at), mesh = le32(f, at + 4), n = le32(f, at + 8);
    const size_t stored = 16 + ((size_t(n) + 3) & ~size_t(3));
    (void)d.feed(&f[at], stored);
    if (!bases) {
      bool all = true;
      for (uint32_t m = 0; m < d.mesh_count(); ++m) all = all && d.mesh_ready(m);
      if (all) bases = true, w.base_bytes = at + stored;
    }
    if (!tens) {
      bool all = true;
      for (uint32_t m = 0; m < d.mesh_count(); ++m) all = all && d.mesh_ready(m) && d.splits_received(m) >= ten[m];
      if (all) tens = true, w.ten_percent_bytes = at + stored;
    }
    std::map<std::string, std::vector<uint8_t>> groups;
    if ((type == 4 || type == 5) && n >= 4) {
      std::vector<uint8_t> raw(le32(f, at + 16));
      if (!ZSTD_isError(ZSTD_decompress(raw.data(), raw.size(), &f[at + 20], n - 4))) {
        const uint32_t lanes = whole.mesh_info(mesh).vertex_code.lanes;
        size_t pos = type == 5 ? 8 : size_t(whole.mesh_info(mesh).material_count) * 4;
        groups[type == 5 ? "split records" : "connectivity"].insert(groups[type == 5 ? "split records" : "connectivity"].end(),
                                                                   raw.begin(), raw.begin() + ptrdiff_t(pos));
        const int sections = type == 5 ? int(kPlodSplitSections) : 4;
        for (int k = 0; k < sections && pos + 4 <= raw.size(); ++k) {
          const uint32_t len = le32(raw, pos);
          pos += 4;
          const std::string part = type == 5 ? kSplitParts[k] : k == 0 ? "connectivity" : k == 1 ? "records" : "skin";
          if (part == "records") {  // planar 16-bit lanes: positions are lanes 0..2 of each record
            const size_t values = len / 2;
            for (size_t i = 0; i < values; ++i) {
              std::vector<uint8_t>& g = groups[i % lanes < 3 ? "positions" : "other attributes"];
              g.push_back(raw[pos + i]);
              g.push_back(raw[pos + values + i]);
            }
          } else {
            groups[part].insert(groups[part].end(), raw.begin() + ptrdiff_t(pos), raw.begin() + ptrdiff_t(pos + len));
          }
          pos += len;
        }
      }
    }
    double alone = 0;
    std::map<std::string, double> sizes;
    for (const auto& [k, g] : groups) alone += sizes[k] = double(zstd_size(g.data(), g.size()));
    if (alone > 0) {
      for (const auto& [k, z] : sizes) w.parts[k] += double(n - 4) * z / alone;
      w.parts["tables and chunk headers"] += double(stored - (n - 4));
    } else {
      w.parts["tables and chunk headers"] += double(stored);
    }
    at += stored;
  }
  w.parts["tables and chunk headers"] += 48;
  return w;
}

std::string kb(double bytes) {
  char s[32];
  std::snprintf(s, sizeof(s), "%.1f", bytes / 1024.0);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string models = "../shared/models", dir = "/tmp/poselod-stream", gltfpack;
  std::string only = "figure_parts";  // the multi-part cases to make (the others are always there)
  Bits bits;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--models") models = next();
    else if (a == "--dir") dir = next();
    else if (a == "--only") only = next();
    else if (a == "--gltfpack") gltfpack = next();
    else if (a == "--position-bits") bits.position = std::atoi(next().c_str());
    else if (a == "--oct-bits") bits.oct = std::atoi(next().c_str());
    else if (a == "--generic-bits") bits.generic = std::atoi(next().c_str());
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (std::system(("mkdir -p '" + dir + "'").c_str()) != 0) return 1;
  std::vector<quality::ModelCase> cases;
  std::string notes, error;
  if (!quality::list_cases(dir, models, only, &cases, &notes, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  std::printf("machine: %s; meshoptimizer %d; zstd %s\n\n%s", bench::cpu_model().c_str(), MESHOPTIMIZER_VERSION,
              ZSTD_versionString(), notes.c_str());
  std::string summary;     // one row per character: the stream as written
  std::string compressed;  // ... and the compressed glTF outputs
  for (const quality::ModelCase& c : cases) {
    BakeOptions o;
    o.input = c.path;
    o.output = dir + "/" + c.name + "_baked.glb";
    o.stream = dir + "/" + c.name + ".plod";
    o.ratio = 0.1;
    o.quiet = true;
    if (run_bake(o) != 0) {
      std::fprintf(stderr, "%s: bake failed\n", c.name.c_str());
      return 1;
    }
    const std::vector<uint8_t> file = read_file(o.stream), source = read_file(c.path);
    const std::vector<uint8_t> arrays = uncompressed(file);
    PlodDecoder dec;
    if (dec.feed(file.data(), file.size()) != Status::kOk || !dec.complete()) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), dec.message().c_str());
      return 1;
    }
    Breakdown b;
    for (uint32_t m = 0; m < dec.mesh_count(); ++m) analyse_mesh(dec, m, bits, &b);
    size_t v1_parts = 0;
    for (const auto& [k, n] : b.v1) v1_parts += n;
    b.v1["tables and chunk headers"] = arrays.size() - v1_parts;
    size_t packed = 0, packed_file = 0;
    std::map<std::string, size_t> packed_parts;
    if (!gltfpack.empty()) {
      const std::string out = dir + "/" + c.name + "_gltfpack_cc.glb";
      const std::string cmd = gltfpack + " -i '" + c.path + "' -o '" + out + "' -cc > /dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) packed = mesh_bytes(read_file(out), &packed_file, &packed_parts);
    }
    std::printf("\n### %s\n\nsource %s KB; `.plod` %s KB; its arrays uncompressed (version 1) %s KB, with zstd -19 "
                "over the whole file %s KB", c.name.c_str(), kb(double(source.size())).c_str(), kb(double(file.size())).c_str(),
                kb(double(arrays.size())).c_str(), kb(double(zstd_size(arrays.data(), arrays.size()))).c_str());
    if (packed)
      std::printf("; gltfpack -cc %s KB, of which its meshes and skins (compressed buffer views) %s KB", kb(double(packed_file)).c_str(),
                  kb(double(packed)).c_str());
    std::printf("; position grid step %.3g = %.3g of the base level's error\n\n", b.position_step,
                b.base_error > 0 ? b.position_step / b.base_error : 0.0);
    std::printf("| part | uncompressed KB |\n|---|---|\n");
    for (const auto& [k, n] : b.v1) std::printf("| %s | %s |\n", k.c_str(), kb(double(n)).c_str());
    std::printf("\n| re-encoded stream | raw KB | zstd KB | meshopt KB | meshopt + zstd KB | best KB |\n|---|---|---|---|---|---|\n");
    // Per part, the best coder of each stream; of alternatives (", mirrored"; the base triangles'
    // index codec) the smaller. Corners and split triangles either as coded here (explicit) or
    // replaced by the one-ring estimate.
    std::map<std::string, size_t> best_of;
    size_t zstd_only = 0, rec_zstd = 0, rec_meshopt = 0, rec_both = 0;  // the record streams, by coder
    for (const auto& [k, p] : b.parts) {
      const Coded cd = code(p);
      std::printf("| %s | %s | %s | %s | %s | %s |\n", k.c_str(), kb(double(cd.raw)).c_str(), kb(double(cd.zstd)).c_str(),
                  cd.meshopt ? kb(double(cd.meshopt)).c_str() : "-", cd.meshopt ? kb(double(cd.meshopt_zstd)).c_str() : "-",
                  kb(double(cd.best())).c_str());
      best_of[k] = cd.best();
      if (cd.meshopt) rec_zstd += cd.zstd, rec_meshopt += cd.meshopt, rec_both += cd.meshopt_zstd;
      if (k.find(", mirrored") == std::string::npos && k.find("(meshopt index codec)") == std::string::npos) zstd_only += cd.zstd;
    }
    auto take_smaller = [&](const std::string& k, const std::string& alt) {
      if (best_of.count(alt)) best_of[k] = std::min(best_of[k], best_of[alt]), best_of.erase(alt);
    };
    take_smaller("connectivity/base triangles", "connectivity/base triangles (meshopt index codec)");
    take_smaller("positions/update residuals", "positions/update residuals, mirrored");
    take_smaller("attributes/update residuals", "attributes/update residuals, mirrored");
    std::printf("\nthe record streams (vertex data and residuals) by coder: zstd %s KB, meshopt vertex codec %s KB, "
                "meshopt + zstd %s KB\n", kb(double(rec_zstd)).c_str(), kb(double(rec_meshopt)).c_str(), kb(double(rec_both)).c_str());
    const size_t onering = size_t(std::ceil(b.onering_bits / 8));
    std::printf("\nmoved corners: %zu; named by their place among their coarse vertex's triangles: %s KB before entropy "
                "coding (%.2f bits each)\n\n", b.corners, kb(double(onering)).c_str(),
                b.corners ? b.onering_bits / double(b.corners) : 0.0);
    const double tc = double(b.tri_corners[0] + b.tri_corners[1] + b.tri_corners[2]);
    std::printf("moved corners whose coarse vertex is their fine vertex's parent: %.2f%%; corners of the added triangles: "
                "a new vertex %.1f%%, a parent of one %.1f%%, another vertex %.1f%%\n\n",
                b.corners ? 100.0 * double(b.corners_from_parent) / double(b.corners) : 0.0, 100 * b.tri_corners[0] / tc,
                100 * b.tri_corners[1] / tc, 100 * b.tri_corners[2] / tc);
    std::map<std::string, size_t> explicit_parts, onering_parts;
    for (const auto& [k, n] : best_of) {
      const std::string part = k.substr(0, k.find('/'));
      explicit_parts[part] += n;
      const bool implied = k == "connectivity/corner positions (as version 1)" || k == "connectivity/split triangles";
      if (!implied) onering_parts[part] += n;
    }
    const size_t tri_bytes = size_t(std::ceil(b.triangle_bits / 8));
    onering_parts["connectivity"] += onering + tri_bytes;
    std::printf("added triangles named from their parent's one-ring: %s KB before entropy coding (%zu escapes)\n\n",
                kb(double(tri_bytes)).c_str(), b.triangle_escapes);
    const size_t tables = b.v1["tables and chunk headers"];  // as they are: skins, mesh tables, levels
    explicit_parts["tables and chunk headers (as version 1)"] = onering_parts["tables and chunk headers (as version 1)"] = tables;
    size_t total_e = 0, total_o = 0;
    std::printf("| part | explicit KB | one-ring KB |\n|---|---|---|\n");
    for (const auto& [k, n] : explicit_parts) {
      std::printf("| %s | %s | %s |\n", k.c_str(), kb(double(n)).c_str(), kb(double(onering_parts[k])).c_str());
      total_e += n, total_o += onering_parts[k];
    }
    std::printf("| total | %s | %s |\n", kb(double(total_e)).c_str(), kb(double(total_o)).c_str());
    std::printf("\nexplicit %.2fx the `.plod`, one-ring %.2fx", double(total_e) / double(file.size()), double(total_o) / double(file.size()));
    if (packed) std::printf("; against gltfpack -cc's meshes and skins: %.2fx, %.2fx", double(total_e) / double(packed),
                            double(total_o) / double(packed));
    std::printf("; zstd on every stream (explicit): %s KB\n", kb(double(zstd_only + tables)).c_str());
    // The stream as written (version 3).
    const Written wr = written_breakdown(file, dec);
    std::printf("\nas written (version 3): %s KB", kb(double(file.size())).c_str());
    for (const auto& [k, n] : wr.parts) std::printf("; %s %s", k.c_str(), kb(n).c_str());
    std::printf(" (stored bytes shared out by each part's size coded alone per chunk); every base drawable after %s KB "
                "(%s KB per mesh), every mesh's 10%% level after %s KB (%.1f%% of the stream)\n",
                kb(double(wr.base_bytes)).c_str(), kb(double(wr.base_bytes) / double(std::max<size_t>(wr.meshes, 1))).c_str(),
                kb(double(wr.ten_percent_bytes)).c_str(), 100.0 * double(wr.ten_percent_bytes) / double(file.size()));
    char row[512];
    const auto part = [&](const char* k) {
      std::string v = kb(wr.parts.count(k) ? wr.parts.at(k) : 0.0);
      if (packed && std::string(k) != "split records" && std::string(k) != "tables and chunk headers")
        v += " (" + kb(double(packed_parts.count(k) ? packed_parts.at(k) : 0)) + ")";
      return v;
    };
    std::snprintf(row, sizeof(row), "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f%% |\n", c.name.c_str(),
                  kb(double(source.size())).c_str(), kb(double(file.size())).c_str(),
                  packed ? (kb(double(packed_file)) + " (" + kb(double(packed)) + ")").c_str() : "-",
                  packed ? (std::to_string(double(file.size()) / double(packed)).substr(0, 4) + "x").c_str() : "-",
                  part("positions").c_str(), part("other attributes").c_str(), part("skin").c_str(), part("connectivity").c_str(),
                  part("split records").c_str(), part("tables and chunk headers").c_str(),
                  kb(double(wr.base_bytes) / double(std::max<size_t>(wr.meshes, 1))).c_str(),
                  100.0 * double(wr.ten_percent_bytes) / double(file.size()));
    summary += row;
    // The compressed glTF outputs against gltfpack -cc of the source (LOD 0 alone): the 10% bake
    // and a four-level LOD chain, both with --compress.
    if (packed) {
      BakeOptions q = o;
      q.stream.clear();
      q.compress = true;
      q.output = dir + "/" + c.name + "_compressed.glb";
      BakeOptions chain = q;
      chain.output = dir + "/" + c.name + "_lods_compressed.glb";
      chain.lods = {0.5, 0.25, 0.1, 0.03};
      if (run_bake(q) != 0 || run_bake(chain) != 0) {
        std::fprintf(stderr, "%s: compressed bake failed\n", c.name.c_str());
        return 1;
      }
      const size_t single = read_file(q.output).size(), lods = read_file(chain.output).size();
      std::printf("\n--compress: the 10%% bake %s KB, the LOD chain 0.5,0.25,0.1,0.03 %s KB = %.2fx gltfpack -cc of the source\n",
                  kb(double(single)).c_str(), kb(double(lods)).c_str(), double(lods) / double(packed_file));
      char line[256];
      std::snprintf(line, sizeof(line), "| %s | %s | %s | %s | %.2fx |\n", c.name.c_str(), kb(double(packed_file)).c_str(),
                    kb(double(single)).c_str(), kb(double(lods)).c_str(), double(lods) / double(packed_file));
      compressed += line;
    }
    std::fflush(stdout);
  }
  std::printf("\n### Version 3 as written\n\n| character | source glb KB | `.plod` KB | gltfpack -cc KB (meshes and skins) | x gltfpack "
              "meshes and skins | positions (gltfpack's) | other attributes (gltfpack's) | skin (gltfpack's) | connectivity (gltfpack's) | "
              "split records | tables and chunk headers | "
              "base KB per mesh | 10%% level after |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n%s",
              summary.c_str());
  if (!compressed.empty())
    std::printf("\n### Compressed glTF (--compress)\n\n| character | gltfpack -cc of the source KB | 10%% bake KB | LOD chain "
                "(0.5, 0.25, 0.1, 0.03) KB | chain x gltfpack |\n|---|---|---|---|---|\n%s",
                compressed.c_str());
  return 0;
}
