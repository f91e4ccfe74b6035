// SPDX-License-Identifier: MIT
// Progressive meshes: Hoppe, "Progressive meshes" (SIGGRAPH 1996); prefix-ordered buffers after
// Melax, "A simple, fast, and effective polygon reduction algorithm" (Game Developer, 1998).
#include "poselod/playback/progressive_mesh.h"

#include <cmath>
#include <cstring>

namespace poselod {
namespace {

bool joints_ok(const uint16_t* joints, size_t count, uint32_t joint_count) {
  for (size_t i = 0; i < count; ++i)
    if (joints[i] >= joint_count) return false;
  return true;
}

bool finite(const float* values, size_t count) {
  for (size_t i = 0; i < count; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

bool csr_ok(span<const uint32_t> offsets, uint32_t splits, size_t entries) {
  if (offsets.size() != size_t(splits) + 1 || offsets[0] != 0 || offsets[splits] != entries) return false;
  for (uint32_t s = 0; s < splits; ++s)
    if (offsets[s] > offsets[s + 1]) return false;
  return true;
}

// Material whose region holds `slot` (regions are non-empty ranges in order).
uint32_t material_of(span<const uint32_t> offsets, uint32_t material_count, uint32_t slot) {
  uint32_t lo = 0, hi = material_count;
  while (hi - lo > 1) {
    const uint32_t mid = (lo + hi) / 2;
    if (offsets[mid] <= slot)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

// Largest s with offsets[s] <= value, for a non-decreasing CSR offset array starting at 0.
uint32_t last_at_most(span<const uint32_t> offsets, uint32_t value) {
  uint32_t lo = 0, hi = uint32_t(offsets.size()) - 1;
  while (lo < hi) {
    const uint32_t mid = lo + (hi - lo + 1) / 2;
    if (offsets[mid] <= value)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

// Null data behind a non-empty span.
template <class T>
bool missing(span<const T> s) {
  return s.data() == nullptr && !s.empty();
}

// The O(1) checks: counts in range, array sizes consistent with the counts and with the last
// offset of each CSR (the CSRs' entries themselves are not read beyond the last), no null data.
bool shape_ok(const ProgressiveMeshView& v) {
  if (v.material_count == 0 || v.material_count > 256) return false;
  if (v.influence_count != 0 && v.influence_count != 4 && v.influence_count != 8) return false;
  if (v.influence_count != 0 && v.joint_count == 0) return false;
  if (v.float_stride < 3 || v.float_stride > 256) return false;
  if (v.base_vertex_count > v.vertex_count) return false;
  if (missing(v.material_offsets) || missing(v.base_triangle_counts) || missing(v.base_indices) ||
      missing(v.vertex_floats) || missing(v.vertex_joints) || missing(v.vertex_weights) ||
      missing(v.split_vertex_offsets) || missing(v.vertex_parent) || missing(v.split_triangle_offsets) ||
      missing(v.added_triangle_slots) || missing(v.added_triangle_indices) || missing(v.split_corner_offsets) ||
      missing(v.corner_index) || missing(v.corner_coarse) || missing(v.corner_fine) || missing(v.split_update_offsets) ||
      missing(v.update_vertex) || missing(v.update_coarse_floats) || missing(v.update_fine_floats) ||
      missing(v.update_coarse_joints) || missing(v.update_fine_joints) || missing(v.update_coarse_weights) ||
      missing(v.update_fine_weights) || missing(v.split_error))
    return false;
  if (v.material_offsets.size() != size_t(v.material_count) + 1 || v.base_triangle_counts.size() != v.material_count)
    return false;
  if (uint64_t(v.material_offsets[v.material_count]) * 3 > 0xffffffffull) return false;
  if (v.vertex_floats.size() != uint64_t(v.vertex_count) * v.float_stride) return false;
  const uint64_t slots = uint64_t(v.vertex_count) * v.influence_count;
  if (v.vertex_joints.size() != slots || v.vertex_weights.size() != slots) return false;
  const size_t offsets = size_t(v.split_count) + 1;
  if (v.split_vertex_offsets.size() != offsets || v.split_triangle_offsets.size() != offsets ||
      v.split_corner_offsets.size() != offsets || v.split_update_offsets.size() != offsets)
    return false;
  if (v.split_vertex_offsets[v.split_count] != v.vertex_parent.size() ||
      v.split_triangle_offsets[v.split_count] != v.added_triangle_slots.size() ||
      v.split_corner_offsets[v.split_count] != v.corner_index.size() ||
      v.split_update_offsets[v.split_count] != v.update_vertex.size())
    return false;
  if (uint64_t(v.base_vertex_count) + v.vertex_parent.size() > v.vertex_count) return false;
  if (v.added_triangle_indices.size() != v.added_triangle_slots.size() * 3) return false;
  if (v.corner_coarse.size() != v.corner_index.size() || v.corner_fine.size() != v.corner_index.size()) return false;
  const uint64_t updates = v.update_vertex.size();
  if (v.update_coarse_floats.size() != updates * v.float_stride || v.update_fine_floats.size() != updates * v.float_stride)
    return false;
  if (v.update_coarse_joints.size() != updates * v.influence_count ||
      v.update_fine_joints.size() != updates * v.influence_count)
    return false;
  if (v.update_coarse_weights.size() != updates * v.influence_count ||
      v.update_fine_weights.size() != updates * v.influence_count)
    return false;
  return v.split_error.size() == v.split_count;
}

}  // namespace

uint32_t ProgressiveMeshView::base_triangle_count() const {
  uint32_t n = 0;
  for (uint32_t c : base_triangle_counts) n += c;
  return n;
}

Status ProgressiveMeshView::validate_base() const {
  const Status bad = Status::kCorruptData;
  if (!shape_ok(*this)) return bad;
  if (material_offsets[0] != 0) return bad;
  for (uint32_t m = 0; m < material_count; ++m)
    if (material_offsets[m] > material_offsets[m + 1]) return bad;
  uint64_t base_triangles = 0;
  for (uint32_t m = 0; m < material_count; ++m) {
    if (base_triangle_counts[m] > material_offsets[m + 1] - material_offsets[m]) return bad;
    base_triangles += base_triangle_counts[m];
  }
  if (base_indices.size() != base_triangles * 3) return bad;
  for (uint32_t i : base_indices)
    if (i >= base_vertex_count) return bad;
  // Vertex data of vertices not yet received is not checked here (validate_splits does).
  if (!finite(vertex_floats.data(), size_t(base_vertex_count) * float_stride) ||
      !finite(vertex_weights.data(), size_t(base_vertex_count) * influence_count) ||
      !joints_ok(vertex_joints.data(), size_t(base_vertex_count) * influence_count, joint_count))
    return bad;

  const uint32_t n = split_count;
  if (!csr_ok(split_vertex_offsets, n, vertex_parent.size())) return bad;
  if (!csr_ok(split_triangle_offsets, n, added_triangle_slots.size())) return bad;
  if (!csr_ok(split_corner_offsets, n, corner_index.size())) return bad;
  if (!csr_ok(split_update_offsets, n, update_vertex.size())) return bad;
  return Status::kOk;
}

Status ProgressiveMeshView::validate_splits(uint32_t begin, uint32_t end, uint32_t* counts) const {
  if (counts == nullptr) return Status::kInvalidArgument;
  const Status bad = Status::kCorruptData;
  if (begin > end || end > split_count || !shape_ok(*this)) return bad;
  const uint32_t triangles = material_offsets[material_count];
  for (uint32_t s = begin; s < end; ++s) {
    // The split's lists: non-decreasing offsets that end inside their arrays.
    if (split_vertex_offsets[s] > split_vertex_offsets[s + 1] || split_vertex_offsets[s + 1] > vertex_parent.size() ||
        split_triangle_offsets[s] > split_triangle_offsets[s + 1] ||
        split_triangle_offsets[s + 1] > added_triangle_slots.size() ||
        split_corner_offsets[s] > split_corner_offsets[s + 1] || split_corner_offsets[s + 1] > corner_index.size() ||
        split_update_offsets[s] > split_update_offsets[s + 1] || split_update_offsets[s + 1] > update_vertex.size())
      return bad;
    if (!std::isfinite(split_error[s]) || split_error[s] < 0) return bad;
    if (s > 0 && split_error[s] > split_error[s - 1]) return bad;
    const uint32_t before = base_vertex_count + split_vertex_offsets[s];
    const uint32_t after = base_vertex_count + split_vertex_offsets[s + 1];
    for (uint32_t k = split_vertex_offsets[s]; k < split_vertex_offsets[s + 1]; ++k) {
      if (vertex_parent[k] >= before) return bad;
      const size_t v = size_t(base_vertex_count) + k;
      if (!finite(&vertex_floats[v * float_stride], float_stride) ||
          !finite(vertex_weights.data() + v * influence_count, influence_count) ||
          !joints_ok(vertex_joints.data() + v * influence_count, influence_count, joint_count))
        return bad;
    }
    for (uint32_t k = split_triangle_offsets[s]; k < split_triangle_offsets[s + 1]; ++k) {
      const uint32_t slot = added_triangle_slots[k];
      if (slot >= triangles) return bad;
      const uint32_t m = material_of(material_offsets, material_count, slot);
      if (slot != material_offsets[m] + counts[m] || slot >= material_offsets[m + 1]) return bad;
      ++counts[m];
      for (int c = 0; c < 3; ++c)
        if (added_triangle_indices[size_t(k) * 3 + size_t(c)] >= after) return bad;
    }
    for (uint32_t k = split_corner_offsets[s]; k < split_corner_offsets[s + 1]; ++k) {
      const uint32_t slot = corner_index[k] / 3;
      if (slot >= triangles) return bad;
      const uint32_t m = material_of(material_offsets, material_count, slot);
      if (slot >= material_offsets[m] + counts[m]) return bad;  // not alive after the split
      if (corner_coarse[k] >= before || corner_fine[k] >= after) return bad;
    }
    for (uint32_t k = split_update_offsets[s]; k < split_update_offsets[s + 1]; ++k) {
      if (update_vertex[k] >= before) return bad;
      const size_t f = size_t(k) * float_stride, j = size_t(k) * influence_count;
      if (!finite(&update_coarse_floats[f], float_stride) || !finite(&update_fine_floats[f], float_stride) ||
          !finite(update_coarse_weights.data() + j, influence_count) ||
          !finite(update_fine_weights.data() + j, influence_count) ||
          !joints_ok(update_coarse_joints.data() + j, influence_count, joint_count) ||
          !joints_ok(update_fine_joints.data() + j, influence_count, joint_count))
        return bad;
    }
  }
  return Status::kOk;
}

Status ProgressiveMeshView::validate() const {
  if (Status s = validate_base(); s != Status::kOk) return s;
  uint32_t counts[256];
  for (uint32_t m = 0; m < material_count; ++m) counts[m] = base_triangle_counts[m];
  return validate_splits(0, split_count, counts);
}

namespace {

// Why `buffers` cannot take `view`'s levels, or null if they can.
const char* buffers_problem(const ProgressiveMeshView& view, const PlaybackBuffers& buffers) {
  if (missing<uint32_t>(buffers.indices) || missing<float>(buffers.floats) || missing<uint16_t>(buffers.joints) ||
      missing<float>(buffers.weights))
    return "a playback buffer has a size but no data";
  if (buffers.indices.size() < view.index_buffer_size()) return "index buffer smaller than triangle_count() * 3";
  if (!buffers.floats.empty() && buffers.floats.size() < view.float_buffer_size())
    return "float buffer smaller than vertex_count * float_stride";
  if (!buffers.joints.empty() && buffers.joints.size() < view.influence_buffer_size())
    return "joint buffer smaller than vertex_count * influence_count";
  if (!buffers.weights.empty() && buffers.weights.size() < view.influence_buffer_size())
    return "weight buffer smaller than vertex_count * influence_count";
  return nullptr;
}

}  // namespace

Status ProgressivePlayback::reset(const ProgressiveMeshView& view, const PlaybackBuffers& buffers) {
  *this = ProgressivePlayback();  // empty unless everything checks out
  // validate(), keeping the per-material triangle counts at the view's end for extend().
  bool valid = view.validate_base() == Status::kOk;
  if (valid) {
    for (uint32_t m = 0; m < view.material_count; ++m) view_counts_[m] = view.base_triangle_counts[m];
    valid = view.validate_splits(0, view.split_count, view_counts_) == Status::kOk;
  }
  if (!valid) {  // still empty: view_counts_ is read only by extend(), which needs ready()
    message_ = "the view does not validate";
    return Status::kInvalidArgument;
  }
  if (const char* problem = buffers_problem(view, buffers)) {
    message_ = problem;
    return Status::kInvalidArgument;
  }
  view_ = view;
  buffers_ = buffers;
  ready_ = true;
  vertices_ = view.base_vertex_count;
  size_t src = 0;
  for (uint32_t m = 0; m < view.material_count; ++m) {
    const uint32_t count = view.base_triangle_counts[m];
    if (count > 0)
      std::memcpy(buffers.indices.data() + size_t(view.material_offsets[m]) * 3, view.base_indices.data() + src,
                  size_t(count) * 3 * 4);
    src += size_t(count) * 3;
    material_counts_[m] = count;
    triangles_ += count;
  }
  for (uint32_t v = 0; v < view.base_vertex_count; ++v)
    write_vertex(v, &view.vertex_floats[size_t(v) * view.float_stride],
                 view.influence_count ? &view.vertex_joints[size_t(v) * view.influence_count] : nullptr,
                 view.influence_count ? &view.vertex_weights[size_t(v) * view.influence_count] : nullptr);
  return Status::kOk;
}

namespace {

template <class T>
bool same_array(span<const T> a, span<const T> b) {
  return a.data() == b.data() && a.size() == b.size();
}
template <class T>
bool starts_with(span<const T> longer, span<const T> a) {
  return longer.size() >= a.size() && (a.empty() || longer.data() == a.data());
}

// Why `v` does not extend `w` (progressive_mesh.h, extend), or null if it does.
const char* extension_problem(const ProgressiveMeshView& w, const ProgressiveMeshView& v) {
  if (v.vertex_count != w.vertex_count || v.base_vertex_count != w.base_vertex_count ||
      v.material_count != w.material_count || v.float_stride != w.float_stride ||
      v.influence_count != w.influence_count || v.joint_count != w.joint_count)
    return "the view's counts differ from the view being played";
  if (v.split_count < w.split_count) return "the view has fewer splits than the view being played";
  if (!same_array(v.material_offsets, w.material_offsets) || !same_array(v.base_triangle_counts, w.base_triangle_counts) ||
      !same_array(v.base_indices, w.base_indices) || !same_array(v.vertex_floats, w.vertex_floats) ||
      !same_array(v.vertex_joints, w.vertex_joints) || !same_array(v.vertex_weights, w.vertex_weights))
    return "the view's base arrays are not those of the view being played";
  if (!starts_with(v.split_vertex_offsets, w.split_vertex_offsets) || !starts_with(v.vertex_parent, w.vertex_parent) ||
      !starts_with(v.split_triangle_offsets, w.split_triangle_offsets) ||
      !starts_with(v.added_triangle_slots, w.added_triangle_slots) ||
      !starts_with(v.added_triangle_indices, w.added_triangle_indices) ||
      !starts_with(v.split_corner_offsets, w.split_corner_offsets) || !starts_with(v.corner_index, w.corner_index) ||
      !starts_with(v.corner_coarse, w.corner_coarse) || !starts_with(v.corner_fine, w.corner_fine) ||
      !starts_with(v.split_update_offsets, w.split_update_offsets) || !starts_with(v.update_vertex, w.update_vertex) ||
      !starts_with(v.update_coarse_floats, w.update_coarse_floats) ||
      !starts_with(v.update_fine_floats, w.update_fine_floats) ||
      !starts_with(v.update_coarse_joints, w.update_coarse_joints) ||
      !starts_with(v.update_fine_joints, w.update_fine_joints) ||
      !starts_with(v.update_coarse_weights, w.update_coarse_weights) ||
      !starts_with(v.update_fine_weights, w.update_fine_weights) || !starts_with(v.split_error, w.split_error))
    return "the view's split arrays do not start with those of the view being played";
  return nullptr;
}

}  // namespace

Status ProgressivePlayback::extend(const ProgressiveMeshView& view) {
  if (!ready_) {
    message_ = "extend() on an empty playback (no successful reset())";
    return Status::kInvalidArgument;
  }
  if (const char* problem = extension_problem(view_, view)) {
    message_ = problem;
    return Status::kInvalidArgument;
  }
  uint32_t counts[kMaxMaterials];
  std::memcpy(counts, view_counts_, sizeof(uint32_t) * view.material_count);
  if (view.validate_splits(view_.split_count, view.split_count, counts) != Status::kOk) {
    message_ = "the view's new splits do not validate";
    return Status::kInvalidArgument;
  }
  std::memcpy(view_counts_, counts, sizeof(uint32_t) * view.material_count);
  view_ = view;
  message_ = "";
  return Status::kOk;
}

void ProgressivePlayback::write_vertex(uint32_t v, const float* floats, const uint16_t* joints, const float* weights) {
  if (!buffers_.floats.empty()) std::memcpy(&buffers_.floats[size_t(v) * view_.float_stride], floats, view_.float_stride * 4);
  if (view_.influence_count == 0) return;
  if (!buffers_.joints.empty())
    std::memcpy(&buffers_.joints[size_t(v) * view_.influence_count], joints, view_.influence_count * 2);
  if (!buffers_.weights.empty())
    std::memcpy(&buffers_.weights[size_t(v) * view_.influence_count], weights, view_.influence_count * 4);
}

// Splits [s, e) at once, as one pass over each of their concatenated lists. Equivalent to
// applying them one by one: a split only rewrites corners and vertices that exist after the
// splits before it, never those a later split adds, and each list is walked in split order.
void ProgressivePlayback::apply_splits(uint32_t s, uint32_t e) {
  const ProgressiveMeshView& w = view_;
  const uint32_t stride = w.float_stride, slots = w.influence_count;
  // Added vertices: one contiguous range of the vertex data.
  const uint32_t v0 = w.base_vertex_count + w.split_vertex_offsets[s], v1 = w.base_vertex_count + w.split_vertex_offsets[e];
  if (v1 > v0) {
    if (!buffers_.floats.empty())
      std::memcpy(&buffers_.floats[size_t(v0) * stride], &w.vertex_floats[size_t(v0) * stride], size_t(v1 - v0) * stride * 4);
    if (slots > 0 && !buffers_.joints.empty())
      std::memcpy(&buffers_.joints[size_t(v0) * slots], &w.vertex_joints[size_t(v0) * slots], size_t(v1 - v0) * slots * 2);
    if (slots > 0 && !buffers_.weights.empty())
      std::memcpy(&buffers_.weights[size_t(v0) * slots], &w.vertex_weights[size_t(v0) * slots], size_t(v1 - v0) * slots * 4);
  }
  // Added triangles: with one material their slots follow each other, so one block copy.
  const uint32_t t0 = w.split_triangle_offsets[s], t1 = w.split_triangle_offsets[e];
  if (w.material_count == 1 && t1 > t0) {
    std::memcpy(&buffers_.indices[size_t(w.added_triangle_slots[t0]) * 3], &w.added_triangle_indices[size_t(t0) * 3],
                size_t(t1 - t0) * 12);
    material_counts_[0] += t1 - t0;
    triangles_ += t1 - t0;
  } else {
    for (uint32_t k = t0; k < t1; ++k) {
      const uint32_t slot = w.added_triangle_slots[k];
      std::memcpy(&buffers_.indices[size_t(slot) * 3], &w.added_triangle_indices[size_t(k) * 3], 12);
      ++material_counts_[material_of(w.material_offsets, w.material_count, slot)];
      ++triangles_;
    }
  }
  for (uint32_t k = w.split_corner_offsets[s], end = w.split_corner_offsets[e]; k < end; ++k)
    buffers_.indices[w.corner_index[k]] = w.corner_fine[k];
  for (uint32_t k = w.split_update_offsets[s], end = w.split_update_offsets[e]; k < end; ++k)
    write_vertex(w.update_vertex[k], &w.update_fine_floats[size_t(k) * stride],
                 slots ? &w.update_fine_joints[size_t(k) * slots] : nullptr,
                 slots ? &w.update_fine_weights[size_t(k) * slots] : nullptr);
}

// Undoes splits [s, e), the last first (each list walked backwards).
void ProgressivePlayback::undo_splits(uint32_t s, uint32_t e) {
  const ProgressiveMeshView& w = view_;
  const uint32_t stride = w.float_stride, slots = w.influence_count;
  for (uint32_t k = w.split_update_offsets[e]; k-- > w.split_update_offsets[s];)
    write_vertex(w.update_vertex[k], &w.update_coarse_floats[size_t(k) * stride],
                 slots ? &w.update_coarse_joints[size_t(k) * slots] : nullptr,
                 slots ? &w.update_coarse_weights[size_t(k) * slots] : nullptr);
  for (uint32_t k = w.split_corner_offsets[e]; k-- > w.split_corner_offsets[s];)
    buffers_.indices[w.corner_index[k]] = w.corner_coarse[k];
  const uint32_t t0 = w.split_triangle_offsets[s], t1 = w.split_triangle_offsets[e];
  if (w.material_count == 1) {
    material_counts_[0] -= t1 - t0;
    triangles_ -= t1 - t0;
  } else {
    for (uint32_t k = t1; k-- > t0;) {
      --material_counts_[material_of(w.material_offsets, w.material_count, w.added_triangle_slots[k])];
      --triangles_;
    }
  }
}

void ProgressivePlayback::set_split_count(uint32_t split_count) {
  if (split_count > view_.split_count) split_count = view_.split_count;
  if (split_count > splits_) apply_splits(splits_, split_count);
  if (split_count < splits_) undo_splits(split_count, splits_);
  splits_ = split_count;
  if (ready_) vertices_ = view_.base_vertex_count + view_.split_vertex_offsets[splits_];
}

uint32_t ProgressivePlayback::material_triangle_count(uint32_t material) const {
  return material < view_.material_count ? material_counts_[material] : 0;
}

namespace {

// The offsets of splits [0, split_count] that `offsets` holds (all of them in a view that validates).
span<const uint32_t> level_offsets(span<const uint32_t> offsets, uint32_t split_count) {
  return offsets.subspan(0, offsets.size() <= split_count ? offsets.size() : size_t(split_count) + 1);
}

}  // namespace

uint32_t ProgressiveMeshView::triangles_at(uint32_t splits) const {
  const span<const uint32_t> offsets = level_offsets(split_triangle_offsets, split_count);
  const uint32_t added = offsets.empty() ? 0 : offsets[splits < offsets.size() ? splits : offsets.size() - 1];
  return base_triangle_count() + added;
}

float ProgressiveMeshView::error_at(uint32_t splits) const {
  return splits < split_count && splits < split_error.size() ? split_error[splits] : 0.0f;
}

uint32_t ProgressiveMeshView::splits_for_triangles(uint32_t triangle_count) const {
  const span<const uint32_t> offsets = level_offsets(split_triangle_offsets, split_count);
  const uint32_t base = base_triangle_count();
  return triangle_count <= base || offsets.empty() ? 0 : last_at_most(offsets, triangle_count - base);
}

uint32_t ProgressiveMeshView::splits_for_vertices(uint32_t vertices) const {
  const span<const uint32_t> offsets = level_offsets(split_vertex_offsets, split_count);
  return vertices <= base_vertex_count || offsets.empty() ? 0 : last_at_most(offsets, vertices - base_vertex_count);
}

uint32_t ProgressiveMeshView::splits_for_error(float error) const {
  // Fewest splits s whose level error (split_error[s], 0 at full detail) is <= error.
  uint32_t lo = 0, hi = split_count < split_error.size() ? split_count : uint32_t(split_error.size());
  while (lo < hi) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (split_error[mid] <= error)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

Status ProgressivePlayback::geomorph_targets(uint32_t coarse, span<uint32_t> out_target) const {
  const uint32_t n = vertices_;
  if (!ready_ || out_target.size() < n || out_target.data() == nullptr) return Status::kInvalidArgument;
  if (coarse > splits_) coarse = splits_;
  const uint32_t limit = view_.base_vertex_count + view_.split_vertex_offsets[coarse];
  uint32_t* target = out_target.data();
  for (uint32_t v = 0; v < limit; ++v) target[v] = v;
  for (uint32_t v = limit; v < n; ++v) target[v] = target[view_.vertex_parent[v - view_.base_vertex_count]];  // parent < v
  return Status::kOk;
}

Status ProgressivePlayback::geomorph(uint32_t coarse, const GeomorphBuffers& out) const {
  const uint32_t n = vertices_;
  const ProgressiveMeshView& w = view_;
  const size_t stride = w.float_stride, slots = w.influence_count;
  // Each optional buffer: empty (skipped) or large enough.
  auto usable = [](const auto& buffer, size_t need) { return buffer.empty() || (buffer.size() >= need && buffer.data()); };
  if (!ready_ || !usable(out.floats, size_t(n) * stride) || !usable(out.joints, size_t(n) * slots) ||
      !usable(out.weights, size_t(n) * slots))
    return Status::kInvalidArgument;
  if (Status s = geomorph_targets(coarse, out.target); s != Status::kOk) return s;
  if (coarse > splits_) coarse = splits_;
  const uint32_t limit = w.base_vertex_count + w.split_vertex_offsets[coarse];
  const bool floats = !out.floats.empty();
  const bool joints = slots > 0 && !out.joints.empty();
  const bool weights = slots > 0 && !out.weights.empty();
  // The data of every vertex at level `coarse`: as it entered, then the updates before `coarse`.
  if (floats && limit > 0) std::memcpy(out.floats.data(), w.vertex_floats.data(), size_t(limit) * stride * 4);
  if (joints && limit > 0) std::memcpy(out.joints.data(), w.vertex_joints.data(), size_t(limit) * slots * 2);
  if (weights && limit > 0) std::memcpy(out.weights.data(), w.vertex_weights.data(), size_t(limit) * slots * 4);
  for (uint32_t k = 0; k < w.split_update_offsets[coarse]; ++k) {
    const size_t v = w.update_vertex[k];  // < the vertex count before its split <= limit
    if (floats) std::memcpy(&out.floats[v * stride], &w.update_fine_floats[k * stride], stride * 4);
    if (joints) std::memcpy(&out.joints[v * slots], &w.update_fine_joints[k * slots], slots * 2);
    if (weights) std::memcpy(&out.weights[v * slots], &w.update_fine_weights[k * slots], slots * 4);
  }
  // Vertices the coarse level does not have start at their target's data.
  for (uint32_t v = limit; v < n; ++v) {
    const size_t t = out.target[v];
    if (floats) std::memcpy(&out.floats[size_t(v) * stride], &out.floats[t * stride], stride * 4);
    if (joints) std::memcpy(&out.joints[size_t(v) * slots], &out.joints[t * slots], slots * 2);
    if (weights) std::memcpy(&out.weights[size_t(v) * slots], &out.weights[t * slots], slots * 4);
  }
  return Status::kOk;
}

}  // namespace poselod
