// SPDX-License-Identifier: MIT
#pragma once

// A test pose, and the world-space triangles of a whole scene in that pose.
//
// A TestPose gives a local transform per node of the reference file. It applies to a candidate
// node by node when the candidate has the same node names in the same order (files made from
// the reference), by name otherwise (candidates from other tools); candidate nodes it does not
// name, or that the pose leaves out (`given` 0: nodes a clip does not animate), keep their rest
// transform. A bind pose instead puts every node of each scene at that
// scene's own bind pose (from its inverse bind matrices).
//
// pose_scene skins every imported mesh (skinned meshes with their own weights and inverse bind
// matrices, static meshes by their node's global transform) into one triangle soup.

#include <string>
#include <vector>

#include "gltf/gltf_import.h"
#include "poselod/base/affine.h"

namespace poselod {

struct TestPose {
  std::string label;
  bool bind = false;
  std::vector<std::string> names;  // reference node names, in reference order
  std::vector<Affine3> locals;     // one per reference node
  std::vector<uint8_t> given;      // per reference node: 0 = keep each scene's rest transform
};

struct PosedGeometry {
  std::vector<float> positions;         // xyz
  std::vector<uint32_t> indices;        // 3 per triangle
  std::vector<uint32_t> triangle_mesh;  // index into ImportedScene::meshes, per triangle
  size_t triangle_count() const { return indices.size() / 3; }
};

// Node globals of `scene` in `pose`.
std::vector<Affine3> pose_globals(const ImportedScene& scene, const TestPose& pose);

PosedGeometry pose_scene(const ImportedScene& scene, const TestPose& pose);

// Bounding box of the scene in its bind pose; returns the diagonal length.
double bind_bounds(const ImportedScene& scene, float out_min[3], float out_max[3]);

}  // namespace poselod
