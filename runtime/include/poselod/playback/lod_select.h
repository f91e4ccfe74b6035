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

#include <cstdint>

#include "poselod/base/span.h"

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
bool valid_level_table(span<const LevelError> levels, uint32_t split_count, uint32_t triangle_count);

// The share of the viewport height that a bounding sphere of `radius` covers (its diameter over
// the visible height) at the distance where `error` projects to `pixel_threshold` pixels:
// 2 * radius * pixel_threshold / (error * viewport_height). Below it the level is good enough.
// The same projection as allowed_error; independent of the field of view.
double coverage_for_error(double radius, double error, float viewport_height, float pixel_threshold);

// Largest model-space error that stays within `pixel_threshold` at `distance` (to the nearest
// point of the bounding sphere; clamped to a small positive value).
float allowed_error(float distance, const LodCamera& camera, float pixel_threshold);

// Error of the level with `splits` splits, interpolated in the table.
float error_for_splits(span<const LevelError> levels, uint32_t splits);

// Fewest splits whose (interpolated) error is <= `allowed`.
uint32_t splits_for_error(span<const LevelError> levels, float allowed);

// One instance: `current` is its level last frame (its split count).
uint32_t select_splits(span<const LevelError> levels, float allowed, uint32_t current, float hysteresis = 0.1f);

// Many instances at once, structure-of-arrays: distances (from the camera to each instance's
// bounding sphere), current levels in, new levels out. All spans hold the same count.
void select_splits_batch(span<const LevelError> levels, const LodCamera& camera, float pixel_threshold, float hysteresis,
                         span<const float> distances, span<const uint32_t> current, span<uint32_t> out);

}  // namespace poselod
