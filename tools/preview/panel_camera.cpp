// SPDX-License-Identifier: MIT
#include "preview/panel_camera.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace poselod {
namespace preview {
namespace {

using V3 = glm::dvec3;
using glm::cross;
using glm::dot;

constexpr double kFrameFill = 0.92;  // the framed box spans 92% of the panel (4% margin each side)

}  // namespace

V3 normalized(const V3& a) {
  const double len = glm::length(a);
  return len > 0 ? a * (1.0 / len) : a;
}

PanelView make_view(const PreviewPanel& panel, const RenderOptions& options) {
  PanelView view;
  view.panel = &panel;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double azimuth = double(options.azimuth_degrees) * kDeg;
  const double elevation = std::max(-89.5, std::min(89.5, double(options.elevation_degrees))) * kDeg;
  view.toward = {std::sin(azimuth) * std::cos(elevation), std::sin(elevation), std::cos(azimuth) * std::cos(elevation)};
  const V3 forward = view.toward * -1.0;
  view.right = normalized(cross(forward, V3{0, 1, 0}));
  view.up = cross(view.right, forward);
  view.light = normalized(view.toward + view.up * 0.35 - view.right * 0.35);

  const V3 lo{panel.frame_min[0], panel.frame_min[1], panel.frame_min[2]};
  const V3 hi{panel.frame_max[0], panel.frame_max[1], panel.frame_max[2]};
  view.centre = (lo + hi) * 0.5;
  const V3 extent{std::fabs(hi.x - lo.x), std::fabs(hi.y - lo.y), std::fabs(hi.z - lo.z)};
  const double half_w =
      0.5 * (std::fabs(view.right.x) * extent.x + std::fabs(view.right.y) * extent.y + std::fabs(view.right.z) * extent.z);
  const double half_h =
      0.5 * (std::fabs(view.up.x) * extent.x + std::fabs(view.up.y) * extent.y + std::fabs(view.up.z) * extent.z);
  const double w = options.panel_width, h = options.panel_height;
  constexpr double kTiny = 1e-12;
  double fit;
  if (half_w > kTiny && half_h > kTiny) fit = std::min(w / (2 * half_w), h / (2 * half_h));
  else if (half_w > kTiny) fit = w / (2 * half_w);
  else if (half_h > kTiny) fit = h / (2 * half_h);
  else fit = std::min(w, h) / 2;  // a point: one unit spans the panel
  view.scale = fit * kFrameFill;

  // Start rays in front of everything: the frame's bounding sphere and every vertex.
  double reach = 0.5 * std::sqrt(dot(extent, extent));
  const std::vector<float>& p = panel.positions;
  for (size_t i = 0; i + 2 < p.size(); i += 3) reach = std::max(reach, dot(V3{p[i], p[i + 1], p[i + 2]} - view.centre, view.toward));
  view.distance = 2 * reach + 1e-3 * (1 + std::sqrt(dot(view.centre, view.centre)));
  return view;
}

}  // namespace preview
}  // namespace poselod
