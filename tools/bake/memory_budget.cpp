// SPDX-License-Identifier: MIT
#include "memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <tiny_gltf.h>

#include "gltf/gltf_accessors.h"

namespace poselod {
namespace {

constexpr uint64_t kSaturated = UINT64_MAX / 4;
// The process itself: code, the libraries (TBB, Embree), thread stacks.
constexpr uint64_t kProcessBytes = uint64_t(16) << 20;

uint64_t mul_sat(uint64_t a, uint64_t b) { return b != 0 && a > kSaturated / b ? kSaturated : a * b; }
uint64_t add_sat(uint64_t a, uint64_t b) { return std::min(kSaturated, a + b); }

}  // namespace

bool parse_memory_size(const std::string& text, uint64_t* bytes) {
  size_t end = 0;
  while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.')) ++end;
  if (end == 0) return false;
  const std::string number = text.substr(0, end);
  if (std::count(number.begin(), number.end(), '.') > 1) return false;
  std::string unit = text.substr(end);
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  if (unit.size() >= 2 && unit.compare(unit.size() - 2, 2, "IB") == 0) unit.resize(unit.size() - 2);
  else if (unit.size() >= 2 && unit.back() == 'B') unit.pop_back();
  double scale = 1;
  if (unit == "K") scale = 1024.0;
  else if (unit == "M") scale = 1024.0 * 1024.0;
  else if (unit == "G") scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "T") scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  else if (!unit.empty() && unit != "B") return false;
  const double value = std::strtod(number.c_str(), nullptr) * scale;
  if (!(value >= 1) || value > 1.8e19) return false;
  *bytes = uint64_t(value);
  return true;
}

std::string format_bytes(uint64_t bytes) {
  char out[64];
  const double b = double(bytes);
  if (b >= 1024.0 * 1024.0 * 1024.0)
    std::snprintf(out, sizeof(out), "%.1f GB", b / (1024.0 * 1024.0 * 1024.0));
  else if (b >= 1024.0 * 1024.0)
    std::snprintf(out, sizeof(out), "%.0f MB", b / (1024.0 * 1024.0));
  else if (b >= 1024.0)
    std::snprintf(out, sizeof(out), "%.0f KB", b / 1024.0);
  else
    std::snprintf(out, sizeof(out), "%llu bytes", static_cast<unsigned long long>(bytes));
  return out;
}

uint64_t default_memory_limit() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  uint64_t physical = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : (uint64_t(8) << 30);
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");  // cgroup v2; "max" when unlimited
  std::string limit;
  if (cgroup >> limit && !limit.empty() && std::isdigit(static_cast<unsigned char>(limit[0])))
    physical = std::min<uint64_t>(physical, std::strtoull(limit.c_str(), nullptr, 10));
  return physical / 10 * 9;
}

uint64_t import_bytes_estimate(const tinygltf::Model& model) {
  // The importer reads each accessor as doubles, then keeps floats or integers: 12 bytes per value.
  // An accessor in a buffer view is read only if its elements fit in the view, so it counts at most
  // as many elements as the view holds; one without a view is all zeros (plus sparse values) and
  // counts in full.
  uint64_t total = 0;
  for (const tinygltf::Accessor& a : model.accessors) {
    const int nc = component_count(a.type), cs = component_size(a.componentType);
    uint64_t count = uint64_t(a.count);
    if (a.bufferView >= 0 && size_t(a.bufferView) < model.bufferViews.size() && cs > 0 && nc > 0)
      count = std::min<uint64_t>(count, model.bufferViews[size_t(a.bufferView)].byteLength / uint64_t(nc * cs) + 1);
    total = add_sat(total, mul_sat(mul_sat(count, uint64_t(nc > 0 ? nc : 16)), 12));
  }
  return total;
}

uint64_t bake_working_bytes(const BakeShape& s) {
  const uint64_t t = s.triangles, v = s.vertices;
  // Per triangle: the welded mesh and its adjacency, the engine's copies and its heap.
  uint64_t per_triangle = 300;
  // Per vertex: positions in double, influences, flip-check positions in 8 poses, attributes.
  uint64_t per_vertex = 260 + uint64_t(s.float_stride) * 8 + uint64_t(s.influence_slots) * 12;
  // The quadrics, one per slice, and their accumulation (measured about 72 bytes per point and
  // slice for dsd, whose slices are the poses).
  per_vertex += (s.quadric_slices > 1 ? 80 : 44) * uint64_t(s.quadric_slices);
  if (s.influence_slots > 0) per_vertex += 48;    // the per-pose blend buffer of the accumulation
  if (s.progressive) {
    // The collapse log, the progressive mesh built from it, and the level-error table's level
    // meshes and search trees.
    per_triangle += 220;
    per_vertex += uint64_t(s.float_stride) * 4 * 4 + uint64_t(s.influence_slots) * 24;
  }
  return add_sat(kProcessBytes, add_sat(mul_sat(t, per_triangle), mul_sat(v, per_vertex)));
}

uint64_t bake_result_bytes(const BakeShape& s, double ratio) {
  const uint64_t vertex_bytes = uint64_t(s.float_stride) * 4 + uint64_t(s.influence_slots) * 6;
  if (s.progressive) {
    // Every level: all vertices and triangles in split order, plus the split records; and the
    // meshes of a LOD chain's levels (kept as meshes and again as the output's accessors).
    const uint64_t levels = uint64_t(2.0 * s.lod_fraction * double(s.triangles * 12 + s.vertices * vertex_bytes));
    return add_sat(levels, add_sat(mul_sat(s.triangles, 12 + 16), mul_sat(s.vertices, vertex_bytes * 3 + 16)));
  }
  const double keep = std::min(1.0, std::max(0.0, ratio));
  return uint64_t(keep * double(s.triangles * 12 + s.vertices * vertex_bytes));
}

}  // namespace poselod
