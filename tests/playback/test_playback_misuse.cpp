// SPDX-License-Identifier: MIT
// The playback library used wrongly, as an engine might: empty objects, failed resets and feeds,
// null pointers, zero and huge sizes, indices out of range, buffers too short. Every call either
// works, or fails with a Status (and a message where the object keeps one) and leaves the caller's
// buffers untouched. The sanitizer build runs these too, so any read out of bounds fails them.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "poselod/offline/plod_writer.h"
#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/lod_select.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/progressive_mesh.h"
#include "poselod/playback/impl/progressive_mesh_storage.h"
#include "support/progressive_support.h"

using namespace poselod;
using test::Baked;
using test::bake;

namespace {

constexpr uint32_t kSentinel = 0xA5A5A5A5u;

// A skinned leg with optimal placement (vertex updates present), baked once.
const Baked& leg() {
  static const Baked baked = [] {
    const ProceduralRig rig = make_leg();
    return bake(rig.mesh, SkinningPoses::make_bind_pose(2), Method::kStatic, Placement::kOptimal, 0);
  }();
  return baked;
}

// Playback buffers of exactly the view's sizes, filled with a sentinel so writes show.
struct Buffers {
  std::vector<uint32_t> indices;
  std::vector<float> floats;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  explicit Buffers(const ProgressiveMeshView& v)
      : indices(v.index_buffer_size(), kSentinel),
        floats(v.float_buffer_size(), -7.0f),
        joints(v.influence_buffer_size(), 0xBEEF),
        weights(v.influence_buffer_size(), -7.0f) {}
  PlaybackBuffers view() { return {indices, floats, joints, weights}; }
  bool untouched() const {
    return std::all_of(indices.begin(), indices.end(), [](uint32_t i) { return i == kSentinel; }) &&
           std::all_of(floats.begin(), floats.end(), [](float f) { return f == -7.0f; }) &&
           std::all_of(joints.begin(), joints.end(), [](uint16_t j) { return j == 0xBEEF; }) &&
           std::all_of(weights.begin(), weights.end(), [](float w) { return w == -7.0f; });
  }
};

template <class T>
bool all_equal(const std::vector<T>& v, T value, size_t from = 0) {
  return std::all_of(v.begin() + long(from), v.end(), [&](T x) { return x == value; });
}

// An error whose name (to_string) has `word`.
bool names(Status s, const char* word) {
  return s != Status::kOk && std::string(to_string(s)).find(word) != std::string::npos;
}
bool says(const std::string& message, const char* words) { return message.find(words) != std::string::npos; }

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
// offset)`, its CRC fixed so that the decoder reaches the payload's contents.
template <class Edit>
std::vector<uint8_t> with_chunk_edited(PlodChunk type, Edit edit) {
  std::vector<uint8_t> b = stream().bytes;
  for (size_t at : stream().chunks) {
    if (load(b, at) != uint32_t(type)) continue;
    edit(b, at + 16);
    store(b, at + 12, crc32(&b[at + 16], load(b, at + 8)));
    return b;
  }
  FAIL("no such chunk");
  return b;
}

void check_empty(const ProgressivePlayback& p) {
  CHECK(!p.ready());
  CHECK(p.split_count() == 0);
  CHECK(p.vertex_count() == 0);
  CHECK(p.triangle_count() == 0);
  for (uint32_t m : {0u, 1u, 255u, 256u, 0xFFFFFFFFu}) CHECK(p.material_triangle_count(m) == 0);
  CHECK(p.splits_for_triangles(1000) == 0);
  CHECK(p.splits_for_vertices(1000) == 0);
  CHECK(p.splits_for_error(0.0f) == 0);
  CHECK(p.splits_for_error(-1.0f) == 0);
  CHECK(p.triangles_at(0xFFFFFFFFu) == 0);
  CHECK(p.error_at(3) == 0.0f);
}

}  // namespace

