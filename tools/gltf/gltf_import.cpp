// SPDX-License-Identifier: MIT
#include "gltf_import.h"

#include <algorithm>
#include <set>

#include "gltf_accessors.h"
#include "gltf_io.h"
#include "gltf_read_mesh.h"

namespace poselod {
namespace {

using Attributes = std::map<std::string, int>;

using internal::mesh_label;
using internal::read_mesh;

// A joint whose inverse bind matrix is singular (exporters write zero-scale helper bones so).
struct SingularJoint {
  size_t skin, joint;
};

// The transform a node has in the bind pose when its own inverse bind matrix cannot be inverted:
// its parent's bind transform times its rest transform, as for a node that is not a joint; when
// that is singular too (a zero rest scale), only its translation. Always finite and invertible.
Affine3 substitute_bind(const Affine3& t) {
  bool invertible = false;
  inverse(t, &invertible);
  if (t.is_finite() && invertible) return t;
  Affine3 out = Affine3::identity();
  for (int i = 0; i < 3; ++i) out.m[i][3] = t.m[i][3];
  return out.is_finite() ? out : Affine3::identity();
}

// Gives each singular joint the inverse of a bind transform worked out as Skeleton::finalize does
// (the first skin that lists a node defines its bind transform), with substitute_bind where the
// matrix is singular, and finalizes again. Only vertices weighted to such a joint would see the
// difference, and a file with any is refused (check_singular_joints).
void replace_singular_inverse_binds(const std::vector<SingularJoint>& singular, Skeleton* sk) {
  const size_t n = sk->nodes.size();
  std::vector<int> first_skin(n, -1);
  std::vector<size_t> first_joint(n, 0);
  std::set<std::pair<size_t, size_t>> is_singular;
  for (const SingularJoint& s : singular) is_singular.insert({s.skin, s.joint});
  for (size_t s = sk->skins.size(); s-- > 0;)
    for (size_t j = 0; j < sk->skins[s].joints.size(); ++j) {
      first_skin[sk->skins[s].joints[j]] = int(s);
      first_joint[sk->skins[s].joints[j]] = j;
    }
  std::vector<Affine3> bind(n, Affine3::identity());
  for (uint32_t i : sk->order()) {
    const int32_t p = sk->nodes[i].parent;
    const Affine3 from_parent = (p >= 0 ? bind[size_t(p)] : Affine3::identity()) * sk->nodes[i].rest_matrix;
    if (first_skin[i] < 0)
      bind[i] = from_parent;
    else if (is_singular.count({size_t(first_skin[i]), first_joint[i]}))
      bind[i] = substitute_bind(from_parent);
    else
      bind[i] = inverse(sk->skins[size_t(first_skin[i])].inverse_bind[first_joint[i]]);
  }
  for (const SingularJoint& s : singular) {
    Skin& skin = sk->skins[s.skin];
    skin.inverse_bind[s.joint] = inverse(bind[skin.joints[s.joint]]);
  }
  sk->finalize();
}

// A singular joint no vertex is weighted to bakes with a warning; one that vertices use is an
// error naming it and how many vertices use it. One pass over the vertices of each skin's meshes.
bool check_singular_joints(const std::vector<SingularJoint>& singular, ImportedScene* scene, std::string* error) {
  std::vector<std::vector<size_t>> users(scene->skeleton.skins.size());  // per skin and joint: vertices
  for (const SingularJoint& s : singular) users[s.skin].assign(scene->skeleton.skins[s.skin].joints.size(), 0);
  for (const MeshSource& m : scene->meshes) {
    if (m.skin < 0 || users[size_t(m.skin)].empty()) continue;
    std::vector<size_t>& count = users[size_t(m.skin)];
    const SkinnedMesh& g = m.geometry;
    for (size_t v = 0; v < g.vertex_count(); ++v)
      for (uint32_t k = 0; k < g.influence_count; ++k) {
        const uint32_t j = g.joints[k][v];
        if (!(g.weights[k][v] > 0) || j >= count.size()) continue;
        bool counted = false;  // the same joint in an earlier slot of this vertex
        for (uint32_t e = 0; e < k; ++e) counted |= g.weights[e][v] > 0 && g.joints[e][v] == j;
        if (!counted) ++count[j];
      }
  }
  for (const SingularJoint& s : singular) {
    const size_t used = users[s.skin][s.joint];
    const uint32_t node = scene->skeleton.skins[s.skin].joints[s.joint];
    const std::string label = "skin " + std::to_string(s.skin) + " joint " + std::to_string(s.joint) + " (node " +
                              std::to_string(node) + " '" + scene->skeleton.nodes[node].name + "')";
    if (used > 0) {
      *error = label + " has a singular inverse bind matrix, and " + std::to_string(used) +
               (used == 1 ? " vertex is" : " vertices are") + " weighted to it";
      return false;
    }
    scene->warnings.push_back(label +
                              " has a singular inverse bind matrix; no vertex is weighted to it, so the bake goes on "
                              "and the output keeps the matrix as it is");
  }
  return true;
}

bool read_nodes(const tinygltf::Model& model, ImportedScene* scene, std::vector<SingularJoint>* singular,
                std::string* error) {
  Skeleton& sk = scene->skeleton;
  const size_t n = model.nodes.size();
  sk.nodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const tinygltf::Node& node = model.nodes[i];
    SkeletonNode& out = sk.nodes[i];
    out.name = node.name.empty() ? "node" + std::to_string(i) : node.name;
    if (node.matrix.size() == 16) {
      out.has_matrix = true;
      out.rest_matrix = Affine3::from_column_major(node.matrix.data());
    } else {
      if (!node.matrix.empty()) {
        *error = "node " + std::to_string(i) + " has a matrix with " + std::to_string(node.matrix.size()) + " values";
        return false;
      }
      if (node.translation.size() == 3) std::copy(node.translation.begin(), node.translation.end(), out.rest.t);
      if (node.rotation.size() == 4) std::copy(node.rotation.begin(), node.rotation.end(), out.rest.r);
      if (node.scale.size() == 3) std::copy(node.scale.begin(), node.scale.end(), out.rest.s);
      out.rest_matrix = out.rest.matrix();
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (int c : model.nodes[i].children) {
      if (c < 0 || size_t(c) >= n) {
        *error = "node " + std::to_string(i) + " has child " + std::to_string(c) + ", which does not exist";
        return false;
      }
      if (sk.nodes[size_t(c)].parent != -1) {
        *error = "node " + std::to_string(c) + " has more than one parent";
        return false;
      }
      sk.nodes[size_t(c)].parent = int32_t(i);
    }
  }
  for (size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& skin = model.skins[s];
    Skin out;
    out.name = skin.name;
    for (int j : skin.joints) {
      if (j < 0 || size_t(j) >= n) {
        *error = "skin " + std::to_string(s) + " lists joint node " + std::to_string(j) + ", which does not exist";
        return false;
      }
      out.joints.push_back(uint32_t(j));
    }
    if (skin.inverseBindMatrices >= 0) {
      std::vector<float> m;
      int nc = 0;
      if (!read_accessor_floats(model, skin.inverseBindMatrices, {TINYGLTF_TYPE_MAT4}, &m, &nc, error)) {
        *error = "skin " + std::to_string(s) + " inverse bind matrices: " + *error;
        return false;
      }
      if (m.size() / 16 < out.joints.size()) {
        *error = "skin " + std::to_string(s) + " has " + std::to_string(m.size() / 16) +
                 " inverse bind matrices for " + std::to_string(out.joints.size()) + " joints";
        return false;
      }
      for (size_t j = 0; j < out.joints.size(); ++j) {
        out.inverse_bind.push_back(Affine3::from_column_major(&m[j * 16]));
        bool invertible = false;
        inverse(out.inverse_bind.back(), &invertible);
        if (out.inverse_bind.back().is_finite() && !invertible) {
          singular->push_back({s, j});
          out.inverse_bind.back() = Affine3::identity();  // replaced once the bind pose is known (below)
        }
      }
    } else {
      out.inverse_bind.assign(out.joints.size(), Affine3::identity());
    }
    sk.skins.push_back(std::move(out));
  }
  if (Status st = sk.validate(error); st != Status::kOk) return false;
  sk.finalize();
  if (!singular->empty()) replace_singular_inverse_binds(*singular, &sk);
  return true;
}

bool read_clips(const tinygltf::Model& model, ImportedScene* scene, std::string* error) {
  for (size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& anim = model.animations[a];
    AnimationClip clip;
    clip.name = anim.name.empty() ? "animation" + std::to_string(a) : anim.name;
    const std::string where = "animation " + std::to_string(a) + " '" + clip.name + "'";
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      if (ch.target_node < 0) continue;  // targets defined by an extension
      if (size_t(ch.target_node) >= model.nodes.size()) {
        *error = where + " channel " + std::to_string(c) + " targets node " + std::to_string(ch.target_node) +
                 ", which does not exist";
        return false;
      }
      AnimationChannel out;
      out.node = uint32_t(ch.target_node);
      if (ch.target_path == "translation")
        out.path = ChannelPath::kTranslation;
      else if (ch.target_path == "rotation")
        out.path = ChannelPath::kRotation;
      else if (ch.target_path == "scale")
        out.path = ChannelPath::kScale;
      else
        continue;  // morph weights
      if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size()) {
        *error = where + " channel " + std::to_string(c) + " has no valid sampler";
        return false;
      }
      const tinygltf::AnimationSampler& sampler = anim.samplers[size_t(ch.sampler)];
      if (sampler.interpolation == "STEP")
        out.interpolation = Interpolation::kStep;
      else if (sampler.interpolation == "CUBICSPLINE")
        out.interpolation = Interpolation::kCubicSpline;
      else
        out.interpolation = Interpolation::kLinear;
      int nc = 0;
      if (!read_accessor_floats(model, sampler.input, {TINYGLTF_TYPE_SCALAR}, &out.times, &nc, error) ||
          !read_accessor_floats(model, sampler.output,
                                {out.path == ChannelPath::kRotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3},
                                &out.values, &nc, error)) {
        *error = where + " sampler " + std::to_string(ch.sampler) + ": " + *error;
        return false;
      }
      const size_t per_key = size_t(nc) * (out.interpolation == Interpolation::kCubicSpline ? 3 : 1);
      if (out.values.size() != out.times.size() * per_key) {
        *error = where + " sampler " + std::to_string(ch.sampler) + " has " + std::to_string(out.times.size()) +
                 " input keys but " + std::to_string(out.values.size() / size_t(nc)) + " output values";
        return false;
      }
      clip.channels.push_back(std::move(out));
    }
    if (Status st = clip.validate(scene->skeleton, error); st != Status::kOk) return false;
    scene->clips.push_back(std::move(clip));
  }
  return true;
}

}  // namespace

