// SPDX-License-Identifier: MIT
#pragma once

// A test character built the way real ones are: make_figure's body cut into a mesh per dominant
// joint (split_mesh_by_joint: pieces meeting along open borders), plus the parts characters carry,
// each its own mesh with the body's material:
//  - eyes (two closed spheres, partly inside the head) and teeth (a closed bar), skinned to Head
//    with weight 1: small closed pieces;
//  - hair cards: 16 two-sided quads behind the head (each side its own vertices, normals
//    opposite), skinned to Head: open, non-manifold where the sides meet;
//  - a belt (a thin closed ring around the hips, skinned to Hips) and chest and back plates (thin
//    closed curved slabs, skinned to Spine2): thin shells close to the body; eight studs on the
//    belt (tiny closed spheres of 3 mm, each its own mesh, skinned to Hips);
//  - a helmet (a closed half-sphere shell over the head) and a sword (a closed bar along +Z from
//    the right hand), static meshes on nodes parented to Head and RightHand: rigid props.
// Metres, y up, in the figure's T-pose; deterministic (the same options give the same bytes).
// Every accessory mesh has POSITION, NORMAL and TEXCOORD_0 (and JOINTS_0/WEIGHTS_0 when skinned).

#include <cstddef>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "procedural_rig.h"

namespace poselod {

struct CharacterParts {
  std::vector<std::string> body;         // the body pieces' mesh names
  std::vector<std::string> closed;       // eyes, teeth, belt, plates, studs: small or thin closed pieces
  std::vector<std::string> cards;        // the hair cards' mesh
  std::vector<std::string> rigid;        // helmet, sword: static meshes under joints
};

// The figure (`options`) as such a character; body pieces of at least `min_piece_triangles`
// (0: the body stays one mesh, the same character uncut). False, with a message, when the figure
// cannot be cut.
bool make_parts_character(const FigureOptions& options, size_t min_piece_triangles, tinygltf::Model* out,
                          CharacterParts* parts, std::string* error);

}  // namespace poselod
