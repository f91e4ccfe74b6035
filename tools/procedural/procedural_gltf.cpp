// SPDX-License-Identifier: MIT
#include "procedural_gltf.h"

#include "gltf/gltf_accessors.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_io.h"

namespace poselod {

namespace {

// The vertex attributes: POSITION, the mesh's own attributes, JOINTS_0, WEIGHTS_0.
void add_vertex_attributes(const SkinnedMesh& mesh, AccessorWriter* writer, tinygltf::Model* model,
                           tinygltf::Primitive* prim) {
  const size_t nv = mesh.vertex_count();
  std::vector<float> pos(nv * 3);
  for (size_t v = 0; v < nv; ++v) {
    pos[v * 3] = mesh.x[v];
    pos[v * 3 + 1] = mesh.y[v];
    pos[v * 3 + 2] = mesh.z[v];
  }
  prim->attributes["POSITION"] =
      writer->add_floats(model, pos, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, false, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  for (const VertexAttribute& a : mesh.attributes) {
    const int type = a.component_count == 2 ? TINYGLTF_TYPE_VEC2 : a.component_count == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
    prim->attributes[a.name] = writer->add_floats(model, a.values, type, TINYGLTF_COMPONENT_TYPE_FLOAT, false, false,
                                                  TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  std::vector<uint32_t> joints(nv * 4);
  std::vector<float> weights(nv * 4);
  for (size_t v = 0; v < nv; ++v)
    for (uint32_t s = 0; s < 4; ++s) {
      joints[v * 4 + s] = s < mesh.influence_count ? mesh.joints[s][v] : 0;
      weights[v * 4 + s] = s < mesh.influence_count ? mesh.weights[s][v] : 0.0f;
    }
  const int jtype = mesh.joint_count > 255 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  prim->attributes["JOINTS_0"] = writer->add_uints(model, joints, TINYGLTF_TYPE_VEC4, jtype, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim->attributes["WEIGHTS_0"] = writer->add_floats(model, weights, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_FLOAT, false,
                                                     false, TINYGLTF_TARGET_ARRAY_BUFFER);
}

// The one mesh: its triangles, with material 0.
void add_mesh(const ProceduralRig& rig, AccessorWriter* writer, tinygltf::Model* model) {
  const SkinnedMesh& mesh = rig.mesh;
  const size_t nv = mesh.vertex_count();
  tinygltf::Primitive prim;
  add_vertex_attributes(mesh, writer, model, &prim);
  prim.indices = writer->add_uints(model, mesh.indices, TINYGLTF_TYPE_SCALAR,
                                   nv <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  prim.material = 0;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gmesh;
  gmesh.name = rig.name;
  gmesh.primitives.push_back(prim);
  model->meshes.push_back(gmesh);
}

void add_material(const ProceduralRig& rig, tinygltf::Model* model) {
  tinygltf::Material material;
  material.name = rig.name + "_skin";
  material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.62, 0.5, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.7;
  model->materials.push_back(material);
}

// Nodes: the joints, then the mesh node.
void add_nodes(const ProceduralRig& rig, tinygltf::Model* model) {
  const Skeleton& sk = rig.skeleton;
  for (const SkeletonNode& n : sk.nodes) {
    tinygltf::Node node;
    node.name = n.name;
    node.translation = {n.rest.t[0], n.rest.t[1], n.rest.t[2]};
    if (n.rest.r[0] != 0 || n.rest.r[1] != 0 || n.rest.r[2] != 0 || n.rest.r[3] != 1)
      node.rotation = {n.rest.r[0], n.rest.r[1], n.rest.r[2], n.rest.r[3]};
    if (n.rest.s[0] != 1 || n.rest.s[1] != 1 || n.rest.s[2] != 1) node.scale = {n.rest.s[0], n.rest.s[1], n.rest.s[2]};
    model->nodes.push_back(node);
  }
  for (size_t i = 0; i < sk.nodes.size(); ++i)
    if (sk.nodes[i].parent >= 0) model->nodes[size_t(sk.nodes[i].parent)].children.push_back(int(i));
  tinygltf::Node mesh_node;
  mesh_node.name = rig.name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model->nodes.push_back(mesh_node);
}

void add_skin(const ProceduralRig& rig, AccessorWriter* writer, tinygltf::Model* model) {
  const Skeleton& sk = rig.skeleton;
  tinygltf::Skin skin;
  skin.name = rig.name + "_skeleton";
  std::vector<float> ibm;
  for (size_t j = 0; j < sk.skins[0].joints.size(); ++j) {
    skin.joints.push_back(int(sk.skins[0].joints[j]));
    float m[16];
    sk.skins[0].inverse_bind[j].to_column_major(m);
    ibm.insert(ibm.end(), m, m + 16);
  }
  skin.inverseBindMatrices = writer->add_floats(model, ibm, TINYGLTF_TYPE_MAT4, TINYGLTF_COMPONENT_TYPE_FLOAT, false, false, 0);
  for (size_t i = 0; i < sk.nodes.size(); ++i)
    if (sk.nodes[i].parent < 0) skin.skeleton = int(i);
  model->skins.push_back(skin);
}

void add_animations(const ProceduralRig& rig, AccessorWriter* writer, tinygltf::Model* model) {
  for (const AnimationClip& clip : rig.clips) {
    tinygltf::Animation anim;
    anim.name = clip.name;
    for (const AnimationChannel& c : clip.channels) {
      tinygltf::AnimationSampler sampler;
      sampler.input = writer->add_floats(model, c.times, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_FLOAT, false, true, 0);
      sampler.output = writer->add_floats(model, c.values,
                                          c.path == ChannelPath::kRotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                                          TINYGLTF_COMPONENT_TYPE_FLOAT, false, false, 0);
      sampler.interpolation = c.interpolation == Interpolation::kStep          ? "STEP"
                              : c.interpolation == Interpolation::kCubicSpline ? "CUBICSPLINE"
                                                                               : "LINEAR";
      anim.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = int(anim.samplers.size() - 1);
      channel.target_node = int(c.node);
      channel.target_path = c.path == ChannelPath::kRotation ? "rotation" : c.path == ChannelPath::kScale ? "scale" : "translation";
      anim.channels.push_back(channel);
    }
    model->animations.push_back(anim);
  }
}

// The scene: the skeleton's roots and the mesh node.
void add_scene(const ProceduralRig& rig, tinygltf::Model* model) {
  const Skeleton& sk = rig.skeleton;
  tinygltf::Scene scene;
  scene.name = rig.name;
  for (size_t i = 0; i < model->nodes.size(); ++i) {
    const bool root = i == model->nodes.size() - 1 || sk.nodes[i].parent < 0;
    if (root) scene.nodes.push_back(int(i));
  }
  model->scenes.push_back(scene);
  model->defaultScene = 0;
}

}  // namespace

bool rig_to_gltf(const ProceduralRig& rig, tinygltf::Model* out, std::string* error) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "poselod procedural rig";
  AccessorWriter writer;
  add_mesh(rig, &writer, &model);
  add_material(rig, &model);
  add_nodes(rig, &model);
  add_skin(rig, &writer, &model);
  add_animations(rig, &writer, &model);
  add_scene(rig, &model);

  for (tinygltf::BufferView& v : model.bufferViews) v.buffer = -1;  // all in the writer's bytes
  std::vector<std::string> warnings;
  if (!pack_buffers(&model, writer.bytes(), error, &warnings)) return false;
  *out = std::move(model);
  return true;
}

bool write_rig_gltf(const ProceduralRig& rig, const std::string& path, std::string* error) {
  tinygltf::Model model;
  if (!rig_to_gltf(rig, &model, error)) return false;
  return save_gltf(model, path, error);
}

}  // namespace poselod
