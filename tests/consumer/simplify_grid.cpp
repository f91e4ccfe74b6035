// SPDX-License-Identifier: MIT
// Links poselod::poselod from an installed tree: simplifies a 64x64 grid (bind pose, no skin) to
// a tenth of its triangles and checks what came out. Exit code 0 when it did.
#include <cstdio>
#include <string>

#include "poselod/offline/simplify_job.h"
#include "poselod/offline/skinned_mesh.h"

int main() {
  using namespace poselod;
  const int n = 64;
  SkinnedMesh grid;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      grid.x.push_back(float(x) / n);
      grid.y.push_back(float(y) / n);
      grid.z.push_back(0.05f * float((x * 7 + y * 3) % 5) / n);  // a little relief
    }
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
      grid.indices.insert(grid.indices.end(), {a, b, d, a, d, c});
      grid.materials.insert(grid.materials.end(), {0u, 0u});
    }
  SkinnedMesh out;
  SimplifyJob job;
  job.mesh = &grid;
  job.options.method = Method::kStatic;
  job.options.target_triangle_count = grid.triangle_count() / 10;
  job.out_mesh = &out;
  std::string message;
  if (job.run(&message) != Status::kOk) {
    std::fprintf(stderr, "simplify_grid: %s\n", message.c_str());
    return 1;
  }
  std::printf("simplify_grid: %zu -> %zu triangles\n", grid.triangle_count(), out.triangle_count());
  const bool ok = out.triangle_count() > 0 && out.triangle_count() <= grid.triangle_count() / 10 + 2 &&
                  out.validate() == Status::kOk;
  return ok ? 0 : 1;
}
