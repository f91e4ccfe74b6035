// SPDX-License-Identifier: MIT
// libFuzzer target over PlodDecoder (runtime/docs/plod_format.md).
//
// Every chunk is CRC-protected and compressed, so most mutated inputs would stop at a checksum or
// at decompression. The corpus is in raw form (plod_raw_form.h: payloads uncompressed), and each
// input is decoded three ways:
//  (a) the bytes as they are, in one feed (reaches the checksum, magic, framing and
//      decompression checks);
//  (b) the input with every payload compressed and the sizes and checksums fixed
//      (from_raw_form), in one feed, so the mutations reach the parsers and the per-chunk
//      validation;
//  (c) the same copy in pieces whose sizes come from the input (a generator seeded from the
//      header's reserved words, which the decoder does not interpret), which must end in exactly
//      the state of (b): a piece boundary never changes what is decoded. Meanwhile a playback per
//      mesh follows the stream: reset when the mesh's base arrives, extended after every piece
//      (which must work: a decoder's later view extends its earlier one), and selection over
//      available_levels() must never ask for a split that has not arrived. At the end finish()
//      is kOk exactly for a complete stream.
// After each decode every mesh_ready() mesh must validate, and a ProgressivePlayback over
// buffers of exactly the view's sizes moves across its levels, so the address sanitizer catches
// any access out of bounds that validation let through. Violations trap.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "plod_raw_form.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/lod_select.h"
#include "poselod/playback/progressive_mesh.h"

using namespace poselod;

namespace {

constexpr size_t kMemoryLimit = size_t(64) << 20;
constexpr uint32_t kMaxPlayback = 1u << 20;  // triangles and vertices of a view played back

#define FUZZ_CHECK(cond)          \
  do {                            \
    if (!(cond)) __builtin_trap(); \
  } while (0)

uint32_t load_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}


// Plays the view back at a few levels over buffers of exactly its sizes.
void play(const ProgressiveMeshView& v) {
  if (v.triangle_count() > kMaxPlayback || v.vertex_count > kMaxPlayback) return;
  std::vector<uint32_t> indices(size_t(v.triangle_count()) * 3);
  std::vector<float> floats(size_t(v.vertex_count) * v.float_stride);
  std::vector<uint16_t> joints(size_t(v.vertex_count) * v.influence_count);
  std::vector<float> weights(size_t(v.vertex_count) * v.influence_count);
  ProgressivePlayback p;
  FUZZ_CHECK(p.reset(v, {indices, floats, joints, weights}) == Status::kOk);
  const uint32_t base = v.base_triangle_count();
  FUZZ_CHECK(p.triangle_count() == base && p.vertex_count() == v.base_vertex_count);
  const uint32_t n = v.split_count;
  for (uint32_t s : {0u, n, n / 2, 0u, n}) {
    p.set_split_count(s);
    FUZZ_CHECK(p.split_count() == s);
    FUZZ_CHECK(p.triangle_count() == p.triangles_at(s));
    uint32_t sum = 0;
    for (uint32_t m = 0; m < v.material_count; ++m) sum += p.material_triangle_count(m);
    FUZZ_CHECK(sum == p.triangle_count());
    // Every live index refers to a vertex the buffers hold.
    for (uint32_t m = 0; m < v.material_count; ++m) {
      const size_t first = size_t(v.material_offsets[m]) * 3, count = size_t(p.material_triangle_count(m)) * 3;
      for (size_t i = first; i < first + count; ++i) FUZZ_CHECK(indices[i] < v.vertex_count);
    }
  }
  std::vector<uint32_t> targets(p.vertex_count());
  FUZZ_CHECK(p.geomorph_targets(n / 2, targets) == Status::kOk);
  for (uint32_t t : targets) FUZZ_CHECK(t < p.vertex_count());
  FUZZ_CHECK(p.splits_for_triangles(p.triangle_count()) <= n);
  FUZZ_CHECK(p.splits_for_vertices(p.vertex_count()) <= n);
  FUZZ_CHECK(p.splits_for_error(0.0f) <= n);
  (void)p.error_at(n / 2);
}

