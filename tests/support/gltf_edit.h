// SPDX-License-Identifier: MIT
#pragma once

// glTF in tests: write the procedural figure, load a file, add attribute accessors, expand
// indexed primitives, merge two models into one file.

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf/gltf_import.h"
#include "procedural/procedural_rig.h"

namespace poselod {
namespace test {

// `m` imported as the bake imports it (fails the test if it does not import).
ImportedScene import_model(const tinygltf::Model& m);

// A procedural rig (procedural_rig.h) as a glTF model (fails the test if it cannot be written).
tinygltf::Model rig_model(const ProceduralRig& rig);

// The small figure (FigureOptions{40, 2}) cut into a mesh per dominant joint (split_mesh_by_joint,
// at least 40 triangles a piece): pieces that meet along open borders; `pieces` gets their count.
tinygltf::Model figure_in_pieces(size_t* pieces);

// The procedural leg (make_leg: two joints, a bend clip) as a glTF model.
tinygltf::Model leg_model(size_t rings, size_t segments);

// Writes the procedural figure (make_figure, 2 smoothing iterations) to DIR/figure.glb; its path.
std::string write_figure(const std::string& dir, size_t resolution);

// Loads a glTF file (fails the test if it cannot be read).
tinygltf::Model load_model(const std::string& path);

// Triangles of one mesh's primitives (from their index accessors).
size_t mesh_triangles(const tinygltf::Model& m, int mesh);

// Appends `values` (count * components floats) as an accessor of the given component type
// (integers are rounded; normalized types take values in [0, 1]) and returns its index.
int add_accessor(tinygltf::Model* m, const std::vector<float>& values, int type, int component_type, bool normalized);

// Reads any accessor as floats (normalized integers mapped to [0, 1]).
std::vector<float> accessor_values(const tinygltf::Model& m, int accessor);

// Stores the positions of the skinned mesh node `mesh_node`'s mesh as `bits`-bit integers
// (0 .. 2^bits - 1) of `component_type` (UNSIGNED_SHORT or SHORT), normalized or not, as
// gltfpack writes a skinned mesh (KHR_mesh_quantization, in extensionsUsed and
// extensionsRequired): one uniform scale and an offset from the positions' bounding box, folded
// into the skin's inverse bind matrices (IBM * T(offset) * S(scale)); the mesh and skin move to a
// new unnamed child of `mesh_node` whose translation and scale are that dequantization (which
// glTF ignores for a skinned mesh). The mesh must have no morph targets. Returns the quantization
// step in model units.
double quantize_positions(tinygltf::Model* m, int mesh_node, int component_type, bool normalized, int bits = 14);

// Replaces every indexed primitive by a non-indexed one with the same triangles.
void expand_indices(tinygltf::Model* m);

// Appends b's nodes, meshes, skins, materials, accessors, views and animations to a, with its
// scene roots added to a's default scene.
void merge_models(tinygltf::Model* a, const tinygltf::Model& b);

}  // namespace test
}  // namespace poselod
