// SPDX-License-Identifier: MIT
#pragma once

// The orthographic camera of one preview panel: the eight corners of the panel's frame box,
// projected onto the view plane, fit the panel with a 4% margin on each side (so every panel of
// one model, same frame, lines up); rays start in front of the frame and of every vertex. Camera
// math in doubles (GLM); the mesh stays float for Embree.

#include <embree3/rtcore.h>

#include <glm/vec3.hpp>

#include "preview/raycast_renderer.h"

namespace poselod {
namespace preview {

struct PanelView {
  const PreviewPanel* panel = nullptr;
  RTCScene scene = nullptr;      // null for a panel without triangles
  glm::dvec3 centre, right, up;  // the frame centre and the view plane's unit axes
  glm::dvec3 toward;             // unit vector from the frame centre to the camera
  glm::dvec3 light;              // unit vector towards the light
  double scale = 1;              // pixels per world unit
  double distance = 1;           // ray origins sit this far from the centre along `toward`
};

// The view of a validated panel (finite positions and frame) with the options' camera angles.
PanelView make_view(const PreviewPanel& panel, const RenderOptions& options);

// a / |a|; a zero vector stays zero.
glm::dvec3 normalized(const glm::dvec3& a);

}  // namespace preview
}  // namespace poselod
