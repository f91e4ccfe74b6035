// SPDX-License-Identifier: MIT
#pragma once

// Helpers shared by the tests: skinning a mesh into a pose, brute-force surface distances,
// topology checks, temporary folders and running the `poselod` binary.

#include <cstddef>
#include <string>
#include <vector>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/offline/skinning_poses.h"

namespace poselod {
namespace test {

// Skinning matrices of skin 0 for one set of node local transforms.
SkinningPoses pose_from_locals(const Skeleton& skeleton, const std::vector<NodeTrs>& locals);
SkinningPoses pose_from_clip(const Skeleton& skeleton, const AnimationClip& clip, double time);

// Posed positions, xyz interleaved (a static mesh is returned as it is).
std::vector<double> skin(const SkinnedMesh& mesh, const SkinningPoses& poses, size_t pose = 0);

// Symmetric surface distance between two triangle soups (xyz positions + indices), from the
// vertices, triangle centroids and `samples_per_triangle` fixed-seed area samples of each side
// to the exact closest point on the other (brute force).
struct Distance {
  double hausdorff = 0, rms = 0, mean = 0;
};
Distance surface_distance(const std::vector<double>& pa, const std::vector<uint32_t>& ia, const std::vector<double>& pb,
                          const std::vector<uint32_t>& ib, int samples_per_triangle = 2);
double point_triangle_distance_sq(const double p[3], const double a[3], const double b[3], const double c[3]);

// Topology after welding vertices with identical positions.
struct Topology {
  size_t non_manifold_edges = 0;   // used by more than two triangles
  size_t border_edges = 0;         // used once
  size_t inconsistent_edges = 0;   // two triangles traversing the edge in the same direction
  size_t degenerate_triangles = 0; // two corners at one position, or zero area
  size_t duplicate_triangles = 0;  // same three positions as another triangle
};
Topology topology(const SkinnedMesh& mesh);

// Temporary folder under the build tree, emptied on construction.
std::string temp_dir(const std::string& name);
bool file_exists(const std::string& path);
std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& bytes);
// Files in a folder (names only).
std::vector<std::string> list_dir(const std::string& dir);

// Runs a shell command; returns its exit code (-1 if it was killed by a signal) and puts what it
// wrote on stdout in `output`.
int run_shell(const std::string& command, std::string* output);

// Runs the poselod binary with `args` (shell-quoted here); returns the exit code and puts
// stdout+stderr in `output`.
int run_poselod(const std::vector<std::string>& args, std::string* output);

// Folder of the real characters, or "" when it is absent (tests then skip).
std::string shared_models();

}  // namespace test
}  // namespace poselod
