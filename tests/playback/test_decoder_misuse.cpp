// SPDX-License-Identifier: MIT
// The .plod decoder and the CRC-32 used wrongly: an empty decoder, null data, refused headers
// and chunks, out-of-range meshes, bytes after the end, a decoder moved from. Every refusal names
// itself and leaves nothing of the refused bytes behind. The sanitizer build runs these too.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <tuple>
#include <string>
#include <utility>
#include <vector>

#include <zstd.h>

#include "fuzz/plod_raw_form.h"
#include "misuse_support.h"
#include "poselod/offline/plod_writer.h"
#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/plod_decoder.h"

using namespace poselod;
using namespace poselod::misuse_test;
using test::Baked;

namespace {

// A .plod stream of the leg (skin 0, one mesh with a level table), and its chunks' offsets.
struct Stream {
  std::vector<uint8_t> bytes;
  std::vector<size_t> chunks;  // offset of each chunk header
};

const Stream& stream() {
  static const Stream built = [] {
    Stream s;
    const Baked& b = leg();
    PlodSkinSource skin;
    for (uint32_t j = 0; j < b.data.joint_count; ++j) {
      skin.joints.push_back("joint" + std::to_string(j));
      for (int k = 0; k < 16; ++k) skin.inverse_bind.push_back(k % 5 == 0 ? 1.0f : 0.0f);
    }
    PlodMeshSource mesh;
    mesh.name = "leg";
    mesh.node = "Leg";
    mesh.skin = 0;
    mesh.data = &b.data;
    const uint32_t n = b.data.split_count;
    mesh.levels = {{0, b.data.view().base_triangle_count(), 0.5f}, {n / 2, 0, 0.1f}, {n, 0, 0.0f}};
    PlodWriteOptions options;
    options.chunk_bytes = 2048;
    REQUIRE(write_plod({skin}, {mesh}, options, &s.bytes, nullptr) == Status::kOk);
    for (size_t at = 48; at + 16 <= s.bytes.size();) {
      s.chunks.push_back(at);
      uint32_t payload;
      std::memcpy(&payload, &s.bytes[at + 8], 4);
      at += 16 + ((payload + 3) & ~size_t(3));
    }
    return s;
  }();
  return built;
}

uint32_t load(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, &b[at], 4);
  return v;
}
void store(std::vector<uint8_t>& b, size_t at, uint32_t v) { std::memcpy(&b[at], &v, 4); }

// The stream with chunk `type` of mesh 0 (or the file-level one) changed by `edit(payload
// offset)` in its uncompressed payload (the stream in raw form, tests/fuzz/plod_raw_form.h), then
// compressed again with its sizes and CRC fixed, so that the decoder reaches the payload's
// contents.
template <class Edit>
std::vector<uint8_t> with_chunk_edited(PlodChunk type, Edit edit) {
  std::vector<uint8_t> b = fuzz::to_raw_form(stream().bytes);
  for (size_t at = 48; at + 16 <= b.size(); at += 16 + ((load(b, at + 8) + 3) & ~size_t(3))) {
    if (load(b, at) != uint32_t(type)) continue;
    edit(b, at + 16);
    return fuzz::from_raw_form(b.data(), b.size());
  }
  FAIL("no such chunk");
  return b;
}

}  // namespace

TEST_CASE("Decoder misuse: an empty decoder answers every call safely", "[plod][misuse]") {
  PlodDecoder d;
  CHECK(d.status() == Status::kOk);
  CHECK(d.message().empty());
  CHECK(!d.header_received());
  CHECK(!d.complete());
  CHECK(d.version() == 0);
  CHECK(d.flags() == 0);
  CHECK(d.chunks_received() == 0);
  CHECK(d.chunk_count() == 0);
  CHECK(d.bytes_received() == 0);
  CHECK(d.total_bytes() == 0);
  CHECK(d.skins().empty());
  CHECK(d.mesh_count() == 0);
  for (uint32_t m : {0u, 1u, 0xFFFFFFFFu}) {
    const PlodMeshInfo& info = d.mesh_info(m);
    CHECK(info.name.empty());
    CHECK(info.vertex_count == 0);
    CHECK(info.split_count == 0);
    CHECK(info.skin == -1);
    CHECK(info.levels.empty());
    CHECK(!d.mesh_ready(m));
    CHECK(d.splits_received(m) == 0);
    CHECK(d.view(m).validate() != Status::kOk);
    CHECK(d.available_levels(m).empty());
  }
  // Empty feeds do nothing, with or without data.
  const uint8_t byte = 'P';
  CHECK(d.feed(nullptr, 0) == Status::kOk);
  CHECK(d.feed(&byte, 0) == Status::kOk);
  CHECK(d.bytes_received() == 0);
  // The view of a mesh that is not there plays as nothing.
  ProgressivePlayback p;
  std::vector<uint32_t> indices(16);
  CHECK(p.reset(d.view(0), {indices, {}, {}, {}}) == Status::kInvalidArgument);
  CHECK(says(p.message(), "does not validate"));
}

