// SPDX-License-Identifier: MIT
#pragma once

// Progressive mesh (Hoppe 1996): a base mesh and vertex splits in coarse-to-fine order, laid out
// so that every level is prefixes of caller-owned buffers (Melax 1998 collapse map):
//  - vertices: the base vertices first, then the vertices each split adds, in split order; a
//    level with s splits uses the first vertex_prefix(s) vertices;
//  - triangles: one region of the index buffer per material (`material_offsets`, in triangles);
//    inside a region the base triangles come first, then the triangles each split adds, so a
//    level draws, per material, the first material_triangles(s, m) triangles of its region.
// A split adds its vertices and triangles at the ends of those prefixes, moves some corners from
// a coarse vertex back to a fine one, and (optimal placement only) changes the data of some
// vertices that survive the collapse. Undoing it applies the same edits backwards.
//
// Vertex data is `float_stride` floats per vertex (position xyz first, then the attribute
// streams described by the producer) and `influence_count` (0, 4 or 8) skin influence slots
// (uint16 joint, float weight). With subset placement no split changes vertex data, so one
// vertex buffer serves every level and `update_*` spans are empty.
//
// ProgressiveMeshView is a non-owning view of validated arrays (from ProgressiveMeshBuilder or a
// decoded stream); validate() checks every count, index and offset so playback never reads or
// writes out of bounds. ProgressivePlayback moves between levels incrementally: the work is
// proportional to the number of splits between the two levels, not to the mesh. Neither
// allocates nor uses threads; both are usable without the offline layer.

#include <cstddef>
#include <cstdint>

#include "poselod/base/span.h"
#include "poselod/base/status.h"

namespace poselod {

struct ProgressiveMeshView {
  uint32_t vertex_count = 0;       // at full detail
  uint32_t base_vertex_count = 0;
  uint32_t material_count = 0;
  uint32_t split_count = 0;        // splits available (a stream being decoded may have fewer so far)
  uint32_t float_stride = 3;       // floats per vertex (xyz first)
  uint32_t influence_count = 0;    // 0, 4 or 8
  uint32_t joint_count = 0;        // joints in the skin: every joint index is below it (>= 1 with influences)

  span<const uint32_t> material_offsets;      // material_count + 1, in triangles; last = triangle count
  span<const uint32_t> base_triangle_counts;  // material_count
  span<const uint32_t> base_indices;          // 3 per base triangle, material by material, region order

  // Vertex data as each vertex enters the mesh (base vertices: their base-level data).
  span<const float> vertex_floats;     // vertex_count * float_stride
  span<const uint16_t> vertex_joints;  // vertex_count * influence_count
  span<const float> vertex_weights;    // vertex_count * influence_count

  // Per split s (CSR: entries [offsets[s], offsets[s+1])):
  span<const uint32_t> split_vertex_offsets;    // split_count + 1; vertices added = difference
  span<const uint32_t> vertex_parent;           // per added vertex (in order): the vertex it merges
                                                // into when its split is undone
  span<const uint32_t> split_triangle_offsets;  // split_count + 1, into the added_* arrays
  span<const uint32_t> added_triangle_slots;    // global triangle slot (region offset + index)
  span<const uint32_t> added_triangle_indices;  // 3 per added triangle, at the finer level
  span<const uint32_t> split_corner_offsets;    // split_count + 1, into the corner_* arrays
  span<const uint32_t> corner_index;            // position in the index buffer (slot * 3 + corner)
  span<const uint32_t> corner_coarse;           // vertex before the split
  span<const uint32_t> corner_fine;             // vertex after the split
  span<const uint32_t> split_update_offsets;    // split_count + 1, into the update_* arrays
  span<const uint32_t> update_vertex;
  span<const float> update_coarse_floats, update_fine_floats;      // float_stride each
  span<const uint16_t> update_coarse_joints, update_fine_joints;   // influence_count each
  span<const float> update_coarse_weights, update_fine_weights;    // influence_count each
  span<const float> split_error;  // split_count: error of the level before split s (model units),
                                  // non-increasing with s; the full mesh has error 0

  // Triangles at full detail: material_offsets[material_count] (0 if material_offsets does not
  // have that entry).
  uint32_t triangle_count() const {
    return material_count < material_offsets.size() ? material_offsets[material_count] : 0;
  }
  uint32_t base_triangle_count() const;