void check(const PlodDecoder& d) {
  for (uint32_t m = 0; m < d.mesh_count(); ++m) {
    if (!d.mesh_ready(m)) continue;
    const ProgressiveMeshView v = d.view(m);
    FUZZ_CHECK(v.validate() == Status::kOk);
    FUZZ_CHECK(v.split_count == d.splits_received(m));
    play(v);
  }
}

// The decoders of (b) and (c) must agree on everything they report.
void check_same(const PlodDecoder& a, const PlodDecoder& b) {
  FUZZ_CHECK(a.status() == b.status() && a.message() == b.message());
  FUZZ_CHECK(a.complete() == b.complete() && a.header_received() == b.header_received());
  FUZZ_CHECK(a.chunks_received() == b.chunks_received() && a.bytes_received() == b.bytes_received());
  FUZZ_CHECK(a.mesh_count() == b.mesh_count() && a.skins().size() == b.skins().size());
  for (uint32_t m = 0; m < a.mesh_count(); ++m)
    FUZZ_CHECK(a.mesh_ready(m) == b.mesh_ready(m) && a.splits_received(m) == b.splits_received(m));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    PlodDecoder raw(kMemoryLimit);
    FUZZ_CHECK(raw.feed(data, size) == raw.status());
    check(raw);
  }

  const std::vector<uint8_t> fixed = fuzz::from_raw_form(data, size);
  PlodDecoder whole(kMemoryLimit);
  FUZZ_CHECK(whole.feed(fixed.data(), fixed.size()) == whole.status());
  check(whole);

  // Piece sizes from a xorshift generator: mostly short pieces (1..16 bytes) that cut through
  // chunk headers, sometimes long ones.
  uint32_t state = 0x9e3779b9u ^ uint32_t(size);
  if (size >= 48) state ^= load_u32(data + 32) ^ load_u32(data + 36) * 0x85ebca6bu ^ load_u32(data + 40) * 0xc2b2ae35u;
  if (state == 0) state = 1;
  PlodDecoder pieces(kMemoryLimit);
  struct Follow {
    std::vector<uint32_t> indices;
    std::vector<float> floats;
    ProgressivePlayback playback;
  };
  std::vector<Follow> follow;
  const auto follow_stream = [&] {
    if (follow.size() < pieces.mesh_count() && pieces.mesh_count() <= 16) follow.resize(pieces.mesh_count());
    for (uint32_t m = 0; m < follow.size(); ++m) {
      if (!pieces.mesh_ready(m)) continue;
      const ProgressiveMeshView v = pieces.view(m);
      Follow& f = follow[m];
      if (!f.playback.ready()) {
        if (v.triangle_count() > kMaxPlayback || v.vertex_count > kMaxPlayback) continue;
        f.indices.assign(v.index_buffer_size(), 0);
        f.floats.assign(v.float_buffer_size(), 0.0f);
        FUZZ_CHECK(f.playback.reset(v, {f.indices, f.floats, {}, {}}) == Status::kOk);
      } else {
        FUZZ_CHECK(f.playback.extend(v) == Status::kOk);
      }
      const span<const LevelError> levels = pieces.available_levels(m);
      FUZZ_CHECK(valid_level_table(levels, pieces.splits_received(m), pieces.mesh_info(m).triangle_count));
      f.playback.set_split_count(select_splits(levels, 0.0f, f.playback.split_count(), 0.0f));
      FUZZ_CHECK(f.playback.split_count() <= pieces.splits_received(m));
      f.playback.set_split_count(pieces.splits_received(m));
      FUZZ_CHECK(f.playback.split_count() == pieces.splits_received(m));
    }
  };
  size_t at = 0;
  while (at < fixed.size()) {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    const size_t piece = (state & 0x300) == 0 ? 1 + state % 4096 : 1 + (state & 15);
    const size_t take = piece < fixed.size() - at ? piece : fixed.size() - at;
    const Status s = pieces.feed(fixed.data() + at, take);
    FUZZ_CHECK(s == pieces.status());
    at += take;
    follow_stream();
  }
  check(pieces);
  check_same(whole, pieces);
  const bool complete = whole.complete(), failed = whole.status() != Status::kOk;
  const Status end = whole.finish();
  FUZZ_CHECK((end == Status::kOk) == complete);
  FUZZ_CHECK(!failed || end == whole.status());
  return 0;
}
