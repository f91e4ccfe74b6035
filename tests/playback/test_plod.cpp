// SPDX-License-Identifier: MIT
// The .plod stream: writer and incremental decoder.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "fuzz/plod_raw_form.h"
#include "poselod/offline/plod_writer.h"
#include "poselod/playback/impl/crc32.h"
#include "poselod/playback/plod_decoder.h"
#include "support/progressive_support.h"

using namespace poselod;
using test::Baked;
using test::bake;
using test::table_poses;

namespace {

// Two meshes (a skinned figure with optimal placement, so vertex updates are present, and a
// static leg with subset placement) and one skin.
struct Stream {
  Baked figure, leg;
  std::vector<PlodSkinSource> skins;
  std::vector<PlodMeshSource> meshes;
  std::vector<uint8_t> bytes;
};

const Stream& stream() {
  static const Stream built = [] {
    Stream s;
    const ProceduralRig figure = make_figure(FigureOptions{16, 1});
    s.figure = bake(figure.mesh, table_poses(figure, 8), Method::kPose, Placement::kOptimal, 0);
    LegOptions lo;
    lo.rings = 10;
    lo.segments = 8;
    const ProceduralRig leg = make_leg(lo);
    s.leg = bake(leg.mesh, SkinningPoses::make_bind_pose(2), Method::kStatic, Placement::kSubset, 0);
    PlodSkinSource skin;
    for (uint32_t j = 0; j < figure.mesh.joint_count; ++j) {
      skin.joints.push_back("joint" + std::to_string(j));
      for (int k = 0; k < 16; ++k) skin.inverse_bind.push_back(k % 5 == 0 ? 1.0f : 0.0f);
    }
    s.skins.push_back(skin);
    PlodMeshSource a;
    a.name = "figure";
    a.node = "Figure";
    a.skin = 0;
    a.data = &s.figure.data;
    const uint32_t n = s.figure.data.split_count;
    a.levels = {{0, s.figure.data.view().base_triangle_count(), 0.5f}, {n / 2, 0, 0.1f}, {n, 0, 0.0f}};
    PlodMeshSource b;
    b.name = "leg";
    b.node = "Leg";
    b.data = &s.leg.data;
    s.meshes = {a, b};
    PlodWriteOptions options;
    options.chunk_bytes = 2048;  // many small chunks
    std::string message;
    REQUIRE(write_plod(s.skins, s.meshes, options, &s.bytes, &message) == Status::kOk);
    return s;
  }();
  return built;
}

// The code the writer chooses for mesh m of `meshes` (one position grid over all of them).
PlodVertexCode code_for(const std::vector<PlodMeshSource>& meshes, size_t m) {
  std::array<float, 6> box = {HUGE_VALF, HUGE_VALF, HUGE_VALF, -HUGE_VALF, -HUGE_VALF, -HUGE_VALF};
  for (const PlodMeshSource& x : meshes) {
    const std::array<float, 6> b = plod_position_box(*x.data);
    for (size_t k = 0; k < 3; ++k) box[k] = std::min(box[k], b[k]), box[k + 3] = std::max(box[k + 3], b[k + 3]);
  }
  return plod_vertex_code(*meshes[m].data, PlodQuantization(), box);
}

// What a reader decodes of mesh m: its data quantized with that code.
ProgressiveMeshData as_decoded(const std::vector<PlodMeshSource>& meshes, size_t m) {
  return plod_quantized(*meshes[m].data, code_for(meshes, m));
}

template <class T>
bool same(span<const T> a, const std::vector<T>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

void check_equal(const ProgressiveMeshView& v, const ProgressiveMeshData& d) {
  CHECK(v.vertex_count == d.vertex_count);
  CHECK(v.base_vertex_count == d.base_vertex_count);
  CHECK(v.material_count == d.material_count);
  CHECK(v.split_count == d.split_count);
  CHECK(v.float_stride == d.float_stride);
  CHECK(v.influence_count == d.influence_count);
  CHECK(same(v.material_offsets, d.material_offsets));
  CHECK(same(v.base_triangle_counts, d.base_triangle_counts));
  CHECK(same(v.base_indices, d.base_indices));
  CHECK(same(v.vertex_floats, d.vertex_floats));
  CHECK(same(v.vertex_joints, d.vertex_joints));
  CHECK(same(v.vertex_weights, d.vertex_weights));
  CHECK(same(v.split_vertex_offsets, d.split_vertex_offsets));
  CHECK(same(v.vertex_parent, d.vertex_parent));
  CHECK(same(v.split_triangle_offsets, d.split_triangle_offsets));
  CHECK(same(v.added_triangle_slots, d.added_triangle_slots));
  CHECK(same(v.added_triangle_indices, d.added_triangle_indices));
  CHECK(same(v.split_corner_offsets, d.split_corner_offsets));
  CHECK(same(v.corner_index, d.corner_index));
  CHECK(same(v.corner_coarse, d.corner_coarse));
  CHECK(same(v.corner_fine, d.corner_fine));
  CHECK(same(v.split_update_offsets, d.split_update_offsets));
  CHECK(same(v.update_vertex, d.update_vertex));
  CHECK(same(v.update_coarse_floats, d.update_coarse_floats));
  CHECK(same(v.update_fine_floats, d.update_fine_floats));
  CHECK(same(v.update_coarse_joints, d.update_coarse_joints));
  CHECK(same(v.update_fine_joints, d.update_fine_joints));
  CHECK(same(v.update_coarse_weights, d.update_coarse_weights));
  CHECK(same(v.update_fine_weights, d.update_fine_weights));
  CHECK(same(v.split_error, d.split_error));
}

// Feeds `bytes` in pieces of random size; returns the decoder.
void feed_in_pieces(PlodDecoder& d, const std::vector<uint8_t>& bytes, uint32_t seed) {
  std::mt19937 rng(seed);
  size_t at = 0;
  while (at < bytes.size()) {
    const size_t piece = std::min<size_t>(bytes.size() - at, 1 + rng() % 3000);
    REQUIRE(d.feed(bytes.data() + at, piece) == Status::kOk);
    at += piece;
  }
}

}  // namespace

TEST_CASE("plod: encoding then decoding gives the quantized progressive meshes, skins and levels", "[plod]") {
  const Stream& s = stream();
  REQUIRE(s.figure.data.update_vertex.size() > 0);
  REQUIRE(s.leg.data.update_vertex.empty());
  CHECK(s.bytes.size() % 4 == 0);
  for (uint32_t seed : {1u, 2u, 3u}) {
    PlodDecoder d;
    feed_in_pieces(d, s.bytes, seed);
    REQUIRE(d.complete());
    CHECK(d.status() == Status::kOk);
    CHECK(d.flags() == 0);  // the figure has vertex updates
    CHECK(d.bytes_received() == s.bytes.size());
    REQUIRE(d.mesh_count() == 2);
    REQUIRE(d.skins().size() == 1);
    CHECK(d.skins()[0].joints == s.skins[0].joints);
    CHECK(d.skins()[0].inverse_bind == s.skins[0].inverse_bind);
    for (uint32_t m = 0; m < 2; ++m) {
      CAPTURE(m);
      const PlodMeshInfo& info = d.mesh_info(m);
      CHECK(info.name == s.meshes[m].name);
      CHECK(info.node == s.meshes[m].node);
      CHECK(info.skin == s.meshes[m].skin);
      CHECK(info.joint_count == s.meshes[m].data->joint_count);
      REQUIRE(info.attributes.size() == s.meshes[m].data->layout.size());
      for (size_t a = 0; a < info.attributes.size(); ++a) {
        CHECK(info.attributes[a].name == s.meshes[m].data->layout[a].name);
        CHECK(info.attributes[a].kind == uint8_t(s.meshes[m].data->layout[a].kind));
        CHECK(info.attributes[a].component_count == s.meshes[m].data->layout[a].component_count);
      }
      // Every level error includes the quantization's, rounded up.
      CHECK(info.quantization_error > 0);
      REQUIRE(info.levels.size() == s.meshes[m].levels.size());
      for (size_t l = 0; l < info.levels.size(); ++l) {
        CHECK(info.levels[l].splits == s.meshes[m].levels[l].splits);
        const double sum = double(s.meshes[m].levels[l].error) + double(info.quantization_error);
        CHECK(double(info.levels[l].error) >= sum);
        CHECK(double(info.levels[l].error) <= sum * (1 + 1e-6));
      }
      REQUIRE(d.mesh_ready(m));
      CHECK(d.splits_received(m) == s.meshes[m].data->split_count);
      const ProgressiveMeshView v = d.view(m);
      CHECK(v.validate() == Status::kOk);
      // Exactly the data quantized with the code the writer chooses for it: both meshes on one grid.
      CHECK(info.vertex_code.step == d.mesh_info(1 - m).vertex_code.step);
      const PlodVertexCode code = code_for(s.meshes, m);
      check_equal(v, plod_quantized(*s.meshes[m].data, code));
      CHECK(info.vertex_code.step == code.step);
      CHECK(info.vertex_code.lanes == code.lanes);
    }
  }
  // Deterministic.
  std::vector<uint8_t> again;
  PlodWriteOptions options;
  options.chunk_bytes = 2048;
  REQUIRE(write_plod(s.skins, s.meshes, options, &again, nullptr) == Status::kOk);
  CHECK(again == s.bytes);
}

TEST_CASE("plod: every prefix is a valid partial stream that refines chunk by chunk", "[plod]") {
  const Stream& s = stream();
  PlodDecoder d;
  uint32_t last[2] = {0, 0};
  uint32_t refinements = 0;
  for (size_t i = 0; i < s.bytes.size(); ++i) {
    REQUIRE(d.feed(&s.bytes[i], 1) == Status::kOk);
    if (i + 1 < s.bytes.size()) REQUIRE(!d.complete());  // a truncated stream never looks complete
    for (uint32_t m = 0; m < d.mesh_count(); ++m) {
      const uint32_t now = d.splits_received(m);
      REQUIRE(now >= last[m]);
      if (now != last[m]) {
        ++refinements;
        // The partial mesh validates and plays back at every split received so far.
        const ProgressiveMeshView v = d.view(m);
        REQUIRE(v.split_count == now);
        REQUIRE(v.validate() == Status::kOk);
        std::vector<uint32_t> indices(size_t(v.triangle_count()) * 3);
        std::vector<float> floats(size_t(v.vertex_count) * v.float_stride);
        ProgressivePlayback p;
        REQUIRE(p.reset(v, {indices, floats, {}, {}}) == Status::kOk);
        p.set_split_count(now);
        REQUIRE(p.split_count() == now);
        last[m] = now;
      }
    }
  }
  CHECK(d.complete());
  CHECK(refinements >= 10);  // small chunks: the meshes refined many times as bytes arrived
}

TEST_CASE("plod: each mesh carries its world scale and a bounding sphere", "[plod]") {
  const Stream& s = stream();
  std::vector<PlodMeshSource> meshes = s.meshes;
  meshes[0].error_scale = 0.01;                 // centimetres
  meshes[0].bounds = {1.5f, -2.0f, 0.25f, 7.0f};  // given: stored as it is
  std::vector<uint8_t> bytes;
  std::string message;
  REQUIRE(write_plod(s.skins, meshes, {}, &bytes, &message) == Status::kOk);
  PlodDecoder d;
  REQUIRE(d.feed(bytes.data(), bytes.size()) == Status::kOk);
  const PlodMeshInfo& a = d.mesh_info(0);
  CHECK(a.world_scale == 0.01f);
  CHECK((a.bounds[0] == 1.5f && a.bounds[1] == -2.0f && a.bounds[2] == 0.25f && a.bounds[3] == 7.0f));
  // Not given: the sphere around every position the data holds, entry data and updates.
  const PlodMeshInfo& b = d.mesh_info(1);
  CHECK(b.world_scale == 1.0f);
  const ProgressiveMeshData& leg = s.leg.data;
  REQUIRE(b.bounds[3] > 0);
  float farthest = 0;
  for (const std::vector<float>* f : {&leg.vertex_floats, &leg.update_fine_floats})
    for (size_t v = 0; v + 3 <= f->size(); v += leg.float_stride) {
      const float dx = (*f)[v] - b.bounds[0], dy = (*f)[v + 1] - b.bounds[1], dz = (*f)[v + 2] - b.bounds[2];
      farthest = std::max(farthest, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  CHECK(farthest <= b.bounds[3]);
  CHECK(farthest >= b.bounds[3] * 0.999f);  // and no larger than that needs
}

TEST_CASE("plod: a playback follows the stream as it arrives, extended without a reset", "[plod]") {
  const Stream& s = stream();
  // What the stream carries: the data quantized.
  const ProgressiveMeshData quantized[2] = {as_decoded(s.meshes, 0), as_decoded(s.meshes, 1)};
  const ProgressiveMeshData* full[2] = {&quantized[0], &quantized[1]};
  for (uint32_t seed : {1u, 2u, 3u}) {
    PlodDecoder d;
    ProgressivePlayback p[2];
    std::vector<uint32_t> indices[2];
    std::vector<float> floats[2];
    std::mt19937 rng(seed);
    size_t at = 0;
    uint32_t extensions = 0;
    while (at < s.bytes.size()) {
      const size_t piece = std::min<size_t>(s.bytes.size() - at, 1 + rng() % 1500);
      REQUIRE(d.feed(s.bytes.data() + at, piece) == Status::kOk);
      at += piece;
      for (uint32_t m = 0; m < 2; ++m) {
        if (!d.mesh_ready(m)) continue;
        const uint32_t got = d.splits_received(m);
        if (!p[m].ready()) {
          const ProgressiveMeshView v = d.view(m);
          indices[m].assign(v.index_buffer_size(), 0);
          floats[m].assign(v.float_buffer_size(), 0.0f);
          REQUIRE(p[m].reset(v, {indices[m], floats[m], {}, {}}) == Status::kOk);
        } else {
          REQUIRE(p[m].extend(d.view(m)) == Status::kOk);
          ++extensions;
        }
        // Selection over the levels that arrived never asks for more splits than that.
        const span<const LevelError> levels = d.available_levels(m);
        if (d.mesh_info(m).levels.empty()) continue;
        REQUIRE(!levels.empty());
        CHECK(levels[levels.size() - 1].splits == std::min(got, d.mesh_info(m).levels.back().splits));
        CHECK(valid_level_table(levels, got, d.mesh_info(m).triangle_count));
        CHECK(select_splits(levels, 0.0f, p[m].split_count()) <= got);
        // The playback moves to the newest split and draws what a fresh one on the whole mesh draws.
        p[m].set_split_count(select_splits(levels, 0.0f, p[m].split_count(), 0.0f));
        REQUIRE(p[m].split_count() <= got);
        p[m].set_split_count(got);
        REQUIRE(p[m].split_count() == got);
        const ProgressiveMeshView whole = full[m]->view();
        std::vector<uint32_t> ref_i(whole.index_buffer_size(), 0);
        std::vector<float> ref_f(whole.float_buffer_size(), 0.0f);
        ProgressivePlayback ref;
        REQUIRE(ref.reset(whole, {ref_i, ref_f, {}, {}}) == Status::kOk);
        ref.set_split_count(got);
        REQUIRE(p[m].triangle_count() == ref.triangle_count());
        REQUIRE(p[m].vertex_count() == ref.vertex_count());
        REQUIRE(std::equal(indices[m].begin(), indices[m].end(), ref_i.begin()));
        REQUIRE(std::equal(floats[m].begin(), floats[m].begin() + ptrdiff_t(size_t(ref.vertex_count()) * whole.float_stride),
                           ref_f.begin()));
      }
    }
    REQUIRE(d.complete());
    REQUIRE(d.finish() == Status::kOk);
    CHECK(extensions >= 10);
    for (uint32_t m = 0; m < 2; ++m) {  // complete: the whole table
      const span<const LevelError> levels = d.available_levels(m);
      const std::vector<LevelError>& table = d.mesh_info(m).levels;
      REQUIRE(levels.size() == table.size());
      for (size_t k = 0; k < table.size(); ++k)
        CHECK((levels[k].splits == table[k].splits && levels[k].triangles == table[k].triangles &&
               levels[k].error == table[k].error));
    }
  }
}

TEST_CASE("plod: finish() names what a truncated stream is missing", "[plod]") {
  const Stream& s = stream();
  {
    PlodDecoder d;
    REQUIRE(d.feed(s.bytes.data(), 20) == Status::kOk);
    REQUIRE(d.finish() == Status::kCorruptData);
    CHECK(d.message().find("before its header (20 of 48 bytes)") != std::string::npos);
    CHECK(d.feed(s.bytes.data() + 20, 4) == Status::kCorruptData);  // the error stays
  }
  {
    PlodDecoder d;
    REQUIRE(d.finish() == Status::kCorruptData);  // no byte at all
    CHECK(d.message().find("0 of 48") != std::string::npos);
  }
  // Half the stream: cut inside a chunk's payload, the meshes short of their splits.
  for (size_t cut : {s.bytes.size() / 2, s.bytes.size() - 1, size_t(kPlodHeaderBytes + 3)}) {
    PlodDecoder d;
    REQUIRE(d.feed(s.bytes.data(), cut) == Status::kOk);
    const uint32_t got = d.splits_received(0), declared = d.mesh_info(0).split_count;
    REQUIRE(d.finish() == Status::kCorruptData);
    const std::string& m = d.message();
    INFO(m);
    CHECK(m.find("the stream ended early: " + std::to_string(cut) + " of " + std::to_string(s.bytes.size()) + " bytes") !=
          std::string::npos);
    if (cut == size_t(kPlodHeaderBytes + 3)) {
      CHECK(m.find("a chunk header cut after 3 of 16 bytes") != std::string::npos);
      CHECK(m.find("mesh 0: not declared") != std::string::npos);
    } else if (cut == s.bytes.size() - 1) {
      CHECK(m.find("(END) cut after") == std::string::npos);  // END is empty: its header was cut
      CHECK(m.find("the END chunk did not") != std::string::npos);
    } else {
      CHECK(m.find("payload bytes") != std::string::npos);
      CHECK(m.find("mesh 'figure': " + std::to_string(got) + " of " + std::to_string(declared) + " splits") !=
            std::string::npos);
    }
    CHECK(d.status() == Status::kCorruptData);
    CHECK(d.finish() == Status::kCorruptData);  // asked again: the same
    // The meshes stay at the last good level.
    if (d.mesh_ready(0)) {
      CHECK(d.splits_received(0) == got);
      CHECK(d.view(0).validate() == Status::kOk);
    }
  }
}

TEST_CASE("plod: every single corrupted byte is detected", "[plod]") {
  const Stream& s = stream();
  std::vector<uint8_t> bad = s.bytes;
  // Every byte of the header and of every chunk header and chunk end (lengths, types, CRCs,
  // padding), and every 11th payload byte (all payload bytes are covered by the same CRC).
  std::vector<size_t> positions;
  for (size_t i = 0; i < 48; ++i) positions.push_back(i);
  for (size_t at = 48; at < bad.size();) {
    const uint32_t bytes = uint32_t(bad[at + 8]) | uint32_t(bad[at + 9]) << 8 | uint32_t(bad[at + 10]) << 16 |
                           uint32_t(bad[at + 11]) << 24;
    const size_t end = at + 16 + ((bytes + 3) & ~3u);
    for (size_t i = at; i < end; ++i)
      if (i < at + 24 || i + 8 >= end || (i - at) % 11 == 0) positions.push_back(i);
    at = end;
  }
  INFO(positions.size() << " of " << bad.size() << " bytes");
  REQUIRE(positions.back() == bad.size() - 1);
  size_t undetected = 0;
  for (size_t i : positions) {
    for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80)}) {
      bad[i] ^= flip;
      PlodDecoder d;
      const Status st = d.feed(bad.data(), bad.size());
      if (st == Status::kOk && d.complete()) ++undetected;
      // Whatever was accepted before the damage still validates.
      for (uint32_t m = 0; m < d.mesh_count(); ++m)
        if (d.mesh_ready(m)) REQUIRE(d.view(m).validate() == Status::kOk);
      bad[i] ^= flip;
    }
  }
  CHECK(undetected == 0);
}

