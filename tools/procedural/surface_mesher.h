// SPDX-License-Identifier: MIT
#pragma once

// Triangle meshes of an implicit surface: marching tetrahedra over a grid, then smoothing that
// keeps the vertices on the surface.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "procedural/implicit_surface.h"

namespace poselod {
namespace procedural {

// An indexed triangle mesh.
struct Surface {
  std::vector<V3> positions;
  std::vector<uint32_t> indices;
};

// Grid points are at origin + (i, j, k) * h. Each cube is split into the 6 tetrahedra of the
// Kuhn triangulation around its (0,0,0)-(1,1,1) diagonal: every tetrahedron is a monotone chain
// 0 -> e_a -> e_a + e_b -> (1,1,1), so every edge joins a grid point to grid point + an offset in
// {0,1}^3 and the face diagonals of neighbouring cubes match. One vertex per crossed edge.
Surface extract_surface(const Field& field, V3 origin, double h, int nx, int ny, int nz);

// Tangential smoothing: move each vertex towards its neighbours' average within the tangent
// plane, project it back onto the zero set with Newton steps, and undo the moves of vertices
// whose triangles would flip. Jacobi updates, so the result does not depend on a visiting order.
void smooth_surface(const Field& field, double h, size_t iterations, Surface* s);

}  // namespace procedural
}  // namespace poselod
