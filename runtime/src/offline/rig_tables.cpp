// SPDX-License-Identifier: MIT
// Ranges of motion: rounded active ranges from clinical goniometry tables (e.g. the AAOS
// "Joint motion: method of measuring and recording", and Soucie et al. 2011), restated as swings
// of the bone away from a T-pose bind: flex towards a named body direction, side perpendicular
// to it, twist about the bone.
#include "poselod/offline/rig_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "internal/vec3.h"

namespace poselod {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

enum class Part {
  kUnknown, kFixed, kRoot, kSpine, kNeck, kHead, kClavicle, kUpperArm, kForearm, kHand, kThumb,
  kFingerProximal, kFingerMiddle, kFingerDistal, kThigh, kShin, kFoot, kToe, kTwist, kEye,
};

struct Range {
  BodyDirection flex_toward;
  double flex_lo, flex_hi;
  BodyDirection side_toward;
  double side_lo, side_hi;
  double twist_lo, twist_hi;
  double cone;  // > 0: a cone instead of flex/side
};

Range range_of(Part part) {
  using B = BodyDirection;
  switch (part) {
    case Part::kSpine: return {B::kForward, -15, 30, B::kOut, -15, 15, -15, 15, 0};
    case Part::kNeck: return {B::kForward, -25, 30, B::kOut, -20, 20, -35, 35, 0};
    case Part::kHead: return {B::kForward, -25, 25, B::kOut, -15, 15, -35, 35, 0};
    case Part::kClavicle: return {B::kUp, -10, 30, B::kForward, -15, 20, 0, 0, 0};
    case Part::kUpperArm: return {B::kForward, -40, 110, B::kDown, -60, 85, -60, 60, 0};
    case Part::kForearm: return {B::kForward, 0, 140, B::kDown, 0, 0, -45, 45, 0};
    case Part::kHand: return {B::kDown, -70, 80, B::kForward, -20, 30, 0, 0, 0};
    case Part::kThumb: return {B::kDown, 0, 0, B::kForward, 0, 0, -10, 10, 35};
    case Part::kFingerProximal: return {B::kDown, 0, 90, B::kForward, -15, 15, 0, 0, 0};
    case Part::kFingerMiddle: return {B::kDown, 0, 100, B::kForward, 0, 0, 0, 0, 0};
    case Part::kFingerDistal: return {B::kDown, 0, 80, B::kForward, 0, 0, 0, 0, 0};
    case Part::kThigh: return {B::kForward, -20, 120, B::kOut, -20, 45, -30, 30, 0};
    case Part::kShin: return {B::kBack, 0, 140, B::kOut, 0, 0, -5, 5, 0};
    case Part::kFoot: return {B::kUp, -45, 20, B::kOut, -20, 20, -10, 10, 0};
    case Part::kToe: return {B::kUp, -20, 45, B::kOut, 0, 0, 0, 0, 0};
    case Part::kTwist: return {B::kForward, 0, 0, B::kOut, 0, 0, -45, 45, 0};
    case Part::kEye: return {B::kForward, 0, 0, B::kOut, 0, 0, 0, 0, 20};
    case Part::kUnknown: return {B::kForward, 0, 0, B::kOut, 0, 0, -15, 15, 30};
    case Part::kFixed:
    case Part::kRoot: break;
  }
  return {B::kForward, 0, 0, B::kOut, 0, 0, 0, 0, 0};
}

JointPoseSpec spec_of(const Range& r) {
  JointPoseSpec s;
  s.flex_toward = r.flex_toward;
  s.side_toward = r.side_toward;
  s.flex = r.flex_hi > r.flex_lo ? ParamDistribution::box(r.flex_lo * kDeg, r.flex_hi * kDeg) : ParamDistribution::fixed(0);
  s.side = r.side_hi > r.side_lo ? ParamDistribution::box(r.side_lo * kDeg, r.side_hi * kDeg) : ParamDistribution::fixed(0);
  s.twist = r.twist_hi > r.twist_lo ? ParamDistribution::box(r.twist_lo * kDeg, r.twist_hi * kDeg) : ParamDistribution::fixed(0);
  s.cone_angle = r.cone * kDeg;
  return s;
}

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }
bool contains(const std::string& s, const char* p) { return s.find(p) != std::string::npos; }

