// SPDX-License-Identifier: MIT
#include "poselod/playback/plod_decoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <zstd.h>

#include "poselod/playback/impl/crc32.h"

namespace poselod {
namespace {

constexpr uint32_t kMaxMeshes = 1024, kMaxSkins = 1024, kMaxJoints = 65536, kMaxString = 4096;
constexpr uint32_t kMaxCount = 1u << 28;  // any element count
constexpr uint32_t kMaxChunk = 1u << 30;
constexpr uint32_t kEntry = 0xFFFFFFFFu;

uint32_t align4(uint32_t n) { return (n + 3u) & ~3u; }

uint32_t load_u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

// Bounds-checked little-endian reader over one payload.
struct Reader {
  const uint8_t* p;
  size_t n, pos = 0;
  bool ok = true;

  bool need(size_t bytes) {
    if (!ok || bytes > n - pos) ok = false;
    return ok;
  }
  uint32_t u32() {
    if (!need(4)) return 0;
    const uint32_t v = load_u32(p + pos);
    pos += 4;
    return v;
  }
  int32_t i32() { return int32_t(u32()); }
  uint8_t u8() {
    if (!need(1)) return 0;
    return p[pos++];
  }
  uint16_t u16() {
    if (!need(2)) return 0;
    const uint16_t v = uint16_t(p[pos] | p[pos + 1] << 8);
    pos += 2;
    return v;
  }
  // LEB128, at most 5 bytes and 32 bits.
  uint32_t varint() {
    uint32_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (!need(1)) return 0;
      const uint8_t b = p[pos++];
      if (shift == 28 && b > 0x0F) break;
      v |= uint32_t(b & 0x7F) << shift;
      if (!(b & 0x80)) return v;
    }
    ok = false;
    return 0;
  }
  // The next section: its u32 byte length, then a reader over exactly its bytes.
  Reader section() {
    const uint32_t len = u32();
    if (!need(len)) return Reader{p, 0, 0, false};
    Reader r{p + pos, len};
    pos += len;
    return r;
  }
  bool done() const { return ok && pos == n; }

  float f32() {
    const uint32_t u = u32();
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  bool string(std::string* out) {
    const uint32_t len = u32();
    if (!ok || len > kMaxString || !need(align4(len))) return ok = false;
    out->assign(reinterpret_cast<const char*>(p + pos), len);
    pos += align4(len);
    return true;
  }
  // Reads `count` 4-byte values into out[0..count).
  template <class T>
  bool words(T* out, uint64_t count) {
    static_assert(sizeof(T) == 4, "4-byte values");
    if (count > kMaxCount || !need(size_t(count) * 4)) return ok = false;
    for (size_t i = 0; i < count; ++i) {
      const uint32_t u = load_u32(p + pos + i * 4);
      std::memcpy(&out[i], &u, 4);
    }
    pos += size_t(count) * 4;
    return true;
  }
  bool halves(uint16_t* out, uint64_t count) {
    if (count > kMaxCount || !need(size_t(align4(uint32_t(count * 2))))) return ok = false;
    for (size_t i = 0; i < count; ++i) out[i] = uint16_t(p[pos + i * 2] | p[pos + i * 2 + 1] << 8);
    pos += align4(uint32_t(count * 2));
    return true;
  }
};

// A section of 16-bit values stored as two byte planes (low bytes, then high bytes), read in order.
struct Planes {
  const uint8_t* p = nullptr;
  size_t n = 0, pos = 0;  // values, values read
  bool ok = true;

  explicit Planes(const Reader& r) : p(r.p), n(r.n / 2), ok(r.ok && r.n % 2 == 0) {}
  uint16_t u16() {
    if (!ok || pos >= n) {
      ok = false;
      return 0;
    }
    const uint16_t v = uint16_t(p[pos] | p[n + pos] << 8);
    ++pos;
    return v;
  }
  bool done() const { return ok && pos == n; }
};

const char* chunk_name(uint32_t type) {
  switch (type) {
    case uint32_t(PlodChunk::kSkins): return "SKINS";
    case uint32_t(PlodChunk::kMesh): return "MESH";
    case uint32_t(PlodChunk::kLevels): return "LEVELS";
    case uint32_t(PlodChunk::kBase): return "BASE";
    case uint32_t(PlodChunk::kSplits): return "SPLITS";
    case uint32_t(PlodChunk::kEnd): return "END";
    default: return "unknown";
  }
}

bool finite_all(const float* f, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(f[i])) return false;
  return true;
}

// Vertex v's lanes, as residuals against those of `pred` (kEntry: against 0), checked and decoded
// into out[float_stride]. v may be pred (an update).
bool read_vertex(Planes& r, const PlodVertexCode& code, std::vector<uint16_t>& lanes, uint32_t v, uint32_t pred, float* out) {
  const uint32_t n = code.lanes;
  uint16_t* q = &lanes[size_t(v) * n];
  const uint16_t* pq = pred == kEntry ? nullptr : &lanes[size_t(pred) * n];
  for (uint32_t k = 0; k < n; ++k) q[k] = plod_unzigzag16(r.u16(), pq ? pq[k] : 0);
  if (!r.ok || !code.valid(q)) return false;
  code.decode(q, out);
  return true;
}

// Vertex v's influences as differences from `pred`'s (kEntry: from 0), modulo the width: joints
// below joint_count, weights summing to 255.
bool read_influences(Reader& jr, Reader& wr, bool wide, uint32_t slots, uint32_t joint_count, uint32_t weight_bits,
                     std::vector<uint16_t>& joints, std::vector<uint16_t>& weights, uint32_t v, uint32_t pred, uint16_t* out_joints,
                     float* out_weights) {
  const uint32_t total = (1u << weight_bits) - 1;
  uint32_t sum = 0;
  for (uint32_t k = 0; k < slots; ++k) {
    const uint16_t pj = pred == kEntry ? 0 : joints[size_t(pred) * slots + k];
    const uint16_t pw = pred == kEntry ? 0 : weights[size_t(pred) * slots + k];
    const uint16_t j = wide ? uint16_t(jr.u16() + pj) : uint16_t(uint8_t(jr.u8() + pj));
    const uint16_t w = weight_bits > 8 ? uint16_t(wr.u16() + pw) : uint16_t(uint8_t(wr.u8() + pw));
    if (j >= joint_count) return false;
    joints[size_t(v) * slots + k] = j;
    weights[size_t(v) * slots + k] = w;
    out_joints[k] = j;
    out_weights[k] = plod_decode_weight(w, total);
    sum += w;
  }
  return jr.ok && wr.ok && sum == total;
}

}  // namespace