TEST_CASE("Decoder misuse: null data is an error that names itself and stays", "[plod][misuse]") {
  const Stream& s = stream();
  PlodDecoder d;
  REQUIRE(d.feed(s.bytes.data(), 100) == Status::kOk);  // the header and part of the first chunk
  REQUIRE(d.header_received());
  CHECK(d.feed(nullptr, 64) == Status::kInvalidArgument);
  CHECK(d.status() == Status::kInvalidArgument);
  CHECK(says(d.message(), "null"));
  CHECK(d.bytes_received() == 100);
  // The error stays: the rest of the stream is not read.
  CHECK(d.feed(s.bytes.data() + 100, s.bytes.size() - 100) == Status::kInvalidArgument);
  CHECK(d.bytes_received() == 100);
  CHECK(!d.complete());
  CHECK(!d.mesh_ready(0));
  CHECK(d.mesh_info(0).name.empty());
  // From the start too.
  PlodDecoder e;
  CHECK(e.feed(nullptr, size_t(1) << 40) == Status::kInvalidArgument);
  CHECK(says(e.message(), "null"));
  CHECK(!e.header_received());
}

TEST_CASE("Decoder misuse: a refused header leaves nothing received", "[plod][misuse]") {
  const Stream& s = stream();
  {
    std::vector<uint8_t> b = s.bytes;
    b[0] = 'X';
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "magic"));
    CHECK(!d.header_received());
    CHECK(d.version() == 0);
    CHECK(d.mesh_count() == 0);
    CHECK(d.chunk_count() == 0);
    CHECK(d.mesh_info(0).vertex_count == 0);
    CHECK(!d.mesh_ready(0));
  }
  {
    std::vector<uint8_t> b = s.bytes;
    b[4] = 7;  // the version, checksum not fixed: the header's fields cannot be trusted
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "checksum"));
    CHECK(!d.header_received());
    CHECK(d.version() == 0);
    CHECK(d.flags() == 0);
  }
  {
    std::vector<uint8_t> b = s.bytes;
    b[4] = 4;  // version 4, checksum fixed up: the version is known, the header not accepted
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kUnsupportedVersion);
    CHECK(says(d.message(), "version 4"));
    CHECK(d.version() == 4);
    CHECK(!d.header_received());
    CHECK(d.mesh_count() == 0);
    CHECK(d.chunk_count() == 0);
  }
  {
    std::vector<uint8_t> b = s.bytes;
    store(b, 12, 5000);  // mesh count beyond the limit
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "out of range"));
    CHECK(!d.header_received());
    CHECK(d.mesh_count() == 0);
    CHECK(d.chunk_count() == 0);
    CHECK(d.total_bytes() == 0);
  }
  for (size_t limit : {size_t(0), size_t(100)}) {
    PlodDecoder d(limit);
    CHECK(d.feed(s.bytes.data(), s.bytes.size()) == Status::kOutOfMemory);
    CHECK(says(d.message(), "memory limit"));
    CHECK(!d.header_received());
  }
  // The largest limit decodes as usual.
  PlodDecoder d(std::numeric_limits<size_t>::max());
  CHECK(d.feed(s.bytes.data(), s.bytes.size()) == Status::kOk);
  CHECK(d.complete());
}

