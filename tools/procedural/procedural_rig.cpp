// SPDX-License-Identifier: MIT
#include "procedural_rig.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "poselod/base/affine.h"
#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"

namespace poselod {
namespace {

constexpr double kPi = 3.14159265358979323846;

double radians(double degrees) { return degrees * (kPi / 180.0); }

// ---------------------------------------------------------------------------------------------
// Small vector and quaternion helpers (doubles).

struct V3 {
  double x = 0, y = 0, z = 0;
};

V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(V3 a) { return std::sqrt(dot(a, a)); }
V3 mirror_x(V3 a) { return {-a.x, a.y, a.z}; }

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};

// Rotation by `degrees` about the unit axis (ax, ay, az).
Quat quat_axis(double ax, double ay, double az, double degrees) {
  const double half = 0.5 * radians(degrees), s = std::sin(half);
  return {ax * s, ay * s, az * s, std::cos(half)};
}
Quat rot_x(double degrees) { return quat_axis(1, 0, 0, degrees); }
Quat rot_y(double degrees) { return quat_axis(0, 1, 0, degrees); }
Quat rot_z(double degrees) { return quat_axis(0, 0, 1, degrees); }

// Hamilton product: (a * b) applies b first, then a.
Quat operator*(Quat a, Quat b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// ---------------------------------------------------------------------------------------------
// Skeleton, influences and clip helpers shared by both rigs.

struct JointSpec {
  const char* name;
  int32_t parent;  // index into the spec list (parents come first), -1 for the root
  V3 position;     // bind / rest global position; rest rotations are the identity
};

Skeleton build_skeleton(const std::vector<JointSpec>& specs, const std::string& skin_name) {
  Skeleton skeleton;
  const size_t n = specs.size();
  skeleton.nodes.resize(n);
  std::vector<Affine3> global(n);
  Skin skin;
  skin.name = skin_name;
  for (size_t i = 0; i < n; ++i) {
    SkeletonNode& node = skeleton.nodes[i];
    node.name = specs[i].name;
    node.parent = specs[i].parent;
    const V3 parent_position = node.parent >= 0 ? specs[size_t(node.parent)].position : V3{};
    const V3 t = specs[i].position - parent_position;
    node.rest.t[0] = t.x;
    node.rest.t[1] = t.y;
    node.rest.t[2] = t.z;
    node.has_matrix = false;
    node.rest_matrix = node.rest.matrix();
    global[i] = node.parent >= 0 ? global[size_t(node.parent)] * node.rest_matrix : node.rest_matrix;
    skin.joints.push_back(uint32_t(i));
    skin.inverse_bind.push_back(inverse(global[i]));
  }
  skeleton.skins.push_back(std::move(skin));
  skeleton.finalize();
  return skeleton;
}

struct Influence {
  uint16_t joint = 0;
  double weight = 0;
};

// Heavier first; equal weights by ascending joint so the order never depends on the input order.
bool heavier(const Influence& a, const Influence& b) {
  if (a.weight != b.weight) return a.weight > b.weight;
  return a.joint < b.joint;
}

void prepare_influences(SkinnedMesh* mesh, uint16_t joint_count, size_t vertex_count) {
  mesh->influence_count = 4;
  mesh->joint_count = joint_count;
  for (uint32_t s = 0; s < 4; ++s) {
    mesh->joints[s].assign(vertex_count, 0);
    mesh->weights[s].assign(vertex_count, 0.0f);
  }
}

// Keeps the 4 heaviest influences, drops those below `drop_below` of their sum, renormalizes and
// stores them sorted by weight (unused slots: joint 0, weight 0). So that the weights stay
// continuous over the surface, the cut is soft: the kept weights are lowered by the larger of the
// fifth-heaviest weight and the threshold (an influence fades to 0 as it reaches either, instead
// of jumping). The heaviest float weight absorbs the rounding so that the float weights sum to 1.
void store_influences(std::vector<Influence> list, double drop_below, size_t v, SkinnedMesh* mesh) {
  std::sort(list.begin(), list.end(), heavier);
  const double fifth = list.size() > 4 ? list[4].weight : 0.0;
  if (list.size() > 4) list.resize(4);
  double sum = 0;
  for (const Influence& inf : list) sum += inf.weight;
  const double cut = std::max(fifth, drop_below * sum);
  size_t kept = 0;
  for (const Influence& inf : list)
    if (kept == 0 || inf.weight > cut) list[kept++] = {inf.joint, inf.weight - cut};  // sorted: a prefix
  list.resize(kept);
  if (!(list[0].weight > 0)) list[0].weight = 1;  // the heaviest always stays (ties at the cut)
  sum = 0;
  for (const Influence& inf : list) sum += inf.weight;
  float rest = 0;
  for (size_t s = 1; s < list.size(); ++s) {
    const float w = float(list[s].weight / sum);
    mesh->joints[s][v] = list[s].joint;
    mesh->weights[s][v] = w;
    rest += w;
  }
  mesh->joints[0][v] = list[0].joint;
  mesh->weights[0][v] = 1.0f - rest;
  // The rounding adjustment may reorder near-ties: restore the descending order.
  for (size_t s = 1; s < list.size(); ++s)
    for (size_t m = s; m > 0 && (mesh->weights[m][v] > mesh->weights[m - 1][v] ||
                                 (mesh->weights[m][v] == mesh->weights[m - 1][v] &&
                                  mesh->joints[m][v] < mesh->joints[m - 1][v]));
         --m) {
      std::swap(mesh->weights[m][v], mesh->weights[m - 1][v]);
      std::swap(mesh->joints[m][v], mesh->joints[m - 1][v]);
    }
}

AnimationChannel rotation_channel(uint32_t node, const std::vector<float>& times, const std::vector<Quat>& keys) {
  AnimationChannel c;
  c.node = node;
  c.path = ChannelPath::kRotation;
  c.interpolation = Interpolation::kLinear;
  c.times = times;
  Quat previous;
  for (size_t k = 0; k < keys.size(); ++k) {
    Quat q = keys[k];
    // Keep consecutive keys in the same hemisphere (slerp would flip them anyway).
    if (k > 0 && q.x * previous.x + q.y * previous.y + q.z * previous.z + q.w * previous.w < 0)
      q = {-q.x, -q.y, -q.z, -q.w};
    previous = q;
    c.values.push_back(float(q.x));
    c.values.push_back(float(q.y));
    c.values.push_back(float(q.z));
    c.values.push_back(float(q.w));
  }
  return c;
}

AnimationChannel translation_channel(uint32_t node, const std::vector<float>& times, const std::vector<V3>& keys) {
  AnimationChannel c;
  c.node = node;
  c.path = ChannelPath::kTranslation;
  c.interpolation = Interpolation::kLinear;
  c.times = times;
  for (const V3& t : keys) {
    c.values.push_back(float(t.x));
    c.values.push_back(float(t.y));
    c.values.push_back(float(t.z));
  }
  return c;
}

void add_attributes(SkinnedMesh* mesh, std::vector<float> normals, std::vector<float> uvs) {
  VertexAttribute normal;
  normal.name = "NORMAL";
  normal.kind = AttributeKind::kNormal;
  normal.component_count = 3;
  normal.values = std::move(normals);
  VertexAttribute texcoord;
  texcoord.name = "TEXCOORD_0";
  texcoord.kind = AttributeKind::kGeneric;
  texcoord.component_count = 2;
  texcoord.values = std::move(uvs);
  mesh->attributes.push_back(std::move(normal));
  mesh->attributes.push_back(std::move(texcoord));
}

// ---------------------------------------------------------------------------------------------
// Figure surface: a smooth union of round cones (capsules with two radii; a sphere when a == b).

struct Part {
  V3 a, b;
  double ra = 0, rb = 0;
  // Shape constants (Inigo Quilez's exact round-cone distance).
  V3 ba;
  double l2 = 0, rr = 0, a2 = 0, il2 = 0;
  bool sphere = false;
  // Bounding sphere, for skipping parts that cannot change the smooth minimum.
  V3 centre;
  double bound = 0;
};

Part make_part(V3 a, V3 b, double ra, double rb) {
  Part p;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  p.ba = b - a;
  p.l2 = dot(p.ba, p.ba);
  p.sphere = p.l2 < 1e-12;
  p.rr = ra - rb;
  p.a2 = p.l2 - p.rr * p.rr;
  p.il2 = p.sphere ? 0.0 : 1.0 / p.l2;
  p.centre = (a + b) * 0.5;
  p.bound = 0.5 * std::sqrt(p.l2) + std::max(ra, rb) + 1e-6;
  return p;
}

double part_distance(const Part& p, V3 q) {
  const V3 pa = q - p.a;
  if (p.sphere) return length(pa) - p.ra;
  const double y = dot(pa, p.ba);
  const double z = y - p.l2;
  const V3 w = pa * p.l2 - p.ba * y;
  const double x2 = dot(w, w);
  const double y2 = y * y * p.l2;
  const double z2 = z * z * p.l2;
  const double k = (p.rr > 0 ? 1.0 : (p.rr < 0 ? -1.0 : 0.0)) * p.rr * p.rr * x2;
  const double sz = z > 0 ? 1.0 : (z < 0 ? -1.0 : 0.0);
  const double sy = y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0);
  if (sz * p.a2 * z2 > k) return std::sqrt(x2 + z2) * p.il2 - p.rb;
  if (sy * p.a2 * y2 < k) return std::sqrt(x2 + y2) * p.il2 - p.ra;
  return (std::sqrt(x2 * p.a2 * p.il2) + y * p.rr) * p.il2 - p.ra;
}

class Field {
 public:
  Field(std::vector<Part> parts, double k) : parts_(std::move(parts)), k_(k) {}

