// SPDX-License-Identifier: MIT
#pragma once

// What a point of the welded mesh may do in a collapse, from its own triangles only.
//
// A point is one position of the welded mesh; its wedges are the render vertices at that
// position (several where a UV seam, a normal crease or a material boundary passes). A point is
//   kFree     interior, manifold, one fan, one wedge: may move anywhere;
//   kFeature  on an open border (exactly two border edges) or on a seam (exactly two wedges): may
//             move only along its feature (the collapse checks that its wedges map onto the other
//             point's, and a border point moves only along a border edge);
//   kLocked   anything else (non-manifold edges, several fans meeting at the point, a border with
//             more than two border edges, more than two wedges, no triangle): never moves.
// kPointClassRules says, per class, whether the point may be the one removed and whether its
// wedges must be listed to check that mapping.
//
// classify_point reads only the point's triangle list and the triangle arrays: safe to call for
// different points from several threads, each with its own scratch.

#include <cstdint>
#include <vector>

namespace poselod {
namespace internal {

enum class PointClass : uint8_t { kFree = 0, kFeature = 1, kLocked = 2 };

struct PointClassRule {
  bool may_move;      // may be the removed end of a collapse
  bool lists_wedges;  // its wedges must be mapped onto the kept point's
};

constexpr PointClassRule kPointClassRules[3] = {
    {true, false},   // kFree: one wedge, which every triangle on the edge carries
    {true, true},    // kFeature
    {false, false},  // kLocked
};

constexpr const PointClassRule& rule_of(PointClass c) { return kPointClassRules[static_cast<int>(c)]; }

struct PointTopology {
  PointClass point_class = PointClass::kFree;
  bool on_border = false;  // has an edge used by one triangle only
};

// Lists reused from point to point (one per thread).
struct PointClassScratch {
  std::vector<uint32_t> neighbours, uses, wedges, stack, seen;
};

// Point `p` with the `count` triangles `triangles` around it; `tri_points` and `tri_wedges` hold
// three point and three wedge indices per triangle.
PointTopology classify_point(uint32_t p, const uint32_t* triangles, uint32_t count, const uint32_t* tri_points,
                             const uint32_t* tri_wedges, PointClassScratch* scratch);

}  // namespace internal
}  // namespace poselod