// Where the world scale sits in a MESH payload (raw form): after the names, nine counts, the
// attribute table, the material offsets and the three split totals.
size_t world_scale_at(const std::vector<uint8_t>& bytes, size_t payload) {
  size_t at = payload;
  const auto skip_string = [&] { at += 4 + ((load(bytes, at) + 3) & ~3u); };
  skip_string();
  skip_string();
  const uint32_t materials = load(bytes, at + 16);
  at += 9 * 4;
  const uint32_t attributes = load(bytes, at);
  at += 4;
  for (uint32_t a = 0; a < attributes; ++a) {
    skip_string();
    at += 4;
  }
  return at + (materials + 1) * 4 + 3 * 4;
}

TEST_CASE("Decoder misuse: a refused chunk leaves nothing of itself behind", "[plod][misuse]") {
  {
    // SKINS: the last inverse bind value is NaN, found after the joint names were read.
    std::vector<uint8_t> b = with_chunk_edited(PlodChunk::kSkins, [](std::vector<uint8_t>& bytes, size_t payload) {
      const size_t end = payload + load(bytes, payload - 8);
      store(bytes, end - 4, 0x7FC00000u);
    });
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "inverse bind"));
    REQUIRE(d.skins().size() == 1);
    CHECK(d.skins()[0].joints.empty());
    CHECK(d.skins()[0].inverse_bind.empty());
  }
  {
    // MESH: zero materials, found after the name and counts were read.
    std::vector<uint8_t> b = with_chunk_edited(PlodChunk::kMesh, [](std::vector<uint8_t>& bytes, size_t payload) {
      size_t at = payload;
      for (int str = 0; str < 2; ++str) at += 4 + ((load(bytes, at) + 3) & ~3u);  // name, node
      store(bytes, at + 16, 0);  // skin, vertex_count, base_vertex_count, triangle_count, material_count
    });
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "mesh counts"));
    CHECK(d.mesh_count() == 1);
    const PlodMeshInfo& info = d.mesh_info(0);
    CHECK(info.name.empty());
    CHECK(info.vertex_count == 0);
    CHECK(info.triangle_count == 0);
    CHECK(!d.mesh_ready(0));
    CHECK(d.view(0).validate() != Status::kOk);
  }
  for (const float bad : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    // MESH: a world scale that is not positive and finite (then the sphere's centre and radius).
    std::vector<uint8_t> b = with_chunk_edited(PlodChunk::kMesh, [&](std::vector<uint8_t>& bytes, size_t payload) {
      uint32_t u;
      std::memcpy(&u, &bad, 4);
      store(bytes, world_scale_at(bytes, payload), u);
    });
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "bad world scale or bounding sphere"));
    CHECK(d.mesh_info(0).name.empty());
  }
  {
    // MESH: a negative radius.
    std::vector<uint8_t> b = with_chunk_edited(PlodChunk::kMesh, [&](std::vector<uint8_t>& bytes, size_t payload) {
      const float r = -0.5f;
      uint32_t u;
      std::memcpy(&u, &r, 4);
      store(bytes, world_scale_at(bytes, payload) + 16, u);
    });
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "bounding sphere"));
  }
  {
    // LEVELS: the middle entry's error above the first's.
    std::vector<uint8_t> b = with_chunk_edited(PlodChunk::kLevels, [](std::vector<uint8_t>& bytes, size_t payload) {
      REQUIRE(load(bytes, payload) == 3);
      const float error = 0.9f;
      uint32_t u;
      std::memcpy(&u, &error, 4);
      store(bytes, payload + 4 + 12 + 8, u);
    });
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kCorruptData);
    CHECK(says(d.message(), "level table"));
    CHECK(d.mesh_info(0).name == "leg");  // the MESH chunk before it was accepted
    CHECK(d.mesh_info(0).levels.empty());
  }
}