  // Negative inside. Polynomial smooth minimum applied part by part in a fixed order.
  double operator()(V3 q) const {
    double d = 1e30;
    for (const Part& part : parts_) {
      // A part at least k beyond the current minimum leaves it unchanged (h = 0 below).
      if (length(q - part.centre) - part.bound >= d + k_) continue;
      const double di = part_distance(part, q);
      const double h = std::max(k_ - std::fabs(d - di), 0.0) / k_;
      d = std::min(d, di) - h * h * k_ * 0.25;
    }
    return d;
  }

  V3 gradient(V3 q) const {
    const double e = 1e-5;
    const double gx = (*this)({q.x + e, q.y, q.z}) - (*this)({q.x - e, q.y, q.z});
    const double gy = (*this)({q.x, q.y + e, q.z}) - (*this)({q.x, q.y - e, q.z});
    const double gz = (*this)({q.x, q.y, q.z + e}) - (*this)({q.x, q.y, q.z - e});
    return V3{gx, gy, gz} * (0.5 / e);
  }

  const std::vector<Part>& parts() const { return parts_; }

 private:
  std::vector<Part> parts_;
  double k_;
};

// Figure dimensions (metres).
constexpr double kHeadCentreY = 1.74;
constexpr double kHeadRadius = 0.11;
constexpr double kFigureHeight = kHeadCentreY + kHeadRadius;  // top of the head; the soles are at y = 0
constexpr double kArmY = 1.5;                                  // the arms' axis in the T-pose
constexpr double kHandTipX = 0.80;                             // end of the hand capsule's axis

std::vector<Part> figure_parts() {
  std::vector<Part> parts;
  // Trunk.
  parts.push_back(make_part({-0.075, 0.97, 0}, {0.075, 0.97, 0}, 0.105, 0.105));  // pelvis
  parts.push_back(make_part({0, 1.0, 0}, {0, 1.32, 0}, 0.11, 0.13));               // abdomen
  parts.push_back(make_part({-0.06, 1.38, 0}, {0.06, 1.38, 0}, 0.135, 0.135));     // chest
  parts.push_back(make_part({0, 1.5, 0}, {0, 1.66, 0}, 0.05, 0.05));               // neck
  parts.push_back(make_part({0, kHeadCentreY, 0.015}, {0, kHeadCentreY, 0.015}, kHeadRadius, kHeadRadius));
  // Limbs, left side (+X) then mirrored.
  const Part left[] = {
      make_part({0.04, 1.46, 0}, {0.18, kArmY, 0}, 0.07, 0.06),          // shoulder (deltoid)
      make_part({0.18, kArmY, 0}, {0.45, kArmY, 0}, 0.055, 0.047),       // upper arm
      make_part({0.45, kArmY, 0}, {0.70, kArmY, 0}, 0.045, 0.036),       // forearm
      make_part({0.72, kArmY, 0}, {kHandTipX, kArmY, 0}, 0.035, 0.035),  // hand
      make_part({0.1, 0.95, 0}, {0.1, 0.52, 0}, 0.085, 0.06),            // thigh
      make_part({0.1, 0.52, 0}, {0.1, 0.1, 0}, 0.055, 0.04),             // shin
      make_part({0.1, 0.06, -0.02}, {0.1, 0.035, 0.17}, 0.055, 0.035),   // foot
  };
  for (const Part& p : left) parts.push_back(p);
  for (const Part& p : left) parts.push_back(make_part(mirror_x(p.a), mirror_x(p.b), p.ra, p.rb));
  return parts;
}

// Joint indices of the figure (node order).
enum FigureJoint : uint16_t {
  kHips, kSpine, kSpine1, kSpine2, kNeck, kHead, kHeadTopEnd,
  kLeftShoulder, kLeftArm, kLeftForeArm, kLeftHand,
  kRightShoulder, kRightArm, kRightForeArm, kRightHand,
  kLeftUpLeg, kLeftLeg, kLeftFoot, kLeftToeBase, kLeftToeEnd,
  kRightUpLeg, kRightLeg, kRightFoot, kRightToeBase, kRightToeEnd,
  kFigureJointCount
};

std::vector<JointSpec> figure_joints() {
  std::vector<JointSpec> j = {
      {"Hips", -1, {0, 1.0, 0}},
      {"Spine", kHips, {0, 1.1, 0}},
      {"Spine1", kSpine, {0, 1.25, 0}},
      {"Spine2", kSpine1, {0, 1.4, 0}},
      {"Neck", kSpine2, {0, 1.55, 0}},
      {"Head", kNeck, {0, 1.65, 0}},
      {"HeadTop_End", kHead, {0, kFigureHeight, 0}},
      {"LeftShoulder", kSpine2, {0.05, kArmY, 0}},
      {"LeftArm", kLeftShoulder, {0.18, kArmY, 0}},
      {"LeftForeArm", kLeftArm, {0.45, kArmY, 0}},
      {"LeftHand", kLeftForeArm, {0.70, kArmY, 0}},
      {"RightShoulder", kSpine2, {-0.05, kArmY, 0}},
      {"RightArm", kRightShoulder, {-0.18, kArmY, 0}},
      {"RightForeArm", kRightArm, {-0.45, kArmY, 0}},
      {"RightHand", kRightForeArm, {-0.70, kArmY, 0}},
      {"LeftUpLeg", kHips, {0.1, 0.95, 0}},
      {"LeftLeg", kLeftUpLeg, {0.1, 0.52, 0}},
      {"LeftFoot", kLeftLeg, {0.1, 0.1, 0}},
      {"LeftToeBase", kLeftFoot, {0.1, 0.03, 0.12}},
      {"LeftToe_End", kLeftToeBase, {0.1, 0.03, 0.2}},
      {"RightUpLeg", kHips, {-0.1, 0.95, 0}},
      {"RightLeg", kRightUpLeg, {-0.1, 0.52, 0}},
      {"RightFoot", kRightLeg, {-0.1, 0.1, 0}},
      {"RightToeBase", kRightFoot, {-0.1, 0.03, 0.12}},
      {"RightToe_End", kRightToeBase, {-0.1, 0.03, 0.2}},
  };
  return j;
}

// ---------------------------------------------------------------------------------------------
// Marching tetrahedra.

struct Surface {
  std::vector<V3> positions;
  std::vector<uint32_t> indices;
};

int det3(int a[3], int b[3], int c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// Grid points are at origin + (i, j, k) * h. Each cube is split into the 6 tetrahedra of the
// Kuhn triangulation around its (0,0,0)-(1,1,1) diagonal: every tetrahedron is a monotone chain
// 0 -> e_a -> e_a + e_b -> (1,1,1), so every edge joins a grid point to grid point + an offset in
// {0,1}^3 and the face diagonals of neighbouring cubes match. One vertex per crossed edge.
Surface extract_surface(const Field& field, V3 origin, double h, int nx, int ny, int nz) {
  const size_t sx = size_t(nx), sz = size_t(nz);
  std::vector<double> values(size_t(nx) * size_t(ny) * size_t(nz));
  for (int j = 0; j < ny; ++j)
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        double f = field(origin + V3{i * h, j * h, k * h});
        if (f == 0) f = 1e-12;  // no vertex exactly on a grid point
        values[(size_t(j) * sz + size_t(k)) * sx + size_t(i)] = f;
      }
  auto value = [&](int i, int j, int k) { return values[(size_t(j) * sz + size_t(k)) * sx + size_t(i)]; };

  Surface s;
  // Edge vertex ids for the grid points of the two vertex layers j and j + 1 of the current cube
  // layer: (k * nx + i) * 8 + offset code (bit 0 = +x, bit 1 = +y, bit 2 = +z).
  std::vector<int32_t> lower(sx * sz * 8, -1), upper(sx * sz * 8, -1);

  // Corner c of a cube has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
  static const int kChains[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                    {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  auto bits = [](int c, int out[3]) {
    out[0] = c & 1;
    out[1] = (c >> 1) & 1;
    out[2] = (c >> 2) & 1;
  };

  for (int j = 0; j + 1 < ny; ++j) {
    if (j > 0) {
      std::swap(lower, upper);
      std::fill(upper.begin(), upper.end(), -1);
    }
    for (int k = 0; k + 1 < nz; ++k) {
      for (int i = 0; i + 1 < nx; ++i) {
        double f[8];
        int negative = 0;
        for (int c = 0; c < 8; ++c) {
          f[c] = value(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          negative += f[c] < 0 ? 1 : 0;
        }
        if (negative == 0 || negative == 8) continue;

        // The vertex on the edge between corners ca and cb (comparable in the chain order).
        auto edge_vertex = [&](int ca, int cb) -> uint32_t {
          const int lo = (ca & cb) == ca ? ca : cb;
          const int hi = lo == ca ? cb : ca;
          const int code = hi ^ lo;
          const int bi = i + (lo & 1), bj = j + ((lo >> 1) & 1), bk = k + ((lo >> 2) & 1);
          std::vector<int32_t>& layer = bj == j ? lower : upper;
          int32_t& slot = layer[(size_t(bk) * sx + size_t(bi)) * 8 + size_t(code)];
          if (slot < 0) {
            const double f0 = f[lo], f1 = f[hi];
            double t = f0 / (f0 - f1);
            t = std::min(std::max(t, 1e-3), 1.0 - 1e-3);
            const V3 p0 = origin + V3{bi * h, bj * h, bk * h};
            const V3 d = V3{double(code & 1), double((code >> 1) & 1), double((code >> 2) & 1)} * h;
            slot = int32_t(s.positions.size());
            s.positions.push_back(p0 + d * t);
          }
          return uint32_t(slot);
        };
        auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
          const V3 n = cross(s.positions[b] - s.positions[a], s.positions[c] - s.positions[a]);
          if (dot(n, n) == 0) return;  // zero area
          s.indices.push_back(a);
          s.indices.push_back(b);
          s.indices.push_back(c);
        };

        for (const auto& chain : kChains) {
          int in[4], out[4], n_in = 0, n_out = 0;
          for (int c : chain) {
            if (f[c] < 0)
              in[n_in++] = c;
            else
              out[n_out++] = c;
          }
          if (n_in == 0 || n_out == 0) continue;
          if (n_in == 1 || n_out == 1) {
            // One triangle around the lone corner L; its normal must point away from L if L is
            // inside, towards L if outside. n . (P1 - L) has the sign of det(o1-L, o2-L, o3-L).
            const bool lone_inside = n_in == 1;
            const int lone = lone_inside ? in[0] : out[0];
            const int* others = lone_inside ? out : in;
            int l[3], o[3][3];
            bits(lone, l);
            for (int m = 0; m < 3; ++m) {
              bits(others[m], o[m]);
              for (int axis = 0; axis < 3; ++axis) o[m][axis] -= l[axis];
            }
            const int det = det3(o[0], o[1], o[2]);
            const uint32_t v0 = edge_vertex(lone, others[0]);
            const uint32_t v1 = edge_vertex(lone, others[1]);
            const uint32_t v2 = edge_vertex(lone, others[2]);
            if ((det > 0) == lone_inside)
              emit(v0, v1, v2);
            else
              emit(v0, v2, v1);
          } else {
            // Inside a, b; outside c, d: the quad (ac, ad, bd, bc) faces outwards when
            // det(b - a, c - a, d - a) > 0.
            const int a = in[0], b = in[1], c = out[0], d = out[1];
            int pa[3], e[3][3];
            bits(a, pa);
            const int rel[3] = {b, c, d};
            for (int m = 0; m < 3; ++m) {
              bits(rel[m], e[m]);
              for (int axis = 0; axis < 3; ++axis) e[m][axis] -= pa[axis];
            }
            uint32_t q[4] = {edge_vertex(a, c), edge_vertex(a, d), edge_vertex(b, d), edge_vertex(b, c)};
            if (det3(e[0], e[1], e[2]) < 0) std::swap(q[1], q[3]);
            // Split along the shorter diagonal (internal to the tetrahedron).
            const V3 d02 = s.positions[q[2]] - s.positions[q[0]];
            const V3 d13 = s.positions[q[3]] - s.positions[q[1]];
            if (dot(d02, d02) <= dot(d13, d13)) {
              emit(q[0], q[1], q[2]);
              emit(q[0], q[2], q[3]);
            } else {
              emit(q[1], q[2], q[3]);
              emit(q[1], q[3], q[0]);
            }
          }
        }
      }
    }
  }
  return s;
}

// Tangential smoothing: move each vertex towards its neighbours' average within the tangent
// plane, project it back onto the zero set with Newton steps, and undo the moves of vertices
// whose triangles would flip. Jacobi updates, so the result does not depend on a visiting order.
void smooth_surface(const Field& field, double h, size_t iterations, Surface* s) {
  const size_t nv = s->positions.size(), nt = s->indices.size() / 3;
  if (iterations == 0 || nv == 0) return;
  // Neighbour lists (CSR, sorted and unique per vertex).
  std::vector<uint32_t> start(nv + 1, 0);
  for (uint32_t v : s->indices) start[v + 1] += 2;
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1), neighbours(start[nv]);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* tri = &s->indices[t * 3];
    for (int c = 0; c < 3; ++c) {
      neighbours[fill[tri[c]]++] = tri[(c + 1) % 3];
      neighbours[fill[tri[c]]++] = tri[(c + 2) % 3];
    }
  }
  std::vector<uint32_t> nb_start(nv + 1, 0), nb;
  nb.reserve(neighbours.size() / 2);
  for (size_t v = 0; v < nv; ++v) {
    auto first = neighbours.begin() + start[v], last = neighbours.begin() + start[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    nb.insert(nb.end(), first, last);
    nb_start[v + 1] = uint32_t(nb.size());
  }

  std::vector<V3> next(nv);
  std::vector<uint8_t> moved(nv);
  const double max_step = 0.5 * h;
  for (size_t it = 0; it < iterations; ++it) {
    const std::vector<V3>& cur = s->positions;
    for (size_t v = 0; v < nv; ++v) {
      const V3 p = cur[v];
      next[v] = p;
      moved[v] = 0;
      const uint32_t b = nb_start[v], e = nb_start[v + 1];
      if (b == e) continue;
      V3 avg;
      for (uint32_t m = b; m < e; ++m) avg = avg + cur[nb[m]];
      avg = avg * (1.0 / double(e - b));
      const V3 g = field.gradient(p);
      const double gg = dot(g, g);
      if (!(gg > 1e-12)) continue;
      V3 delta = avg - p;
      delta = delta - g * (dot(delta, g) / gg);
      V3 q = p + delta * 0.5;
      V3 gq = field.gradient(q);
      double gq2 = dot(gq, gq);
      if (!(gq2 > 1e-12)) continue;
      for (int step = 0; step < 2; ++step) q = q - gq * (field(q) / gq2);
      const V3 shift = q - p;
      if (!(dot(shift, shift) < max_step * max_step)) continue;  // also rejects NaN
      next[v] = q;
      moved[v] = 1;
    }
    // Undo moves that flip or collapse a triangle, until none does.
    for (;;) {
      bool changed = false;
      for (size_t t = 0; t < nt; ++t) {
        const uint32_t* tri = &s->indices[t * 3];
        if (!moved[tri[0]] && !moved[tri[1]] && !moved[tri[2]]) continue;
        const V3 n_old = cross(cur[tri[1]] - cur[tri[0]], cur[tri[2]] - cur[tri[0]]);
        const V3 n_new = cross(next[tri[1]] - next[tri[0]], next[tri[2]] - next[tri[0]]);
        if (dot(n_old, n_new) > 0 && dot(n_new, n_new) > 1e-6 * dot(n_old, n_old)) continue;
        for (int c = 0; c < 3; ++c) {
          if (moved[tri[c]]) {
            next[tri[c]] = cur[tri[c]];
            moved[tri[c]] = 0;
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
    s->positions.swap(next);
  }
}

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

// ---------------------------------------------------------------------------------------------
// Figure clips.

std::vector<float> key_times(int count, double step) {
  std::vector<float> t;
  for (int k = 0; k < count; ++k) t.push_back(float(k * step));
  return t;
}

AnimationClip figure_walk() {
  constexpr int kKeys = 9;  // every 1/8 s over the 1 s loop; the last key repeats the first
  const std::vector<float> times = key_times(kKeys, 1.0 / 8.0);
  std::vector<std::vector<Quat>> rot(kFigureJointCount);
  std::vector<V3> hips_t;
  for (int k = 0; k < kKeys; ++k) {
    const double phase = 2 * kPi * double(k % (kKeys - 1)) / double(kKeys - 1);
    const double s = std::sin(phase);
    // Legs: the left thigh is forward (negative about X) for s > 0 and swings forwards while
    // c > 0; its knee flexes most early in the swing (60 degrees at phase -pi/6) and stays almost
    // straight (5..8 degrees) from heel strike (phase pi/2) through the stance. The right leg is
    // half a cycle later.
    rot[kLeftUpLeg].push_back(rot_x(-30 * s));
    rot[kRightUpLeg].push_back(rot_x(30 * s));
    const double left_knee = 0.5 + 0.5 * std::cos(phase + kPi / 6), right_knee = 0.5 - 0.5 * std::cos(phase + kPi / 6);
    rot[kLeftLeg].push_back(rot_x(5 + 55 * left_knee * left_knee));
    rot[kRightLeg].push_back(rot_x(5 + 55 * right_knee * right_knee));
    // Arms hang 70 degrees down and swing opposite to the leg on their side.
    const double left_fwd = -20 * s, right_fwd = 20 * s;
    rot[kLeftArm].push_back(rot_x(-left_fwd) * rot_z(-70));
    rot[kRightArm].push_back(rot_x(-right_fwd) * rot_z(70));
    // Elbows bend forward (about the arm's own Y) 10..40 degrees, most when the arm is forward.
    rot[kLeftForeArm].push_back(rot_y(-(25 + 15 * left_fwd / 20)));
    rot[kRightForeArm].push_back(rot_y(25 + 15 * right_fwd / 20));
    // The pelvis turns with the forward leg, the chest against it.
    rot[kHips].push_back(rot_y(-4 * s));
    rot[kSpine1].push_back(rot_y(4 * s));
    rot[kSpine2].push_back(rot_y(3 * s));
    // Lowest in double support (phase pi/2, 3 pi/2).
    hips_t.push_back({0, 1.0 - 0.03 * (0.5 - 0.5 * std::cos(2 * phase)), 0});
  }
  AnimationClip clip;
  clip.name = "Walk";
  clip.channels.push_back(translation_channel(kHips, times, hips_t));
  for (uint32_t j = 0; j < kFigureJointCount; ++j)
    if (!rot[j].empty()) clip.channels.push_back(rotation_channel(j, times, rot[j]));
  return clip;
}

AnimationClip figure_crouch(const Skeleton& skeleton) {
  constexpr int kKeys = 17;  // every 1/8 s over 2 s
  const std::vector<float> times = key_times(kKeys, 1.0 / 8.0);
  std::vector<std::vector<Quat>> rot(kFigureJointCount);
  std::vector<V3> hips_t;
  const double kPelvisTilt = 30, kHipFlex = 90, kKneeFlex = 110, kSpineBend = 20;
  for (int k = 0; k < kKeys; ++k) {
    const int m = std::min(k, kKeys - 1 - k);
    const double sn = std::sin(kPi * 0.5 * double(m) / double((kKeys - 1) / 2));
    const double s = sn * sn;  // 0 -> 1 (t = 1 s) -> 0, easing in and out
    // The pelvis tilts forward; the hips flex 90 degrees relative to it, the knees 110, and the
    // ankles flex so that the soles stay level.
    const Quat hips = rot_x(kPelvisTilt * s);
    rot[kHips].push_back(hips);
    rot[kLeftUpLeg].push_back(rot_x(-kHipFlex * s));
    rot[kRightUpLeg].push_back(rot_x(-kHipFlex * s));
    rot[kLeftLeg].push_back(rot_x(kKneeFlex * s));
    rot[kRightLeg].push_back(rot_x(kKneeFlex * s));
    const double ankle = -(kPelvisTilt - kHipFlex + kKneeFlex) * s;
    rot[kLeftFoot].push_back(rot_x(ankle));
    rot[kRightFoot].push_back(rot_x(ankle));
    // The spine bends forward, the neck and head look up again.
    rot[kSpine].push_back(rot_x(0.5 * kSpineBend * s));
    rot[kSpine1].push_back(rot_x(0.5 * kSpineBend * s));
    rot[kNeck].push_back(rot_x(-15 * s));
    rot[kHead].push_back(rot_x(-15 * s));
    // Arms reach forward (about Y) and are raised back to level against the trunk's lean.
    const double lean = kPelvisTilt + kSpineBend;
    rot[kLeftArm].push_back(rot_x(-lean * s) * rot_y(-80 * s));
    rot[kRightArm].push_back(rot_x(-lean * s) * rot_y(80 * s));
    rot[kLeftForeArm].push_back(rot_y(-10 * s));
    rot[kRightForeArm].push_back(rot_y(10 * s));

    // Lower and shift the hips so that the ankles stay where they are in the rest pose.
    const double zero[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    auto local = [&](uint32_t node, const Quat& q) {
      const double qq[4] = {q.x, q.y, q.z, q.w};
      return affine_from_trs(skeleton.nodes[node].rest.t, qq, one);
    };
    const Quat no_rotation;
    const double hips_q[4] = {hips.x, hips.y, hips.z, hips.w};
    const Affine3 hips_local = affine_from_trs(zero, hips_q, one);
    const Affine3 ankle_global = hips_local * local(kLeftUpLeg, rot[kLeftUpLeg].back()) *
                                 local(kLeftLeg, rot[kLeftLeg].back()) * local(kLeftFoot, no_rotation);
    const Affine3& rest_ankle = skeleton.rest_global(kLeftFoot);
    hips_t.push_back({rest_ankle.m[0][3] - ankle_global.m[0][3], rest_ankle.m[1][3] - ankle_global.m[1][3],
                      rest_ankle.m[2][3] - ankle_global.m[2][3]});
  }
  AnimationClip clip;
  clip.name = "Crouch";
  clip.channels.push_back(translation_channel(kHips, times, hips_t));
  for (uint32_t j = 0; j < kFigureJointCount; ++j)
    if (!rot[j].empty()) clip.channels.push_back(rotation_channel(j, times, rot[j]));
  return clip;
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

ProceduralRig make_figure(const FigureOptions& options) {
  const size_t resolution = std::max<size_t>(options.resolution, 16);
  const Field field(figure_parts(), 0.03);
  const double h = kFigureHeight / double(resolution);

  // Grid aligned so that the planes x = 0, z = 0 and y = kArmY hold grid points: the spine, the
  // arms' axes and the symmetry plane are sampled at every resolution.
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
  smooth_surface(field, h, options.smoothing_iterations, &surface);

  ProceduralRig rig;
  rig.name = "figure";
  rig.skeleton = build_skeleton(figure_joints(), "figure");

  // Bone segments for the weights: each joint towards the child that continues its chain; the
  // hands (leaves of the skeleton) along the hand; HeadTop_End and the Toe_Ends get none.
  std::vector<Bone> bones;
  {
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
  }

  // UV seam: triangles straddling u = 0 / 1 use duplicates (u + 1) of their corners with u < 0.5.
  std::vector<V3>& pos = surface.positions;
  const size_t base_count = pos.size();
  std::vector<double> u(base_count);
  for (size_t v = 0; v < base_count; ++v) u[v] = std::atan2(pos[v].x, pos[v].z) / (2 * kPi) + 0.5;
  std::vector<uint32_t> source;  // original vertex of each output vertex
  source.reserve(base_count + base_count / 16);
  for (size_t v = 0; v < base_count; ++v) source.push_back(uint32_t(v));
  std::vector<int32_t> duplicate(base_count, -1);
  for (size_t t = 0; t < surface.indices.size(); t += 3) {
    uint32_t* tri = &surface.indices[t];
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

  SkinnedMesh& mesh = rig.mesh;
  const size_t nv = source.size();
  mesh.x.resize(nv);
  mesh.y.resize(nv);
  mesh.z.resize(nv);
  prepare_influences(&mesh, kFigureJointCount, nv);
  std::vector<float> normals(nv * 3), uvs(nv * 2);
  std::vector<Influence> list;
  std::vector<double> d(bones.size());
  for (size_t v = 0; v < base_count; ++v) {
    const V3 p = pos[v];
    mesh.x[v] = float(p.x);
    mesh.y[v] = float(p.y);
    mesh.z[v] = float(p.z);
    V3 g = field.gradient(p);
    const double gl = length(g);
    g = gl > 0 ? g * (1.0 / gl) : V3{0, 1, 0};
    normals[v * 3 + 0] = float(g.x);
    normals[v * 3 + 1] = float(g.y);
    normals[v * 3 + 2] = float(g.z);
    uvs[v * 2 + 0] = float(u[v]);
    uvs[v * 2 + 1] = float(p.y / kFigureHeight);
    // Weights: exp(-(d - d_min) / sigma) over the bone segments, with two refinements for the
    // thick trunk. (1) The trunk bones' distances are measured from a core of radius
    // (body radius - kCoreSlack) around the segment, so that the chest's flank belongs to the
    // spine rather than to the nearby arm joint. (2) sigma is 0.012..0.02 m on the limbs, which
    // keeps one bone at weight 1 on the middle of the long segments, and grows with d_min where
    // the body is thick (the torso), so that the blends there are wide.
    // Bones of one side fade out smoothly across the symmetry plane (|x| < kSideBlend), so that
    // the inner thighs are not pulled by the other leg; the crotch still blends both.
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
    store_influences(list, 0.01, v, &mesh);
  }
  for (size_t v = base_count; v < nv; ++v) {
    const uint32_t o = source[v];
    mesh.x[v] = mesh.x[o];
    mesh.y[v] = mesh.y[o];
    mesh.z[v] = mesh.z[o];
    for (int c = 0; c < 3; ++c) normals[v * 3 + c] = normals[o * 3 + c];
    uvs[v * 2 + 0] = float(u[o] + 1.0);
    uvs[v * 2 + 1] = uvs[o * 2 + 1];
    for (uint32_t s = 0; s < 4; ++s) {
      mesh.joints[s][v] = mesh.joints[s][o];
      mesh.weights[s][v] = mesh.weights[s][o];
    }
  }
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