void PlodDecoder::FreeDctx::operator()(ZSTD_DCtx_s* d) const { ZSTD_freeDCtx(d); }

Status PlodDecoder::fail(Status s, std::string message) {
  if (status_ == Status::kOk) {
    status_ = s;
    message_ = std::move(message);
  }
  phase_ = kFailed;
  return status_;
}

const PlodMeshInfo& PlodDecoder::mesh_info(uint32_t mesh) const {
  static const PlodMeshInfo none;
  return mesh < meshes_.size() ? meshes_[mesh].info : none;
}

Status PlodDecoder::feed(const uint8_t* data, size_t size) {
  if (phase_ == kFailed) return status_;
  if (data == nullptr && size > 0) return fail(Status::kInvalidArgument, "feed() given null data with a nonzero size");
  while (size > 0) {
    if (phase_ == kDone) return fail(Status::kCorruptData, "bytes after the END chunk");
    if (staging_.size() < need_) {
      // Only before the header (resized to the largest chunk by header()), unless moved from.
      if (phase_ != kHeader || have_ > 0) return fail(Status::kInvalidArgument, "decoder used after being moved from");
      staging_.resize(kPlodHeaderBytes);
    }
    const size_t take = need_ - have_ < size ? need_ - have_ : size;
    std::memcpy(staging_.data() + have_, data, take);
    have_ += take;
    consumed_ += take;
    data += take;
    size -= take;
    if (have_ < need_) break;
    Status s = Status::kOk;
    if (phase_ == kHeader) {
      s = header();
    } else if (phase_ == kChunkHeader) {
      chunk_type_ = load_u32(staging_.data());
      chunk_mesh_ = load_u32(staging_.data() + 4);
      chunk_bytes_ = load_u32(staging_.data() + 8);
      chunk_crc_ = load_u32(staging_.data() + 12);
      if (chunk_bytes_ > max_chunk_) return fail(Status::kCorruptData, "chunk larger than the header's max_chunk_bytes");
      have_ = 0;
      need_ = align4(chunk_bytes_);
      phase_ = kPayload;
      if (need_ == 0) s = chunk();
    } else {
      s = chunk();
    }
    if (s != Status::kOk) return s;
  }
  return status_;
}

Status PlodDecoder::header() {
  const uint8_t* h = staging_.data();
  if (std::memcmp(h, "PLOD", 4) != 0) return fail(Status::kCorruptData, "not a .plod stream (bad magic)");
  if (crc32(h, kPlodHeaderBytes - 4) != load_u32(h + kPlodHeaderBytes - 4)) return fail(Status::kCorruptData, "header checksum mismatch");
  // Known from here on (also for an unsupported version); the counts only once they are accepted.
  version_ = uint32_t(h[4] | h[5] << 8);
  flags_ = uint32_t(h[6] | h[7] << 8);
  if (version_ >= 1 && version_ < kPlodVersion)
    return fail(Status::kUnsupportedVersion, "a version " + std::to_string(version_) + " .plod stream, which this reader no longer reads (version " +
                                                 std::to_string(kPlodVersion) + " quantizes and compresses its chunks): bake it again "
                                                 "with this poselod (poselod bake IN.glb -o OUT.glb --stream OUT.plod)");
  if (version_ != kPlodVersion) return fail(Status::kUnsupportedVersion, "unsupported .plod version " + std::to_string(version_));
  if (load_u32(h + 8) != kPlodHeaderBytes) return fail(Status::kCorruptData, "bad header size");
  const uint32_t meshes = load_u32(h + 12), skins = load_u32(h + 16), max_chunk = load_u32(h + 24);
  const uint32_t max_raw = load_u32(h + 32);
  if (meshes > kMaxMeshes || skins > kMaxSkins || max_chunk > kMaxChunk || max_raw > kMaxChunk)
    return fail(Status::kCorruptData, "header counts out of range");
  if (load_u32(h + 36) != 0 || load_u32(h + 40) != 0) return fail(Status::kCorruptData, "reserved header words are not 0");
  // The staging buffer of a stored chunk, the buffer it decompresses into, zstd's context.
  size_t buffers = size_t(align4(max_chunk)) + size_t(max_raw) + 64;
  if (buffers > limit_) return fail(Status::kOutOfMemory, "stream chunks exceed the memory limit");
  dctx_.reset(ZSTD_createDCtx());
  if (!dctx_) return fail(Status::kOutOfMemory, "cannot create the decompression context");
  buffers += ZSTD_sizeof_DCtx(dctx_.get());
  if (buffers > limit_) return fail(Status::kOutOfMemory, "stream chunks exceed the memory limit");
  chunk_count_ = load_u32(h + 20);
  max_chunk_ = max_chunk;
  total_ = load_u32(h + 28);
  max_raw_ = max_raw;
  staging_.assign(std::max<size_t>(align4(max_chunk_), kPlodHeaderBytes), 0);
  raw_.assign(max_raw_, 0);
  used_ += buffers;
  meshes_.assign(meshes, Mesh());
  skins_.resize(skins);
  header_ = true;
  phase_ = kChunkHeader;
  have_ = 0;
  need_ = kPlodChunkHeaderBytes;
  return Status::kOk;
}