TEST_CASE("Playback misuse: an empty playback answers every call safely", "[playback][misuse]") {
  ProgressivePlayback p;
  check_empty(p);
  CHECK(std::string(p.message()).empty());
  p.set_split_count(10);  // nothing to move to
  p.set_split_count(0xFFFFFFFFu);
  check_empty(p);
  std::vector<uint32_t> target(16, kSentinel);
  CHECK(names(p.geomorph_targets(0, target), "invalid"));
  CHECK(names(p.geomorph_targets(5, {}), "invalid"));
  std::vector<float> floats(64, -7.0f);
  CHECK(names(p.geomorph(0, {target, floats, {}, {}}), "invalid"));
  CHECK(names(p.geomorph(0, {}), "invalid"));
  CHECK(all_equal(target, kSentinel));
  CHECK(all_equal(floats, -7.0f));
  // Copies of an empty playback are empty too.
  const ProgressivePlayback q = p;
  check_empty(q);
}

TEST_CASE("Playback misuse: a failed reset names the problem, writes nothing and leaves the playback empty",
          "[playback][misuse]") {
  const ProgressiveMeshView view = leg().data.view();
  REQUIRE(view.validate() == Status::kOk);
  REQUIRE(view.influence_count > 0);
  Buffers good(view);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, good.view()) == Status::kOk);
  CHECK(p.ready());
  CHECK(std::string(p.message()).empty());
  p.set_split_count(view.split_count / 2);
  REQUIRE(p.vertex_count() > view.base_vertex_count);
  const Buffers snapshot = good;

  auto refused = [&](const ProgressiveMeshView& v, Buffers& b, const PlaybackBuffers& pb, const char* words) {
    const Status s = p.reset(v, pb);
    CAPTURE(words, p.message());
    CHECK(s == Status::kInvalidArgument);
    CHECK(says(p.message(), words));
    CHECK(b.untouched());
    check_empty(p);
    // The buffers of the previous, good reset are not touched either.
    CHECK(good.indices == snapshot.indices);
    CHECK(good.floats == snapshot.floats);
  };
  {
    Buffers b(view);
    refused(ProgressiveMeshView(), b, b.view(), "does not validate");
  }
  {
    Buffers b(view);
    b.indices.pop_back();
    refused(view, b, b.view(), "index buffer");
  }
  {
    Buffers b(view);
    refused(view, b, {{}, b.floats, b.joints, b.weights}, "index buffer");
  }
  {
    Buffers b(view);
    b.floats.pop_back();
    refused(view, b, b.view(), "float buffer");
  }
  {
    Buffers b(view);
    b.joints.pop_back();
    refused(view, b, b.view(), "joint buffer");
  }
  {
    Buffers b(view);
    b.weights.pop_back();
    refused(view, b, b.view(), "weight buffer");
  }
  {
    Buffers b(view);
    refused(view, b, {b.indices, span<float>(nullptr, b.floats.size()), {}, {}}, "no data");
    refused(view, b, {span<uint32_t>(nullptr, b.indices.size()), {}, {}, {}}, "no data");
  }
  {
    // A view with an array that has a size but no data does not validate.
    ProgressiveMeshView broken = view;
    broken.vertex_parent = span<const uint32_t>(nullptr, view.vertex_parent.size());
    CHECK(broken.validate() == Status::kCorruptData);
    Buffers b(view);
    refused(broken, b, b.view(), "does not validate");
  }
  // After the failures every call is the empty playback's; a good reset plays again.
  std::vector<uint32_t> target(view.vertex_count, kSentinel);
  CHECK(names(p.geomorph_targets(0, target), "invalid"));
  CHECK(all_equal(target, kSentinel));
  REQUIRE(p.reset(view, good.view()) == Status::kOk);
  CHECK(std::string(p.message()).empty());
  CHECK(p.vertex_count() == view.base_vertex_count);
  p.set_split_count(view.split_count);
  CHECK(p.vertex_count() == view.vertex_count);
  CHECK(p.triangle_count() == view.triangle_count());
}

