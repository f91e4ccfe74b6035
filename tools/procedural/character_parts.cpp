// SPDX-License-Identifier: MIT
#include "character_parts.h"

#include <array>
#include <cmath>

#include "figure_shape.h"
#include "gltf/gltf_accessors.h"
#include "gltf/gltf_export.h"
#include "piece_split.h"
#include "procedural_gltf.h"

namespace poselod {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct P3 {
  double x = 0, y = 0, z = 0;
};
P3 operator+(P3 a, P3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
P3 operator-(P3 a, P3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
P3 operator*(double s, P3 a) { return {s * a.x, s * a.y, s * a.z}; }
P3 cross(P3 a, P3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(P3 a, P3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// One part's triangles, positions in world units (the figure's bind space).
struct PartMesh {
  std::vector<P3> p;
  std::vector<uint32_t> t;
  uint32_t vertex(P3 v) {
    p.push_back(v);
    return uint32_t(p.size() - 1);
  }
  void tri(uint32_t a, uint32_t b, uint32_t c) {
    if (a == b || b == c || a == c) return;  // a pole's degenerate half of a quad
    t.insert(t.end(), {a, b, c});
  }
  void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d) { tri(a, b, c), tri(a, c, d); }
  // Closed parts face outwards: flipped when their signed volume is negative.
  void orient_outwards() {
    double volume = 0;
    for (size_t i = 0; i < t.size(); i += 3) volume += dot(p[t[i]], cross(p[t[i + 1]], p[t[i + 2]]));
    if (volume < 0)
      for (size_t i = 0; i < t.size(); i += 3) std::swap(t[i + 1], t[i + 2]);
  }
};

// Rings of the closed polygon `section` ((u, v) pairs, counter-clockwise about u x v) placed at
// path[i] on the axes u[i], v[i]; quads between consecutive rings, around the loop when `loop`,
// else capped at both ends.
void sweep(PartMesh* m, const std::vector<P3>& path, const std::vector<P3>& u, const std::vector<P3>& v,
           const std::vector<std::array<double, 2>>& section, bool loop) {
  const uint32_t n = uint32_t(path.size()), k = uint32_t(section.size()), base = uint32_t(m->p.size());
  for (uint32_t i = 0; i < n; ++i)
    for (const auto& s : section) m->vertex(path[i] + s[0] * u[i] + s[1] * v[i]);
  const auto r = [&](uint32_t i, uint32_t j) { return base + i * k + j; };
  for (uint32_t i = 0; i < (loop ? n : n - 1); ++i)
    for (uint32_t j = 0; j < k; ++j) m->quad(r(i, j), r(i, (j + 1) % k), r((i + 1) % n, (j + 1) % k), r((i + 1) % n, j));
  if (loop) return;
  for (uint32_t j = 1; j + 1 < k; ++j) {
    m->tri(r(0, 0), r(0, j + 1), r(0, j));
    m->tri(r(n - 1, 0), r(n - 1, j), r(n - 1, j + 1));
  }
}

// The closed profile loop `profile` ((radius, height) pairs; radius 0 is a pole) turned about
// the vertical axis through `centre` in `segments` steps.
void revolve(PartMesh* m, const std::vector<std::array<double, 2>>& profile, P3 centre, uint32_t segments) {
  std::vector<std::vector<uint32_t>> ring(profile.size());
  for (size_t k = 0; k < profile.size(); ++k)
    for (uint32_t s = 0; s < segments; ++s) {
      const double phi = 2 * kPi * double(s) / double(segments), r = profile[k][0];
      if (r == 0 && s > 0) {
        ring[k].push_back(ring[k][0]);  // a pole: one vertex
        continue;
      }
      ring[k].push_back(m->vertex(centre + P3{r * std::cos(phi), profile[k][1], r * std::sin(phi)}));
    }
  for (size_t k = 0; k < profile.size(); ++k) {
    const size_t k1 = (k + 1) % profile.size();
    if (profile[k][0] == 0 && profile[k1][0] == 0) continue;  // along the axis
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t s1 = (s + 1) % segments;
      m->quad(ring[k][s], ring[k1][s], ring[k1][s1], ring[k][s1]);
    }
  }
}

PartMesh sphere(P3 centre, double radius) {
  PartMesh m;
  std::vector<std::array<double, 2>> profile;
  for (int i = 0; i <= 8; ++i) {
    const double a = kPi * double(i) / 8;
    profile.push_back({i == 0 || i == 8 ? 0.0 : radius * std::sin(a), -radius * std::cos(a)});
  }
  revolve(&m, profile, centre, 12);
  m.orient_outwards();
  return m;
}

// A bar from `a` to `b` in `steps` lengths, its rectangular section 2*hu by 2*hv on axes u, v.
PartMesh bar(P3 a, P3 b, P3 u, P3 v, double hu, double hv, int steps) {
  PartMesh m;
  std::vector<P3> path, us, vs;
  for (int i = 0; i <= steps; ++i) path.push_back(a + (double(i) / steps) * (b - a)), us.push_back(u), vs.push_back(v);
  sweep(&m, path, us, vs, {{-hu, -hv}, {hu, -hv}, {hu, hv}, {-hu, hv}}, false);
  m.orient_outwards();
  return m;
}

// A thin shell along the ellipse (semi-axes ax, az at height y) from angle a0 to a1 (a closed
// ring when `loop`): `thickness` outwards, `height` tall.
PartMesh shell(double ax, double az, double y, double a0, double a1, int steps, bool loop, double thickness,
               double height) {
  PartMesh m;
  std::vector<P3> path, us, vs;
  for (int i = 0; i < steps + (loop ? 0 : 1); ++i) {
    const double a = a0 + (a1 - a0) * double(i) / double(steps);
    path.push_back({ax * std::cos(a), y, az * std::sin(a)});
    const double nx = std::cos(a) / ax, nz = std::sin(a) / az, l = std::sqrt(nx * nx + nz * nz);
    us.push_back({nx / l, 0, nz / l});
    vs.push_back({0, 1, 0});
  }
  sweep(&m, path, us, vs, {{0, -height / 2}, {thickness, -height / 2}, {thickness, height / 2}, {0, height / 2}}, loop);
  m.orient_outwards();
  return m;
}

// Two-sided cards behind the head: each side its own vertices, the back side's triangles reversed.
PartMesh hair_cards() {
  PartMesh m;
  const P3 head{0, procedural::kHeadCentreY, 0.015};
  for (int c = 0; c < 16; ++c) {
    const double a = kPi * (0.6 + 0.8 * double(c) / 15);
    const P3 at = head + P3{0.12 * std::sin(a), 0, 0.12 * std::cos(a)}, side{std::cos(a), 0, -std::sin(a)};
    for (int back = 0; back < 2; ++back) {
      std::array<uint32_t, 10> v{};
      for (int row = 0; row < 5; ++row)
        for (int col = 0; col < 2; ++col)
          v[size_t(row * 2 + col)] = m.vertex(at + P3{0, 0.10 - 0.045 * row, 0} + (col ? 0.025 : -0.025) * side);
      for (int row = 0; row < 4; ++row) {
        const uint32_t a0 = v[size_t(row * 2)], a1 = v[size_t(row * 2 + 1)], b0 = v[size_t(row * 2 + 2)],
                       b1 = v[size_t(row * 2 + 3)];
        if (back) m.quad(a0, a1, b1, b0);
        else m.quad(a0, b0, b1, a1);
      }
    }
  }
  return m;
}

// Helmet: a half-sphere shell over the head, its rim a flat ring.
PartMesh helmet() {
  PartMesh m;
  std::vector<std::array<double, 2>> profile;
  const double outer = 0.135, inner = 0.123;
  for (int i = 0; i <= 8; ++i) {
    const double a = 0.5 * kPi * double(i) / 8;
    profile.push_back({i == 8 ? 0.0 : outer * std::cos(a), outer * std::sin(a)});
  }
  for (int i = 8; i >= 0; --i) {
    const double a = 0.5 * kPi * double(i) / 8;
    profile.push_back({i == 8 ? 0.0 : inner * std::cos(a), inner * std::sin(a)});
  }
  revolve(&m, profile, {0, procedural::kHeadCentreY, 0.015}, 24);
  m.orient_outwards();
  return m;
}

// `part` as a mesh named `name`: positions mapped through `to_local` (the node's frame), normals
// from the faces, planar UVs; skinned to `joint` with weight 1 when joint >= 0. Returns its index.
int add_mesh(tinygltf::Model* model, AccessorWriter* writer, const PartMesh& part, const std::string& name,
             const Affine3& to_local, int joint) {
  std::vector<float> pos, nrm(part.p.size() * 3, 0.0f), uv;
  std::vector<P3> n(part.p.size());
  for (size_t i = 0; i < part.t.size(); i += 3) {
    const P3 a = part.p[part.t[i]], b = part.p[part.t[i + 1]], c = part.p[part.t[i + 2]];
    const P3 f = cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) n[part.t[i + size_t(k)]] = n[part.t[i + size_t(k)]] + f;
  }
  for (size_t v = 0; v < part.p.size(); ++v) {
    double w[3], l[3];
    const double in[3] = {part.p[v].x, part.p[v].y, part.p[v].z}, dir[3] = {n[v].x, n[v].y, n[v].z};
    to_local.apply(in, w);
    to_local.apply_linear(dir, l);
    const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    for (int k = 0; k < 3; ++k) pos.push_back(float(w[k])), nrm[v * 3 + size_t(k)] = len > 0 ? float(l[k] / len) : 0.0f;
    uv.push_back(float(part.p[v].x + 0.5));
    uv.push_back(float(part.p[v].y * 0.5));
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = model->materials.empty() ? -1 : 0;
  constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kVertex = TINYGLTF_TARGET_ARRAY_BUFFER;
  prim.attributes["POSITION"] = writer->add_floats(model, pos, TINYGLTF_TYPE_VEC3, kFloat, false, true, kVertex);
  prim.attributes["NORMAL"] = writer->add_floats(model, nrm, TINYGLTF_TYPE_VEC3, kFloat, false, false, kVertex);
  prim.attributes["TEXCOORD_0"] = writer->add_floats(model, uv, TINYGLTF_TYPE_VEC2, kFloat, false, false, kVertex);
  if (joint >= 0) {
    std::vector<uint32_t> joints(part.p.size() * 4, 0);
    std::vector<float> weights(part.p.size() * 4, 0.0f);
    for (size_t v = 0; v < part.p.size(); ++v) joints[v * 4] = uint32_t(joint), weights[v * 4] = 1.0f;
    prim.attributes["JOINTS_0"] =
        writer->add_uints(model, joints, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, kVertex);
    prim.attributes["WEIGHTS_0"] = writer->add_floats(model, weights, TINYGLTF_TYPE_VEC4, kFloat, false, false, kVertex);
  }
  prim.indices = writer->add_uints(model, part.t, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(prim);
  model->meshes.push_back(mesh);
  return int(model->meshes.size() - 1);
}

int node_named(const tinygltf::Model& model, const std::string& name) {
  for (size_t n = 0; n < model.nodes.size(); ++n)
    if (model.nodes[n].name == name) return int(n);
  return -1;
}

// A node for mesh `mesh`: skinned (skin 0, a scene root) or static under `parent`.
void add_node(tinygltf::Model* model, int mesh, const std::string& name, int parent, bool skinned) {
  tinygltf::Node node;
  node.name = name;
  node.mesh = mesh;
  if (skinned) node.skin = 0;
  model->nodes.push_back(node);
  const int index = int(model->nodes.size() - 1);
  if (parent >= 0) model->nodes[size_t(parent)].children.push_back(index);
  else model->scenes[size_t(model->defaultScene < 0 ? 0 : model->defaultScene)].nodes.push_back(index);
}

}  // namespace

bool make_parts_character(const FigureOptions& options, size_t min_piece_triangles, tinygltf::Model* out,
                          CharacterParts* parts, std::string* error) {
  const ProceduralRig rig = make_figure(options);
  tinygltf::Model m;
  if (!rig_to_gltf(rig, &m, error)) return false;
  int body = -1;
  for (size_t n = 0; n < m.nodes.size(); ++n)
    if (m.nodes[n].mesh >= 0) body = int(n);
  if (body < 0) {
    *error = "make_parts_character: the figure has no mesh node";
    return false;
  }
  size_t pieces = 1;
  if (min_piece_triangles > 0 && !split_mesh_by_joint(&m, body, min_piece_triangles, &pieces, error)) return false;
  *parts = CharacterParts();
  for (const tinygltf::Mesh& mesh : m.meshes) parts->body.push_back(mesh.name);
  const int head = node_named(m, "Head"), hand = node_named(m, "RightHand");
  if (head < 0 || hand < 0 || m.buffers.empty() || m.scenes.empty()) {
    *error = "make_parts_character: the figure has no Head or RightHand joint";
    return false;
  }
  const Affine3 world = Affine3::identity();
  AccessorWriter writer;  // the parts' data, packed into the model's buffer at the end
  const size_t first_new_view = m.bufferViews.size();
  const double hy = procedural::kHeadCentreY;
  struct Skinned {
    PartMesh mesh;
    const char* name;
    uint16_t joint;
  };
  const Skinned skinned[] = {
      {sphere({0.04, hy + 0.025, 0.105}, 0.02), "eye_L", procedural::kHead},
      {sphere({-0.04, hy + 0.025, 0.105}, 0.02), "eye_R", procedural::kHead},
      {bar({-0.025, hy - 0.045, 0.118}, {0.025, hy - 0.045, 0.118}, {0, 1, 0}, {0, 0, 1}, 0.006, 0.005, 6), "teeth",
       procedural::kHead},
      {shell(0.19, 0.125, 0.975, 0, 2 * kPi, 40, true, 0.012, 0.05), "belt", procedural::kHips},
      {shell(0.215, 0.16, 1.38, 0.25 * kPi, 0.75 * kPi, 16, false, 0.01, 0.14), "chest_plate", procedural::kSpine2},
      {shell(0.215, 0.16, 1.38, 1.25 * kPi, 1.75 * kPi, 16, false, 0.01, 0.14), "back_plate", procedural::kSpine2},
  };
  for (const Skinned& s : skinned) {
    add_node(&m, add_mesh(&m, &writer, s.mesh, s.name, world, s.joint), s.name, -1, true);
    parts->closed.push_back(s.name);
  }
  // Studs on the belt's front: tiny closed pieces, each its own mesh.
  for (int k = 0; k < 8; ++k) {
    const double a = kPi * (0.3 + 0.4 * double(k) / 7);
    const std::string name = "stud_" + std::to_string(k);
    const PartMesh stud = sphere({0.202 * std::cos(a), 0.975, 0.137 * std::sin(a)}, 0.003);
    add_node(&m, add_mesh(&m, &writer, stud, name, world, procedural::kHips), name, -1, true);
    parts->closed.push_back(name);
  }
  add_node(&m, add_mesh(&m, &writer, hair_cards(), "hair_cards", world, procedural::kHead), "hair_cards", -1, true);
  parts->cards.push_back("hair_cards");
  // The props in their joints' frames: the bind pose places them where the body has them.
  const Affine3 to_head = inverse(rig.skeleton.rest_global(procedural::kHead));
  const Affine3 to_hand = inverse(rig.skeleton.rest_global(procedural::kRightHand));
  add_node(&m, add_mesh(&m, &writer, helmet(), "helmet", to_head, -1), "helmet", head, false);
  add_node(&m, add_mesh(&m, &writer, bar({-0.76, procedural::kArmY, 0.0}, {-0.76, procedural::kArmY, 0.8}, {1, 0, 0}, {0, 1, 0},
                                0.02, 0.006, 12),
                        "sword", to_hand, -1),
           "sword", hand, false);
  parts->rigid = {"helmet", "sword"};
  for (size_t v = first_new_view; v < m.bufferViews.size(); ++v) m.bufferViews[v].buffer = -1;  // in the writer's bytes
  std::vector<std::string> warnings;
  if (!pack_buffers(&m, writer.bytes(), error, &warnings)) return false;
  *out = std::move(m);
  return true;
}

}  // namespace poselod