Status PlodDecoder::chunk() {
  const uint8_t* p = staging_.data();
  size_t n = chunk_bytes_;
  phase_ = kChunkHeader;
  have_ = 0;
  need_ = kPlodChunkHeaderBytes;
  if (++chunks_ > chunk_count_) return fail(Status::kCorruptData, "more chunks than the header declares");
  if (crc32(p, n) != chunk_crc_) return fail(Status::kCorruptData, "chunk " + std::to_string(chunks_) + ": checksum mismatch");
  for (size_t k = n; k < align4(uint32_t(n)); ++k)
    if (p[k] != 0) return fail(Status::kCorruptData, "chunk " + std::to_string(chunks_) + ": nonzero padding");
  if (chunk_type_ < uint32_t(PlodChunk::kSkins) || chunk_type_ > uint32_t(PlodChunk::kEnd))
    return fail(Status::kCorruptData, "chunk " + std::to_string(chunks_) + ": unknown type " + std::to_string(chunk_type_));
  // Every payload but END's (empty) is its raw size and one zstd frame of exactly that size.
  size_t n_raw = 0;
  if (chunk_type_ != uint32_t(PlodChunk::kEnd)) {
    const auto what = [&] { return "chunk " + std::to_string(chunks_) + " (" + chunk_name(chunk_type_) + ")"; };
    if (n < 4) return fail(Status::kCorruptData, what() + ": no compressed payload");
    n_raw = load_u32(p);
    if (n_raw > max_raw_)
      return fail(Status::kCorruptData, what() + ": declares " + std::to_string(n_raw) + " bytes uncompressed, more than the "
                                            "header's largest chunk (" + std::to_string(max_raw_) + ")");
    const unsigned long long content = ZSTD_getFrameContentSize(p + 4, n - 4);
    if (content != n_raw || ZSTD_findFrameCompressedSize(p + 4, n - 4) != n - 4)
      return fail(Status::kCorruptData, what() + ": the compressed payload is not one zstd frame of its declared size");
    const size_t got = ZSTD_decompressDCtx(dctx_.get(), raw_.data(), n_raw, p + 4, n - 4);
    if (ZSTD_isError(got) || got != n_raw) return fail(Status::kCorruptData, what() + ": the compressed payload does not decompress");
    p = raw_.data();
  } else if (n != 0) {
    return fail(Status::kCorruptData, "chunk " + std::to_string(chunks_) + ": the END chunk has a payload");
  }
  n = n_raw;
  const bool file_level = chunk_type_ == uint32_t(PlodChunk::kSkins) || chunk_type_ == uint32_t(PlodChunk::kEnd);
  if (file_level ? chunk_mesh_ != 0xFFFFFFFFu : chunk_mesh_ >= meshes_.size())
    return fail(Status::kCorruptData, "chunk " + std::to_string(chunks_) + ": bad mesh index");
  if ((chunks_ == 1) != (chunk_type_ == uint32_t(PlodChunk::kSkins)))
    return fail(Status::kCorruptData, "the SKINS chunk must come first, and only once");
  switch (PlodChunk(chunk_type_)) {
    case PlodChunk::kSkins: {
      Reader r{p, n};
      std::vector<PlodSkin> skins(skins_.size());  // kept only if the whole chunk is good
      for (PlodSkin& skin : skins) {
        const uint32_t joints = r.u32();
        if (!r.ok || joints > kMaxJoints) return fail(Status::kCorruptData, "bad skin joint count");
        // A joint: its matrix, its name's bytes (at most the payload) and the string object.
        const size_t bytes = size_t(joints) * (64 + sizeof(std::string));
        if (bytes > limit_ - used_ || n > limit_ - used_ - bytes) return fail(Status::kOutOfMemory, "skins exceed the memory limit");
        used_ += bytes;
        skin.joints.resize(joints);
        for (std::string& name : skin.joints)
          if (!r.string(&name)) return fail(Status::kCorruptData, "bad joint name");
        skin.inverse_bind.resize(size_t(joints) * 16);
        if (!r.words(skin.inverse_bind.data(), uint64_t(joints) * 16) || !finite_all(skin.inverse_bind.data(), skin.inverse_bind.size()))
          return fail(Status::kCorruptData, "bad inverse bind matrices");
      }
      used_ += n;  // joint names
      if (r.pos != n) return fail(Status::kCorruptData, "SKINS chunk longer than its skins");
      skins_ = std::move(skins);
      return Status::kOk;
    }
    case PlodChunk::kMesh: return mesh_chunk(meshes_[chunk_mesh_], p, n);
    case PlodChunk::kLevels: {
      Mesh& m = meshes_[chunk_mesh_];
      if (!m.declared || m.levels) return fail(Status::kCorruptData, "LEVELS chunk out of order");
      Reader r{p, n};
      const uint32_t count = r.u32();
      if (!r.ok || count > 65536 || !r.need(size_t(count) * 12)) return fail(Status::kCorruptData, "bad level table");
      std::vector<LevelError> levels(count);  // kept only if the whole table is good
      for (LevelError& e : levels) {
        e.splits = r.u32();
        e.triangles = r.u32();
        e.error = r.f32();
      }
      if (!valid_level_table(levels, m.info.split_count, m.info.triangle_count))
        return fail(Status::kCorruptData, "bad level table entry");
      if (r.pos != n) return fail(Status::kCorruptData, "LEVELS chunk longer than its table");
      m.info.levels = std::move(levels);
      m.levels = true;
      m.available.reserve(m.info.levels.size() + 1);
      refresh_available(m);
      return Status::kOk;
    }
    case PlodChunk::kBase: return base_chunk(meshes_[chunk_mesh_], p, n);
    case PlodChunk::kSplits: return splits_chunk(meshes_[chunk_mesh_], p, n);
    case PlodChunk::kEnd:
      if (chunks_ != chunk_count_) return fail(Status::kCorruptData, "END before all declared chunks");
      if (consumed_ != total_) return fail(Status::kCorruptData, "stream size differs from the header's total_bytes");
      phase_ = kDone;
      return Status::kOk;
  }
  return Status::kOk;
}

