// SPDX-License-Identifier: MIT
#include "poselod/playback/lod_select.h"

#include <cmath>

namespace poselod {

bool valid_level_table(span<const LevelError> levels, uint32_t split_count, uint32_t triangle_count) {
  if (levels.size() > 65536) return false;
  for (size_t i = 0; i < levels.size(); ++i) {
    const LevelError& e = levels[i];
    if (e.splits > split_count || e.triangles > triangle_count || !std::isfinite(e.error) || e.error < 0) return false;
    if (i > 0 && (e.splits <= levels[i - 1].splits || e.error > levels[i - 1].error)) return false;
  }
  return true;
}

double coverage_for_error(double radius, double error, float viewport_height, float pixel_threshold) {
  return 2.0 * radius * double(pixel_threshold) / (error * double(viewport_height));
}

float allowed_error(float distance, const LodCamera& camera, float pixel_threshold) {
  const float d = distance > 1e-6f ? distance : 1e-6f;
  return pixel_threshold * 2.0f * d * std::tan(0.5f * camera.vertical_fov) / camera.viewport_height;
}

float error_for_splits(span<const LevelError> levels, uint32_t splits) {
  const size_t n = levels.size();
  if (n == 0) return 0.0f;
  if (splits <= levels[0].splits) return levels[0].error;
  if (splits >= levels[n - 1].splits) return levels[n - 1].error;
  size_t lo = 0, hi = n - 1;  // levels[lo].splits < splits <= levels[hi].splits
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (levels[mid].splits < splits)
      lo = mid;
    else
      hi = mid;
  }
  const float t = float(splits - levels[lo].splits) / float(levels[hi].splits - levels[lo].splits);
  return levels[lo].error + t * (levels[hi].error - levels[lo].error);
}

namespace {

// The split count for an `allowed` error with levels[0].error > allowed >= levels[n - 1].error
// (n >= 2): the entries around it, then linear in the number of splits between them. The search
// runs a number of steps that depends on n only and picks each half with a conditional move, so
// a batch of instances keeps the pipeline full instead of mispredicting on the probes.
inline uint32_t interpolate_splits(const LevelError* levels, size_t n, float allowed) {
  // First entry in [1, n - 1] whose error is <= allowed (the last one is); errors are non-increasing.
  const LevelError* first = levels + 1;
  size_t len = n - 1;
  while (len > 1) {
    const size_t half = len / 2;
    first = first[half - 1].error > allowed ? first + half : first;
    len -= half;
  }
  const LevelError& lo = first[-1];
  const LevelError& hi = *first;
  const float e0 = lo.error, e1 = hi.error;
  const float t = e0 > e1 ? (e0 - allowed) / (e0 - e1) : 1.0f;
  const float s = float(lo.splits) + t * float(hi.splits - lo.splits);
  const uint32_t splits = uint32_t(std::ceil(s));  // round towards detail: never above the allowed error
  return splits < hi.splits ? splits : hi.splits;
}

// splits_for_error for n >= 2: interpolates at the error clamped into the table's range, then
// picks the answer for an error outside it.
inline uint32_t splits_for_error_n2(const LevelError* levels, size_t n, float allowed) {
  const float e_first = levels[0].error, e_last = levels[n - 1].error;
  float clamped = allowed < e_first ? allowed : e_first;
  clamped = clamped < e_last ? e_last : clamped;
  const uint32_t inside = interpolate_splits(levels, n, clamped);
  const uint32_t outside = allowed >= e_first ? levels[0].splits : levels[n - 1].splits;
  return allowed >= e_first || allowed < e_last ? outside : inside;
}

inline uint32_t select_splits_n2(const LevelError* levels, size_t n, float allowed, uint32_t current,
                                 float hysteresis) {
  const uint32_t needed = splits_for_error_n2(levels, n, allowed);
  // Coarser: only as far as stays clearly within the budget. Computed either way so that the
  // choice is a select rather than a branch on the instance's data.
  const uint32_t relaxed = splits_for_error_n2(levels, n, allowed * (1.0f - hysteresis));
  const uint32_t coarser = relaxed < current ? relaxed : current;
  return needed >= current ? needed : coarser;  // finer (or the same): switch at once
}

}  // namespace

uint32_t splits_for_error(span<const LevelError> levels, float allowed) {
  const size_t n = levels.size();
  if (n == 0) return 0;
  if (allowed >= levels[0].error || n == 1) return levels[0].splits;
  if (allowed < levels[n - 1].error) return levels[n - 1].splits;
  return interpolate_splits(levels.data(), n, allowed);
}

uint32_t select_splits(span<const LevelError> levels, float allowed, uint32_t current, float hysteresis) {
  if (levels.size() < 2) return levels.empty() ? 0u : levels[0].splits;  // nothing to choose from
  return select_splits_n2(levels.data(), levels.size(), allowed, current, hysteresis);
}

void select_splits_batch(span<const LevelError> levels, const LodCamera& camera, float pixel_threshold, float hysteresis,
                         span<const float> distances, span<const uint32_t> current, span<uint32_t> out) {
  const size_t n = distances.size() < out.size() ? distances.size() : out.size();
  const size_t levels_n = levels.size();
  if (levels_n < 2) {
    for (size_t i = 0; i < n; ++i) out[i] = levels_n == 0 ? 0u : levels[0].splits;
    return;
  }
  // allowed_error with the tangent taken once; the same operations in the same order, so the
  // result is bit for bit what select_splits(levels, allowed_error(...), ...) returns.
  const float tangent = std::tan(0.5f * camera.vertical_fov);
  const size_t with_current = current.size() < n ? current.size() : n;
  for (size_t i = 0; i < n; ++i) {
    const float d = distances[i] > 1e-6f ? distances[i] : 1e-6f;
    const float allowed = pixel_threshold * 2.0f * d * tangent / camera.viewport_height;
    const uint32_t c = i < with_current ? current[i] : 0u;
    out[i] = select_splits_n2(levels.data(), levels_n, allowed, c, hysteresis);
  }
}

}  // namespace poselod
