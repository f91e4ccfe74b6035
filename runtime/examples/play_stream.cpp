// SPDX-License-Identifier: MIT
// An engine's use of the playback library alone (no tinygltf, Embree or TBB): read a .plod
// stream in network-sized pieces, refine a mesh as chunks arrive, pick a level per instance from
// the camera, move to it incrementally, and get geomorph start data for the transition.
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

  // 1. Stream: feed bytes as they arrive; draw mesh 0 as soon as its base is in.
  PlodDecoder decoder;
  uint32_t shown = 0;
  for (size_t at = 0; at < file.size(); at += piece) {
    if (decoder.feed(file.data() + at, std::min(piece, file.size() - at)) != Status::kOk) {
      std::fprintf(stderr, "play_stream: %s (mesh kept at %u splits)\n", decoder.message().c_str(),
                   decoder.splits_received(0));
      return 1;
    }
    if (decoder.mesh_ready(0) && decoder.splits_received(0) != shown) {
      shown = decoder.splits_received(0);
      std::printf("%8zu bytes: mesh 0 refined to %u of %u splits\n", std::min(at + piece, file.size()), shown,
                  decoder.mesh_info(0).split_count);
    }
  }
  if (!decoder.complete() || !decoder.mesh_ready(0)) {
    std::fprintf(stderr, "play_stream: the stream ended early\n");
    return 1;
  }

  // 2. Playback: buffers sized once, from the view; then only incremental updates.
  const ProgressiveMeshView view = decoder.view(0);
  std::vector<uint32_t> indices(view.index_buffer_size());
  std::vector<float> floats(view.float_buffer_size()), weights(view.influence_buffer_size());
  std::vector<uint16_t> joints(view.influence_buffer_size());
  ProgressivePlayback playback;
  if (playback.reset(view, {indices, floats, joints, weights}) != Status::kOk) return 1;

  // 3. LOD selection: the measured error table, a camera, one pixel of error allowed.
  const std::vector<LevelError>& levels = decoder.mesh_info(0).levels;
  const LodCamera camera{0.9f, 1080.0f};
  uint32_t current = 0;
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
