// SPDX-License-Identifier: MIT
#pragma once

// Skeleton: the scene's node hierarchy (every node, joints or not, because a joint's parents
// may be plain nodes such as an "Armature" with a scale) with rest transforms, and the skins
// (joint lists with inverse bind matrices, glTF `inverseBindMatrices`, the paper's N_b).
//
// Bind globals: a joint's bind global is inverse(IBM) of the first skin that lists it; any other
// node's bind global is its parent's bind global times its rest local. bind_local(n) is then
// inverse(bind global of the parent) * bind global of n, so that composing bind locals down the
// hierarchy gives back the bind pose exactly, where every skinning matrix is the identity, even
// when the node rest pose differs from the bind pose.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/affine.h"
#include "poselod/base/status.h"

namespace poselod {

struct NodeTrs {
  double t[3] = {0, 0, 0};
  double r[4] = {0, 0, 0, 1};  // unit quaternion x, y, z, w
  double s[3] = {1, 1, 1};
  Affine3 matrix() const { return affine_from_trs(t, r, s); }
};

struct SkeletonNode {
  std::string name;
  int32_t parent = -1;
  NodeTrs rest;              // rest local transform (glTF node TRS)
  bool has_matrix = false;   // the node gave a matrix instead of TRS (cannot be animated)
  Affine3 rest_matrix;       // rest local transform as a matrix (always set)
};

struct Skin {
  std::string name;
  std::vector<uint32_t> joints;        // node indices
  std::vector<Affine3> inverse_bind;   // one per joint
};

class Skeleton {
 public:
  std::vector<SkeletonNode> nodes;
  std::vector<Skin> skins;

  // Fails with kInvalidArgument (message in `out_message`) if a parent index is out of range,
  // the hierarchy has a cycle, a skin joint is out of range or listed twice, a skin's
  // inverse_bind count differs from its joint count, or an inverse bind matrix is not finite or
  // not invertible. Call before finalize().
  Status validate(std::string* out_message = nullptr) const;

  // Computes the traversal order and the bind transforms. Requires validate() == kOk.
  void finalize();

  const std::vector<uint32_t>& order() const { return order_; }  // parents before children
  const Affine3& bind_global(size_t node) const { return bind_global_[node]; }
  const Affine3& bind_local(size_t node) const { return bind_local_[node]; }
  const Affine3& rest_global(size_t node) const { return rest_global_[node]; }
  bool is_joint(size_t node) const { return joint_skin_[node] >= 0; }
  // Children of a node (node indices, ascending).
  const std::vector<uint32_t>& children(size_t node) const { return children_[node]; }

  // Globals from per-node locals: out[n] = out[parent] * locals[n].
  void globals_from_locals(const std::vector<Affine3>& locals, std::vector<Affine3>* out) const;

  int32_t find(const std::string& name) const;  // -1 if absent

 private:
  std::vector<uint32_t> order_;
  std::vector<int32_t> joint_skin_;
  std::vector<Affine3> bind_global_, bind_local_, rest_global_;
  std::vector<std::vector<uint32_t>> children_;
};

}  // namespace poselod
