// SPDX-License-Identifier: MIT
#pragma once

// Memory limits for `poselod bake`: the bake's peak memory is estimated from the input's counts
// before the large allocations, and a bake over the limit stops with a clear error instead of
// being killed by the system (or swapping a bake farm to a halt).
//
// The estimates are upper bounds calibrated on the procedural figure and the shared characters
// (bench/results/memory.txt: measured peak / estimate between about 0.55 and 1.0 for the three
// methods, with and without --stream and --lods, from 2.5K to 800K triangles).

#include <cstddef>
#include <cstdint>
#include <string>

namespace tinygltf {
class Model;
}

namespace poselod {

// "1048576", "512K", "512M", "4G", "1.5G" (also with a trailing B or iB; powers of 1024).
// False on anything else, on zero and on overflow.
bool parse_memory_size(const std::string& text, uint64_t* bytes);

// "812 MB", "1.7 GB", "512 KB", "900 bytes" (powers of 1024).
std::string format_bytes(uint64_t bytes);

// The default limit: 90% of the physical memory, or of the control group's limit when that is
// lower (containers).
uint64_t default_memory_limit();

// Bytes the import needs beyond the loaded file: every accessor read densely (sparse and
// buffer-view-less accessors included), as the importer stages them. Saturates instead of
// overflowing.
uint64_t import_bytes_estimate(const tinygltf::Model& model);

// One mesh's simplification, as the bake runs it.
struct BakeShape {
  size_t triangles = 0, vertices = 0;
  uint32_t influence_slots = 0;   // 0 for a static mesh
  size_t quadric_slices = 1;      // poses for the dsd method, else 1
  uint32_t float_stride = 3;      // floats per vertex: position and the other attributes
  bool progressive = false;       // --stream or --lods: collapse log, progressive mesh, level errors
  double lod_fraction = 0;        // --lods: the sum of the LOD ratios
};

// Peak bytes of simplifying one mesh (working set, freed afterwards).
uint64_t bake_working_bytes(const BakeShape& shape);
// Bytes of one mesh's result kept until the outputs are written (the progressive mesh, or the
// simplified mesh).
uint64_t bake_result_bytes(const BakeShape& shape, double ratio);

}  // namespace poselod
