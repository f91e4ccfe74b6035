// SPDX-License-Identifier: MIT
#pragma once

// The procedural characters' vector and quaternion types: GLM's, in doubles. Built with
// GLM_FORCE_CTOR_INIT (the poselod_glm target), so a default V3 is zero and a default Quat the
// identity rotation. A Quat is built from an axis and an angle here, never from four numbers:
// GLM's constructor takes (w, x, y, z) while glTF stores (x, y, z, w).

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace poselod {
namespace procedural {

constexpr double kPi = 3.14159265358979323846;

inline double radians(double degrees) { return degrees * (kPi / 180.0); }

using V3 = glm::dvec3;
using Quat = glm::dquat;
using glm::cross;
using glm::dot;
using glm::length;

inline V3 mirror_x(V3 a) { return {-a.x, a.y, a.z}; }

// Rotation by `degrees` about the unit axis (ax, ay, az).
inline Quat quat_axis(double ax, double ay, double az, double degrees) {
  return glm::angleAxis(radians(degrees), V3{ax, ay, az});
}
inline Quat rot_x(double degrees) { return quat_axis(1, 0, 0, degrees); }
inline Quat rot_y(double degrees) { return quat_axis(0, 1, 0, degrees); }
inline Quat rot_z(double degrees) { return quat_axis(0, 0, 1, degrees); }
// (a * b) applies b first, then a (GLM's Hamilton product).

}  // namespace procedural
}  // namespace poselod
