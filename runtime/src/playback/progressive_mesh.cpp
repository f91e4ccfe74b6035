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

}  // namespace

uint32_t ProgressiveMeshView::base_triangle_count() const {
  uint32_t n = 0;
  for (uint32_t c : base_triangle_counts) n += c;
  return n;
}

Status ProgressiveMeshView::validate_base() const {
  const Status bad = Status::kCorruptData;
  if (material_count == 0 || material_count > 256) return bad;
  if (influence_count != 0 && influence_count != 4 && influence_count != 8) return bad;
  if (influence_count != 0 && joint_count == 0) return bad;
  if (float_stride < 3 || float_stride > 256) return bad;
  if (base_vertex_count > vertex_count) return bad;
  if (material_offsets.size() != size_t(material_count) + 1 || material_offsets[0] != 0) return bad;
  for (uint32_t m = 0; m < material_count; ++m)
    if (material_offsets[m] > material_offsets[m + 1]) return bad;
  const uint64_t triangles = material_offsets[material_count];
  if (triangles * 3 > 0xffffffffull) return bad;
  if (base_triangle_counts.size() != material_count) return bad;
  uint64_t base_triangles = 0;
  for (uint32_t m = 0; m < material_count; ++m) {
    if (base_triangle_counts[m] > material_offsets[m + 1] - material_offsets[m]) return bad;
    base_triangles += base_triangle_counts[m];
  }
  if (base_indices.size() != base_triangles * 3) return bad;
  for (uint32_t i : base_indices)
    if (i >= base_vertex_count) return bad;
  if (vertex_floats.size() != uint64_t(vertex_count) * float_stride) return bad;
  const uint64_t slots = uint64_t(vertex_count) * influence_count;
  if (vertex_joints.size() != slots || vertex_weights.size() != slots) return bad;
  // Vertex data of vertices not yet received is not checked here (validate_splits does).
  if (!finite(vertex_floats.data(), size_t(base_vertex_count) * float_stride) ||
      !finite(vertex_weights.data(), size_t(base_vertex_count) * influence_count) ||
      !joints_ok(vertex_joints.data(), size_t(base_vertex_count) * influence_count, joint_count))
    return bad;

  const uint32_t n = split_count;
  if (!csr_ok(split_vertex_offsets, n, vertex_parent.size())) return bad;
  if (uint64_t(base_vertex_count) + vertex_parent.size() > vertex_count) return bad;
  if (!csr_ok(split_triangle_offsets, n, added_triangle_slots.size())) return bad;
  if (added_triangle_indices.size() != added_triangle_slots.size() * 3) return bad;
  if (!csr_ok(split_corner_offsets, n, corner_index.size())) return bad;
  if (corner_coarse.size() != corner_index.size() || corner_fine.size() != corner_index.size()) return bad;
  if (!csr_ok(split_update_offsets, n, update_vertex.size())) return bad;
  const uint64_t updates = update_vertex.size();
  if (update_coarse_floats.size() != updates * float_stride || update_fine_floats.size() != updates * float_stride) return bad;
  if (update_coarse_joints.size() != updates * influence_count || update_fine_joints.size() != updates * influence_count)
    return bad;
  if (update_coarse_weights.size() != updates * influence_count || update_fine_weights.size() != updates * influence_count)
    return bad;
  if (split_error.size() != n) return bad;
  return Status::kOk;
}

