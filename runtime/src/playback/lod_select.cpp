// SPDX-License-Identifier: MIT
#include "poselod/playback/lod_select.h"

#include <cmath>

namespace poselod {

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

uint32_t splits_for_error(span<const LevelError> levels, float allowed) {
  const size_t n = levels.size();
  if (n == 0) return 0;
  if (allowed >= levels[0].error) return levels[0].splits;
  if (allowed < levels[n - 1].error) return levels[n - 1].splits;
  // First entry whose error is <= allowed; errors are non-increasing.
  size_t lo = 0, hi = n - 1;  // levels[lo].error > allowed >= levels[hi].error
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (levels[mid].error > allowed)
      lo = mid;
    else
      hi = mid;
  }
  const float e0 = levels[lo].error, e1 = levels[hi].error;
  const float t = e0 > e1 ? (e0 - allowed) / (e0 - e1) : 1.0f;
  const float s = float(levels[lo].splits) + t * float(levels[hi].splits - levels[lo].splits);
  uint32_t splits = uint32_t(std::ceil(s));  // round towards detail: never above the allowed error
  if (splits > levels[hi].splits) splits = levels[hi].splits;
  return splits;
}

uint32_t select_splits(span<const LevelError> levels, float allowed, uint32_t current, float hysteresis) {
  const uint32_t needed = splits_for_error(levels, allowed);
  if (needed >= current) return needed;  // finer (or the same): switch at once
  // Coarser: only as far as stays clearly within the budget.
  const uint32_t relaxed = splits_for_error(levels, allowed * (1.0f - hysteresis));
  return relaxed < current ? relaxed : current;
}

void select_splits_batch(span<const LevelError> levels, const LodCamera& camera, float pixel_threshold, float hysteresis,
                         span<const float> distances, span<const uint32_t> current, span<uint32_t> out) {
  const size_t n = distances.size() < out.size() ? distances.size() : out.size();
  const float k = pixel_threshold * 2.0f * std::tan(0.5f * camera.vertical_fov) / camera.viewport_height;
  for (size_t i = 0; i < n; ++i) {
    const float d = distances[i] > 1e-6f ? distances[i] : 1e-6f;
    out[i] = select_splits(levels, k * d, i < current.size() ? current[i] : 0u, hysteresis);
  }
}

}  // namespace poselod
