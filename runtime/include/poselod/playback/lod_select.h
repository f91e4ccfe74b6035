// SPDX-License-Identifier: MIT
#pragma once

// Screen-space LOD selection over a level error table.
//
// Each LevelError says: with `splits` splits applied (`triangles` triangles) the mesh's
// pose-aware error is `error` model units. A table runs from the base (splits 0, largest error)
// to the full mesh (error 0); errors are non-increasing. Between entries the error is taken as
// linear in the number of splits.
//
// A level's error projected to the screen is e * viewport_height / (2 * distance * tan(fov/2))
// pixels. select_splits returns the fewest splits whose projected error stays within the pixel
// threshold, with hysteresis: an instance moves to a coarser level only when that level's error
// is below (1 - hysteresis) times the allowed error, so it does not flicker at a boundary.
// No allocation; thread-safe (pure functions).
//
// The lookups expect a table that passes valid_level_table (the stream decoder and the writer
// check theirs); they do not check it, as that would cost O(table) per call. On any other table
// they still read only inside it and return a split count no larger than its largest (0 for an
// empty table), just not a meaningful one. A table span with a size but no data (a null
// pointer) is read as empty.

#include <cstdint>

#include "poselod/base/span.h"
#include "poselod/base/status.h"

namespace poselod {

struct LevelError {
  uint32_t splits = 0;
  uint32_t triangles = 0;
  float error = 0;  // model units
};

struct LodCamera {
  float vertical_fov = 1.0f;        // radians
  float viewport_height = 1080.0f;  // pixels
};

// True if the table can drive selection: at most 65536 entries, splits increasing and at most
// `split_count`, triangles at most `triangle_count`, errors finite, >= 0 and non-increasing.
// False for a span with a size but no data; true for an empty table.
bool valid_level_table(span<const LevelError> levels, uint32_t split_count, uint32_t triangle_count);

// The share of the viewport height that a bounding sphere of `radius` covers (its diameter over
// the visible height) at the distance where `error` projects to `pixel_threshold` pixels:
// 2 * radius * pixel_threshold / (error * viewport_height). Below it the level is good enough.
// The same projection as allowed_error; independent of the field of view. +infinity (good at any
// size) when error * viewport_height is not positive, e.g. for the full mesh's error 0.
double coverage_for_error(double radius, double error, float viewport_height, float pixel_threshold);

// Largest model-space error that stays within `pixel_threshold` at `distance` (to the nearest
// point of the bounding sphere; clamped to a small positive value, as is a NaN distance). The
// camera's viewport_height must be positive and its field of view in (0, pi): others give an
// infinite or meaningless allowed error (harmless: selection still returns a level of the
// table).
float allowed_error(float distance, const LodCamera& camera, float pixel_threshold);

// Error of the level with `splits` splits, interpolated in the table (clamped to its ends; 0 for
// an empty table).
float error_for_splits(span<const LevelError> levels, uint32_t splits);

// Fewest splits whose (interpolated) error is <= `allowed`; the table's last entry's splits if no
// entry's error is (0 for an empty table).
uint32_t splits_for_error(span<const LevelError> levels, float allowed);

// One instance: `current` is its level last frame (its split count). With fewer than two entries
// there is nothing to choose: the first entry's splits (0 for an empty table).
uint32_t select_splits(span<const LevelError> levels, float allowed, uint32_t current, float hysteresis = 0.1f);

// Many instances at once, structure-of-arrays: distances (from the camera to each instance's
// bounding sphere), current levels in, new levels out; with a valid table out[i] is bit for bit
// select_splits(levels, allowed_error(distances[i], camera, pixel_threshold), current[i],
// hysteresis). Fails with kInvalidArgument, writing nothing, unless distances, current and out
// hold the same count, or if a non-empty span (levels included) has no data. An empty batch is
// kOk. `out` may be `current` itself (levels updated in place).
Status select_splits_batch(span<const LevelError> levels, const LodCamera& camera, float pixel_threshold,
                           float hysteresis, span<const float> distances, span<const uint32_t> current,
                           span<uint32_t> out);

}  // namespace poselod