TEST_CASE("plod: header problems are named", "[plod]") {
  const Stream& s = stream();
  auto decode = [](std::vector<uint8_t> b, PlodDecoder& d) { return d.feed(b.data(), b.size()); };
  {
    std::vector<uint8_t> b = s.bytes;
    b[0] = 'X';
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kCorruptData);
    CHECK(d.message().find("magic") != std::string::npos);
  }
  {
    std::vector<uint8_t> b = s.bytes;
    b[4] = 4;  // version 4, checksum fixed up
    const uint32_t c = crc32(b.data(), 44);
    for (int k = 0; k < 4; ++k) b[44 + k] = uint8_t(c >> (8 * k));
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kUnsupportedVersion);
    CHECK(d.message().find("version 4") != std::string::npos);
  }
  for (uint8_t old : {uint8_t(1), uint8_t(2)}) {
    std::vector<uint8_t> b = s.bytes;
    b[4] = old;  // an old stream: said so, with how to bake it again
    const uint32_t c = crc32(b.data(), 44);
    for (int k = 0; k < 4; ++k) b[44 + k] = uint8_t(c >> (8 * k));
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kUnsupportedVersion);
    CHECK(d.message().find("a version " + std::to_string(old) + " .plod stream") != std::string::npos);
    CHECK(d.message().find("poselod bake IN.glb -o OUT.glb --stream OUT.plod") != std::string::npos);
    CHECK(!d.header_received());
  }
  {
    PlodDecoder d(4096);  // far too little memory for the meshes
    CHECK(decode(s.bytes, d) == Status::kOutOfMemory);
    CHECK(d.message().find("memory limit") != std::string::npos);
    CHECK(!d.mesh_ready(0));
  }
  {
    std::vector<uint8_t> b = s.bytes;
    b.push_back(0);
    PlodDecoder d;
    CHECK(decode(b, d) == Status::kCorruptData);
    CHECK(d.message().find("after the END") != std::string::npos);
  }
}