Status PlodDecoder::mesh_chunk(Mesh& m, const uint8_t* p, size_t n) {
  if (m.declared) return fail(Status::kCorruptData, "second MESH chunk for a mesh");
  Reader r{p, n};
  PlodMeshInfo i;  // becomes m.info once the whole chunk is accepted
  r.string(&i.name);
  r.string(&i.node);
  i.skin = r.i32();
  i.vertex_count = r.u32();
  i.base_vertex_count = r.u32();
  i.triangle_count = r.u32();
  i.material_count = r.u32();
  i.split_count = r.u32();
  i.float_stride = r.u32();
  i.influence_count = r.u32();
  i.joint_count = r.u32();
  const uint32_t attributes = r.u32();
  if (!r.ok || attributes > 64) return fail(Status::kCorruptData, "bad mesh header");
  uint32_t stride = 3;
  i.attributes.resize(attributes);
  for (PlodAttribute& a : i.attributes) {
    r.string(&a.name);
    const uint32_t packed = r.u32();
    a.kind = uint8_t(packed & 0xff);
    a.component_count = uint8_t((packed >> 8) & 0xff);
    if (a.kind > 3 || a.component_count < 1 || a.component_count > 4) return fail(Status::kCorruptData, "bad attribute");
    stride += a.component_count;
  }
  if (!r.ok || i.material_count < 1 || i.material_count > 256 || i.float_stride != stride ||
      (i.influence_count != 0 && i.influence_count != 4 && i.influence_count != 8) || i.base_vertex_count > i.vertex_count ||
      i.vertex_count > kMaxCount || i.triangle_count > kMaxCount || i.split_count > kMaxCount ||
      (i.skin >= 0 && uint32_t(i.skin) >= skins_.size()) || i.skin < -1 || i.joint_count > kMaxJoints ||
      (i.influence_count > 0 && i.joint_count == 0) ||
      (i.skin >= 0 && i.joint_count > skins_[size_t(i.skin)].joints.size()))
    return fail(Status::kCorruptData, "mesh counts out of range");
  m.data.material_offsets.resize(size_t(i.material_count) + 1);
  if (!r.words(m.data.material_offsets.data(), m.data.material_offsets.size())) return fail(Status::kCorruptData, "bad material offsets");
  if (m.data.material_offsets[0] != 0 || m.data.material_offsets[i.material_count] != i.triangle_count)
    return fail(Status::kCorruptData, "bad material offsets");
  for (uint32_t k = 0; k < i.material_count; ++k)
    if (m.data.material_offsets[k] > m.data.material_offsets[k + 1]) return fail(Status::kCorruptData, "bad material offsets");
  i.added_triangles = r.u32();
  i.corners = r.u32();
  i.updates = r.u32();
  if (!r.ok || i.added_triangles > i.triangle_count || i.corners > kMaxCount || i.updates > kMaxCount)
    return fail(Status::kCorruptData, "bad split totals");
  i.world_scale = r.f32();
  for (float& b : i.bounds) b = r.f32();
  if (!r.ok || !(i.world_scale > 0) || !std::isfinite(i.world_scale) || !finite_all(i.bounds, 4) || !(i.bounds[3] >= 0))
    return fail(Status::kCorruptData, "bad world scale or bounding sphere");
  // Version 3: the quantization error and the vertex code.
  i.quantization_error = r.f32();
  PlodVertexCode& code = i.vertex_code;
  code.position_bits = r.u32();
  code.weight_bits = r.u32();
  for (float& o : code.origin) o = r.f32();
  code.step = r.f32();
  for (const PlodAttribute& a : i.attributes) {
    PlodAttributeCode c;
    const uint32_t packed = r.u32();
    if ((packed & 0xff) > 3 || (packed >> 16) != 0) return fail(Status::kCorruptData, "bad attribute code");
    c.encoding = PlodEncoding(packed & 0xff);
    c.bits = uint8_t(packed >> 8);
    c.components = a.component_count;
    if (c.encoding == PlodEncoding::kGrid)
      for (uint32_t k = 0; k < c.components; ++k) {
        c.lo[k] = r.f32();
        c.step[k] = r.f32();
      }
    code.attributes.push_back(c);
  }
  if (!r.ok || !(i.quantization_error >= 0) || !std::isfinite(i.quantization_error) || !code.finish() ||
      code.float_stride != i.float_stride)
    return fail(Status::kCorruptData, "bad vertex code");
  if (r.pos != n) return fail(Status::kCorruptData, "MESH chunk longer than its fields");
  // Memory: every array at its full size, checked against the limit before allocating.
  const uint64_t added_vertices = i.vertex_count - i.base_vertex_count;
  const uint64_t vertex_bytes = uint64_t(i.float_stride) * 4 + uint64_t(i.influence_count) * 6;
  const uint64_t state_bytes = uint64_t(i.vertex_count) * (uint64_t(code.lanes) * 2 + uint64_t(i.influence_count) * 4 + 4) +
                               uint64_t(i.triangle_count) * 3 * 8;
  const uint64_t bytes = uint64_t(i.vertex_count) * vertex_bytes + (uint64_t(i.split_count) + 1) * 16 + added_vertices * 4 +
                         uint64_t(i.added_triangles) * 16 + uint64_t(i.corners) * 12 +
                         uint64_t(i.updates) * (4 + 2 * vertex_bytes) + uint64_t(i.split_count) * 4 +
                         uint64_t(i.triangle_count) * 24 + uint64_t(i.vertex_count) * 4 + state_bytes;
  if (bytes > limit_ || used_ + bytes > limit_) return fail(Status::kOutOfMemory, "mesh '" + i.name + "' exceeds the memory limit");
  used_ += size_t(bytes);
  const size_t slots = i.influence_count;
  m.data.vertex_floats.assign(size_t(i.vertex_count) * i.float_stride, 0.0f);
  m.data.vertex_joints.assign(size_t(i.vertex_count) * slots, 0);
  m.data.vertex_weights.assign(size_t(i.vertex_count) * slots, 0.0f);
  for (auto* o : {&m.data.split_vertex_offsets, &m.data.split_triangle_offsets, &m.data.split_corner_offsets, &m.data.split_update_offsets})
    o->assign(size_t(i.split_count) + 1, 0);
  m.data.vertex_parent.assign(size_t(added_vertices), 0);
  m.data.added_triangle_slots.assign(i.added_triangles, 0);
  m.data.added_triangle_indices.assign(size_t(i.added_triangles) * 3, 0);
  for (auto* c : {&m.data.corner_index, &m.data.corner_coarse, &m.data.corner_fine}) c->assign(i.corners, 0);
  m.data.update_vertex.assign(i.updates, 0);
  for (auto* f : {&m.data.update_coarse_floats, &m.data.update_fine_floats}) f->assign(size_t(i.updates) * i.float_stride, 0.0f);
  for (auto* j : {&m.data.update_coarse_joints, &m.data.update_fine_joints}) j->assign(size_t(i.updates) * slots, 0);
  for (auto* w : {&m.data.update_coarse_weights, &m.data.update_fine_weights}) w->assign(size_t(i.updates) * slots, 0.0f);
  m.data.split_error.assign(i.split_count, 0.0f);
  m.data.base_triangle_counts.assign(i.material_count, 0);
  m.state_indices.assign(size_t(i.triangle_count) * 3, 0);
  m.last_update.assign(i.vertex_count, kEntry);
  m.lanes.assign(size_t(i.vertex_count) * code.lanes, 0);
  m.joints.assign(size_t(i.vertex_count) * slots, 0);
  m.weights.assign(size_t(i.vertex_count) * slots, 0);
  m.rings.reset(i.vertex_count, size_t(i.triangle_count) * 3);
  ProgressiveMeshStorage& d = m.data;
  d.vertex_count = i.vertex_count;
  d.base_vertex_count = i.base_vertex_count;
  d.material_count = i.material_count;
  d.split_count = i.split_count;
  d.float_stride = i.float_stride;
  d.influence_count = i.influence_count;
  d.joint_count = i.joint_count;
  m.info = std::move(i);
  m.declared = true;
  return Status::kOk;
}

