// SPDX-License-Identifier: MIT
#pragma once

// Small vector and quaternion helpers (doubles) of the procedural characters.

#include <cmath>

namespace poselod {
namespace procedural {

constexpr double kPi = 3.14159265358979323846;

inline double radians(double degrees) { return degrees * (kPi / 180.0); }

struct V3 {
  double x = 0, y = 0, z = 0;
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double length(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 mirror_x(V3 a) { return {-a.x, a.y, a.z}; }

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};

// Rotation by `degrees` about the unit axis (ax, ay, az).
inline Quat quat_axis(double ax, double ay, double az, double degrees) {
  const double half = 0.5 * radians(degrees), s = std::sin(half);
  return {ax * s, ay * s, az * s, std::cos(half)};
}
inline Quat rot_x(double degrees) { return quat_axis(1, 0, 0, degrees); }
inline Quat rot_y(double degrees) { return quat_axis(0, 1, 0, degrees); }
inline Quat rot_z(double degrees) { return quat_axis(0, 0, 1, degrees); }

// Hamilton product: (a * b) applies b first, then a.
inline Quat operator*(Quat a, Quat b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

}  // namespace procedural
}  // namespace poselod
