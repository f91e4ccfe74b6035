// SPDX-License-Identifier: MIT
// An engine's use of the playback library alone (no tinygltf, Embree or TBB): read a .plod
// stream in network-sized pieces, play a mesh while its chunks arrive (extended, never replayed),
// pick a level from the camera among the splits received, move to it incrementally, and get
// geomorph start data for the transition.
//
//   play_stream FILE.plod [piece_bytes=16384]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "poselod/playback.h"

using namespace poselod;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: play_stream FILE.plod [piece_bytes]\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t piece = argc > 2 ? size_t(std::atol(argv[2])) : 16384;
  if (file.empty() || piece == 0) {
    std::fprintf(stderr, "play_stream: cannot read '%s'\n", argv[1]);
    return 1;
  }

  // 1. Stream and play at once: feed bytes as they arrive; draw mesh 0 as soon as its base is in,
  // take each new chunk's splits without a reset (extend), and choose the level among the splits
  // that have arrived (available_levels) for a camera coming closer as the bytes come in.
  PlodDecoder decoder;
  ProgressivePlayback playback;
  std::vector<uint32_t> indices;
  std::vector<float> floats, weights;
  std::vector<uint16_t> joints;
  const LodCamera camera{0.9f, 1080.0f};
  uint32_t shown = 0;
  for (size_t at = 0; at < file.size(); at += piece) {
    if (decoder.feed(file.data() + at, std::min(piece, file.size() - at)) != Status::kOk) {
      std::fprintf(stderr, "play_stream: %s (mesh kept at %u splits)\n", decoder.message().c_str(),
                   decoder.splits_received(0));
      return 1;
    }
    if (!decoder.mesh_ready(0)) continue;
    const ProgressiveMeshView view = decoder.view(0);
    if (!playback.ready()) {  // buffers sized once, from the view's full-detail counts
      indices.resize(view.index_buffer_size());
      floats.resize(view.float_buffer_size());
      weights.resize(view.influence_buffer_size());
      joints.resize(view.influence_buffer_size());
      if (playback.reset(view, {indices, floats, joints, weights}) != Status::kOk) return 1;
    } else if (playback.extend(view) != Status::kOk) {  // O(new splits), no replay
      std::fprintf(stderr, "play_stream: %s\n", playback.message());
      return 1;
    }
    const float distance = 40.0f * float(file.size() - at) / float(file.size()) + 1.0f;
    playback.set_split_count(
        select_splits(decoder.available_levels(0), allowed_error(distance, camera, 1.0f), playback.split_count(), 0.1f));
    if (decoder.splits_received(0) != shown) {
      shown = decoder.splits_received(0);
      std::printf("%8zu bytes: %u of %u splits in, drawing %u at distance %.1f\n", std::min(at + piece, file.size()),
                  shown, decoder.mesh_info(0).split_count, playback.split_count(), double(distance));
    }
  }
  // 2. The end of the input: a stream cut short is an error that names what is missing.
  if (decoder.finish() != Status::kOk || !playback.ready()) {
    std::fflush(stdout);  // what was drawn, then why it stops
    std::fprintf(stderr, "play_stream: %s\n", decoder.finish() != Status::kOk ? decoder.message().c_str() : "no mesh");
    return 1;
  }
  const ProgressiveMeshView view = decoder.view(0);

  // 3. LOD selection: the measured error table, a camera, one pixel of error allowed.
  const std::vector<LevelError>& levels = decoder.mesh_info(0).levels;
  uint32_t current = playback.split_count();
  for (float distance : {40.0f, 10.0f, 3.0f, 1.0f, 3.0f, 10.0f}) {
    const uint32_t target = select_splits(levels, allowed_error(distance, camera, 1.0f), current, 0.1f);
    const uint32_t from = playback.split_count();
    playback.set_split_count(target);
    current = playback.split_count();
    std::printf("distance %5.1f: %u splits, %u triangles, %u vertices", double(distance), current,
                playback.triangle_count(), playback.vertex_count());
    if (current > from) {
      // 4. Geomorph: where each vertex of the new level starts, to blend over a few frames.
      std::vector<uint32_t> target_vertex(playback.vertex_count());
      std::vector<float> start(size_t(playback.vertex_count()) * view.float_stride);
      if (playback.geomorph(from, {target_vertex, start, {}, {}}) != Status::kOk) return 1;
      std::printf(", morphing from %u splits", from);
    }
    std::printf("\n");
  }
  return 0;
}