size_t ImportedScene::triangle_count() const {
  size_t n = 0;
  for (const MeshSource& m : meshes) n += m.geometry.triangle_count();
  return n;
}

namespace {

// ---- import_checked's steps ----

// The roots of the default scene (scene 0 when none is named; every root when there are no
// scenes), each checked to name a node.
bool find_scene_roots(const tinygltf::Model& model, const Skeleton& sk, std::vector<int>* roots, std::string* error) {
  const size_t n = model.nodes.size();
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (size_t(s) >= model.scenes.size()) {
      *error = "the default scene " + std::to_string(s) + " does not exist";
      return false;
    }
    *roots = model.scenes[size_t(s)].nodes;
  } else {
    for (size_t i = 0; i < n; ++i)
      if (sk.nodes[i].parent < 0) roots->push_back(int(i));
  }
  for (size_t k = roots->size(); k-- > 0;) {  // from the last: the last bad one is named
    const int r = (*roots)[k];
    if (r < 0 || size_t(r) >= n) {
      *error = "the scene lists node " + std::to_string(r) + ", which does not exist";
      return false;
    }
  }
  return true;
}

// Marks the nodes reachable from `roots` in scene->in_scene; returns them depth first, the first
// root and the first child first.
std::vector<int> walk_scene(const tinygltf::Model& model, const std::vector<int>& roots, ImportedScene* scene) {
  scene->in_scene.assign(model.nodes.size(), 0);
  std::vector<int> stack(roots.rbegin(), roots.rend());  // reversed: the first root is visited first
  std::vector<int> order;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    if (scene->in_scene[size_t(i)]) continue;
    scene->in_scene[size_t(i)] = 1;
    order.push_back(i);
    const auto& children = model.nodes[size_t(i)].children;
    for (size_t k = children.size(); k-- > 0;) stack.push_back(children[k]);
  }
  return order;
}

