// SPDX-License-Identifier: MIT
#include "posed_scene.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace poselod {
namespace {

double distance(const double a[3], const double b[3]) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

bool is_identity(const Affine3& a) {
  const Affine3 id = Affine3::identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (a.m[r][c] != id.m[r][c]) return false;
  return true;
}

// The skinning matrix a skin's joints share in the rest pose, if they do over its meshes' box;
// the identity when it is the identity within that tolerance.
bool rest_frame(const ImportedScene& scene, size_t skin_index, Affine3* out) {
  const Skeleton& sk = scene.skeleton;
  const Skin& skin = sk.skins[skin_index];
  std::vector<uint8_t> used(skin.joints.size(), 0);
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const MeshSource& src : scene.meshes) {
    const SkinnedMesh& mesh = src.geometry;
    if (src.skin != int(skin_index)) continue;
    for (uint32_t s = 0; s < mesh.influence_count; ++s)
      for (size_t v = 0; v < mesh.vertex_count(); ++v)
        if (mesh.weights[s][v] > 0 && mesh.joints[s][v] < used.size()) used[mesh.joints[s][v]] = 1;
    for (size_t v = 0; v < mesh.vertex_count(); ++v) {
      const double p[3] = {mesh.x[v], mesh.y[v], mesh.z[v]};
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
  }
  if (!(lo[0] <= hi[0])) return false;  // no vertex
  // The corners of the box (accessor values), moved by each used joint's skinning matrix at rest.
  double corners[8][3];
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 3; ++k) corners[c][k] = (c >> k) & 1 ? hi[k] : lo[k];
  bool have_first = false;
  double first[8][3] = {}, tolerance = 0;
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    if (!used[j]) continue;
    const Affine3 k = sk.rest_global(skin.joints[j]) * skin.inverse_bind[j];
    double at_rest[8][3];
    for (int c = 0; c < 8; ++c) k.apply(corners[c], at_rest[c]);
    if (!have_first) {
      have_first = true;
      *out = k;
      for (int c = 0; c < 8; ++c)
        for (int i = 0; i < 3; ++i) first[c][i] = at_rest[c][i];
      tolerance = 1e-4 * distance(first[0], first[7]);  // of the moved box's diagonal
      continue;
    }
    for (int c = 0; c < 8; ++c)
      if (distance(at_rest[c], first[c]) > tolerance) return false;  // deformed at rest
  }
  bool moved = false;
  for (int c = 0; c < 8; ++c) moved |= distance(first[c], corners[c]) > tolerance;
  if (!moved) *out = Affine3::identity();
  return have_first;
}

// Median ratio of the skin's bone lengths (a joint to its parent joint) in the rest pose to those
// of its inverse bind matrices' pose mapped by `frame`; 1 without bones.
double bone_length_ratio(const Skeleton& sk, const Skin& skin, const Affine3& frame) {
  std::unordered_map<uint32_t, size_t> slot;
  for (size_t j = 0; j < skin.joints.size(); ++j) slot.emplace(skin.joints[j], j);
  std::vector<double> ratios;
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const int32_t parent = sk.nodes[skin.joints[j]].parent;
    auto it = parent >= 0 ? slot.find(uint32_t(parent)) : slot.end();
    if (it == slot.end()) continue;
    const Affine3 child_bind = frame * inverse(skin.inverse_bind[j]), parent_bind = frame * inverse(skin.inverse_bind[it->second]);
    const Affine3& child_rest = sk.rest_global(skin.joints[j]);
    const Affine3& parent_rest = sk.rest_global(uint32_t(parent));
    const double cb[3] = {child_bind.m[0][3], child_bind.m[1][3], child_bind.m[2][3]};
    const double pb[3] = {parent_bind.m[0][3], parent_bind.m[1][3], parent_bind.m[2][3]};
    const double cr[3] = {child_rest.m[0][3], child_rest.m[1][3], child_rest.m[2][3]};
    const double pr[3] = {parent_rest.m[0][3], parent_rest.m[1][3], parent_rest.m[2][3]};
    const double bind_length = distance(cb, pb), rest_length = distance(cr, pr);
    if (bind_length > 0 && rest_length > 0) ratios.push_back(rest_length / bind_length);
  }
  if (ratios.empty()) return 1;
  std::nth_element(ratios.begin(), ratios.begin() + long(ratios.size() / 2), ratios.end());
  return ratios[ratios.size() / 2];
}

