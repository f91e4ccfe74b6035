// SPDX-License-Identifier: MIT
#include "procedural_rig.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "poselod/base/affine.h"
#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"
#include "procedural/figure_clips.h"
#include "procedural/figure_shape.h"
#include "procedural/rig_building.h"
#include "procedural/rig_math.h"
#include "procedural/surface_mesher.h"

namespace poselod {

using namespace procedural;

namespace {

struct Bone {
  uint16_t joint;
  V3 a, b;
  int side;       // +1 left (x > 0), -1 right, 0 centre
  double radius;  // typical body radius around the bone
};

double segment_distance(V3 p, V3 a, V3 b) {
  const V3 ab = b - a;
  const double l2 = dot(ab, ab);
  double t = l2 > 0 ? dot(p - a, ab) / l2 : 0.0;
  t = std::min(std::max(t, 0.0), 1.0);
  return length(p - (a + ab * t));
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ProceduralRig make_leg(const LegOptions& options) {
  const size_t rings = std::max<size_t>(options.rings, 4);
  const size_t segments = std::max<size_t>(options.segments, 3);
  const size_t columns = segments + 1;
  const double length_m = options.length;

  ProceduralRig rig;
  rig.name = "leg";
  rig.skeleton = build_skeleton({{"Thigh", -1, {0, length_m, 0}}, {"Shin", 0, {0, 0.5 * length_m, 0}}}, "leg");

  SkinnedMesh& mesh = rig.mesh;
  const size_t nv = rings * columns;
  mesh.x.resize(nv);
  mesh.y.resize(nv);
  mesh.z.resize(nv);
  prepare_influences(&mesh, 2, nv);
  std::vector<float> normals(nv * 3), uvs(nv * 2);
  const double slope = (options.top_radius - options.bottom_radius) / length_m;  // dr/dy
  const double band = 0.5 * options.blend_width * length_m;
  for (size_t r = 0; r < rings; ++r) {
    const double v = double(r) / double(rings - 1);
    const double y = length_m * (1.0 - v);  // ring 0 at the top
    const double radius = options.top_radius + (options.bottom_radius - options.top_radius) * v;
    // Shin weight: smoothstep from 0 above the band around the knee to 1 below it.
    double shin;
    if (band > 0) {
      const double t = std::min(std::max((0.5 * length_m + band - y) / (2 * band), 0.0), 1.0);
      shin = t * t * (3 - 2 * t);
    } else {
      shin = y < 0.5 * length_m ? 1.0 : 0.0;
    }
    for (size_t c = 0; c < columns; ++c) {
      const size_t i = r * columns + c;
      const double u = double(c) / double(segments);
      const double angle = 2 * kPi * double(c % segments) / double(segments);  // seam column = column 0
      const double sa = std::sin(angle), ca = std::cos(angle);
      mesh.x[i] = float(radius * sa);
      mesh.y[i] = float(y);
      mesh.z[i] = float(radius * ca);
      // Gradient of sqrt(x^2 + z^2) - radius(y).
      const V3 g{sa, -slope, ca};
      const double gl = length(g);
      normals[i * 3 + 0] = float(g.x / gl);
      normals[i * 3 + 1] = float(g.y / gl);
      normals[i * 3 + 2] = float(g.z / gl);
      uvs[i * 2 + 0] = float(u);
      uvs[i * 2 + 1] = float(v);
      std::vector<Influence> list;
      if (1 - shin > 0) list.push_back({0, 1 - shin});
      if (shin > 0) list.push_back({1, shin});
      store_influences(std::move(list), 0.0, i, &mesh);
    }
  }
  for (size_t r = 0; r + 1 < rings; ++r) {
    for (size_t c = 0; c < segments; ++c) {
      const uint32_t a = uint32_t(r * columns + c), b = uint32_t((r + 1) * columns + c);
      const uint32_t a1 = a + 1, b1 = b + 1;
      // Ring r is above ring r + 1; columns advance from +Z towards +X: (a, b, a1) faces outwards.
      const uint32_t tris[6] = {a, b, a1, a1, b, b1};
      mesh.indices.insert(mesh.indices.end(), tris, tris + 6);
    }
  }
  mesh.materials.assign(mesh.indices.size() / 3, 0);
  add_attributes(&mesh, std::move(normals), std::move(uvs));

  // "Bend": the knee flexes 0 -> 90 (t = 1 s) -> 0 (t = 2 s) degrees about +X, keys every 1/8 s.
  constexpr int kKeys = 17;
  std::vector<Quat> keys;
  for (int k = 0; k < kKeys; ++k) keys.push_back(rot_x(90.0 * double(std::min(k, kKeys - 1 - k)) / 8.0));
  AnimationClip bend;
  bend.name = "Bend";
  bend.channels.push_back(rotation_channel(1, key_times(kKeys, 1.0 / 8.0), keys));
  rig.clips.push_back(std::move(bend));
  return rig;
}

namespace {

// Grid aligned so that the planes x = 0, z = 0 and y = kArmY hold grid points: the spine, the
// arms' axes and the symmetry plane are sampled at every resolution.
Surface mesh_figure_surface(const Field& field, double h, size_t smoothing_iterations) {
  V3 lo{1e30, 1e30, 1e30}, hi{-1e30, -1e30, -1e30};
  for (const Part& p : field.parts()) {
    const double r = std::max(p.ra, p.rb);
    lo = {std::min({lo.x, p.a.x - r, p.b.x - r}), std::min({lo.y, p.a.y - r, p.b.y - r}),
          std::min({lo.z, p.a.z - r, p.b.z - r})};
    hi = {std::max({hi.x, p.a.x + r, p.b.x + r}), std::max({hi.y, p.a.y + r, p.b.y + r}),
          std::max({hi.z, p.a.z + r, p.b.z + r})};
  }
  const double margin = 2 * h + 0.01;
  const int ix = int(std::ceil((std::max(-lo.x, hi.x) + margin) / h));
  const int jy0 = int(std::floor((lo.y - margin - kArmY) / h)), jy1 = int(std::ceil((hi.y + margin - kArmY) / h));
  const int kz0 = int(std::floor((lo.z - margin) / h)), kz1 = int(std::ceil((hi.z + margin) / h));
  const V3 origin{-ix * h, kArmY + jy0 * h, kz0 * h};
  Surface surface = extract_surface(field, origin, h, 2 * ix + 1, jy1 - jy0 + 1, kz1 - kz0 + 1);
  smooth_surface(field, h, smoothing_iterations, &surface);
  return surface;
}

// Bone segments for the weights: each joint towards the child that continues its chain; the
// hands (leaves of the skeleton) along the hand; HeadTop_End and the Toe_Ends get none.
std::vector<Bone> collect_figure_bones() {
  std::vector<Bone> bones;
  const std::vector<JointSpec> specs = figure_joints();
  auto side_of = [](V3 a) { return a.x > 1e-9 ? 1 : (a.x < -1e-9 ? -1 : 0); };
  auto bone = [&](uint16_t j, uint16_t child, double radius) {
    bones.push_back({j, specs[j].position, specs[child].position, side_of(specs[j].position), radius});
  };
  bone(kHips, kSpine, 0.11);
  bone(kSpine, kSpine1, 0.115);
  bone(kSpine1, kSpine2, 0.125);
  bone(kSpine2, kNeck, 0.13);
  bone(kNeck, kHead, 0.05);
  bone(kHead, kHeadTopEnd, 0.11);
  const uint16_t arms[2][4] = {{kLeftShoulder, kLeftArm, kLeftForeArm, kLeftHand},
                               {kRightShoulder, kRightArm, kRightForeArm, kRightHand}};
  for (int side = 0; side < 2; ++side) {
    const double arm_radius[3] = {0.065, 0.051, 0.04};
    for (int m = 0; m < 3; ++m) bone(arms[side][m], arms[side][m + 1], arm_radius[m]);
    const V3 wrist = specs[arms[side][3]].position;
    bones.push_back(
        {arms[side][3], wrist, {side == 0 ? kHandTipX : -kHandTipX, wrist.y, wrist.z}, side_of(wrist), 0.035});
  }
  const uint16_t legs[2][5] = {{kLeftUpLeg, kLeftLeg, kLeftFoot, kLeftToeBase, kLeftToeEnd},
                               {kRightUpLeg, kRightLeg, kRightFoot, kRightToeBase, kRightToeEnd}};
  const double leg_radius[4] = {0.072, 0.047, 0.045, 0.035};
  for (const auto& leg : legs)
    for (int m = 0; m < 4; ++m) bone(leg[m], leg[m + 1], leg_radius[m]);
  return bones;
}

// The u coordinate of every surface vertex: its angle about the vertical axis, 0..1.
std::vector<double> compute_seam_u(const std::vector<V3>& pos) {
  std::vector<double> u(pos.size());
  for (size_t v = 0; v < pos.size(); ++v) u[v] = std::atan2(pos[v].x, pos[v].z) / (2 * kPi) + 0.5;
  return u;
}

// UV seam: triangles straddling u = 0 / 1 use duplicates (u + 1) of their corners with u < 0.5.
// Returns the original vertex of each output vertex.
std::vector<uint32_t> split_uv_seam(const std::vector<double>& u, std::vector<uint32_t>* indices) {
  const size_t base_count = u.size();
  std::vector<uint32_t> source;
  source.reserve(base_count + base_count / 16);
  for (size_t v = 0; v < base_count; ++v) source.push_back(uint32_t(v));
  std::vector<int32_t> duplicate(base_count, -1);
  for (size_t t = 0; t < indices->size(); t += 3) {
    uint32_t* tri = &(*indices)[t];
    const double u0 = u[tri[0]], u1 = u[tri[1]], u2 = u[tri[2]];
    if (std::max({u0, u1, u2}) - std::min({u0, u1, u2}) <= 0.5) continue;
    for (int c = 0; c < 3; ++c) {
      if (u[tri[c]] >= 0.5) continue;
      int32_t& d = duplicate[tri[c]];
      if (d < 0) {
        d = int32_t(source.size());
        source.push_back(tri[c]);
      }
      tri[c] = uint32_t(d);
    }
  }
  return source;
}

// Weights: exp(-(d - d_min) / sigma) over the bone segments, with two refinements for the
// thick trunk. (1) The trunk bones' distances are measured from a core of radius
// (body radius - kCoreSlack) around the segment, so that the chest's flank belongs to the
// spine rather than to the nearby arm joint. (2) sigma is 0.012..0.02 m on the limbs, which
// keeps one bone at weight 1 on the middle of the long segments, and grows with d_min where
// the body is thick (the torso), so that the blends there are wide.
// Bones of one side fade out smoothly across the symmetry plane (|x| < kSideBlend), so that
// the inner thighs are not pulled by the other leg; the crotch still blends both.
// `d_scratch` (one entry per bone) and `list_scratch` are reused from vertex to vertex.
void weigh_figure_vertex(const std::vector<Bone>& bones, V3 p, size_t v, std::vector<double>* d_scratch,
                         std::vector<Influence>* list_scratch, SkinnedMesh* mesh) {
  std::vector<double>& d = *d_scratch;
  std::vector<Influence>& list = *list_scratch;
  constexpr double kSigma = 0.012, kSigmaPerMetre = 0.25, kThick = 0.06, kCoreSlack = 0.075, kSideBlend = 0.02;
  double d_min = 1e30;
  for (size_t b = 0; b < bones.size(); ++b) {
    d[b] = segment_distance(p, bones[b].a, bones[b].b) - std::max(0.0, bones[b].radius - kCoreSlack);
    d_min = std::min(d_min, d[b]);
  }
  const double sigma = std::max({kSigma, kSigmaPerMetre * d_min, d_min - kThick});
  list.clear();
  for (size_t b = 0; b < bones.size(); ++b) {
    double w = std::exp(-(d[b] - d_min) / sigma);
    if (bones[b].side != 0) {
      const double t = std::min(std::max((bones[b].side * p.x + kSideBlend) / (2 * kSideBlend), 0.0), 1.0);
      w *= t * t * (3 - 2 * t);
    }
    if (w > 0) list.push_back({bones[b].joint, w});
  }
  if (list.empty()) {  // cannot happen with this body, kept for safety
    const size_t nearest = size_t(std::min_element(d.begin(), d.end()) - d.begin());
    list.push_back({bones[nearest].joint, 1.0});
  }
  store_influences(list, 0.01, v, mesh);
}

// The surface vertices: position, field normal, uv, weights.
void write_surface_vertices(const Field& field, const std::vector<V3>& pos, const std::vector<double>& u,
                            const std::vector<Bone>& bones, SkinnedMesh* mesh, std::vector<float>* normals,
                            std::vector<float>* uvs) {
  std::vector<Influence> list;
  std::vector<double> d(bones.size());
  for (size_t v = 0; v < pos.size(); ++v) {
    const V3 p = pos[v];
    mesh->x[v] = float(p.x);
    mesh->y[v] = float(p.y);
    mesh->z[v] = float(p.z);
    V3 g = field.gradient(p);
    const double gl = length(g);
    g = gl > 0 ? g * (1.0 / gl) : V3{0, 1, 0};
    (*normals)[v * 3 + 0] = float(g.x);
    (*normals)[v * 3 + 1] = float(g.y);
    (*normals)[v * 3 + 2] = float(g.z);
    (*uvs)[v * 2 + 0] = float(u[v]);
    (*uvs)[v * 2 + 1] = float(p.y / kFigureHeight);
    weigh_figure_vertex(bones, p, v, &d, &list, mesh);
  }
}

// The seam duplicates: copies of their original with u + 1.
void write_seam_duplicates(const std::vector<uint32_t>& source, const std::vector<double>& u, SkinnedMesh* mesh,
                           std::vector<float>* normals, std::vector<float>* uvs) {
  for (size_t v = u.size(); v < source.size(); ++v) {
    const uint32_t o = source[v];
    mesh->x[v] = mesh->x[o];
    mesh->y[v] = mesh->y[o];
    mesh->z[v] = mesh->z[o];
    for (int c = 0; c < 3; ++c) (*normals)[v * 3 + c] = (*normals)[o * 3 + c];
    (*uvs)[v * 2 + 0] = float(u[o] + 1.0);
    (*uvs)[v * 2 + 1] = (*uvs)[o * 2 + 1];
    for (uint32_t s = 0; s < 4; ++s) {
      mesh->joints[s][v] = mesh->joints[s][o];
      mesh->weights[s][v] = mesh->weights[s][o];
    }
  }
}

}  // namespace

ProceduralRig make_figure(const FigureOptions& options) {
  const size_t resolution = std::max<size_t>(options.resolution, 16);
  const Field field(figure_parts(), 0.03);
  const double h = kFigureHeight / double(resolution);
  Surface surface = mesh_figure_surface(field, h, options.smoothing_iterations);

  ProceduralRig rig;
  rig.name = "figure";
  rig.skeleton = build_skeleton(figure_joints(), "figure");
  const std::vector<Bone> bones = collect_figure_bones();

  const std::vector<double> u = compute_seam_u(surface.positions);
  const std::vector<uint32_t> source = split_uv_seam(u, &surface.indices);

  SkinnedMesh& mesh = rig.mesh;
  const size_t nv = source.size();
  mesh.x.resize(nv);
  mesh.y.resize(nv);
  mesh.z.resize(nv);
  prepare_influences(&mesh, kFigureJointCount, nv);
  std::vector<float> normals(nv * 3), uvs(nv * 2);
  write_surface_vertices(field, surface.positions, u, bones, &mesh, &normals, &uvs);
  write_seam_duplicates(source, u, &mesh, &normals, &uvs);
  mesh.indices = std::move(surface.indices);
  mesh.materials.assign(mesh.indices.size() / 3, 0);
  add_attributes(&mesh, std::move(normals), std::move(uvs));

  rig.clips.push_back(figure_walk());
  rig.clips.push_back(figure_crouch(rig.skeleton));
  return rig;
}

bool sample_poses(const ProceduralRig& rig, const PoseModel& model, size_t count, SkinningPoses* out,
                  std::string* error) {
  PoseSet set;
  PoseSamplerJob job;
  job.skeleton = &rig.skeleton;
  job.model = &model;
  job.model_pose_count = count;
  job.out = &set;
  if (job.run(error) != Status::kOk) return false;
  *out = skinning_poses(rig.skeleton, 0, set);
  return true;
}

bool sample_table_poses(const ProceduralRig& rig, size_t count, SkinningPoses* out, std::string* error,
                        bool* humanoid) {
  return sample_poses(rig, humanoid_pose_model(rig.skeleton, humanoid), count, out, error);
}

}  // namespace poselod
