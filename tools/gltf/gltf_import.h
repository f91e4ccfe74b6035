// SPDX-License-Identifier: MIT
#pragma once

// import_scene: a loaded tinygltf::Model -> what the simplifier needs.
//  - Skeleton: every node (TRS or matrix rest transforms) and every skin (joints, inverse bind
//    matrices; identity where the skin gives none).
//  - AnimationClip per animation (translation, rotation and scale channels; morph weights and
//    channels without a target node are skipped).
//  - One MeshSource per glTF mesh instanced in the default scene: its triangle primitives
//    (TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN, indexed or not; strips and fans become lists)
//    merged into one SkinnedMesh whose material id is the primitive's slot, with every attribute
//    (NORMAL, TANGENT, TEXCOORD_n, COLOR_n, custom _NAME, morph-target deltas as "TARGETk/NAME"),
//    and JOINTS_0/WEIGHTS_0 (+ JOINTS_1/WEIGHTS_1) as 4 or 8 influence slots when the instancing
//    node has a skin. Points and lines primitives are left as they are.
// Fails, with a message naming the problem, on: no default scene content, a node with two
// parents or in a cycle, a skin joint that is not a node or not in the scene, invalid accessors
// (see gltf_accessors.h), an index out of range, a triangle index count not a multiple of 3,
// NaN or infinite positions, negative, non-finite or all-zero weights, a joint index past the
// skin, a skinned mesh primitive without joints or weights, animation samplers whose input and
// output counts disagree, and files without any triangle. Weights that do not sum to one are
// renormalized (with a warning). Flat-shaded primitives are detected (see PrimitiveSlot).
// A singular inverse bind matrix (a zero-scale helper bone) is an error naming the joint and the
// number of vertices weighted to it when any vertex is; otherwise a warning, and the skeleton gets
// an invertible stand-in (the joint's bind transform from its parent and its rest transform) that
// no vertex sees; the glTF written keeps the file's matrix. Messages and warnings quote names
// from the file through printable_text (gltf_io.h).

#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"
#include "poselod/offline/skinned_mesh.h"

namespace poselod {

struct AttributeFormat {
  int component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
  bool normalized = false;
  int type = TINYGLTF_TYPE_VEC3;
};

struct PrimitiveSlot {
  int primitive = -1;  // index in the glTF mesh's primitives
  int mode = TINYGLTF_MODE_TRIANGLES;
  std::map<std::string, AttributeFormat> attributes;  // every attribute the primitive had
  std::vector<std::map<std::string, AttributeFormat>> targets;
  uint32_t first_vertex = 0, vertex_count = 0;  // range in MeshSource::geometry
  // Flat shaded: every corner's normal is its face's normal (at least 95% of corners). Its
  // NORMAL and TANGENT values are zeroed in the geometry so that corners sharing a position and
  // UV become one wedge and can collapse; export writes per-face normals (and tangents from the
  // UVs) again.
  bool flat_shaded = false;
};

struct MeshSource {
  int mesh = -1;   // glTF mesh index
  int skin = -1;   // skin of the first node instancing it, -1 for a static mesh
  int node = -1;   // first instancing node
  SkinnedMesh geometry;
  std::vector<PrimitiveSlot> slots;  // triangle primitives, in order; material id = slot index
  std::vector<int> untouched_primitives;  // points and lines: copied unchanged
};

struct ImportedScene {
  Skeleton skeleton;
  std::vector<AnimationClip> clips;
  std::vector<MeshSource> meshes;
  std::vector<uint8_t> in_scene;  // per node: reachable from the default scene
  std::vector<std::string> warnings;

  size_t triangle_count() const;
};

bool import_scene(const tinygltf::Model& model, ImportedScene* out, std::string* error);

}  // namespace poselod