TEST_CASE("Playback misuse: level changes and lookups clamp out-of-range arguments", "[playback][misuse]") {
  const ProgressiveMeshView view = leg().data.view();
  Buffers b(view);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, b.view()) == Status::kOk);
  p.set_split_count(0xFFFFFFFFu);
  CHECK(p.split_count() == view.split_count);
  CHECK(p.vertex_count() == view.vertex_count);
  CHECK(p.material_triangle_count(view.material_count) == 0);
  CHECK(p.material_triangle_count(0xFFFFFFFFu) == 0);
  CHECK(p.triangles_at(0xFFFFFFFFu) == view.triangle_count());
  CHECK(p.error_at(0xFFFFFFFFu) == 0.0f);
  CHECK(p.splits_for_triangles(0xFFFFFFFFu) == view.split_count);
  CHECK(p.splits_for_vertices(0xFFFFFFFFu) == view.split_count);
  CHECK(p.splits_for_triangles(0) == 0);
  CHECK(p.splits_for_error(INFINITY) == 0);
  CHECK(p.splits_for_error(-INFINITY) == view.split_count);
  CHECK(p.splits_for_error(NAN) == view.split_count);
  p.set_split_count(0);
  CHECK(p.vertex_count() == view.base_vertex_count);
}

TEST_CASE("Playback misuse: geomorph targets need vertex_count() entries and write exactly those",
          "[playback][misuse]") {
  const ProgressiveMeshView view = leg().data.view();
  Buffers b(view);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, b.view()) == Status::kOk);
  p.set_split_count(view.split_count * 3 / 4);
  const uint32_t n = p.vertex_count();
  const uint32_t coarse = view.split_count / 4;
  std::vector<uint32_t> reference(n);
  REQUIRE(p.geomorph_targets(coarse, reference) == Status::kOk);
  // Too short by one, empty, no data: refused, nothing written.
  std::vector<uint32_t> short_target(n - 1, kSentinel);
  CHECK(names(p.geomorph_targets(coarse, short_target), "invalid"));
  CHECK(all_equal(short_target, kSentinel));
  CHECK(names(p.geomorph_targets(coarse, {}), "invalid"));
  CHECK(names(p.geomorph_targets(coarse, span<uint32_t>(nullptr, n)), "invalid"));
  // Longer: the first n entries, the rest untouched.
  std::vector<uint32_t> long_target(size_t(n) + 10, kSentinel);
  REQUIRE(p.geomorph_targets(coarse, long_target) == Status::kOk);
  CHECK(std::equal(reference.begin(), reference.end(), long_target.begin()));
  CHECK(all_equal(long_target, kSentinel, n));
  // A "coarse" level finer than the current one clamps to it: every vertex is its own target.
  std::vector<uint32_t> same(n, kSentinel);
  REQUIRE(p.geomorph_targets(0xFFFFFFFFu, same) == Status::kOk);
  for (uint32_t v = 0; v < n; ++v) REQUIRE(same[v] == v);
}

