// SPDX-License-Identifier: MIT
#pragma once

// The figure's surface as an implicit function: a smooth union of round cones (capsules with two
// radii; a sphere when both ends coincide), negative inside.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "procedural/rig_math.h"

namespace poselod {
namespace procedural {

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

Part make_part(V3 a, V3 b, double ra, double rb);

// Signed distance from q to the part (Inigo Quilez's exact round cone); inline: the field's
// inner loop.
inline double part_distance(const Part& p, V3 q) {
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

}  // namespace procedural
}  // namespace poselod