TEST_CASE("plod: the writer refuses what the format cannot hold", "[plod]") {
  const Stream& s = stream();
  std::vector<uint8_t> out = {1, 2, 3};
  std::string message;
  std::vector<PlodMeshSource> meshes = s.meshes;
  meshes[0].skin = 3;
  CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
  CHECK(message.find("skin out of range") != std::string::npos);
  CHECK(out.empty());
  meshes = s.meshes;
  meshes[0].levels[1].error = 0.9f;  // error grows with detail
  CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
  CHECK(message.find("level table") != std::string::npos);
  ProgressiveMeshData broken = s.leg.data;
  broken.corner_fine[0] = broken.vertex_count;
  meshes = s.meshes;
  meshes[1].data = &broken;
  CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
  CHECK(message.find("'leg'") != std::string::npos);
  std::vector<PlodSkinSource> skins = s.skins;
  skins[0].inverse_bind.pop_back();
  CHECK(write_plod(skins, s.meshes, {}, &out, &message) == Status::kInvalidArgument);
  meshes = s.meshes;
  meshes[0].bounds = {0, std::nanf(""), 0, 1};
  CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
  CHECK(message.find("bounding sphere is not finite") != std::string::npos);
  meshes[0].bounds = {0, 0, 0, HUGE_VALF};
  CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
  for (int level : {0, 20, -3}) {
    PlodWriteOptions o;
    o.compression_level = level;
    CHECK(write_plod(s.skins, s.meshes, o, &out, &message) == Status::kInvalidArgument);
    CHECK(message.find("compression level") != std::string::npos);
    CHECK(out.empty());
  }
  for (const double scale : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    meshes = s.meshes;
    meshes[1].error_scale = scale;
    CHECK(write_plod(s.skins, meshes, {}, &out, &message) == Status::kInvalidArgument);
    CHECK(message.find("'leg': error scale") != std::string::npos);
    CHECK(out.empty());
  }
}