// A mesh of the default scene with the skin and the node of its first instancing node.
struct SceneMesh {
  int mesh, skin, node;
};

// A skinned node's joints must all be in the scene.
bool check_joints_in_scene(const ImportedScene& scene, int skin, std::string* error) {
  for (uint32_t j : scene.skeleton.skins[size_t(skin)].joints) {
    if (!scene.in_scene[j]) {
      *error = "skin " + std::to_string(skin) + " uses joint node " + std::to_string(j) + " ('" +
               scene.skeleton.nodes[j].name + "'), which is not in the scene";
      return false;
    }
  }
  return true;
}

// The meshes the scene's nodes (in `order`) instance, in that order, each once; a mesh instanced
// with different skins keeps the first, with a warning.
bool find_scene_meshes(const tinygltf::Model& model, const std::vector<int>& order, ImportedScene* scene,
                       std::vector<SceneMesh>* meshes, std::string* error) {
  std::vector<int> mesh_skin(model.meshes.size(), -2), mesh_node(model.meshes.size(), -1);
  std::vector<int> mesh_order;
  for (int i : order) {
    const tinygltf::Node& node = model.nodes[size_t(i)];
    if (node.mesh < 0) continue;
    if (size_t(node.mesh) >= model.meshes.size()) {
      *error = "node " + std::to_string(i) + " refers to mesh " + std::to_string(node.mesh) + ", which does not exist";
      return false;
    }
    if (node.skin >= 0 && size_t(node.skin) >= model.skins.size()) {
      *error = "node " + std::to_string(i) + " refers to skin " + std::to_string(node.skin) + ", which does not exist";
      return false;
    }
    if (mesh_skin[size_t(node.mesh)] == -2) {
      mesh_skin[size_t(node.mesh)] = node.skin;
      mesh_node[size_t(node.mesh)] = i;
      mesh_order.push_back(node.mesh);
    } else if (mesh_skin[size_t(node.mesh)] != node.skin) {
      scene->warnings.push_back(mesh_label(model, node.mesh) + " is instanced with different skins; using the first");
    }
    if (node.skin >= 0 && !check_joints_in_scene(*scene, node.skin, error)) return false;
  }
  for (int m : mesh_order) meshes->push_back({m, mesh_skin[size_t(m)], mesh_node[size_t(m)]});
  return true;
}