Status PlodDecoder::base_chunk(Mesh& m, const uint8_t* p, size_t n) {
  if (!m.declared || m.base) return fail(Status::kCorruptData, "BASE chunk out of order");
  const PlodMeshInfo& i = m.info;
  Reader r{p, n};
  if (!r.words(m.data.base_triangle_counts.data(), i.material_count)) return fail(Status::kCorruptData, "bad base");
  uint64_t triangles = 0;
  for (uint32_t k = 0; k < i.material_count; ++k) {
    if (m.data.base_triangle_counts[k] > m.data.material_offsets[k + 1] - m.data.material_offsets[k])
      return fail(Status::kCorruptData, "bad base triangle count");
    triangles += m.data.base_triangle_counts[k];
  }
  if (triangles + i.added_triangles != i.triangle_count) return fail(Status::kCorruptData, "triangle totals disagree");
  Reader indices = r.section(), records_bytes = r.section(), joints = r.section(), weights = r.section();
  Planes records(records_bytes);
  if (!r.ok) return fail(Status::kCorruptData, "base chunk too short");
  if (r.pos != n) return fail(Status::kCorruptData, "BASE chunk longer than its base mesh");
  m.data.base_indices.assign(size_t(triangles) * 3, 0);
  uint32_t last = 0;
  for (uint32_t& index : m.data.base_indices) index = last = last + uint32_t(plod_unzigzag32(indices.varint()));
  const size_t slots = i.influence_count, bv = i.base_vertex_count, stride = i.float_stride;
  const bool wide = i.joint_count > 256;
  const PlodVertexCode& code = i.vertex_code;
  for (uint32_t v = 0; v < bv; ++v) {
    if (!read_vertex(records, i.vertex_code, m.lanes, v, v > 0 ? v - 1 : kEntry, &m.data.vertex_floats[v * stride]))
      return fail(Status::kCorruptData, "bad base vertex " + std::to_string(v));
    if (slots && !read_influences(joints, weights, wide, uint32_t(slots), i.joint_count, code.weight_bits, m.joints, m.weights, v, kEntry,
                                  &m.data.vertex_joints[v * slots], &m.data.vertex_weights[v * slots]))
      return fail(Status::kCorruptData, "bad base influences of vertex " + std::to_string(v));
  }
  if (!indices.done() || !records.done() || !joints.done() || !weights.done())
    return fail(Status::kCorruptData, "base sections do not match the base mesh");
  if (m.data.view(0).validate_base() != Status::kOk) return fail(Status::kCorruptData, "base mesh does not validate");
  size_t t = 0;
  for (uint32_t k = 0; k < i.material_count; ++k) {
    m.counts[k] = m.data.base_triangle_counts[k];
    for (uint32_t j = 0; j < m.data.base_triangle_counts[k]; ++j, ++t)
      for (uint32_t c = 0; c < 3; ++c) {
        const uint32_t corner = (m.data.material_offsets[k] + j) * 3 + c;
        m.state_indices[corner] = m.data.base_indices[t * 3 + c];
        m.rings.add(m.data.base_indices[t * 3 + c], corner);
      }
  }
  m.base = true;
  refresh_available(m);
  return Status::kOk;
}

