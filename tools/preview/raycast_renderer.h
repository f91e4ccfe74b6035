// SPDX-License-Identifier: MIT
#pragma once

// Ray-cast pictures of triangle meshes with Embree 3 (no GPU, no window), written as PNG.
//
// A picture is a grid of panels (rows x columns, row-major). Each panel shows one triangle soup
// in world space with one colour per face, flat shaded (a head-on key light plus ambient, so
// facets show), optionally with the triangle edges drawn, a caption in the panel's top-left
// corner, and an orthographic camera that frames `frame_min`..`frame_max` (normally the bind-pose
// bounds of the reference, so panels of one model line up): the box's projected corners fit the
// panel with a 4% margin on each side. Background light grey; faces seen from behind (geometric
// normal of the counter-clockwise winding pointing away from the camera) are drawn dark with a
// magenta tint so holes and flipped faces stand out.
//
// Deterministic: the same input gives the same bytes for any thread count. Face colourings are
// in face_colors.h, PNG files in png_file.h.

#include <cstdint>
#include <string>
#include <vector>

namespace poselod {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

struct PreviewPanel {
  std::vector<float> positions;   // xyz per vertex, world space
  std::vector<uint32_t> indices;  // 3 per triangle
  std::vector<Rgb> face_colors;   // one per triangle
  std::string caption;            // printable ASCII; '\n' starts a new line
  float frame_min[3] = {0, 0, 0}, frame_max[3] = {1, 1, 1};
  bool edges = false;             // draw triangle edges (1 px, darker)
};

struct RenderOptions {
  int panel_width = 320, panel_height = 480;
  int columns = 1;                 // panels per row; rows follow from the panel count
  float azimuth_degrees = 25;      // camera around +Y, 0 = looking at the model's front (+Z side) from +Z
  float elevation_degrees = 10;
  std::string title;               // optional line above the grid
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};

// Renders the panels. Fails (returns false, message in `error`) when Embree cannot be
// initialized or the input is malformed (index out of range, colour count mismatch).
bool render_panels(const std::vector<PreviewPanel>& panels, const RenderOptions& options, Image* out, std::string* error);

}  // namespace poselod