TEST_CASE("Playback misuse: geomorph refuses any buffer too short and writes nothing", "[playback][misuse]") {
  const ProgressiveMeshView view = leg().data.view();
  REQUIRE(!view.update_vertex.empty());
  Buffers b(view);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, b.view()) == Status::kOk);
  p.set_split_count(view.split_count);
  const uint32_t n = p.vertex_count();
  const size_t stride = view.float_stride, slots = view.influence_count;
  const uint32_t coarse = view.split_count / 2;
  struct Out {
    std::vector<uint32_t> target;
    std::vector<float> floats, weights;
    std::vector<uint16_t> joints;
    bool untouched() const {
      return all_equal(target, kSentinel) && all_equal(floats, -7.0f) && all_equal(weights, -7.0f) &&
             all_equal(joints, uint16_t(0xBEEF));
    }
  };
  auto make = [&](size_t t, size_t f, size_t j, size_t w) {
    return Out{std::vector<uint32_t>(t, kSentinel), std::vector<float>(f, -7.0f), std::vector<float>(w, -7.0f),
               std::vector<uint16_t>(j, 0xBEEF)};
  };
  const size_t nf = size_t(n) * stride, ns = size_t(n) * slots;
  for (auto sizes : {std::array<size_t, 4>{n - 1u, nf, ns, ns}, {n, nf - 1, ns, ns}, {n, nf, ns - 1, ns},
                     {n, nf, ns, ns - 1}, {0, nf, ns, ns}, {n, 1, 0, 0}}) {
    CAPTURE(sizes[0], sizes[1], sizes[2], sizes[3]);
    Out o = make(sizes[0], sizes[1], sizes[2], sizes[3]);
    CHECK(names(p.geomorph(coarse, {o.target, o.floats, o.joints, o.weights}), "invalid"));
    CHECK(o.untouched());
  }
  {
    Out o = make(n, nf, ns, ns);
    CHECK(names(p.geomorph(coarse, {o.target, span<float>(nullptr, nf), o.joints, o.weights}), "invalid"));
    CHECK(o.untouched());
  }
  // Everything given: every entry written (no sentinel left), targets as geomorph_targets gives.
  Out full = make(n, nf, ns, ns);
  REQUIRE(p.geomorph(coarse, {full.target, full.floats, full.joints, full.weights}) == Status::kOk);
  std::vector<uint32_t> reference(n);
  REQUIRE(p.geomorph_targets(coarse, reference) == Status::kOk);
  CHECK(full.target == reference);
  CHECK(std::none_of(full.floats.begin(), full.floats.end(), [](float f) { return f == -7.0f; }));
  CHECK(std::none_of(full.weights.begin(), full.weights.end(), [](float f) { return f == -7.0f; }));
  CHECK(std::none_of(full.joints.begin(), full.joints.end(), [](uint16_t j) { return j == 0xBEEF; }));
  // Optional buffers left out are not written; longer ones are written only in their prefix.
  Out partial = make(n + 3u, nf + 5, 0, 0);
  REQUIRE(p.geomorph(coarse, {partial.target, partial.floats, {}, {}}) == Status::kOk);
  CHECK(std::equal(full.floats.begin(), full.floats.end(), partial.floats.begin()));
  CHECK(all_equal(partial.floats, -7.0f, nf));
  CHECK(all_equal(partial.target, kSentinel, n));
}

TEST_CASE("Playback misuse: a mesh without influences ignores joint and weight buffers", "[playback][misuse]") {
  // The leg with its influences dropped from the view.
  ProgressiveMeshView view = leg().data.view();
  view.influence_count = 0;
  view.vertex_joints = {};
  view.vertex_weights = {};
  view.update_coarse_joints = view.update_fine_joints = {};
  view.update_coarse_weights = view.update_fine_weights = {};
  REQUIRE(view.validate() == Status::kOk);
  std::vector<uint32_t> indices(view.index_buffer_size());
  std::vector<float> floats(view.float_buffer_size());
  std::vector<uint16_t> joints(8, 0xBEEF);  // any size: there is nothing to write
  std::vector<float> weights(3, -7.0f);
  ProgressivePlayback p;
  REQUIRE(p.reset(view, {indices, floats, joints, weights}) == Status::kOk);
  p.set_split_count(view.split_count);
  const uint32_t n = p.vertex_count();
  std::vector<uint32_t> target(n);
  std::vector<float> start(size_t(n) * view.float_stride);
  REQUIRE(p.geomorph(0, {target, start, joints, weights}) == Status::kOk);
  CHECK(all_equal(joints, uint16_t(0xBEEF)));
  CHECK(all_equal(weights, -7.0f));
}

