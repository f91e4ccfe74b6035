// SPDX-License-Identifier: MIT
#pragma once

// The playback library in one include: what an engine links (poselod::playback) to stream,
// play back and choose levels of the meshes `poselod bake --stream` writes. No oneTBB, no
// allocation per call; every call works or returns a Status.
//
//   PlodDecoder decoder;                                  // one per stream
//   decoder.feed(bytes, n);                               // as bytes arrive, any piece size
//   if (decoder.mesh_ready(m)) {                          // the base mesh is in: draw it
//     ProgressiveMeshView view = decoder.view(m);         // refines as more chunks arrive
//     if (!playback.ready())  // index, float, joint and weight buffers of view.*_buffer_size(), once:
//       playback.reset(view, {indices, floats, joints, weights});
//     else
//       playback.extend(view);                            // the new splits only, no replay
//   }
//   float allowed = allowed_error(distance, camera, 1.0f);             // 1 pixel on screen
//   playback.set_split_count(select_splits(decoder.available_levels(m), allowed, current, 0.1f));
//   playback.geomorph(from_splits, {target, start, {}, {}});          // optional: blend in
//   ...
//   decoder.finish();  // at the end of the input: a stream cut short is an error naming what is missing
//
// Draw material k's first playback.material_triangle_count(k) triangles from its region of the
// index buffer (view.material_offsets[k], in triangles) and the first vertex_count() vertices.
// Choose levels with the measured LevelError table of the mesh (PlodMeshInfo::levels, the
// two-sided Hausdorff distance over sampled poses; available_levels() is that table cut at the
// splits received, so selection never asks for one that has not arrived);
// ProgressiveMeshView::split_error is the simplifier's running estimate per split, finer-grained
// but not a measured bound.
// The whole engine side, with error handling: runtime/examples/play_stream.cpp.

#include "poselod/playback/lod_select.h"
#include "poselod/playback/plod_decoder.h"
#include "poselod/playback/progressive_mesh.h"