namespace {

uint32_t read_u32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, &b[at], 4);
  return v;
}

// The SPLITS chunks in file order, as (mesh, first split), read from the stream in raw form
// (payloads uncompressed, tests/fuzz/plod_raw_form.h).
std::vector<std::pair<uint32_t, uint32_t>> splits_chunks(const std::vector<uint8_t>& stream) {
  const std::vector<uint8_t> bytes = fuzz::to_raw_form(stream);
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (size_t at = 48; at + 16 <= bytes.size();) {
    const uint32_t type = read_u32(bytes, at), mesh = read_u32(bytes, at + 4), payload = read_u32(bytes, at + 8);
    if (type == 5) out.push_back({mesh, read_u32(bytes, at + 16)});
    at += 16 + (size_t(payload) + 3) / 4 * 4;
  }
  return out;
}

// The largest split error of `d` from split `first` to its end, times `scale`.
double later_error(const ProgressiveMeshData& d, uint32_t first, double scale) {
  double e = 0;
  for (uint32_t k = first; k < d.split_count; ++k) e = std::max(e, double(d.split_error[k]));
  return e * scale;
}

}  // namespace

TEST_CASE("plod: the meshes' SPLITS chunks come largest error first, in world units", "[plod]") {
  const Stream& s = stream();
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> orders;
  for (const double figure_scale : {1.0, 1000.0, 0.001}) {
    CAPTURE(figure_scale);
    std::vector<PlodMeshSource> meshes = s.meshes;
    meshes[0].error_scale = figure_scale;
    PlodWriteOptions options;
    options.chunk_bytes = 2048;
    std::vector<uint8_t> bytes;
    std::string message;
    REQUIRE(write_plod(s.skins, meshes, options, &bytes, &message) == Status::kOk);
    const std::vector<std::pair<uint32_t, uint32_t>> order = splits_chunks(bytes);
    REQUIRE(order.size() > 4);
    double previous = HUGE_VAL;
    uint32_t expected[2] = {0, 0};
    for (size_t k = 0; k < order.size(); ++k) {
      const auto [mesh, first] = order[k];
      REQUIRE(mesh < 2);
      CHECK(first == expected[mesh]);  // each mesh's own chunks in order
      const ProgressiveMeshData& d = mesh == 0 ? s.figure.data : s.leg.data;
      const double key = later_error(d, first, mesh == 0 ? figure_scale : 1.0);
      CHECK(key <= previous);  // never a larger error after a smaller one
      previous = key;
      expected[mesh] = first + 1;  // at least one split a chunk
      for (size_t j = k + 1; j < order.size(); ++j)
        if (order[j].first == mesh) {
          expected[mesh] = order[j].second;
          break;
        }
    }
    // A figure scaled up comes first, scaled down after the leg's coarse levels.
    if (figure_scale > 1) CHECK(order[0].first == 0);
    if (figure_scale < 1) CHECK(order[0].first == 1);
    orders.push_back(order);
    // The stream decodes whole.
    PlodDecoder d;
    REQUIRE(d.feed(bytes.data(), bytes.size()) == Status::kOk);
    CHECK(d.complete());
    CHECK(d.splits_received(0) == s.figure.data.split_count);
    CHECK(d.splits_received(1) == s.leg.data.split_count);
  }
  CHECK(orders[1] != orders[2]);
}