TEST_CASE("Playback misuse: views that do not validate are refused, and read only inside their arrays",
          "[playback][misuse]") {
  const ProgressiveMeshView none;
  CHECK(none.validate() == Status::kCorruptData);
  CHECK(none.validate_base() == Status::kCorruptData);
  uint32_t counts[256] = {};
  CHECK(none.validate_splits(0, 0, counts) == Status::kCorruptData);
  CHECK(none.validate_splits(0, 0, nullptr) == Status::kInvalidArgument);
  CHECK(none.triangle_count() == 0);
  CHECK(none.base_triangle_count() == 0);
  CHECK(none.index_buffer_size() == 0);
  CHECK(none.splits_for_triangles(100) == 0);
  CHECK(none.splits_for_vertices(100) == 0);
  CHECK(none.splits_for_error(0.0f) == 0);
  CHECK(none.triangles_at(100) == 0);
  CHECK(none.error_at(0) == 0.0f);

  // Counts that claim more than the arrays hold.
  const ProgressiveMeshView view = leg().data.view();
  ProgressiveMeshView liar = view;
  liar.split_count = view.split_count + 1000;
  liar.material_count = 200;
  CHECK(liar.validate() == Status::kCorruptData);
  CHECK(liar.triangle_count() == 0);  // material_offsets has no entry 200
  CHECK(liar.triangles_at(0xFFFFFFFFu) == view.triangles_at(view.split_count));
  CHECK(liar.error_at(view.split_count + 10) == 0.0f);
  CHECK(liar.splits_for_error(-1.0f) == view.split_count);
  CHECK(liar.splits_for_triangles(0xFFFFFFFFu) == view.split_count);
  CHECK(liar.splits_for_vertices(0xFFFFFFFFu) == view.split_count);
  CHECK(liar.validate_splits(0, view.split_count, counts) == Status::kCorruptData);

  // validate_splits without validate_base: CSR offsets that decrease or point past their arrays.
  ProgressiveMeshData d = leg().data;
  REQUIRE(d.split_count > 10);
  for (uint32_t m = 0; m < d.material_count; ++m) counts[m] = d.base_triangle_counts[m];
  d.split_vertex_offsets[5] = 0xFFFFFF00u;
  CHECK(d.view().validate_splits(0, d.split_count, counts) == Status::kCorruptData);
  d = leg().data;
  d.split_corner_offsets[d.split_count - 1] = 0;  // decreases before the last split
  CHECK(d.view().validate_splits(d.split_count - 2, d.split_count, counts) == Status::kCorruptData);
  d = leg().data;
  d.split_update_offsets[d.split_count] = uint32_t(d.update_vertex.size()) + 100;
  CHECK(d.view().validate_splits(0, d.split_count, counts) == Status::kCorruptData);
  CHECK(leg().data.view().validate_splits(3, 2, counts) == Status::kCorruptData);
  CHECK(leg().data.view().validate_splits(0, leg().data.split_count + 1, counts) == Status::kCorruptData);

  // Storage that does not hold what its counts say gives views cut to what it holds.
  ProgressiveMeshStorage empty;
  empty.split_count = 50;
  empty.vertex_count = 100;
  empty.material_count = 3;
  for (uint32_t s : {0u, 7u, 50u, 0xFFFFFFFFu}) {
    const ProgressiveMeshView v = empty.view(s);
    CHECK(v.split_vertex_offsets.empty());
    CHECK(v.validate() == Status::kCorruptData);
    CHECK(v.triangles_at(s) == 0);
    ProgressivePlayback p;
    std::vector<uint32_t> indices(16);
    CHECK(p.reset(v, {indices, {}, {}, {}}) == Status::kInvalidArgument);
    check_empty(p);
  }
}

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
    b[4] = 2;  // version 2, checksum fixed up: the version is known, the header not accepted
    store(b, 44, crc32(b.data(), 44));
    PlodDecoder d;
    CHECK(d.feed(b.data(), b.size()) == Status::kUnsupportedVersion);
    CHECK(says(d.message(), "version 2"));
    CHECK(d.version() == 2);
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

