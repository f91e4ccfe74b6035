// SPDX-License-Identifier: MIT
// The playback library's ProgressivePlayback used wrongly, as an engine might: empty objects,
// failed resets, null pointers, zero and huge sizes, indices out of range, buffers too short.
// Every call either works, or fails with a Status (and a message where the object keeps one) and
// leaves the caller's buffers untouched. The sanitizer build runs these too, so any read out of
// bounds fails them. The decoder's and the LOD selection's misuse: test_decoder_misuse.cpp,
// test_lod_misuse.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "misuse_support.h"
#include "poselod/playback/progressive_mesh.h"
#include "poselod/playback/impl/progressive_mesh_storage.h"

using namespace poselod;
using namespace poselod::misuse_test;

namespace {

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

TEST_CASE("Playback misuse: extend takes only a longer view of the same arrays, and changes nothing else",
          "[playback][misuse]") {
  const ProgressiveMeshStorage& data = leg().data;
  const uint32_t n = data.split_count;
  REQUIRE(n >= 4);
  const ProgressiveMeshView part = data.view(n / 2), all = data.view();
  Buffers b(all);
  ProgressivePlayback p;
  REQUIRE(p.extend(all) == Status::kInvalidArgument);  // nothing to extend
  CHECK(says(p.message(), "empty playback"));
  check_empty(p);
  REQUIRE(p.reset(part, b.view()) == Status::kOk);
  p.set_split_count(n / 4);
  const std::vector<uint32_t> indices = b.indices;
  const auto unchanged = [&] {  // the level, the buffers
    CHECK(p.ready());
    CHECK(p.split_count() == n / 4);
    CHECK(b.indices == indices);
  };
  // Fewer splits, another storage's arrays (a copy: same values, other addresses), other counts.
  REQUIRE(p.extend(data.view(n / 2 - 1)) == Status::kInvalidArgument);
  CHECK(says(p.message(), "fewer splits"));
  unchanged();
  const ProgressiveMeshStorage copy = data;
  REQUIRE(p.extend(copy.view()) == Status::kInvalidArgument);
  CHECK(says(p.message(), "base arrays"));
  unchanged();
  ProgressiveMeshView other_counts = all;
  other_counts.float_stride += 1;
  REQUIRE(p.extend(other_counts) == Status::kInvalidArgument);
  CHECK(says(p.message(), "counts"));
  unchanged();
  ProgressiveMeshView moved_splits = all;  // the base shared, the split arrays elsewhere
  moved_splits.vertex_parent = copy.view().vertex_parent;
  REQUIRE(p.extend(moved_splits) == Status::kInvalidArgument);
  CHECK(says(p.message(), "split arrays"));
  unchanged();
  // New splits that do not validate: a corner index past the index buffer in the second half.
  ProgressiveMeshStorage bad = data;
  const uint32_t c = bad.split_corner_offsets[n / 2];
  REQUIRE(c < bad.corner_index.size());
  bad.corner_index[c] = 0xFFFFFFF0u;
  ProgressivePlayback q;
  Buffers bb(bad.view(n / 2));
  REQUIRE(q.reset(bad.view(n / 2), bb.view()) == Status::kOk);
  REQUIRE(q.extend(bad.view()) == Status::kInvalidArgument);
  CHECK(says(q.message(), "new splits do not validate"));
  q.set_split_count(n);
  CHECK(q.split_count() == n / 2);
  p.set_split_count(n);  // still the view it had
  CHECK(p.split_count() == n / 2);
  // The real extension works, and an extension by nothing is fine too.
  REQUIRE(p.extend(all) == Status::kOk);
  CHECK(std::string(p.message()).empty());
  REQUIRE(p.extend(all) == Status::kOk);
  p.set_split_count(n);
  CHECK(p.split_count() == n);
}