TEST_CASE("crc32 matches the zlib/PNG check values", "[plod]") {
  const char* check = "123456789";
  CHECK(crc32(reinterpret_cast<const uint8_t*>(check), 9) == 0xCBF43926u);
  CHECK(crc32(nullptr, 0) == 0u);
  // Any split of the input gives the same CRC as one call (chained through `crc`).
  std::vector<uint8_t> bytes(1000);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t(i * 131 + 7);
  const uint32_t whole = crc32(bytes.data(), bytes.size());
  for (size_t cut : {size_t(1), size_t(7), size_t(8), size_t(513)})
    CHECK(crc32(bytes.data() + cut, bytes.size() - cut, crc32(bytes.data(), cut)) == whole);
  // The bytewise definition.
  uint32_t c = ~0u;
  for (uint8_t b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  CHECK(~c == whole);
}

TEST_CASE("plod: the decoded mesh is within the stated quantization of the baked one", "[plod]") {
  const Stream& s = stream();
  PlodDecoder d;
  REQUIRE(d.feed(s.bytes.data(), s.bytes.size()) == Status::kOk);
  double worst_angle = 0;
  for (uint32_t m = 0; m < 2; ++m) {
    CAPTURE(m);
    const ProgressiveMeshData& a = *s.meshes[m].data;
    const ProgressiveMeshView v = d.view(m);
    const PlodMeshInfo& info = d.mesh_info(m);
    const PlodVertexCode& code = info.vertex_code;
    const uint32_t stride = a.float_stride, slots = a.influence_count;
    REQUIRE(code.position_bits == 14);
    REQUIRE(code.weight_bits == 12);
    REQUIRE(code.step > 0);
    const auto check = [&](span<const float> got, const std::vector<float>& want) {
      REQUIRE(got.size() == want.size());
      for (size_t r = 0; r * stride < want.size(); ++r) {
        const float* g = &got[r * stride];
        const float* w = &want[r * stride];
        for (int k = 0; k < 3; ++k) REQUIRE(std::fabs(double(g[k]) - double(w[k])) <= 0.5 * double(code.step) * (1 + 1e-4));
        uint32_t c = 3;
        for (size_t at = 0; at < a.layout.size(); ++at) {
          const VertexAttribute& attr = a.layout[at];
          const PlodAttributeCode& ac = code.attributes[at];
          if (ac.encoding == PlodEncoding::kOctahedral) {
            const double len = std::sqrt(double(w[c]) * w[c] + double(w[c + 1]) * w[c + 1] + double(w[c + 2]) * w[c + 2]);
            const double dot = (double(g[c]) * w[c] + double(g[c + 1]) * w[c + 1] + double(g[c + 2]) * w[c + 2]) / len;
            worst_angle = std::max(worst_angle, std::acos(std::min(1.0, dot)));
          } else if (ac.encoding == PlodEncoding::kGrid) {
            for (uint32_t k = 0; k < attr.component_count; ++k)
              REQUIRE(std::fabs(double(g[c + k]) - double(w[c + k])) <= 0.5 * double(ac.step[k]) * (1 + 1e-4) + 1e-7);
          }
          c += attr.component_count;
        }
      }
    };
    check(v.vertex_floats, a.vertex_floats);
    check(v.update_fine_floats, a.update_fine_floats);
    // Weights: within one step of 12 bits of the normalized weight.
    for (size_t r = 0; slots && r * slots < a.vertex_weights.size(); ++r) {
      double sum = 0;
      for (uint32_t k = 0; k < slots; ++k) sum += a.vertex_weights[r * slots + k];
      for (uint32_t k = 0; k < slots; ++k)
        REQUIRE(std::fabs(double(v.vertex_weights[r * slots + k]) - a.vertex_weights[r * slots + k] / sum) <= 1.0 / 4095);
    }
    // The static leg: the error is the position grid's alone, at most half the cell's diagonal.
    if (slots == 0) {
      CHECK(info.quantization_error <= 0.5 * std::sqrt(3.0) * double(code.step) * (1 + 1e-5));
      CHECK(info.quantization_error >= 0.1 * double(code.step));
    }
  }
  // 10-bit octahedral normals: the grid's cells are 1/511 of the octahedron's half side, which
  // maps to at most about 0.2 degrees.
  CHECK(worst_angle > 0);
  CHECK(worst_angle * 180 / 3.14159265358979 < 0.2);
}

TEST_CASE("plod: corners and triangles given whole decode as those named in rings", "[plod]") {
  const Stream& s = stream();
  PlodWriteOptions options;
  options.chunk_bytes = 2048;
  options.ring_connectivity = false;
  std::vector<uint8_t> bytes;
  REQUIRE(write_plod(s.skins, s.meshes, options, &bytes, nullptr) == Status::kOk);
  CHECK(bytes.size() > s.bytes.size());  // naming them in rings is what saves those bytes
  PlodDecoder d;
  REQUIRE(d.feed(bytes.data(), bytes.size()) == Status::kOk);
  REQUIRE(d.complete());
  for (uint32_t m = 0; m < 2; ++m) {
    check_equal(d.view(m), as_decoded(s.meshes, m));
  }
}