Status PlodDecoder::splits_chunk(Mesh& m, const uint8_t* p, size_t n) {
  if (!m.base) return fail(Status::kCorruptData, "SPLITS chunk before the mesh's base");
  const PlodMeshInfo& i = m.info;
  Reader r{p, n};
  const uint32_t first = r.u32(), count = r.u32();
  if (!r.ok || first != m.splits || count == 0 || count > i.split_count - first)
    return fail(Status::kCorruptData, "SPLITS chunk out of order");
  Reader counts_s = r.section(), parents_s = r.section(), records_bytes = r.section(), joints_s = r.section(),
         weights_s = r.section(), materials_s = r.section(), triangles_s = r.section(), triangle_refs_s = r.section(),
         corners_s = r.section(),
         update_vertices_s = r.section(), update_records_bytes = r.section(), update_joints_s = r.section(),
         update_weights_s = r.section(), errors_s = r.section();
  Planes records_s(records_bytes), update_records_s(update_records_bytes);
  if (!r.ok) return fail(Status::kCorruptData, "SPLITS chunk too short");
  if (r.pos != n) return fail(Status::kCorruptData, "SPLITS chunk longer than its splits");
  // Per-split counts become the CSR offsets (checked against the declared totals).
  uint64_t v = m.data.split_vertex_offsets[first], t = m.data.split_triangle_offsets[first], c = m.data.split_corner_offsets[first],
           u = m.data.split_update_offsets[first];
  for (uint32_t s = 0; s < count; ++s) {
    v += counts_s.varint();
    t += counts_s.varint();
    c += counts_s.varint();
    u += counts_s.varint();
    if (!counts_s.ok || v > m.data.vertex_parent.size() || t > i.added_triangles || c > i.corners || u > i.updates)
      return fail(Status::kCorruptData, "SPLITS chunk adds more than the mesh declares");
    m.data.split_vertex_offsets[first + s + 1] = uint32_t(v);
    m.data.split_triangle_offsets[first + s + 1] = uint32_t(t);
    m.data.split_corner_offsets[first + s + 1] = uint32_t(c);
    m.data.split_update_offsets[first + s + 1] = uint32_t(u);
  }
  const size_t stride = i.float_stride, slots = i.influence_count;
  const uint32_t bv = i.base_vertex_count, triangle_corners = i.triangle_count * 3;
  const bool wide = i.joint_count > 256;
  const PlodVertexCode& code = i.vertex_code;
  uint32_t live[256];  // triangles per material after each split, for the slots and corners
  std::memcpy(live, m.counts, sizeof(live));
  const auto bad = [&](uint32_t s, const char* what) {
    return fail(Status::kCorruptData, "split " + std::to_string(s) + " of mesh '" + i.name + "': " + what);
  };
  uint16_t error = kPlodErrorStart;  // the split errors' upper bits, non-increasing
  // Each split applied, in playback's order, to the finest level so far: that rebuilds the coarse
  // side of its corners and updates and is the state the next split is predicted from.
  for (uint32_t s = first; s < first + count; ++s) {
    const uint32_t v0 = m.data.split_vertex_offsets[s], v1 = m.data.split_vertex_offsets[s + 1];
    const uint32_t first_new = bv + v0, end_vertex = bv + v1;
    for (uint32_t k = v0; k < v1; ++k) {
      const uint32_t vert = bv + k, back = parents_s.varint();
      if (!parents_s.ok || back == 0 || back > vert || vert - back >= first_new) return bad(s, "bad vertex parent");
      const uint32_t parent = vert - back;
      m.data.vertex_parent[k] = parent;
      if (!read_vertex(records_s, code, m.lanes, vert, parent, &m.data.vertex_floats[size_t(vert) * stride]))
        return bad(s, "bad vertex data");
      if (slots && !read_influences(joints_s, weights_s, wide, uint32_t(slots), i.joint_count, code.weight_bits, m.joints, m.weights, vert, parent,
                                    &m.data.vertex_joints[size_t(vert) * slots], &m.data.vertex_weights[size_t(vert) * slots]))
        return bad(s, "bad influences");
    }
    for (uint32_t k = m.data.split_triangle_offsets[s]; k < m.data.split_triangle_offsets[s + 1]; ++k) {
      const uint32_t mat = i.material_count > 1 ? materials_s.u8() : 0;
      if (!materials_s.ok || mat >= i.material_count) return bad(s, "bad triangle material");
      const uint32_t slot = m.data.material_offsets[mat] + live[mat];
      if (slot >= m.data.material_offsets[mat + 1]) return bad(s, "more triangles than the material holds");
      ++live[mat];
      m.data.added_triangle_slots[k] = slot;
      uint32_t* tri = &m.data.added_triangle_indices[size_t(k) * 3];
      const uint8_t form = triangles_s.u8();
      if (form < kPlodTriangleExplicit) {
        uint32_t cn, cp, co;
        plod_triangle_form(form, &cn, &cp, &co);
        const uint32_t offset = triangle_refs_s.varint(), ref = triangle_refs_s.varint();
        if (!triangle_refs_s.ok || offset >= v1 - v0) return bad(s, "triangle's new vertex out of range");
        tri[cn] = first_new + offset;
        tri[cp] = m.data.vertex_parent[v0 + offset];
        const uint32_t corner = m.rings.at(tri[cp], ref / 2);
        if (corner == PlodCornerRings::kNone) return bad(s, "triangle's third vertex past its ring");
        tri[co] = m.state_indices[corner / 3 * 3 + (corner % 3 + 1 + ref % 2) % 3];
      } else {
        if (form != kPlodTriangleExplicit) return bad(s, "bad triangle form");
        for (uint32_t e = 0; e < 3; ++e) {
          tri[e] = first_new + uint32_t(plod_unzigzag32(triangle_refs_s.varint()));
          if (!triangle_refs_s.ok || tri[e] >= end_vertex) return bad(s, "triangle index out of range");
        }
      }
      if (!triangles_s.ok) return bad(s, "SPLITS chunk too short");
      for (uint32_t e = 0; e < 3; ++e) {
        m.state_indices[size_t(slot) * 3 + e] = tri[e];
        m.rings.add(tri[e], slot * 3 + e);
      }
    }
    for (uint32_t k = m.data.split_corner_offsets[s]; k < m.data.split_corner_offsets[s + 1]; ++k) {
      const uint32_t fine = first_new + uint32_t(plod_unzigzag32(corners_s.varint())), place = corners_s.varint();
      if (!corners_s.ok || fine >= end_vertex) return bad(s, "corner's vertex out of range");
      uint32_t corner = PlodCornerRings::kNone;
      if (place > 0) {
        if (fine < bv) return bad(s, "corner named in the ring of a base vertex's parent");
        corner = m.rings.at(m.data.vertex_parent[fine - bv], place - 1);
        if (corner == PlodCornerRings::kNone) return bad(s, "corner's place past its ring");
      } else {
        corner = corners_s.varint();
        if (!corners_s.ok || corner >= triangle_corners) return bad(s, "corner out of range");
        const uint32_t slot = corner / 3;
        uint32_t mat = 0;
        while (mat + 1 < i.material_count && m.data.material_offsets[mat + 1] <= slot) ++mat;
        if (slot >= m.data.material_offsets[mat] + live[mat]) return bad(s, "corner of a triangle not drawn");
      }
      const uint32_t coarse = m.state_indices[corner];
      m.data.corner_index[k] = corner;
      m.data.corner_fine[k] = fine;
      m.data.corner_coarse[k] = coarse;
      m.rings.remove(coarse, corner);
      m.state_indices[corner] = fine;
      m.rings.add(fine, corner);
    }
    const uint32_t parent0 = v1 > v0 ? m.data.vertex_parent[v0] : kEntry;
    for (uint32_t k = m.data.split_update_offsets[s]; k < m.data.split_update_offsets[s + 1]; ++k) {
      const uint32_t which = update_vertices_s.varint();
      if (!update_vertices_s.ok || (which == 0 && parent0 == kEntry)) return bad(s, "bad updated vertex");
      const uint32_t w = which == 0 ? parent0 : first_new + uint32_t(plod_unzigzag32(which - 1));
      if (w >= end_vertex) return bad(s, "updated vertex out of range");
      m.data.update_vertex[k] = w;
      const uint32_t last = m.last_update[w];
      const float* floats = last == kEntry ? &m.data.vertex_floats[size_t(w) * stride] : &m.data.update_fine_floats[size_t(last) * stride];
      std::memcpy(&m.data.update_coarse_floats[size_t(k) * stride], floats, stride * 4);
      if (slots) {
        const uint16_t* joints = last == kEntry ? &m.data.vertex_joints[size_t(w) * slots] : &m.data.update_fine_joints[size_t(last) * slots];
        const float* weights = last == kEntry ? &m.data.vertex_weights[size_t(w) * slots] : &m.data.update_fine_weights[size_t(last) * slots];
        std::memcpy(&m.data.update_coarse_joints[size_t(k) * slots], joints, slots * 2);
        std::memcpy(&m.data.update_coarse_weights[size_t(k) * slots], weights, slots * 4);
      }
      if (!read_vertex(update_records_s, code, m.lanes, w, w, &m.data.update_fine_floats[size_t(k) * stride]))
        return bad(s, "bad update data");
      if (slots && !read_influences(update_joints_s, update_weights_s, wide, uint32_t(slots), i.joint_count, code.weight_bits, m.joints, m.weights, w, w,
                                    &m.data.update_fine_joints[size_t(k) * slots], &m.data.update_fine_weights[size_t(k) * slots]))
        return bad(s, "bad update influences");
      m.last_update[w] = k;
    }
    const uint32_t drop = errors_s.varint();
    if (!errors_s.ok || drop > error) return bad(s, "bad error");
    error = uint16_t(error - drop);
    m.data.split_error[s] = plod_decode_error(error);
  }
  for (const Reader* sec : {&counts_s, &parents_s, &joints_s, &weights_s, &materials_s, &triangles_s, &triangle_refs_s, &corners_s,
                            &update_vertices_s, &update_joints_s, &update_weights_s, &errors_s})
    if (!sec->done()) return fail(Status::kCorruptData, "SPLITS chunk's sections do not match its splits");
  if (!records_s.done() || !update_records_s.done())
    return fail(Status::kCorruptData, "SPLITS chunk's sections do not match its splits");
  uint32_t counts[256];
  std::memcpy(counts, m.counts, sizeof(counts));
  if (m.data.view(first + count).validate_splits(first, first + count, counts) != Status::kOk)
    return fail(Status::kCorruptData, "splits " + std::to_string(first) + ".." + std::to_string(first + count) +
                                          " of mesh '" + i.name + "' do not validate");
  std::memcpy(m.counts, counts, sizeof(counts));
  m.splits = first + count;
  refresh_available(m);
  return Status::kOk;
}