// Each scene mesh's geometry and primitive slots; one without triangle primitives is left out.
bool read_scene_meshes(const tinygltf::Model& model, const std::vector<SceneMesh>& meshes, ImportedScene* scene,
                       std::string* error) {
  for (const SceneMesh& m : meshes) {
    MeshSource source;
    source.node = m.node;
    if (!read_mesh(model, m.mesh, m.skin, scene, &source, error)) return false;
    if (!source.slots.empty()) scene->meshes.push_back(std::move(source));
  }
  if (scene->triangle_count() == 0) {
    *error = "no triangles in the default scene";
    return false;
  }
  return true;
}

bool import_checked(const tinygltf::Model& model, ImportedScene* out, std::string* error) {
  ImportedScene scene;
  std::vector<SingularJoint> singular;
  if (!read_nodes(model, &scene, &singular, error)) return false;
  std::vector<int> roots;
  if (!find_scene_roots(model, scene.skeleton, &roots, error)) return false;
  const std::vector<int> order = walk_scene(model, roots, &scene);
  if (!read_clips(model, &scene, error)) return false;
  std::vector<SceneMesh> meshes;
  if (!find_scene_meshes(model, order, &scene, &meshes, error)) return false;
  if (!read_scene_meshes(model, meshes, &scene, error)) return false;
  if (!check_singular_joints(singular, &scene, error)) return false;
  *out = std::move(scene);
  return true;
}

}  // namespace

bool import_scene(const tinygltf::Model& model, ImportedScene* out, std::string* error) {
  // Messages quote names from the file: made printable, so that they stay one line of text.
  if (!import_checked(model, out, error)) {
    *error = printable_text(*error);
    return false;
  }
  for (std::string& w : out->warnings) w = printable_text(w);
  return true;
}

}  // namespace poselod
