// SPDX-License-Identifier: MIT
#pragma once

// SkinnedMesh: one triangle mesh ready for simplification, in structure-of-arrays form.
//
// Vertices are render vertices (glTF accessor elements). Several may share a position (UV or
// normal seams, material boundaries); the simplifier welds those into one vertex for collapses.
// - positions: x[], y[], z[] in model units, bind (reference) pose;
// - skin influences: `influence_count` fixed slots (0 for a static mesh, 4 or 8), slot s of vertex
//   v is (joints[s][v], weights[s][v]); weights of a vertex sum to 1, unused slots have weight 0;
// - named float attributes (normals, UVs, tangents, colours, morph-target deltas), each
//   vertex-major with `component_count` floats per vertex;
// - triangles: 3 indices each, counter-clockwise front faces, and a material id per triangle
//   (the glTF primitive the triangle came from; collapses keep material boundaries).
//
// The mesh owns its storage (std::vector); views into it stay valid while it is not resized.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/attribute_kind.h"
#include "poselod/base/status.h"

namespace poselod {

constexpr uint32_t kMaxInfluences = 8;

struct VertexAttribute {
  std::string name;             // glTF semantic: "NORMAL", "TEXCOORD_0", "TARGET1/POSITION", ...
  AttributeKind kind = AttributeKind::kGeneric;
  uint32_t component_count = 0;  // 1..4
  std::vector<float> values;     // vertex_count * component_count, vertex-major
};

struct SkinnedMesh {
  std::vector<float> x, y, z;  // one per vertex
  uint32_t influence_count = 0;  // 0, 4 or 8 slots per vertex
  uint32_t joint_count = 0;      // joints in the skin; every used joint index is below it
  std::vector<uint16_t> joints[kMaxInfluences];  // slot-major: joints[s][v]
  std::vector<float> weights[kMaxInfluences];    // slot-major: weights[s][v]
  std::vector<VertexAttribute> attributes;
  std::vector<uint32_t> indices;    // 3 per triangle
  std::vector<uint32_t> materials;  // 1 per triangle

  size_t vertex_count() const { return x.size(); }
  size_t triangle_count() const { return indices.size() / 3; }

  // Checks that the mesh can be simplified. Fails with kInvalidArgument, and a message naming the
  // first problem in `out_message` (may be null), if:
  //  - the position streams differ in size, or indices.size() is not 3 * materials.size();
  //  - an index is out of range, or a position is NaN or infinite;
  //  - influence_count is not 0, 4 or 8, an influence stream has the wrong size, a weight is
  //    negative or non-finite, a vertex's weights are all zero, or a used joint is >= joint_count;
  //  - an attribute has 0 or more than 4 components or the wrong number of values.
  Status validate(std::string* out_message = nullptr) const;
};

}  // namespace poselod