bool same_bone_lengths(double ratio) { return std::fabs(ratio - 1) <= 0.01; }

}  // namespace

std::vector<Affine3> bind_frames(const ImportedScene& scene) {
  const Skeleton& sk = scene.skeleton;
  std::vector<Affine3> frames(sk.skins.size());
  for (size_t s = 0; s < sk.skins.size(); ++s) {
    Affine3 frame;
    if (rest_frame(scene, s, &frame)) {
      frames[s] = frame;
      continue;
    }
    if (same_bone_lengths(bone_length_ratio(sk, sk.skins[s], Affine3::identity()))) continue;
    for (const MeshSource& src : scene.meshes)
      if (src.skin == int(s) && src.node >= 0) {
        // gltfpack writes the mesh node as a child of the node that instanced the mesh, its own
        // transform the dequantization: its local transform, else its global one.
        for (const Affine3* node : {&sk.nodes[size_t(src.node)].rest_matrix, &sk.rest_global(size_t(src.node))})
          if (same_bone_lengths(bone_length_ratio(sk, sk.skins[s], *node))) {
            frames[s] = *node;
            break;
          }
        break;
      }
  }
  return frames;
}

std::vector<Affine3> bind_globals(const ImportedScene& scene) {
  const Skeleton& sk = scene.skeleton;
  const std::vector<Affine3> frames = bind_frames(scene);
  // A joint's skin: the first that lists it, as Skeleton's bind globals take.
  std::vector<int32_t> skin_of(sk.nodes.size(), -1);
  for (size_t s = sk.skins.size(); s-- > 0;)
    for (uint32_t j : sk.skins[s].joints) skin_of[j] = int32_t(s);
  std::vector<Affine3> globals(sk.nodes.size());
  for (uint32_t i : sk.order()) {
    const int32_t p = sk.nodes[i].parent;
    if (skin_of[i] >= 0)
      globals[i] = frames[size_t(skin_of[i])] * sk.bind_global(i);
    else
      globals[i] = (p >= 0 ? globals[size_t(p)] : Affine3::identity()) * sk.nodes[i].rest_matrix;
  }
  return globals;
}

std::vector<Affine3> bind_locals(const ImportedScene& scene) {
  const Skeleton& sk = scene.skeleton;
  std::vector<Affine3> locals(sk.nodes.size());
  bool identity = true;
  for (const Affine3& f : bind_frames(scene)) identity = identity && is_identity(f);
  if (identity) {
    for (size_t n = 0; n < sk.nodes.size(); ++n) locals[n] = sk.bind_local(n);
    return locals;
  }
  const std::vector<Affine3> globals = bind_globals(scene);
  for (size_t n = 0; n < sk.nodes.size(); ++n) {
    const int32_t p = sk.nodes[n].parent;
    locals[n] = p >= 0 ? inverse(globals[size_t(p)]) * globals[n] : globals[n];
  }
  return locals;
}

std::vector<Affine3> pose_globals(const ImportedScene& scene, const TestPose& pose) {
  const Skeleton& sk = scene.skeleton;
  std::vector<Affine3> locals(sk.nodes.size()), globals;
  if (pose.bind) {
    sk.globals_from_locals(bind_locals(scene), &globals);
    return globals;
  }
  bool same_nodes = pose.names.size() == sk.nodes.size();
  for (size_t n = 0; same_nodes && n < sk.nodes.size(); ++n) same_nodes = pose.names[n] == sk.nodes[n].name;
  std::unordered_map<std::string, size_t> by_name;
  if (!same_nodes)
    for (size_t i = 0; i < pose.names.size(); ++i) by_name.emplace(pose.names[i], i);
  for (size_t n = 0; n < sk.nodes.size(); ++n) {
    size_t r = n;
    if (!same_nodes) {
      auto it = by_name.find(sk.nodes[n].name);
      r = it != by_name.end() ? it->second : pose.names.size();
    }
    const bool given = r < pose.names.size() && (pose.given.empty() || pose.given[r]);
    locals[n] = given ? pose.locals[r] : sk.nodes[n].rest_matrix;
  }
  sk.globals_from_locals(locals, &globals);
  return globals;
}

