// SPDX-License-Identifier: MIT
#include "internal/point_class.h"

#include <algorithm>

namespace poselod {
namespace internal {

PointTopology classify_point(uint32_t p, const uint32_t* triangles, uint32_t count, const uint32_t* tri_points,
                             const uint32_t* tri_wedges, PointClassScratch* scratch) {
  std::vector<uint32_t>& nbr = scratch->neighbours;
  std::vector<uint32_t>& uses = scratch->uses;
  std::vector<uint32_t>& wedges = scratch->wedges;
  nbr.clear();
  uses.clear();
  wedges.clear();
  // Each neighbour with the number of p's triangles on the edge to it, and p's distinct wedges.
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t t = triangles[k];
    for (int c = 0; c < 3; ++c) {
      const uint32_t q = tri_points[t * 3 + c];
      if (q == p) {
        const uint32_t wv = tri_wedges[t * 3 + c];
        if (std::find(wedges.begin(), wedges.end(), wv) == wedges.end()) wedges.push_back(wv);
        continue;
      }
      auto it = std::find(nbr.begin(), nbr.end(), q);
      if (it == nbr.end()) {
        nbr.push_back(q);
        uses.push_back(1);
      } else {
        ++uses[size_t(it - nbr.begin())];
      }
    }
  }
  size_t border_edges = 0;
  bool non_manifold = false;
  for (uint32_t u : uses) {
    if (u == 1) ++border_edges;
    if (u > 2) non_manifold = true;
  }
  // A single fan: the triangles around p are connected through shared edges.
  bool single_fan = true;
  if (!non_manifold && count > 0) {
    std::vector<uint32_t>& stack = scratch->stack;
    std::vector<uint32_t>& seen = scratch->seen;
    stack.assign(1, triangles[0]);
    seen.assign(1, triangles[0]);
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      for (uint32_t k = 0; k < count; ++k) {
        const uint32_t o = triangles[k];
        if (std::find(seen.begin(), seen.end(), o) != seen.end()) continue;
        int shared = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (tri_points[t * 3 + a] == tri_points[o * 3 + b] && tri_points[t * 3 + a] != p) ++shared;
        if (shared > 0) {
          seen.push_back(o);
          stack.push_back(o);
        }
      }
    }
    single_fan = seen.size() == count;
  }
  PointTopology out;
  out.on_border = border_edges > 0;
  if (non_manifold || !single_fan || (border_edges != 0 && border_edges != 2) || wedges.size() > 2 || count == 0) {
    out.point_class = PointClass::kLocked;
  } else if (border_edges == 2 || wedges.size() == 2) {
    out.point_class = PointClass::kFeature;
  }
  return out;
}

}  // namespace internal
}  // namespace poselod