TEST_CASE("Decoder misuse: out-of-range meshes and bytes after the end", "[plod][misuse]") {
  const Stream& s = stream();
  PlodDecoder d;
  REQUIRE(d.feed(s.bytes.data(), s.bytes.size()) == Status::kOk);
  REQUIRE(d.complete());
  REQUIRE(d.mesh_count() == 1);
  for (uint32_t m : {1u, 2u, 1024u, 0xFFFFFFFFu}) {
    CHECK(d.mesh_info(m).name.empty());
    CHECK(d.mesh_info(m).levels.empty());
    CHECK(!d.mesh_ready(m));
    CHECK(d.splits_received(m) == 0);
    CHECK(d.view(m).validate() != Status::kOk);
  }
  CHECK(d.mesh_info(0).name == "leg");
  const uint8_t extra[4] = {0, 0, 0, 0};
  CHECK(d.feed(extra, 0) == Status::kOk);  // nothing: still complete and good
  CHECK(d.feed(extra, 4) == Status::kCorruptData);
  CHECK(says(d.message(), "after the END"));
  CHECK(d.mesh_ready(0));  // the meshes stay
  CHECK(d.view(0).validate() == Status::kOk);
  // A truncated stream: meshes not yet declared answer as empty.
  PlodDecoder t;
  REQUIRE(t.feed(s.bytes.data(), s.chunks[1]) == Status::kOk);  // the header and SKINS only
  CHECK(t.header_received());
  CHECK(t.mesh_info(0).name.empty());
  CHECK(t.mesh_info(0).levels.empty());
  CHECK(!t.mesh_ready(0));
}

TEST_CASE("Decoder misuse: a decoder moved from part way refuses more bytes", "[plod][misuse]") {
  const Stream& s = stream();
  for (size_t cut : {size_t(0), size_t(20), size_t(48), size_t(100), s.chunks[1] + 4}) {
    CAPTURE(cut);
    PlodDecoder a;
    REQUIRE(a.feed(s.bytes.data(), cut) == Status::kOk);
    PlodDecoder b = std::move(a);
    // The new owner carries on.
    CHECK(b.feed(s.bytes.data() + cut, s.bytes.size() - cut) == Status::kOk);
    CHECK(b.complete());
    // The old one holds no stream: more bytes are refused (or, before anything was read, start a
    // stream of their own), never written past its buffers.
    const Status st = a.feed(s.bytes.data() + cut, s.bytes.size() - cut);
    if (cut == 0) {
      CHECK(st == Status::kOk);
    } else {
      CHECK(st != Status::kOk);
      CHECK(!a.message().empty());
    }
    for (uint32_t m = 0; m < 2; ++m) (void)a.view(m).validate();
  }
}

TEST_CASE("CRC-32 misuse: null data reads as no bytes", "[plod][misuse]") {
  CHECK(crc32(nullptr, 0) == 0u);
  CHECK(crc32(nullptr, 64) == 0u);
  CHECK(crc32(nullptr, size_t(1) << 40, 0x12345678u) == 0x12345678u);
  const uint8_t bytes[3] = {1, 2, 3};
  CHECK(crc32(bytes, 0, 0xCAFEu) == 0xCAFEu);
}

namespace {

// The stream with the stored payload (raw size and zstd frame) of its first chunk of `type`
// replaced by `payload`, CRC, sizes and header checksum fixed: what reaches the decompression.
std::vector<uint8_t> with_stored_payload(PlodChunk type, const std::vector<uint8_t>& payload) {
  const std::vector<uint8_t>& in = stream().bytes;
  std::vector<uint8_t> out(in.begin(), in.begin() + 48);
  bool done = false;
  for (size_t at : stream().chunks) {
    const uint32_t n = load(in, at + 8);
    std::vector<uint8_t> p(in.begin() + long(at + 16), in.begin() + long(at + 16 + n));
    if (!done && load(in, at) == uint32_t(type)) p = payload, done = true;
    const size_t h = out.size();
    out.insert(out.end(), in.begin() + long(at), in.begin() + long(at + 16));
    store(out, h + 8, uint32_t(p.size()));
    store(out, h + 12, crc32(p.data(), p.size()));
    out.insert(out.end(), p.begin(), p.end());
    while (out.size() % 4) out.push_back(0);
  }
  REQUIRE(done);
  store(out, 24, std::max<uint32_t>(load(out, 24), uint32_t(payload.size())));
  store(out, 28, uint32_t(out.size()));
  store(out, 44, crc32(out.data(), 44));
  return out;
}

std::vector<uint8_t> frame_of(const std::vector<uint8_t>& raw, uint32_t declared) {
  std::vector<uint8_t> p(4 + ZSTD_compressBound(raw.size()));
  const size_t z = ZSTD_compress(p.data() + 4, p.size() - 4, raw.data(), raw.size(), 3);
  REQUIRE(!ZSTD_isError(z));
  p.resize(4 + z);
  std::memcpy(p.data(), &declared, 4);
  return p;
}

Status decode(const std::vector<uint8_t>& b, PlodDecoder& d) { return d.feed(b.data(), b.size()); }

}  // namespace