PosedGeometry pose_scene(const ImportedScene& scene, const TestPose& pose) {
  const std::vector<Affine3> g = pose_globals(scene, pose);
  PosedGeometry out;
  for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const MeshSource& src = scene.meshes[mi];
    const SkinnedMesh& mesh = src.geometry;
    const uint32_t base = uint32_t(out.positions.size() / 3);
    std::vector<Affine3> k;
    if (src.skin >= 0) {
      const Skin& skin = scene.skeleton.skins[size_t(src.skin)];
      k.resize(skin.joints.size());
      for (size_t j = 0; j < skin.joints.size(); ++j) k[j] = g[skin.joints[j]] * skin.inverse_bind[j];
    }
    const Affine3 node = src.node >= 0 ? g[size_t(src.node)] : Affine3::identity();
    for (size_t v = 0; v < mesh.vertex_count(); ++v) {
      const double p[3] = {mesh.x[v], mesh.y[v], mesh.z[v]};
      double q[3];
      if (src.skin >= 0 && mesh.influence_count > 0) {
        Affine3 m;
        for (auto& row : m.m)
          for (double& e : row) e = 0;
        for (uint32_t s = 0; s < mesh.influence_count; ++s) {
          const double w = mesh.weights[s][v];
          if (w == 0) continue;
          const Affine3& kj = k[mesh.joints[s][v]];
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m.m[r][c] += w * kj.m[r][c];
        }
        m.apply(p, q);
      } else {
        node.apply(p, q);
      }
      for (double c : q) out.positions.push_back(float(c));
    }
    for (uint32_t i : mesh.indices) out.indices.push_back(base + i);
    out.triangle_mesh.insert(out.triangle_mesh.end(), mesh.triangle_count(), uint32_t(mi));
  }
  return out;
}

size_t joint_count(const ImportedScene& scene) {
  size_t n = 0;
  for (size_t i = 0; i < scene.skeleton.nodes.size(); ++i) n += scene.skeleton.is_joint(i) ? 1 : 0;
  return n;
}

size_t matched_joints(const ImportedScene& reference, const ImportedScene& candidate) {
  const Skeleton& rs = reference.skeleton;
  const Skeleton& cs = candidate.skeleton;
  bool same_nodes = rs.nodes.size() == cs.nodes.size();
  for (size_t n = 0; same_nodes && n < cs.nodes.size(); ++n) same_nodes = rs.nodes[n].name == cs.nodes[n].name;
  std::unordered_set<std::string> names;
  if (!same_nodes)
    for (size_t n = 0; n < rs.nodes.size(); ++n)
      if (rs.is_joint(n) && !rs.nodes[n].name.empty()) names.insert(rs.nodes[n].name);
  size_t matched = 0;
  for (size_t n = 0; n < cs.nodes.size(); ++n)
    if (cs.is_joint(n) && (same_nodes ? rs.is_joint(n) : names.count(cs.nodes[n].name) > 0)) ++matched;
  return matched;
}

double bind_bounds(const ImportedScene& scene, float out_min[3], float out_max[3]) {
  TestPose bind;
  bind.bind = true;
  const PosedGeometry geometry = pose_scene(scene, bind);
  for (int k = 0; k < 3; ++k) out_min[k] = HUGE_VALF, out_max[k] = -HUGE_VALF;
  for (size_t i = 0; i < geometry.positions.size(); ++i) {
    out_min[i % 3] = std::min(out_min[i % 3], geometry.positions[i]);
    out_max[i % 3] = std::max(out_max[i % 3], geometry.positions[i]);
  }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += double(out_max[k] - out_min[k]) * double(out_max[k] - out_min[k]);
  return std::sqrt(d);
}

}  // namespace poselod
