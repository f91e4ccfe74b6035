// SPDX-License-Identifier: MIT
#include "poselod/playback/lod_select.h"

#include <cmath>
#include <cstring>

namespace poselod {

namespace {

// A span with elements but no data is read as empty.
template <class T>
span<const T> or_empty(span<const T> s) {
  return s.data() != nullptr ? s : span<const T>();
}

}  // namespace

bool valid_level_table(span<const LevelError> levels, uint32_t split_count, uint32_t triangle_count) {
  if (levels.size() > 65536 || (levels.data() == nullptr && !levels.empty())) return false;
  for (size_t i = 0; i < levels.size(); ++i) {
    const LevelError& e = levels[i];
    if (e.splits > split_count || e.triangles > triangle_count || !std::isfinite(e.error) || e.error < 0) return false;
    if (i > 0 && (e.splits <= levels[i - 1].splits || e.error > levels[i - 1].error)) return false;
  }
  return true;
}

double coverage_for_error(double radius, double error, float viewport_height, float pixel_threshold) {
  const double scale = error * double(viewport_height);
  return scale > 0 ? 2.0 * radius * double(pixel_threshold) / scale : HUGE_VAL;
}

float allowed_error(float distance, const LodCamera& camera, float pixel_threshold) {
  const float d = distance > 1e-6f ? distance : 1e-6f;
  return pixel_threshold * 2.0f * d * std::tan(0.5f * camera.vertical_fov) / camera.viewport_height;
}

float error_for_splits(span<const LevelError> table, uint32_t splits) {
  const span<const LevelError> levels = or_empty(table);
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
  // A table whose splits do not increase (not valid) gives lo's error rather than a 0 / 0.
  const uint32_t span_splits = levels[hi].splits - levels[lo].splits;
  const float t = span_splits > 0 ? float(splits - levels[lo].splits) / float(span_splits) : 0.0f;
  return levels[lo].error + t * (levels[hi].error - levels[lo].error);
}

namespace {

// First entry in [1, n - 1] whose error is <= allowed, for levels[n - 1].error <= allowed (n >= 2;
// errors are non-increasing, so those entries are a suffix). The search runs a number of steps
// that depends on n only and picks each half with a conditional move, so a batch of instances
// keeps the pipeline full instead of mispredicting on the probes.
inline size_t search_first(const LevelError* levels, size_t n, float allowed) {
  const LevelError* first = levels + 1;
  size_t len = n - 1;
  while (len > 1) {
    const size_t half = len / 2;
    first = first[half - 1].error > allowed ? first + half : first;
    len -= half;
  }
  return size_t(first - levels);
}

// Splits per unit of error between entries i - 1 and i (infinite on a flat stretch).
inline float slope_at(const LevelError* levels, size_t i) {
  const LevelError& lo = levels[i - 1];
  const LevelError& hi = levels[i];
  return lo.error > hi.error ? float(hi.splits - lo.splits) / (lo.error - hi.error) : HUGE_VALF;
}

// Rounds s >= 0 up to an integer, as std::ceil does below 2^32 (a float at or above 2^23 is an
// integer already, so the truncation is then exact).
inline uint32_t ceil_count(float s) {
  const uint32_t i = uint32_t(s);
  return i + (float(i) < s ? 1u : 0u);
}

// The split count for `allowed` between entries i - 1 and i (levels[i - 1].error > allowed >=
// levels[i].error, or allowed at the table's ends): linear in the number of splits between them,
// `slope` being slope_at(levels, i).
inline uint32_t interpolate_at(const LevelError* levels, size_t i, float allowed, float slope) {
  const LevelError& lo = levels[i - 1];
  const LevelError& hi = levels[i];
  const float gap = lo.error - allowed;  // >= 0
  // Round towards detail: never above the allowed error. A flat stretch takes its finer end.
  const float s = gap > 0 ? float(lo.splits) + gap * slope : float(lo.splits);
  // (s >= 0 always in a valid table; the test keeps the conversion defined in any other.)
  const uint32_t splits = lo.error > hi.error && s >= 0.0f && s < float(hi.splits) ? ceil_count(s) : hi.splits;
  return splits < hi.splits ? splits : hi.splits;
}

// search_first through the binary search.
struct SearchFirst {
  const LevelError* levels;
  size_t n;
  size_t operator()(float allowed) const { return search_first(levels, n, allowed); }
  float slope(size_t i) const { return slope_at(levels, i); }
};

// search_first through a table indexed by the top bits of the float `allowed` (16 buckets per
// octave between the smallest positive error and the largest), with each entry's slope taken
// once: each bucket holds the answer for its lower bound, and the answer for a value in the
// bucket is at most a step or two before it (entries whose error falls inside the bucket). For
// batches, where building it is paid once.
class BucketFirst {
 public:
  // False if the table spans too many octaves (or has no positive error): use SearchFirst.
  bool init(const LevelError* levels, size_t n) {
    if (n > kMaxLevels) return false;
    levels_ = levels;
    n_ = n;
    for (size_t i = 1; i < n; ++i) slopes_[i] = slope_at(levels, i);
    float lo = 0;
    for (size_t i = 0; i < n; ++i)
      if (levels[i].error > 0) lo = levels[i].error;  // the last positive one is the smallest
    if (!(lo > 0)) return false;
    key_lo_ = key(lo);
    const uint32_t key_hi = key(levels[0].error);
    if (key_hi < key_lo_ || key_hi - key_lo_ >= kMaxBuckets) return false;  // the first below: not a valid table
    count_ = key_hi - key_lo_ + 1;
    const float e_last = levels[n - 1].error;
    for (uint32_t b = 0; b < count_; ++b) {
      const uint32_t bits = (key_lo_ + b) << kShift;
      float bound;
      std::memcpy(&bound, &bits, sizeof(bound));
      start_[b] = uint16_t(search_first(levels, n, bound > e_last ? bound : e_last));
    }
    return true;
  }
  size_t operator()(float allowed) const {  // allowed >= levels[n - 1].error
    if (!(allowed > 0)) return search_first(levels_, n_, allowed);  // zero (either sign) and below
    const uint32_t k = key(allowed);
    size_t j = n_ - 1;
    if (k >= key_lo_) j = start_[k - key_lo_ < count_ ? k - key_lo_ : count_ - 1];
    while (j > 1 && levels_[j - 1].error <= allowed) --j;
    return j;
  }
  float slope(size_t i) const { return slopes_[i]; }