TEST_CASE("Decoder misuse: compressed payloads that lie, break or explode are refused by name", "[plod][misuse]") {
  const std::vector<uint8_t> raw = fuzz::to_raw_form(stream().bytes);
  const uint32_t max_raw = load(stream().bytes, 32);
  REQUIRE(max_raw > 0);
  // The LEVELS payload of the stream, uncompressed (the first LEVELS chunk of the raw form).
  std::vector<uint8_t> levels;
  for (size_t at = 48; at + 16 <= raw.size(); at += 16 + ((load(raw, at + 8) + 3) & ~size_t(3)))
    if (load(raw, at) == uint32_t(PlodChunk::kLevels)) {
      levels.assign(raw.begin() + long(at + 16), raw.begin() + long(at + 16 + load(raw, at + 8)));
      break;
    }
  REQUIRE(!levels.empty());
  const auto refused = [](const std::vector<uint8_t>& b, const char* words) {
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kCorruptData);
    CHECK(says(d.message(), words));
    CHECK(d.mesh_info(0).levels.empty());  // nothing of the chunk is kept
    CHECK(!d.complete());
  };
  // A bomb: a payload that claims 4 GiB uncompressed (and a frame that says so too).
  refused(with_stored_payload(PlodChunk::kLevels, frame_of(levels, 0xFFFFFFFFu)), "declares 4294967295 bytes uncompressed");
  // Declared size and the frame's disagree; bytes after the frame; a broken frame; no frame.
  refused(with_stored_payload(PlodChunk::kLevels, frame_of(levels, uint32_t(levels.size() - 4))), "not one zstd frame");
  std::vector<uint8_t> trailing = frame_of(levels, uint32_t(levels.size()));
  trailing.push_back(0);
  refused(with_stored_payload(PlodChunk::kLevels, trailing), "not one zstd frame");
  std::vector<uint8_t> broken = frame_of(levels, uint32_t(levels.size()));
  for (size_t k = 10; k < broken.size(); k += 3) broken[k] ^= 0x5A;
  {
    PlodDecoder d;
    CHECK(decode(with_stored_payload(PlodChunk::kLevels, broken), d) == Status::kCorruptData);
    CHECK((says(d.message(), "does not decompress") || says(d.message(), "not one zstd frame")));
    CHECK(d.mesh_info(0).levels.empty());
  }
  refused(with_stored_payload(PlodChunk::kLevels, {1, 2}), "no compressed payload");
  refused(with_stored_payload(PlodChunk::kLevels, {1, 2, 3, 4, 5, 6, 7, 8}), "");
  // A header whose largest raw chunk is smaller than one of its chunks.
  {
    std::vector<uint8_t> b = stream().bytes;
    store(b, 32, 8);
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kCorruptData);
    CHECK(says(d.message(), "more than the header's largest chunk (8)"));
  }
  // A header claiming chunks of 1 GiB uncompressed is refused by a decoder of less memory, before
  // it allocates; more than 1 GiB is out of range; reserved words must stay 0.
  for (const auto& [value, status, words] :
       {std::tuple<uint32_t, Status, const char*>{1u << 30, Status::kOutOfMemory, "memory limit"},
        {(1u << 30) + 1, Status::kCorruptData, "out of range"},
        {0xFFFFFFFFu, Status::kCorruptData, "out of range"}}) {
    std::vector<uint8_t> b = stream().bytes;
    store(b, 32, value);
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d(size_t(64) << 20);
    CHECK(decode(b, d) == status);
    CHECK(says(d.message(), words));
    CHECK(!d.header_received());
  }
  {
    std::vector<uint8_t> b = stream().bytes;
    store(b, 40, 1);
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kCorruptData);
    CHECK(says(d.message(), "reserved header words"));
  }
  // END with a payload.
  {
    PlodDecoder d;
    CHECK(decode(with_stored_payload(PlodChunk::kEnd, {0, 0, 0, 0}), d) == Status::kCorruptData);
    CHECK(says(d.message(), "END chunk has a payload"));
    CHECK(!d.complete());
  }
}