  // Level lookups (binary searches, O(log splits)); split counts are clamped to split_count.
  // Meant for a view that validates; on any other (a default-constructed one included) they stay
  // inside the arrays, clamping to what the arrays hold, and return 0 when there is nothing.
  uint32_t splits_for_triangles(uint32_t triangle_count) const;  // most splits with <= that many
  uint32_t splits_for_vertices(uint32_t vertices) const;         // most splits with <= that many
  uint32_t splits_for_error(float error) const;                  // fewest splits with error <= it
  uint32_t triangles_at(uint32_t splits) const;
  float error_at(uint32_t splits) const;  // 0 at full detail

  // Buffer sizes a playback needs (elements), known before any level is played.
  size_t index_buffer_size() const { return size_t(triangle_count()) * 3; }
  size_t float_buffer_size() const { return size_t(vertex_count) * float_stride; }
  size_t influence_buffer_size() const { return size_t(vertex_count) * influence_count; }

  // Fails with kCorruptData if a size, offset or index is inconsistent or out of range, an array
  // has elements but no data (a null pointer), a CSR is not non-decreasing, a split adds a
  // triangle slot out of order or a vertex not at the end of the prefix, a joint index is not
  // below joint_count, a float or weight is not finite, or an error is not finite and
  // non-increasing. It checks bounds, so playback never reads or writes out of bounds; that each
  // corner_coarse and update_coarse_* equals the data the level before the split holds is the
  // producer's guarantee (build_progressive_mesh and PlodDecoder, which reconstructs them, give
  // it). Any view may be validated, a default-constructed one included (it fails).
  Status validate() const;

  // The checks validate() makes on everything but the splits.
  Status validate_base() const;
  // The per-split checks for splits [begin, end), given per material the triangle count before
  // `begin` (updated to the count after `end`). Lets a decoder check each new chunk in O(chunk):
  // meant for a view whose validate_base() passed. Whatever the view, it reads only inside its
  // arrays: it fails with kCorruptData if the array sizes disagree with the counts (checked in
  // O(1)), an offset of the splits in [begin, end) decreases or points past its array, or
  // begin > end or end > split_count. Fails with kInvalidArgument, touching nothing, if
  // `material_counts` is null. Precondition: `material_counts` holds material_count entries.
  Status validate_splits(uint32_t begin, uint32_t end, uint32_t* material_counts) const;
};

// Caller-owned buffers a geomorph writes, each for the current level's vertex_count() vertices
// (floats, joints and weights may be empty).
struct GeomorphBuffers {
  span<uint32_t> target;   // 1 per vertex
  span<float> floats;      // float_stride per vertex
  span<uint16_t> joints;   // influence_count per vertex
  span<float> weights;     // influence_count per vertex
};

// Caller-owned buffers a playback writes.
struct PlaybackBuffers {
  span<uint32_t> indices;   // triangle_count() * 3
  span<float> floats;       // vertex_count * float_stride (may be empty: indices only)
  span<uint16_t> joints;    // vertex_count * influence_count (may be empty)
  span<float> weights;      // vertex_count * influence_count (may be empty)
};

// Every call is safe on any playback: a default-constructed one, or one whose last reset() failed,
// is empty (no mesh: every count 0, level changes do nothing, geomorphs fail). Calls that can fail
// return a Status and change nothing when they do; the others clamp their arguments. Not
// thread-safe for a call that changes the level; the const calls may run concurrently.
class ProgressivePlayback {
 public:
  // Writes the base level into `buffers` (indices and, when given, vertex data). Keeps pointers to
  // the view's arrays and the buffers: both must outlive the playback (or the next reset()).
  // Fails with kInvalidArgument (message() says why) if the view does not validate, a buffer is
  // too small (indices below triangle_count() * 3 entries; floats, joints or weights non-empty
  // but below vertex_count * float_stride or vertex_count * influence_count), or a buffer has a
  // size but no data. On failure nothing is written and the playback is empty.
  Status reset(const ProgressiveMeshView& view, const PlaybackBuffers& buffers);

