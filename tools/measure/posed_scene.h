// SPDX-License-Identifier: MIT
#pragma once

// A test pose, and the world-space triangles of a whole scene in that pose.
//
// A TestPose gives a local transform per node of the reference file. It applies to a candidate
// node by node when the candidate has the same node names in the same order (files made from
// the reference), by name otherwise (candidates from other tools); candidate nodes it does not
// name, or that the pose leaves out (`given` 0: nodes a clip does not animate), keep their rest
// transform. A bind pose instead puts every node of each scene at that scene's own bind pose
// (bind_locals below).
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

// The bind pose: where the skin puts every skinned mesh undeformed. For each skin, its bind frame
// (bind_frames) is the skinning matrix all its joints have there: mostly the identity, so that the
// bind pose is the pose of the inverse bind matrices (Skeleton::bind_global) and the mesh is its
// accessor values, even when the nodes' rest pose differs. But gltfpack stores positions as
// integers (KHR_mesh_quantization) and folds their dequantization D into the inverse bind
// matrices: there the bind pose has every skinning matrix equal to D, the dequantized mesh, not
// the integers. A skin's bind frame is, in this order:
//  - the skinning matrix its joints share in the rest pose, when the rest pose leaves its meshes
//    undeformed (the skinning matrices of all the joints that move their vertices agree, to 1e-4
//    of the meshes' size over their bounding box): the rest pose is the bind pose (the identity
//    when that matrix is the identity to the same tolerance, as in most files);
//  - the local, else the global, transform of the first node instancing one of its meshes, when
//    the inverse bind matrices' bone lengths differ from the rest pose's (median ratio off by more
//    than 1%) and those mapped by that transform match them: gltfpack also writes D as the
//    transform of the mesh node, a child of the node that instanced the mesh (glTF ignores a
//    skinned mesh node's transform, which is otherwise no part of the bind pose);
//  - the identity.
std::vector<Affine3> bind_frames(const ImportedScene& scene);
// The bind pose's node globals: a joint's is its skin's bind frame times Skeleton::bind_global
// (so that its skinning matrix is that frame); any other node's is its parent's times its rest
// local, as in Skeleton.
std::vector<Affine3> bind_globals(const ImportedScene& scene);
// The bind pose's node locals (composing them gives bind_globals): Skeleton::bind_local when
// every bind frame is the identity.
std::vector<Affine3> bind_locals(const ImportedScene& scene);

// Node globals of `scene` in `pose`.
std::vector<Affine3> pose_globals(const ImportedScene& scene, const TestPose& pose);

PosedGeometry pose_scene(const ImportedScene& scene, const TestPose& pose);

// Joints (nodes some skin lists) of a scene.
size_t joint_count(const ImportedScene& scene);
// How many of `candidate`'s joints the poses of `reference` move (pose_globals): with the same
// node names in the same order, the joints that are joints in both; otherwise those named as a
// joint of the reference (unnamed joints match nothing). The others keep their rest transforms.
size_t matched_joints(const ImportedScene& reference, const ImportedScene& candidate);

// Bounding box of the scene in its bind pose; returns the diagonal length.
double bind_bounds(const ImportedScene& scene, float out_min[3], float out_max[3]);

}  // namespace poselod
