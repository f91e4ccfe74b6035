// SPDX-License-Identifier: MIT
#pragma once

// PlodDecoder: reads a `.plod` stream (runtime/docs/plod_format.md) incrementally. Feed it the
// bytes as they arrive, in pieces of any size; after each complete chunk the meshes refine to
// the splits received so far (view()).
//
// Nothing is used before it is checked: the header and every chunk's CRC, every count against
// the payload length and fixed limits, and every split (indices, slots, offsets) before it
// becomes visible. Memory is allocated only when the header arrives (a staging buffer of the
// declared largest chunk), when a mesh's MESH chunk arrives (its arrays, from the declared
// counts) and with its LEVELS chunk (its table), never per feed otherwise, and never beyond
// `memory_limit_bytes`. A mesh's arrays never move and an accepted split never changes, so a
// view() stays valid, with the same data, across later feed() and finish() calls, for as long as
// the decoder (or one it is moved to) lives: a playback reset on an earlier view takes a later
// one with ProgressivePlayback::extend, at the cost of the new splits only. A corrupt, truncated
// or unsupported chunk stops the decoder with an error (status(), message()); the meshes stay at
// the last good level. Not thread-safe; one decoder per stream.
//
// Every call is safe in every state: before any byte, part way, after an error. Accessors of what
// has not arrived (or was refused) give empty or zero values, and mesh indices out of range are
// answered as for a mesh that has not arrived. A chunk that fails leaves nothing of itself
// behind: skins(), mesh_info() and view() only ever show accepted chunks.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/playback/lod_select.h"
#include "poselod/playback/progressive_mesh.h"
#include "poselod/playback/impl/plod_codec.h"
#include "poselod/playback/impl/plod_format.h"
#include "poselod/playback/impl/progressive_mesh_storage.h"

struct ZSTD_DCtx_s;  // zstd's decompression context (zstd.h)

namespace poselod {

constexpr uint32_t kPlodVersion = 3;

struct PlodSkin {
  std::vector<std::string> joints;
  std::vector<float> inverse_bind;  // 16 per joint, column-major
};

struct PlodAttribute {
  std::string name;
  uint8_t kind = 0;  // an AttributeKind (poselod/base/attribute_kind.h)
  uint8_t component_count = 0;
};

struct PlodMeshInfo {
  std::string name, node;
  int32_t skin = -1;
  uint32_t joint_count = 0;
  uint32_t vertex_count = 0, base_vertex_count = 0, triangle_count = 0, material_count = 0, split_count = 0;
  uint32_t float_stride = 3, influence_count = 0;
  uint32_t added_triangles = 0, corners = 0, updates = 0;
  // World units (metres in glTF) per model unit: allowed_error's distance is in world units, the
  // errors in model units. And the bounding sphere (centre xyz, radius; model units, in the space
  // the mesh is drawn in, skinned meshes after skinning) over the poses the bake sampled: where to
  // measure the camera's distance from (transform it with the instance).
  float world_scale = 1.0f;
  float bounds[4] = {0, 0, 0, 0};
  // How the vertex data was quantized, and the largest distance (model units, over the poses the
  // bake sampled) between a decoded vertex and the one baked, which every level error includes.
  PlodVertexCode vertex_code;
  float quantization_error = 0.0f;
  std::vector<PlodAttribute> attributes;
  std::vector<LevelError> levels;
};

class PlodDecoder {
 public:
  explicit PlodDecoder(size_t memory_limit_bytes = size_t(4) << 30) : limit_(memory_limit_bytes) {}

  // Consumes the bytes. Returns kOk while the stream is good so far (complete or not), else the
  // first error (kCorruptData, kUnsupportedVersion, kOutOfMemory), which stays: later calls
  // return it and read nothing. Null `data` with a nonzero `size` is such an error too
  // (kInvalidArgument, consuming nothing), as is feeding a decoder that was moved from part way;
  // an empty feed (size 0, any data) does nothing.
  Status feed(const uint8_t* data, size_t size);

  Status status() const { return status_; }
  const std::string& message() const { return message_; }  // empty while status() is kOk
  // True once a header has been accepted (not after a header that failed).
  bool header_received() const { return header_; }
  bool complete() const { return phase_ == kDone; }
  // The header's version and flags once its checksum matched (also when the version is
  // unsupported), else 0.
  uint32_t version() const { return version_; }
  uint32_t flags() const { return flags_; }
  uint32_t chunks_received() const { return chunks_; }
  uint32_t chunk_count() const { return chunk_count_; }  // declared in the header; 0 before it
  uint64_t bytes_received() const { return consumed_; }
  uint64_t total_bytes() const { return total_; }  // declared in the header; 0 before it