  // Takes the splits that arrived since (a stream being decoded: PlodDecoder::view after more
  // feed() calls) without replaying anything. `view` must extend the view being played: the same
  // counts but split_count, the same base arrays (same data and sizes), and split arrays that
  // start at the same data and are at least as long, which a decoder's later view of the same
  // mesh is (plod_decoder.h). Only the new splits are checked (validate_splits), so the cost is
  // proportional to them; the level and the buffers stay as they are. Fails with
  // kInvalidArgument (message() says why), changing nothing, on an empty playback, if `view` is
  // not such an extension (fewer splits, another mesh's or another storage's arrays) or if its
  // new splits do not validate.
  Status extend(const ProgressiveMeshView& view);

  // False before the first successful reset() and after a failed one.
  bool ready() const { return ready_; }
  // Why the last reset() or extend() failed: a static string, empty before any and after a
  // successful one.
  const char* message() const { return message_; }

  // Moves to `split_count` splits (clamped to the view's splits), incrementally: one pass over the
  // concatenated lists of the splits crossed, O(what they change), block copies for the vertices
  // and (with one material) the triangles they add. On an empty playback it does nothing (the
  // view has no splits: the count clamps to 0).
  void set_split_count(uint32_t split_count);

  // The current level: 0 each on an empty playback.
  uint32_t split_count() const { return splits_; }
  uint32_t vertex_count() const { return vertices_; }
  uint32_t triangle_count() const { return triangles_; }
  // Triangles of material m at the current level: draw indices [offset*3, offset*3 + count*3).
  // 0 for a material the view does not have (and on an empty playback).
  uint32_t material_triangle_count(uint32_t material) const;

  // The view's level lookups (ProgressiveMeshView), for the view being played; 0 on an empty
  // playback.
  uint32_t splits_for_triangles(uint32_t triangle_count) const { return view_.splits_for_triangles(triangle_count); }
  uint32_t splits_for_vertices(uint32_t vertex_count) const { return view_.splits_for_vertices(vertex_count); }
  uint32_t splits_for_error(float error) const { return view_.splits_for_error(error); }
  uint32_t triangles_at(uint32_t split_count) const { return view_.triangles_at(split_count); }
  float error_at(uint32_t split_count) const { return view_.error_at(split_count); }

  // Geomorph targets for a transition from level `coarse` (fewer splits; clamped to the current
  // level) to the current level: for every vertex v of the current level, out_target[v] is the
  // index of the vertex it merges into at level `coarse`, so an engine can blend position(v) ->
  // position(out_target[v]). Writes the first vertex_count() entries of `out_target` (it may be
  // longer). Work proportional to the splits in between. Fails with kInvalidArgument, writing
  // nothing, on an empty playback or if `out_target` holds fewer than vertex_count() entries (or
  // has a size but no data).
  Status geomorph_targets(uint32_t coarse, span<uint32_t> out_target) const;

  // Geomorph start data for a transition from level `coarse` to the current level: for every
  // vertex v of the current level, target[v] as above and, in floats/joints/weights, the data
  // that target vertex has at level `coarse` (with optimal placement a survivor's data differs
  // between levels, so the target's current data would be wrong). Blend from these to the
  // current vertex data over a few frames; for skinned meshes skin both ends with their own
  // influences and blend the posed positions. Reads only the view, so it works whatever the
  // playback buffers hold. Work: O(vertices * stride + vertex updates before `coarse`).
  // `out.target` is required; floats, joints and weights may each be empty (not written), else
  // they must hold vertex_count() vertices (joints and weights are not written when the view has
  // no influences). Fails with kInvalidArgument, writing nothing, on an empty playback or if a
  // buffer is too small or has a size but no data.
  Status geomorph(uint32_t coarse, const GeomorphBuffers& out) const;

 private:
  void apply_splits(uint32_t begin, uint32_t end);  // splits [begin, end), fine-ward
  void undo_splits(uint32_t begin, uint32_t end);   // the same, coarse-ward
  void write_vertex(uint32_t v, const float* floats, const uint16_t* joints, const float* weights);

  ProgressiveMeshView view_;
  PlaybackBuffers buffers_;
  bool ready_ = false;
  const char* message_ = "";
  uint32_t splits_ = 0;
  uint32_t vertices_ = 0;
  uint32_t triangles_ = 0;
  static constexpr uint32_t kMaxMaterials = 256;
  uint32_t material_counts_[kMaxMaterials] = {};
  uint32_t view_counts_[kMaxMaterials] = {};  // per material, the triangles with all the view's splits
};

}  // namespace poselod