// Removes a side marker; returns 'l', 'r' or 0.
char strip_side(std::string& s) {
  if (starts_with(s, "left")) {
    s = s.substr(4);
    return 'l';
  }
  if (starts_with(s, "right")) {
    s = s.substr(5);
    return 'r';
  }
  // Tokens ".l" "_l" " l" "-l" at the end or before another '.' (Rigify "upper_arm.L.001").
  for (char side : {'l', 'r'}) {
    for (char sep : {'.', '_', ' ', '-'}) {
      const std::string tok = std::string(1, sep) + side;
      size_t pos = s.find(tok);
      while (pos != std::string::npos) {
        const size_t after = pos + 2;
        if (after == s.size() || s[after] == '.' || s[after] == '_') {
          s.erase(pos, 2);
          return side;
        }
        pos = s.find(tok, pos + 1);
      }
    }
  }
  return 0;
}

int last_digit(const std::string& s) {
  for (size_t i = s.size(); i-- > 0;)
    if (std::isdigit(static_cast<unsigned char>(s[i]))) return s[i] - '0';
  return -1;
}

Part classify(const std::string& raw, bool* rigify) {
  std::string s = raw;
  const std::string lower = [&] {
    std::string l = raw;
    const size_t colon = l.rfind(':');
    if (colon != std::string::npos) l = l.substr(colon + 1);
    for (char& c : l) c = char(std::tolower(static_cast<unsigned char>(c)));
    return l;
  }();
  *rigify = starts_with(lower, "def-") || starts_with(lower, "org-") || starts_with(lower, "mch-");
  s = canonical_joint_name(raw);
  strip_side(s);
  if (contains(s, "twist")) return Part::kTwist;
  if (contains(s, "_end") || s == "end" || starts_with(s, "ik_") || s == "root" || contains(s, "ik_")) return Part::kFixed;
  if (contains(s, "thumb")) return last_digit(s) == 4 ? Part::kFixed : Part::kThumb;
  if (contains(s, "index") || contains(s, "middle") || contains(s, "ring") || contains(s, "pinky")) {
    const int d = last_digit(s);
    if (d == 1) return Part::kFingerProximal;
    if (d == 2) return Part::kFingerMiddle;
    if (d == 3) return Part::kFingerDistal;
    return Part::kFixed;
  }
  if (s == "hips" || s == "hip" || s == "pelvis") return Part::kRoot;
  if (*rigify) {
    if (s == "spine") return Part::kRoot;  // Rigify's first spine bone is the hips
    if (s == "spine.004" || s == "spine.005") return Part::kNeck;
    if (s == "spine.006") return Part::kHead;
    // Rigify splits limbs into two deform bones; the ".001" half carries the twist.
    if (s.size() > 4 && s.compare(s.size() - 4, 4, ".001") == 0 &&
        (starts_with(s, "upper_arm") || starts_with(s, "forearm") || starts_with(s, "thigh") || starts_with(s, "shin")))
      return Part::kTwist;
  }
  if (starts_with(s, "spine") || starts_with(s, "chest") || starts_with(s, "torso") || starts_with(s, "abdomen"))
    return Part::kSpine;
  if (starts_with(s, "neck")) return Part::kNeck;
  if (starts_with(s, "head")) return Part::kHead;
  if (contains(s, "eye")) return Part::kEye;
  if (contains(s, "shoulder") || contains(s, "clavicle") || contains(s, "collar")) return Part::kClavicle;
  if (contains(s, "upleg") || contains(s, "up_leg") || contains(s, "thigh") || contains(s, "upperleg")) return Part::kThigh;
  if (contains(s, "forearm") || contains(s, "lowerarm") || contains(s, "lower_arm") || contains(s, "elbow"))
    return Part::kForearm;
  if (contains(s, "calf") || contains(s, "shin") || contains(s, "lowerleg") || contains(s, "knee") || s == "leg")
    return Part::kShin;
  if (contains(s, "upperarm") || contains(s, "upper_arm") || s == "arm") return Part::kUpperArm;
  if (contains(s, "hand") || contains(s, "wrist")) return Part::kHand;
  if (contains(s, "foot") || contains(s, "ankle")) return Part::kFoot;
  if (contains(s, "toe") || contains(s, "ball")) return Part::kToe;
  return Part::kUnknown;
}

}  // namespace

