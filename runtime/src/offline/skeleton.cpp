// SPDX-License-Identifier: MIT
#include "poselod/offline/skeleton.h"

#include "internal/invalid.h"

#include <functional>

namespace poselod {
Status Skeleton::validate(std::string* out_message) const {
  const size_t n = nodes.size();
  for (size_t i = 0; i < n; ++i) {
    const int32_t p = nodes[i].parent;
    if (p < -1 || p >= int32_t(n) || p == int32_t(i))
      return internal::invalid(out_message, "node " + std::to_string(i) + " has an invalid parent");
    if (!nodes[i].rest_matrix.is_finite())
      return internal::invalid(out_message, "node " + std::to_string(i) + " has a non-finite transform");
  }
  // Cycle check in O(n): walk up from each unvisited node, marking the path; meeting the
  // current path again is a cycle, meeting a finished node ends the walk.
  std::vector<uint8_t> state(n, 0);  // 0 unvisited, 1 on the current path, 2 done
  std::vector<size_t> path;
  for (size_t i = 0; i < n; ++i) {
    path.clear();
    int32_t p = int32_t(i);
    while (p >= 0 && state[size_t(p)] == 0) {
      state[size_t(p)] = 1;
      path.push_back(size_t(p));
      p = nodes[size_t(p)].parent;
    }
    if (p >= 0 && state[size_t(p)] == 1)
      return internal::invalid(out_message, "the node hierarchy has a cycle through node " + std::to_string(p));
    for (size_t k : path) state[k] = 2;
  }
  for (size_t s = 0; s < skins.size(); ++s) {
    const Skin& skin = skins[s];
    if (skin.inverse_bind.size() != skin.joints.size())
      return internal::invalid(out_message, "skin " + std::to_string(s) + " has " + std::to_string(skin.inverse_bind.size()) +
                                   " inverse bind matrices for " + std::to_string(skin.joints.size()) + " joints");
    std::vector<uint8_t> seen(n, 0);
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const uint32_t node = skin.joints[j];
      if (node >= n) return internal::invalid(out_message, "skin " + std::to_string(s) + " joint " + std::to_string(j) + " is not a node");
      if (seen[node]) return internal::invalid(out_message, "skin " + std::to_string(s) + " lists node " + std::to_string(node) + " twice");
      seen[node] = 1;
      bool ok = false;
      inverse(skin.inverse_bind[j], &ok);
      if (!skin.inverse_bind[j].is_finite() || !ok)
        return internal::invalid(out_message, "skin " + std::to_string(s) + " joint " + std::to_string(j) +
                                     " has a non-finite or singular inverse bind matrix");
    }
  }
  return Status::kOk;
}

void Skeleton::finalize() {
  const size_t n = nodes.size();
  children_.assign(n, {});
  for (size_t i = 0; i < n; ++i)
    if (nodes[i].parent >= 0) children_[size_t(nodes[i].parent)].push_back(uint32_t(i));
  order_.clear();
  order_.reserve(n);
  std::vector<uint32_t> stack;
  for (size_t i = n; i-- > 0;)
    if (nodes[i].parent < 0) stack.push_back(uint32_t(i));
  while (!stack.empty()) {
    const uint32_t i = stack.back();
    stack.pop_back();
    order_.push_back(i);
    for (size_t k = children_[i].size(); k-- > 0;) stack.push_back(children_[i][k]);
  }
  joint_skin_.assign(n, -1);
  std::vector<Affine3> joint_bind(n);
  for (size_t s = skins.size(); s-- > 0;)  // first skin wins
    for (size_t j = 0; j < skins[s].joints.size(); ++j) {
      joint_skin_[skins[s].joints[j]] = int32_t(s);
      joint_bind[skins[s].joints[j]] = inverse(skins[s].inverse_bind[j]);
    }
  bind_global_.assign(n, Affine3());
  bind_local_.assign(n, Affine3());
  rest_global_.assign(n, Affine3());
  for (uint32_t i : order_) {
    const int32_t p = nodes[i].parent;
    const Affine3 parent_rest = p >= 0 ? rest_global_[size_t(p)] : Affine3::identity();
    const Affine3 parent_bind = p >= 0 ? bind_global_[size_t(p)] : Affine3::identity();
    rest_global_[i] = parent_rest * nodes[i].rest_matrix;
    bind_global_[i] = joint_skin_[i] >= 0 ? joint_bind[i] : parent_bind * nodes[i].rest_matrix;
    bind_local_[i] = inverse(parent_bind) * bind_global_[i];
  }
}

void Skeleton::globals_from_locals(const std::vector<Affine3>& locals, std::vector<Affine3>* out) const {
  out->resize(nodes.size());
  for (uint32_t i : order_) {
    const int32_t p = nodes[i].parent;
    (*out)[i] = p >= 0 ? (*out)[size_t(p)] * locals[i] : locals[i];
  }
}

int32_t Skeleton::find(const std::string& name) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return int32_t(i);
  return -1;
}

}  // namespace poselod
