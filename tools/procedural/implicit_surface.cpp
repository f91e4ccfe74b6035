// SPDX-License-Identifier: MIT
#include "procedural/implicit_surface.h"


namespace poselod {
namespace procedural {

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

}  // namespace procedural
}  // namespace poselod