 private:
  static constexpr int kShift = 19;  // 8 exponent bits and 4 mantissa bits remain
  static constexpr uint32_t kMaxBuckets = 2048;
  static constexpr size_t kMaxLevels = 1024;
  static uint32_t key(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    return bits >> kShift;
  }
  const LevelError* levels_ = nullptr;
  size_t n_ = 0;
  uint32_t key_lo_ = 0, count_ = 0;
  uint16_t start_[kMaxBuckets];
  float slopes_[kMaxLevels];
};

// splits_for_error for n >= 2: interpolates at the error clamped into the table's range, then
// picks the answer for an error outside it.
template <class First>
inline uint32_t splits_for_error_n2(const LevelError* levels, size_t n, const First& first, float allowed) {
  const float e_first = levels[0].error, e_last = levels[n - 1].error;
  float clamped = allowed < e_first ? allowed : e_first;
  clamped = clamped < e_last ? e_last : clamped;
  const size_t i = first(clamped);
  const uint32_t inside = interpolate_at(levels, i, clamped, first.slope(i));
  const uint32_t outside = allowed >= e_first ? levels[0].splits : levels[n - 1].splits;
  return allowed >= e_first || allowed < e_last ? outside : inside;
}

template <class First>
inline uint32_t select_splits_n2(const LevelError* levels, size_t n, const First& first, float allowed,
                                 uint32_t current, float hysteresis) {
  const uint32_t needed = splits_for_error_n2(levels, n, first, allowed);
  // Coarser: only as far as stays clearly within the budget. Computed either way so that the
  // choice is a select rather than a branch on the instance's data.
  const uint32_t relaxed = splits_for_error_n2(levels, n, first, allowed * (1.0f - hysteresis));
  const uint32_t coarser = relaxed < current ? relaxed : current;
  return needed >= current ? needed : coarser;  // finer (or the same): switch at once
}

// allowed_error's factors, the tangent taken once.
struct Projection {
  float pixels, tangent, viewport;
};

// The batch loop for one way of finding entries.
template <class First>
void select_batch(const LevelError* levels, size_t levels_n, const First& first, const Projection& scale, float hysteresis,
                  const float* distances, const uint32_t* current, uint32_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const float d = distances[i] > 1e-6f ? distances[i] : 1e-6f;
    const float allowed = scale.pixels * 2.0f * d * scale.tangent / scale.viewport;
    out[i] = select_splits_n2(levels, levels_n, first, allowed, current[i], hysteresis);
  }
}

}  // namespace

uint32_t splits_for_error(span<const LevelError> table, float allowed) {
  const span<const LevelError> levels = or_empty(table);
  if (levels.size() < 2) return levels.empty() ? 0u : levels[0].splits;
  return splits_for_error_n2(levels.data(), levels.size(), SearchFirst{levels.data(), levels.size()}, allowed);
}

uint32_t select_splits(span<const LevelError> table, float allowed, uint32_t current, float hysteresis) {
  const span<const LevelError> levels = or_empty(table);
  if (levels.size() < 2) return levels.empty() ? 0u : levels[0].splits;  // nothing to choose from
  return select_splits_n2(levels.data(), levels.size(), SearchFirst{levels.data(), levels.size()}, allowed, current,
                          hysteresis);
}

Status select_splits_batch(span<const LevelError> levels, const LodCamera& camera, float pixel_threshold,
                           float hysteresis, span<const float> distances, span<const uint32_t> current,
                           span<uint32_t> out) {
  const size_t n = out.size();
  if (distances.size() != n || current.size() != n) return Status::kInvalidArgument;
  if (n == 0) return Status::kOk;
  if (!out.data() || !distances.data() || !current.data() || (levels.data() == nullptr && !levels.empty()))
    return Status::kInvalidArgument;
  const size_t levels_n = levels.size();
  if (levels_n < 2) {
    const uint32_t only = levels_n == 0 ? 0u : levels[0].splits;
    for (size_t i = 0; i < n; ++i) out[i] = only;
    return Status::kOk;
  }
  // allowed_error with the tangent taken once; the same operations in the same order, so the
  // result is bit for bit what select_splits(levels, allowed_error(...), ...) returns.
  const Projection scale{pixel_threshold, std::tan(0.5f * camera.vertical_fov), camera.viewport_height};
  BucketFirst buckets;
  if (n >= 64 && buckets.init(levels.data(), levels_n))
    select_batch(levels.data(), levels_n, buckets, scale, hysteresis, distances.data(), current.data(), out.data(), n);
  else
    select_batch(levels.data(), levels_n, SearchFirst{levels.data(), levels_n}, scale, hysteresis, distances.data(),
                 current.data(), out.data(), n);
  return Status::kOk;
}

}  // namespace poselod