  // The skins: empty ones (as many as the header declares) until the SKINS chunk is accepted.
  const std::vector<PlodSkin>& skins() const { return skins_; }
  uint32_t mesh_count() const { return uint32_t(meshes_.size()); }  // declared in the header; 0 before it
  // The mesh's MESH chunk (levels: its LEVELS chunk). A default PlodMeshInfo (counts 0, no
  // levels) until they arrive, and for `mesh` >= mesh_count().
  const PlodMeshInfo& mesh_info(uint32_t mesh) const;
  // True once the mesh's base has arrived: view() can be played back. False out of range.
  bool mesh_ready(uint32_t mesh) const { return mesh < meshes_.size() && meshes_[mesh].base; }
  uint32_t splits_received(uint32_t mesh) const { return mesh < meshes_.size() ? meshes_[mesh].splits : 0; }
  // The mesh with the splits received so far, which validates. A default-constructed view (which
  // does not validate: ProgressivePlayback::reset refuses it) until mesh_ready(), and out of range.
  ProgressiveMeshView view(uint32_t mesh) const;
  // The mesh's level table (mesh_info().levels) cut at the splits received: the entries below
  // splits_received(), then one at splits_received() with the table's interpolated error there
  // (the whole table once every split its last entry names has arrived). What LOD selection is
  // to be given while the stream arrives: select_splits over it never asks for a split that has
  // not arrived. Empty until both the base and the table have arrived, and out of range. The
  // span stays valid until the next feed() or finish().
  span<const LevelError> available_levels(uint32_t mesh) const;

  // The end of the input. kOk if the stream is complete. Otherwise the decoder fails with
  // kCorruptData (status() and message() keep it; later feeds are refused) and the message names
  // what is missing: the bytes and chunks received of the header's totals, the chunk that was cut
  // (its type, mesh and the payload bytes received) and each mesh that did not arrive whole (no
  // MESH chunk, no base, or its splits received of those declared). An earlier error is returned
  // as it was. The meshes stay usable at the last good level, as after any error.
  Status finish();

 private:
  enum Phase { kHeader, kChunkHeader, kPayload, kDone, kFailed };
  struct Mesh {
    PlodMeshInfo info;
    bool declared = false, base = false, levels = false;
    uint32_t splits = 0;
    uint32_t counts[256] = {};
    ProgressiveMeshStorage data;  // arrays at full size from the MESH chunk; filled as chunks arrive
    // The finest level received so far, from which the coarse side of each new split's corners
    // and vertex updates is rebuilt: its index buffer, and per vertex the last update that set
    // its data (kEntry: the data it entered with).
    std::vector<uint32_t> state_indices, last_update;
    // Each vertex's current quantized data (the prediction of the next split's), and the rings
    // that name moved corners (plod_codec.h).
    std::vector<uint16_t> lanes, joints, weights;
    PlodCornerRings rings;
    std::vector<LevelError> available;  // the level table cut at the splits received (capacity from LEVELS)
  };

  Status fail(Status s, std::string message);
  void refresh_available(Mesh& m);
  Status header();
  Status chunk();
  Status mesh_chunk(Mesh& m, const uint8_t* p, size_t n);
  Status base_chunk(Mesh& m, const uint8_t* p, size_t n);
  Status splits_chunk(Mesh& m, const uint8_t* p, size_t n);

  size_t limit_, used_ = 0;
  Phase phase_ = kHeader;
  bool header_ = false;
  Status status_ = Status::kOk;
  std::string message_;
  struct FreeDctx {
    void operator()(ZSTD_DCtx_s* d) const;
  };
  std::vector<uint8_t> staging_, raw_;  // a stored chunk as it arrives; its payload decompressed
  std::unique_ptr<ZSTD_DCtx_s, FreeDctx> dctx_;
  uint32_t max_raw_ = 0;
  size_t have_ = 0, need_ = kPlodHeaderBytes;
  uint64_t consumed_ = 0, total_ = 0;
  uint32_t version_ = 0, flags_ = 0, chunk_count_ = 0, max_chunk_ = 0, chunks_ = 0;
  uint32_t chunk_type_ = 0, chunk_mesh_ = 0, chunk_bytes_ = 0, chunk_crc_ = 0;
  std::vector<PlodSkin> skins_;
  std::vector<Mesh> meshes_;
};

}  // namespace poselod
