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

}  // namespace procedural
}  // namespace poselod