TEST_CASE("LOD misuse: the batch refuses mismatched or missing arrays and writes nothing", "[lod][misuse]") {
  const std::vector<LevelError> table = {{0, 100, 1.0f}, {50, 300, 0.2f}, {100, 500, 0.0f}};
  const LodCamera camera;
  const size_t n = 100;  // enough for the batch's bucket lookup
  std::vector<float> distances(n);
  std::vector<uint32_t> current(n, 0);
  for (size_t i = 0; i < n; ++i) distances[i] = 0.1f * float(i + 1);
  auto refused = [&](span<const LevelError> levels, span<const float> d, span<const uint32_t> c, size_t out_size) {
    std::vector<uint32_t> out(out_size, kSentinel);
    const Status s = select_splits_batch(levels, camera, 1.0f, 0.1f, d, c, out);
    return names(s, "invalid") && all_equal(out, kSentinel);
  };
  CHECK(refused(table, distances, current, n + 1));  // out longer
  CHECK(refused(table, distances, current, n - 1));  // out shorter
  CHECK(refused(table, distances, span<const uint32_t>(current.data(), n - 1), n));
  CHECK(refused(table, span<const float>(distances.data(), n - 1), current, n));
  CHECK(refused(table, distances, {}, n));
  CHECK(refused(table, {}, current, n));
  CHECK(refused(table, span<const float>(nullptr, n), current, n));
  CHECK(refused(table, distances, span<const uint32_t>(nullptr, n), n));
  CHECK(refused(span<const LevelError>(nullptr, 3), distances, current, n));
  CHECK(refused({}, distances, current, n + 1));  // checked whatever the table
  CHECK(select_splits_batch(table, camera, 1.0f, 0.1f, distances, current, span<uint32_t>(nullptr, n)) ==
        Status::kInvalidArgument);
  // An empty batch is fine, with or without data.
  CHECK(select_splits_batch(table, camera, 1.0f, 0.1f, {}, {}, {}) == Status::kOk);
  CHECK(select_splits_batch(span<const LevelError>(nullptr, 3), camera, 1.0f, 0.1f, {}, {}, {}) == Status::kOk);
  // Matching arrays: every entry written, as select_splits gives; in place too.
  std::vector<uint32_t> out(n, kSentinel);
  REQUIRE(select_splits_batch(table, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(out[i] == select_splits(table, allowed_error(distances[i], camera, 1.0f), current[i], 0.1f));
  std::vector<uint32_t> in_place = out;
  REQUIRE(select_splits_batch(table, camera, 1.0f, 0.1f, distances, in_place, in_place) == Status::kOk);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(in_place[i] == select_splits(table, allowed_error(distances[i], camera, 1.0f), out[i], 0.1f));
  // Tables of fewer than two entries: every entry written.
  std::vector<uint32_t> one(n, kSentinel);
  REQUIRE(select_splits_batch(std::vector<LevelError>{{7, 10, 0.5f}}, camera, 1.0f, 0.1f, distances, current, one) ==
          Status::kOk);
  CHECK(all_equal(one, 7u));
  REQUIRE(select_splits_batch({}, camera, 1.0f, 0.1f, distances, current, one) == Status::kOk);
  CHECK(all_equal(one, 0u));
}

TEST_CASE("LOD misuse: the one-instance functions take null, empty and invalid tables and odd inputs",
          "[lod][misuse]") {
  const span<const LevelError> null_table(nullptr, 5);
  CHECK(!valid_level_table(null_table, 100, 100));
  CHECK(valid_level_table({}, 0, 0));
  CHECK(error_for_splits(null_table, 3) == 0.0f);
  CHECK(splits_for_error(null_table, 0.1f) == 0);
  CHECK(select_splits(null_table, 0.1f, 3) == 0);
  CHECK(error_for_splits({}, 3) == 0.0f);
  CHECK(splits_for_error({}, 0.1f) == 0);
  CHECK(select_splits({}, 0.1f, 3) == 0);

  const std::vector<LevelError> table = {{0, 100, 1.0f}, {50, 300, 0.2f}, {100, 500, 0.0f}};
  CHECK(select_splits(table, INFINITY, 100) == 0);
  CHECK(select_splits(table, -1.0f, 0) == 100);
  CHECK(select_splits(table, NAN, 40) <= 100);
  CHECK(select_splits(table, 0.5f, 0xFFFFFFFFu) <= 100);
  CHECK(error_for_splits(table, 0xFFFFFFFFu) == 0.0f);
  CHECK(std::isinf(coverage_for_error(1.0, 0.0, 1080.0f, 1.0f)));
  CHECK(std::isinf(coverage_for_error(1.0, 0.01, 0.0f, 1.0f)));
  CHECK(coverage_for_error(1.0, 0.01, 1000.0f, 1.0f) == Approx(0.2));
  CHECK(allowed_error(NAN, LodCamera(), 1.0f) == allowed_error(0.0f, LodCamera(), 1.0f));

  // Tables that do not validate (splits out of order, errors growing, NaN, infinite, negative):
  // the answers are not meaningful, but stay within the table's split counts, in the batch too.
  // The sanitizers check that nothing is read out of bounds and no float converts to an integer
  // out of range. First errors growing by one bucket of the batch's lookup (the first entry's
  // error below the smallest), then random tables.
  const LodCamera camera;
  const std::vector<LevelError> growing = {{0, 10, 0.5f}, {10, 20, 0.54f}, {20, 30, 0.0f}};
  std::vector<float> distances(100);
  std::vector<uint32_t> current(100, 5), out(100);
  for (size_t i = 0; i < distances.size(); ++i) distances[i] = 0.01f * float(i * i);
  REQUIRE(select_splits_batch(growing, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
  for (size_t i = 0; i < out.size(); ++i) REQUIRE(out[i] <= 20);
  std::mt19937 rng(17);
  const float odd[] = {NAN, INFINITY, -INFINITY, -1.0f, 0.0f, 1e-30f, 1e30f, 0.5f};
  for (size_t i = 0; i < distances.size(); ++i) distances[i] = i % 7 == 0 ? odd[i % 8] : float(rng() % 1000) / 10.0f;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<LevelError> bad(2 + rng() % 12);
    uint32_t largest = 0;
    for (LevelError& e : bad) {
      e.splits = rng() % 3 == 0 ? 0xFFFFFFF0u + rng() % 16 : rng() % 1000;
      e.error = rng() % 4 == 0 ? odd[rng() % 8] : float(rng() % 1000) / 100.0f;
      largest = std::max(largest, e.splits);
    }
    for (uint32_t& c : current) c = rng() % 2000;
    CAPTURE(trial);
    for (float allowed : odd) {
      REQUIRE(splits_for_error(bad, allowed) <= largest);
      REQUIRE(select_splits(bad, allowed, rng() % 2000, 0.1f) <= largest);
      (void)error_for_splits(bad, rng() % 2000);
    }
    REQUIRE(select_splits_batch(bad, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
    for (size_t i = 0; i < out.size(); ++i) REQUIRE(out[i] <= largest);
  }
}

TEST_CASE("CRC-32 misuse: null data reads as no bytes", "[plod][misuse]") {
  CHECK(crc32(nullptr, 0) == 0u);
  CHECK(crc32(nullptr, 64) == 0u);
  CHECK(crc32(nullptr, size_t(1) << 40, 0x12345678u) == 0x12345678u);
  const uint8_t bytes[3] = {1, 2, 3};
  CHECK(crc32(bytes, 0, 0xCAFEu) == 0xCAFEu);
}
