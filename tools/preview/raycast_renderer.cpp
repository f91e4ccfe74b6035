// SPDX-License-Identifier: MIT
// The preview picture: panels laid out in a grid, each pixel shaded from one Embree ray, then
// the captions.
#include "preview/raycast_renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "preview/embree_scene.h"
#include "preview/panel_camera.h"
#include "preview/text_overlay.h"

namespace poselod {
namespace {

using V3 = glm::dvec3;
using glm::cross;
using glm::dot;
using namespace preview;

V3 vertex(const std::vector<float>& positions, uint32_t index) {
  const float* p = positions.data() + size_t(index) * 3;
  return {p[0], p[1], p[2]};
}

// ---------------------------------------------------------------------------------------------
// Look.

constexpr Rgb kBackground{200, 200, 200};
constexpr Rgb kTitleBand{232, 232, 232};
constexpr Rgb kSeparator{160, 160, 160};
constexpr double kAmbient = 0.35, kDiffuse = 0.65;
constexpr double kEdgeHalfWidth = 0.6;   // pixels on each side of an edge, so lines are ~1.2 px
constexpr double kEdgeDarken = 0.45;
constexpr int kTextPad = 4;              // pixels between a panel's corner and its caption
constexpr int kMaxDimension = 1 << 15;
constexpr int64_t kMaxPixels = int64_t(1) << 28;

uint8_t to_byte(double v) {
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  return uint8_t(std::lround(v));
}

// ---------------------------------------------------------------------------------------------
// Validation.

bool validate_panel(const PreviewPanel& panel, size_t index, std::string* error) {
  const std::string where = "preview panel " + std::to_string(index) + ": ";
  if (panel.positions.size() % 3 != 0) {
    *error = where + "position count " + std::to_string(panel.positions.size()) + " is not a multiple of 3";
    return false;
  }
  if (panel.indices.size() % 3 != 0) {
    *error = where + "index count " + std::to_string(panel.indices.size()) + " is not a multiple of 3";
    return false;
  }
  const size_t vertex_count = panel.positions.size() / 3, triangle_count = panel.indices.size() / 3;
  if (panel.face_colors.size() != triangle_count) {
    *error = where + std::to_string(panel.face_colors.size()) + " face colours for " + std::to_string(triangle_count) +
             " triangles";
    return false;
  }
  for (size_t i = 0; i < panel.indices.size(); ++i) {
    if (panel.indices[i] >= vertex_count) {
      *error = where + "index " + std::to_string(panel.indices[i]) + " of triangle " + std::to_string(i / 3) +
               " is out of range (" + std::to_string(vertex_count) + " vertices)";
      return false;
    }
  }
  for (size_t i = 0; i < panel.positions.size(); ++i) {
    if (!std::isfinite(panel.positions[i])) {
      *error = where + "position of vertex " + std::to_string(i / 3) + " is not finite";
      return false;
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(panel.frame_min[a]) || !std::isfinite(panel.frame_max[a])) {
      *error = where + "frame bounds are not finite";
      return false;
    }
  }
  return true;
}

// Colour of pixel (lx, ly) of a panel (pixel centres at +0.5).
Rgb shade_pixel(const PanelView& view, const RenderOptions& options, int lx, int ly) {
  if (!view.scene) return kBackground;
  const double vx = (lx + 0.5 - 0.5 * options.panel_width) / view.scale;
  const double vy = (0.5 * options.panel_height - (ly + 0.5)) / view.scale;
  const V3 origin = view.centre + view.right * vx + view.up * vy + view.toward * view.distance;

  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = float(origin.x);
  rh.ray.org_y = float(origin.y);
  rh.ray.org_z = float(origin.z);
  rh.ray.dir_x = float(-view.toward.x);
  rh.ray.dir_y = float(-view.toward.y);
  rh.ray.dir_z = float(-view.toward.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(view.scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return kBackground;

  const PreviewPanel& panel = *view.panel;
  const uint32_t tri = rh.hit.primID;
  const V3 p0 = vertex(panel.positions, panel.indices[size_t(tri) * 3 + 0]);
  const V3 p1 = vertex(panel.positions, panel.indices[size_t(tri) * 3 + 1]);
  const V3 p2 = vertex(panel.positions, panel.indices[size_t(tri) * 3 + 2]);
  const V3 n = cross(p1 - p0, p2 - p0);  // counter-clockwise front faces, as in glTF
  const Rgb face = panel.face_colors[tri];
  double r, g, b;
  if (dot(n, view.toward) >= 0) {
    const double shade = kAmbient + kDiffuse * std::fabs(dot(normalized(n), view.light));
    r = face.r * shade;
    g = face.g * shade;
    b = face.b * shade;
  } else {
    // Seen from behind (a hole or a flipped face): dark, tinted magenta.
    r = face.r * kAmbient * 0.6 + 80;
    g = face.g * kAmbient * 0.5;
    b = face.b * kAmbient * 0.6 + 80;
  }

  if (panel.edges) {
    // Distance in pixels from the hit to each edge: barycentric weight times the projected
    // altitude onto that edge (twice the projected area over the projected edge length).
    const auto project = [&](V3 p) {
      const V3 d = p - view.centre;
      return std::pair<double, double>(dot(d, view.right) * view.scale, dot(d, view.up) * view.scale);
    };
    const auto a0 = project(p0), a1 = project(p1), a2 = project(p2);
    const auto length = [](std::pair<double, double> a, std::pair<double, double> c) {
      return std::hypot(c.first - a.first, c.second - a.second);
    };
    const double twice_area = std::fabs((a1.first - a0.first) * (a2.second - a0.second) -
                                        (a1.second - a0.second) * (a2.first - a0.first));
    const double u = rh.hit.u, v = rh.hit.v, w = 1.0 - u - v;
    const double l0 = length(a1, a2), l1 = length(a0, a2), l2 = length(a0, a1);
    // d_i * l_i = b_i * twice_area; compare without dividing by a possibly zero length.
    const double lim = kEdgeHalfWidth;
    const bool on_edge = w * twice_area < lim * l0 || u * twice_area < lim * l1 || v * twice_area < lim * l2;
    if (on_edge) {
      r *= kEdgeDarken;
      g *= kEdgeDarken;
      b *= kEdgeDarken;
    }
  }
  return {to_byte(r), to_byte(g), to_byte(b)};
}

// The picture's size: columns x rows of panels under an optional title band.
struct Layout {
  int columns = 1;
  int64_t width = 0, height = 0;
  int text_scale = 1, title_height = 0;
};

bool check_request(const std::vector<PreviewPanel>& panels, const RenderOptions& options, Layout* layout,
                   std::string* error) {
  if (panels.empty()) {
    *error = "render_panels: no panels";
    return false;
  }
  if (options.panel_width < 1 || options.panel_height < 1 || options.columns < 1 ||
      options.panel_width > kMaxDimension || options.panel_height > kMaxDimension || options.columns > kMaxDimension) {
    *error = "render_panels: invalid layout (panel " + std::to_string(options.panel_width) + "x" +
             std::to_string(options.panel_height) + ", " + std::to_string(options.columns) + " columns)";
    return false;
  }
  if (!std::isfinite(options.azimuth_degrees) || !std::isfinite(options.elevation_degrees)) {
    *error = "render_panels: camera angles are not finite";
    return false;
  }
  for (size_t i = 0; i < panels.size(); ++i)
    if (!validate_panel(panels[i], i, error)) return false;

  layout->columns = options.columns;
  const int64_t rows = (int64_t(panels.size()) + layout->columns - 1) / layout->columns;
  layout->text_scale = text_scale(options.panel_width, options.panel_height);
  const int title_lines = line_count(options.title);
  layout->title_height = title_lines > 0 ? title_lines * kLineHeight * layout->text_scale + 2 * kTextPad : 0;
  layout->width = int64_t(layout->columns) * options.panel_width;
  layout->height = rows * options.panel_height + layout->title_height;
  if (layout->width > kMaxDimension || layout->height > kMaxDimension || layout->width * layout->height > kMaxPixels) {
    *error = "render_panels: image of " + std::to_string(layout->width) + "x" + std::to_string(layout->height) +
             " pixels is too large";
    return false;
  }
  return true;
}

// One view per panel, each with its Embree scene (owned by `scenes`) when it has triangles.
bool build_views(const std::vector<PreviewPanel>& panels, const RenderOptions& options, RTCDevice device,
                 EmbreeErrors* errors, SceneHandles* scenes, std::vector<PanelView>* views, std::string* error) {
  views->reserve(panels.size());
  for (const PreviewPanel& panel : panels) {
    views->push_back(make_view(panel, options));
    if (panel.indices.empty()) continue;
    RTCScene scene = build_scene(device, panel);
    scenes->scenes.push_back(scene);
    if (!device_ok(device, errors, "building a panel's scene", error)) return false;
    if (!scene) {
      *error = "Embree error while building a panel's scene: no scene";
      return false;
    }
    views->back().scene = scene;
  }
  return true;
}

// Every pixel: the title band, the separators between panels, or a panel's shaded ray.
void shade_image(const std::vector<PanelView>& views, const RenderOptions& options, const Layout& layout, Image* image) {
  const int pw = options.panel_width, ph = options.panel_height, title_h = layout.title_height;
  const int columns = layout.columns;
  tbb::parallel_for(tbb::blocked_range<int>(0, image->height), [&](const tbb::blocked_range<int>& range) {
    for (int y = range.begin(); y != range.end(); ++y) {
      for (int x = 0; x < image->width; ++x) {
        Rgb c = kBackground;
        if (y < title_h) {
          c = kTitleBand;
        } else {
          const int py = y - title_h;
          const int row = py / ph, col = x / pw;
          const int lx = x - col * pw, ly = py - row * ph;
          const size_t index = size_t(row) * size_t(columns) + size_t(col);
          if ((col > 0 && lx == 0) || ((row > 0 || title_h > 0) && ly == 0)) c = kSeparator;
          else if (index < views.size()) c = shade_pixel(views[index], options, lx, ly);
        }
        put_pixel(image, x, y, c);
      }
    }
  });
}

// The title and the captions, serially (they touch a few pixels).
void draw_captions(const std::vector<PreviewPanel>& panels, const RenderOptions& options, const Layout& layout,
                   Image* image) {
  const int pw = options.panel_width, ph = options.panel_height, title_h = layout.title_height;
  const int s = layout.text_scale;
  if (title_h > 0) draw_text(image, options.title, kTextPad + 2, kTextPad, s, 0, 0, image->width, title_h);
  for (size_t i = 0; i < panels.size(); ++i) {
    if (panels[i].caption.empty()) continue;
    const int x0 = int(i % size_t(layout.columns)) * pw, y0 = title_h + int(i / size_t(layout.columns)) * ph;
    draw_text(image, panels[i].caption, x0 + kTextPad, y0 + kTextPad, s, x0, y0, x0 + pw, y0 + ph);
  }
}

}  // namespace

bool render_panels(const std::vector<PreviewPanel>& panels, const RenderOptions& options, Image* out, std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  error->clear();
  if (!out) {
    *error = "render_panels: no output image";
    return false;
  }
  *out = Image{};
  Layout layout;
  if (!check_request(panels, options, &layout, error)) return false;

  // Declared in this order so that scenes go before the device and the device before the
  // error sink its callback writes to.
  EmbreeErrors embree_errors;
  DeviceHandle device;
  device.device = rtcNewDevice("verbose=0");
  if (!device.device) {
    *error = std::string("Embree error while creating the device: ") + embree_error_name(rtcGetDeviceError(nullptr));
    return false;
  }
  rtcSetDeviceErrorFunction(device.device, &on_embree_error, &embree_errors);
  SceneHandles scenes;
  std::vector<PanelView> views;
  if (!build_views(panels, options, device.device, &embree_errors, &scenes, &views, error)) return false;

  Image image;
  image.width = int(layout.width);
  image.height = int(layout.height);
  image.rgb.assign(size_t(layout.width) * size_t(layout.height) * 3, 0);
  shade_image(views, options, layout, &image);
  if (!device_ok(device.device, &embree_errors, "casting rays", error)) return false;
  draw_captions(panels, options, layout, &image);
  *out = std::move(image);
  return true;
}

}  // namespace poselod