void PlodDecoder::refresh_available(Mesh& m) {
  // Within the capacity reserved with the table: no allocation here.
  m.available.clear();
  if (!m.base || !m.levels) return;
  const std::vector<LevelError>& all = m.info.levels;
  if (all.empty() || m.splits >= all.back().splits) {
    m.available.assign(all.begin(), all.end());
    return;
  }
  for (const LevelError& e : all)
    if (e.splits < m.splits) m.available.push_back(e);
  LevelError last;
  last.splits = m.splits;
  last.triangles = m.data.view(m.splits).triangles_at(m.splits);
  last.error = error_for_splits(all, m.splits);
  m.available.push_back(last);
}

span<const LevelError> PlodDecoder::available_levels(uint32_t mesh) const {
  if (mesh >= meshes_.size()) return {};
  return span<const LevelError>(meshes_[mesh].available.data(), meshes_[mesh].available.size());
}

Status PlodDecoder::finish() {
  if (phase_ == kDone || phase_ == kFailed) return status_;
  std::string what;
  if (!header_) {
    what = "the stream ended before its header (" + std::to_string(consumed_) + " of " +
           std::to_string(kPlodHeaderBytes) + " bytes)";
    return fail(Status::kCorruptData, what);
  }
  what = "the stream ended early: " + std::to_string(consumed_) + " of " + std::to_string(total_) + " bytes, " +
         std::to_string(chunks_) + " of " + std::to_string(chunk_count_) + " chunks";
  if (phase_ == kPayload) {
    what += "; chunk " + std::to_string(chunks_ + 1) + " (" + chunk_name(chunk_type_);
    if (chunk_mesh_ < meshes_.size() && meshes_[chunk_mesh_].declared)
      what += " of mesh '" + meshes_[chunk_mesh_].info.name + "'";
    what += ") cut after " + std::to_string(have_) + " of " + std::to_string(chunk_bytes_) + " payload bytes";
  } else if (have_ > 0) {
    what += "; a chunk header cut after " + std::to_string(have_) + " of " + std::to_string(kPlodChunkHeaderBytes) + " bytes";
  }
  size_t short_meshes = 0;
  for (size_t k = 0; k < meshes_.size(); ++k) {
    const Mesh& m = meshes_[k];
    const bool whole = m.declared && m.base && m.levels && m.splits == m.info.split_count;
    if (whole) continue;
    if (++short_meshes > 8) continue;  // named up to 8, counted after
    if (!m.declared) what += "; mesh " + std::to_string(k) + ": not declared (no MESH chunk)";
    else if (!m.base) what += "; mesh '" + m.info.name + "': no base";
    else what += "; mesh '" + m.info.name + "': " + std::to_string(m.splits) + " of " + std::to_string(m.info.split_count) +
                 " splits" + (m.levels ? "" : ", no level table");
  }
  if (short_meshes > 8) what += "; and " + std::to_string(short_meshes - 8) + " more meshes";
  if (short_meshes == 0) what += "; every mesh arrived whole, the END chunk did not";
  return fail(Status::kCorruptData, what);
}

ProgressiveMeshView PlodDecoder::view(uint32_t mesh) const {
  if (mesh >= meshes_.size() || !meshes_[mesh].base) return ProgressiveMeshView();
  return meshes_[mesh].data.view(meshes_[mesh].splits);
}

}  // namespace poselod