Status ProgressiveMeshView::validate_splits(uint32_t begin, uint32_t end, uint32_t* counts) const {
  const Status bad = Status::kCorruptData;
  if (begin > end || end > split_count) return bad;
  const uint32_t triangles = material_offsets[material_count];
  for (uint32_t s = begin; s < end; ++s) {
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

Status ProgressivePlayback::reset(const ProgressiveMeshView& view, const PlaybackBuffers& buffers) {
  if (view.validate() != Status::kOk) return Status::kInvalidArgument;
  if (buffers.indices.size() < size_t(view.triangle_count()) * 3) return Status::kInvalidArgument;
  const bool with_floats = !buffers.floats.empty();
  if (with_floats && buffers.floats.size() < size_t(view.vertex_count) * view.float_stride) return Status::kInvalidArgument;
  if (!buffers.joints.empty() && buffers.joints.size() < size_t(view.vertex_count) * view.influence_count)
    return Status::kInvalidArgument;
  if (!buffers.weights.empty() && buffers.weights.size() < size_t(view.vertex_count) * view.influence_count)
    return Status::kInvalidArgument;
  view_ = view;
  buffers_ = buffers;
  splits_ = 0;
  triangles_ = 0;
  size_t src = 0;
  for (uint32_t m = 0; m < view.material_count; ++m) {
    const uint32_t count = view.base_triangle_counts[m];
    std::memcpy(&buffers.indices[size_t(view.material_offsets[m]) * 3], &view.base_indices[src], size_t(count) * 3 * 4);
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
}

uint32_t ProgressivePlayback::vertex_count() const { return view_.base_vertex_count + view_.split_vertex_offsets[splits_]; }

uint32_t ProgressivePlayback::material_triangle_count(uint32_t material) const {
  return material < view_.material_count ? material_counts_[material] : 0;
}

uint32_t ProgressiveMeshView::triangles_at(uint32_t splits) const {
  return base_triangle_count() + split_triangle_offsets[splits < split_count ? splits : split_count];
}

float ProgressiveMeshView::error_at(uint32_t splits) const { return splits < split_count ? split_error[splits] : 0.0f; }

uint32_t ProgressiveMeshView::splits_for_triangles(uint32_t triangle_count) const {
  const uint32_t base = base_triangle_count();
  return triangle_count <= base ? 0 : last_at_most(split_triangle_offsets, triangle_count - base);
}

uint32_t ProgressiveMeshView::splits_for_vertices(uint32_t vertices) const {
  return vertices <= base_vertex_count ? 0 : last_at_most(split_vertex_offsets, vertices - base_vertex_count);
}

uint32_t ProgressiveMeshView::splits_for_error(float error) const {
  // Fewest splits s whose level error (split_error[s], 0 at full detail) is <= error.
  uint32_t lo = 0, hi = split_count;
  while (lo < hi) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (split_error[mid] <= error)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

void ProgressivePlayback::geomorph_targets(uint32_t coarse, span<uint32_t> out_target) const {
  if (coarse > splits_) coarse = splits_;
  const uint32_t limit = view_.base_vertex_count + view_.split_vertex_offsets[coarse];
  const uint32_t n = vertex_count();
  for (uint32_t v = 0; v < n && v < out_target.size(); ++v) {
    if (v < limit) {
      out_target[v] = v;
    } else {
      const uint32_t parent = view_.vertex_parent[v - view_.base_vertex_count];  // parent < v
      out_target[v] = out_target[parent];
    }
  }
}

void ProgressivePlayback::geomorph(uint32_t coarse, const GeomorphBuffers& out) const {
  if (coarse > splits_) coarse = splits_;
  const uint32_t n = vertex_count();
  if (out.target.size() < n) return;
  geomorph_targets(coarse, out.target);
  const ProgressiveMeshView& w = view_;
  const uint32_t limit = w.base_vertex_count + w.split_vertex_offsets[coarse];
  const size_t stride = w.float_stride, slots = w.influence_count;
  const bool floats = out.floats.size() >= size_t(n) * stride;
  const bool joints = slots > 0 && out.joints.size() >= size_t(n) * slots;
  const bool weights = slots > 0 && out.weights.size() >= size_t(n) * slots;
  // The data of every vertex at level `coarse`: as it entered, then the updates before `coarse`.
  if (floats) std::memcpy(out.floats.data(), w.vertex_floats.data(), size_t(limit) * stride * 4);
  if (joints) std::memcpy(out.joints.data(), w.vertex_joints.data(), size_t(limit) * slots * 2);
  if (weights) std::memcpy(out.weights.data(), w.vertex_weights.data(), size_t(limit) * slots * 4);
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
}

}  // namespace poselod
