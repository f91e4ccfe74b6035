// SPDX-License-Identifier: MIT
#pragma once

// WeldedMesh: the topology the simplifier works on. Render vertices of a SkinnedMesh that share a
// position and the same skin influences become one *point*; triangles refer to points. Render
// vertices at one point that differ in other attributes (normals, UVs, material) are the point's
// *wedges*: seams stay seams because collapses map wedges, never merge them across a seam.
//
// Vertices at the same position but with different influences are kept apart (they already tear
// apart in every pose but the bind pose; welding them would change the skinning).
//
// Two-sided sheets (hair cards, leaves, cloth: every triangle duplicated with its corners in
// reverse order) keep their two sides apart: the vertices used only by the reversed copies (the
// later of each pair) get points of their own, so each side is a sheet with open borders that
// simplifies on its own, instead of one surface whose every edge has a triangle facing each way
// (which no collapse may touch).
//
// Triangles whose corners weld to fewer than three distinct points are dropped (zero area).
// Point streams are padded to padded_count(point_count): padding copies the last point's
// position and has zero weights.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/offline/skinned_mesh.h"

namespace poselod {

struct WeldedMesh {
  size_t point_count = 0;
  std::vector<uint32_t> point_of_vertex;  // vertex_count: render vertex -> point
  std::vector<uint32_t> representative;   // point_count: first render vertex at the point
  std::vector<float> x, y, z;             // padded point positions, model units
  uint32_t influence_count = 0;
  std::vector<uint16_t> joints[kMaxInfluences];  // padded, slot-major
  std::vector<float> weights[kMaxInfluences];    // padded, slot-major, normalized to sum 1

  // Render vertices identical in every stream and used by the same material are one wedge;
  // wedge_of_vertex maps each render vertex to the first such vertex.
  std::vector<uint32_t> wedge_of_vertex;  // vertex_count

  std::vector<uint32_t> triangle_source;  // kept triangle -> triangle index in the SkinnedMesh
  std::vector<uint32_t> triangle_points;  // 3 per kept triangle
  std::vector<uint32_t> triangle_vertices;  // 3 per kept triangle: wedges (canonical render vertices)

  // CSR point -> incident triangles (ascending triangle order).
  std::vector<uint32_t> point_triangle_offsets;  // point_count + 1
  std::vector<uint32_t> point_triangles;

  // Open border edges (point-space edges used by exactly one triangle), oriented as in that
  // triangle, and CSR point -> incident border edges.
  std::vector<uint32_t> border_edges;          // 2 per edge
  std::vector<uint32_t> border_edge_triangle;  // 1 per edge
  std::vector<uint32_t> point_border_offsets;  // point_count + 1
  std::vector<uint32_t> point_borders;

  // Folded interior edges: edges between two triangles whose bind-pose normals differ by more
  // than about 11 degrees (sin^2 of half the angle above 0.01), with their two triangles, and
  // CSR point -> incident fold edges. They carry fold constraint planes (quadric_accumulate_job.h).
  std::vector<uint32_t> fold_edges;           // 2 per edge
  std::vector<uint32_t> fold_edge_triangles;  // 2 per edge
  std::vector<uint32_t> point_fold_offsets;   // point_count + 1
  std::vector<uint32_t> point_folds;

  size_t triangle_count() const { return triangle_source.size(); }
};

// Builds the welded topology of `mesh` (which must have passed validate()). Deterministic: points
// are numbered in order of first occurrence.
WeldedMesh weld_mesh(const SkinnedMesh& mesh);

}  // namespace poselod