std::string canonical_joint_name(const std::string& name) {
  std::string s = name;
  const size_t colon = s.rfind(':');
  if (colon != std::string::npos) s = s.substr(colon + 1);
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const char* p : {"def-", "org-", "mch-"})
    if (s.rfind(p, 0) == 0) s = s.substr(4);
  return s;
}

PoseModel humanoid_pose_model(const Skeleton& skeleton, bool* out_recognized) {
  PoseModel model;
  const size_t n = skeleton.nodes.size();
  model.joints.resize(n);
  std::vector<Part> parts(n, Part::kFixed);
  std::vector<char> sides(n, 0);
  int found[2][4] = {};  // side x {thigh, shin, upper arm, forearm}
  bool spine = false, rigify_any = false;
  for (size_t i = 0; i < n; ++i) {
    if (!skeleton.is_joint(i)) continue;
    bool rigify = false;
    parts[i] = classify(skeleton.nodes[i].name, &rigify);
    rigify_any |= rigify;
    std::string s = canonical_joint_name(skeleton.nodes[i].name);
    sides[i] = strip_side(s);
    const int side = sides[i] == 'l' ? 0 : sides[i] == 'r' ? 1 : -1;
    if (side >= 0) {
      if (parts[i] == Part::kThigh) found[side][0] = 1;
      if (parts[i] == Part::kShin) found[side][1] = 1;
      if (parts[i] == Part::kUpperArm) found[side][2] = 1;
      if (parts[i] == Part::kForearm) found[side][3] = 1;
    }
    spine |= parts[i] == Part::kSpine;
  }
  bool recognized = spine;
  for (auto& s : found)
    for (int f : s) recognized &= f == 1;
  if (out_recognized) *out_recognized = recognized;

  // Body frame: +Y up (glTF); forward from the feet towards the toes when both are known.
  internal::Vec3 fwd(0, 0, 0);
  int32_t root = -1;
  for (size_t i = 0; i < n; ++i) {
    if (parts[i] == Part::kRoot && root < 0) root = int32_t(i);
    if (parts[i] != Part::kToe) continue;
    const int32_t parent = skeleton.nodes[i].parent;
    if (parent < 0 || parts[size_t(parent)] != Part::kFoot) continue;
    fwd += internal::translation_of(skeleton.bind_global(i)) - internal::translation_of(skeleton.bind_global(size_t(parent)));
  }
  fwd.y = 0;
  const double len = glm::length(fwd);
  if (len > 1e-9) {
    model.body.forward[0] = fwd.x / len;
    model.body.forward[1] = 0;
    model.body.forward[2] = fwd.z / len;
  }
  if (root < 0 && !skeleton.skins.empty() && !skeleton.skins[0].joints.empty()) root = int32_t(skeleton.skins[0].joints[0]);
  model.body.root = root;

  for (size_t i = 0; i < n; ++i) {
    if (!skeleton.is_joint(i)) continue;
    Part part = parts[i];
    if (!recognized && part != Part::kFixed) part = Part::kUnknown;
    const int32_t parent = skeleton.nodes[i].parent;
    const bool top = parent < 0 || !skeleton.is_joint(size_t(parent));
    if (top && part == Part::kUnknown) part = Part::kFixed;  // a root we could not name
    model.joints[i] = spec_of(range_of(part));
  }
  model.description = recognized ? (rigify_any ? "humanoid table (rigify names)" : "humanoid table")
                                 : "generic default (30 degree cones, 15 degree twist)";
  return model;
}

PoseModel generic_pose_model(const Skeleton& skeleton) {
  PoseModel model;
  const size_t n = skeleton.nodes.size();
  model.joints.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (!skeleton.is_joint(i)) continue;
    const int32_t parent = skeleton.nodes[i].parent;
    if (parent < 0 || !skeleton.is_joint(size_t(parent))) continue;  // roots stay fixed
    model.joints[i] = spec_of(range_of(Part::kUnknown));
  }
  if (!skeleton.skins.empty() && !skeleton.skins[0].joints.empty()) model.body.root = int32_t(skeleton.skins[0].joints[0]);
  model.description = "generic default (30 degree cones, 15 degree twist)";
  return model;
}

}  // namespace poselod
