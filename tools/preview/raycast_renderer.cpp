// SPDX-License-Identifier: MIT
#include "preview/raycast_renderer.h"

#include <embree3/rtcore.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <utility>

// Third-party single-header library, included from /usr/include (a system directory, so its
// warnings stay quiet). Static so that another translation unit may embed its own copy.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>
#include <stb/stb_easy_font.h>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace poselod {
namespace {

// ---------------------------------------------------------------------------------------------
// Camera math in doubles (GLM); the mesh stays float for Embree.

using V3 = glm::dvec3;
using glm::cross;
using glm::dot;
V3 normalized(V3 a) {
  const double len = glm::length(a);
  return len > 0 ? a * (1.0 / len) : a;
}
V3 vertex(const std::vector<float>& positions, uint32_t index) {
  const float* p = positions.data() + size_t(index) * 3;
  return {p[0], p[1], p[2]};
}

// ---------------------------------------------------------------------------------------------
// Look.

constexpr Rgb kBackground{200, 200, 200};
constexpr Rgb kTitleBand{232, 232, 232};
constexpr Rgb kSeparator{160, 160, 160};
constexpr Rgb kText{0, 0, 0};
constexpr double kAmbient = 0.35, kDiffuse = 0.65;
constexpr double kFrameFill = 0.92;      // the framed box spans 92% of the panel (4% margin each side)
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

// Text is drawn with stb_easy_font (libstb-dev): each glyph a few axis-aligned quads in font
// units, one line every 12 units.
constexpr int kLineHeight = 12;

int text_scale(int width, int height) { return (width >= 200 && height >= 120) ? 2 : 1; }

int line_count(const std::string& text) {
  if (text.empty()) return 0;
  return 1 + int(std::count(text.begin(), text.end(), '\n'));
}

void put_pixel(Image* image, int x, int y, Rgb c) {
  uint8_t* p = image->rgb.data() + (size_t(y) * size_t(image->width) + size_t(x)) * 3;
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

// Draws `text` with its top-left corner at (x0, y0), `scale` pixels per font unit, clipped to
// [cx0, cx1) x [cy0, cy1). Bytes outside printable ASCII (stb_easy_font has glyphs for 32..126
// only) are drawn as '?', tabs as spaces.
void draw_text(Image* image, const std::string& text, int x0, int y0, int scale, int cx0, int cy0, int cx1, int cy1) {
  std::string ascii = text;
  for (char& ch : ascii) {
    const int code = static_cast<unsigned char>(ch);
    if (ch == '\t') ch = ' ';
    else if (ch != '\n' && (code < 32 || code > 126)) ch = '?';
  }
  // 16 bytes per vertex, 4 vertices per quad; no glyph has more than 16 quads.
  constexpr size_t kQuadBytes = 64, kMaxQuadsPerGlyph = 16;
  std::vector<char> quads(ascii.size() * kMaxQuadsPerGlyph * kQuadBytes + kQuadBytes);
  const int count = stb_easy_font_print(0.0f, 0.0f, ascii.data(), nullptr, quads.data(), int(quads.size()));
  for (int q = 0; q < count; ++q) {
    float lo[2] = {HUGE_VALF, HUGE_VALF}, hi[2] = {-HUGE_VALF, -HUGE_VALF};
    for (size_t corner = 0; corner < 4; ++corner) {
      float xy[2];
      std::memcpy(xy, quads.data() + size_t(q) * kQuadBytes + corner * 16, sizeof(xy));
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], xy[k]);
        hi[k] = std::max(hi[k], xy[k]);
      }
    }
    const int px0 = std::max(cx0, x0 + int(lo[0]) * scale), px1 = std::min(cx1, x0 + int(hi[0]) * scale);
    const int py0 = std::max(cy0, y0 + int(lo[1]) * scale), py1 = std::min(cy1, y0 + int(hi[1]) * scale);
    for (int y = py0; y < py1; ++y)
      for (int x = px0; x < px1; ++x) put_pixel(image, x, y, kText);
  }
}

// ---------------------------------------------------------------------------------------------
// Embree plumbing.

const char* embree_error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognized error";
}

// Collects the first message Embree reports through its error callback.
struct EmbreeErrors {
  std::mutex mutex;
  std::string first;
};

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* errors = static_cast<EmbreeErrors*>(user);
  std::lock_guard<std::mutex> lock(errors->mutex);
  if (errors->first.empty()) errors->first = std::string(embree_error_name(code)) + ": " + (message ? message : "");
}

struct DeviceHandle {
  RTCDevice device = nullptr;
  DeviceHandle() = default;
  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  ~DeviceHandle() {
    if (device) rtcReleaseDevice(device);
  }
};

struct SceneHandles {
  std::vector<RTCScene> scenes;
  SceneHandles() = default;
  SceneHandles(const SceneHandles&) = delete;
  SceneHandles& operator=(const SceneHandles&) = delete;
  ~SceneHandles() {
    for (RTCScene s : scenes)
      if (s) rtcReleaseScene(s);
  }
};

// Returns false (with `error` set) when the device reports an error since the last check.
bool device_ok(RTCDevice device, EmbreeErrors* errors, const char* stage, std::string* error) {
  const RTCError code = rtcGetDeviceError(device);
  if (code == RTC_ERROR_NONE) return true;
  std::lock_guard<std::mutex> lock(errors->mutex);
  *error = std::string("Embree error while ") + stage + ": " +
           (errors->first.empty() ? std::string(embree_error_name(code)) : errors->first);
  return false;
}

// ---------------------------------------------------------------------------------------------
// Validation and the per-panel camera.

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

struct PanelView {
  const PreviewPanel* panel = nullptr;
  RTCScene scene = nullptr;  // null for a panel without triangles
  V3 centre, right, up, toward;  // toward: unit vector from the frame centre to the camera
  V3 light;                      // unit vector towards the light
  double scale = 1;              // pixels per world unit
  double distance = 1;           // ray origins sit this far from the centre along `toward`
};

// Orthographic camera: the eight corners of the frame box, projected onto the view plane, fit the
// panel with a small margin (so every panel of one model, same frame, lines up).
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

RTCScene build_scene(RTCDevice device, const PreviewPanel& panel) {
  const size_t vertex_count = panel.positions.size() / 3, triangle_count = panel.indices.size() / 3;
  RTCScene scene = rtcNewScene(device);
  if (!scene) return nullptr;
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geometry) return scene;  // the caller sees the device error
  // Embree copies: its own buffers are padded for SIMD loads, the caller's vectors are not.
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
  auto* indices = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangle_count));
  if (vertices && indices) {
    std::memcpy(vertices, panel.positions.data(), panel.positions.size() * sizeof(float));
    std::memcpy(indices, panel.indices.data(), panel.indices.size() * sizeof(uint32_t));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
  }
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  rtcCommitScene(scene);
  return scene;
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

// ---------------------------------------------------------------------------------------------
// Colour ramps.

struct Stop {
  double t;
  double r, g, b;
};

template <size_t N>
Rgb ramp(const Stop (&stops)[N], double t) {
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  for (size_t i = 1; i < N; ++i) {
    if (t <= stops[i].t || i + 1 == N) {
      const Stop& a = stops[i - 1];
      const Stop& c = stops[i];
      const double f = c.t > a.t ? std::min(1.0, std::max(0.0, (t - a.t) / (c.t - a.t))) : 1.0;
      return {to_byte(a.r + (c.r - a.r) * f), to_byte(a.g + (c.g - a.g) * f), to_byte(a.b + (c.b - a.b) * f)};
    }
  }
  return {to_byte(stops[0].r), to_byte(stops[0].g), to_byte(stops[0].b)};
}

uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

Rgb hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6.0;
  const int sector = std::min(5, int(h));
  const double f = h - sector;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  return {to_byte(r * 255), to_byte(g * 255), to_byte(b * 255)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------

bool render_panels(const std::vector<PreviewPanel>& panels, const RenderOptions& options, Image* out, std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  error->clear();
  if (!out) {
    *error = "render_panels: no output image";
    return false;
  }
  *out = Image{};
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

  const int columns = options.columns;
  const int64_t rows = (int64_t(panels.size()) + columns - 1) / columns;
  const int text_s = text_scale(options.panel_width, options.panel_height);
  const int title_lines = line_count(options.title);
  const int title_h = title_lines > 0 ? title_lines * kLineHeight * text_s + 2 * kTextPad : 0;
  const int64_t width = int64_t(columns) * options.panel_width;
  const int64_t height = rows * options.panel_height + title_h;
  if (width > kMaxDimension || height > kMaxDimension || width * height > kMaxPixels) {
    *error = "render_panels: image of " + std::to_string(width) + "x" + std::to_string(height) + " pixels is too large";
    return false;
  }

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
  views.reserve(panels.size());
  for (const PreviewPanel& panel : panels) {
    views.push_back(make_view(panel, options));
    if (panel.indices.empty()) continue;
    RTCScene scene = build_scene(device.device, panel);
    scenes.scenes.push_back(scene);
    if (!device_ok(device.device, &embree_errors, "building a panel's scene", error)) return false;
    if (!scene) {
      *error = "Embree error while building a panel's scene: no scene";
      return false;
    }
    views.back().scene = scene;
  }

  Image image;
  image.width = int(width);
  image.height = int(height);
  image.rgb.assign(size_t(width) * size_t(height) * 3, 0);
  const int pw = options.panel_width, ph = options.panel_height;
  tbb::parallel_for(tbb::blocked_range<int>(0, image.height), [&](const tbb::blocked_range<int>& range) {
    for (int y = range.begin(); y != range.end(); ++y) {
      for (int x = 0; x < image.width; ++x) {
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
        put_pixel(&image, x, y, c);
      }
    }
  });
  if (!device_ok(device.device, &embree_errors, "casting rays", error)) return false;

  // Text last, serially (it only touches a few pixels).
  if (title_h > 0) draw_text(&image, options.title, kTextPad + 2, kTextPad, text_s, 0, 0, image.width, title_h);
  for (size_t i = 0; i < panels.size(); ++i) {
    if (panels[i].caption.empty()) continue;
    const int x0 = int(i % size_t(columns)) * pw, y0 = title_h + int(i / size_t(columns)) * ph;
    draw_text(&image, panels[i].caption, x0 + kTextPad, y0 + kTextPad, text_s, x0, y0, x0 + pw, y0 + ph);
  }
  *out = std::move(image);
  return true;
}

bool write_png(const Image& image, const std::string& path, std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  error->clear();
  if (image.width < 1 || image.height < 1 || image.rgb.size() != size_t(image.width) * size_t(image.height) * 3) {
    *error = "write_png: image of " + std::to_string(image.width) + "x" + std::to_string(image.height) + " with " +
             std::to_string(image.rgb.size()) + " bytes is malformed";
    return false;
  }
  if (int64_t(image.width) * 3 > std::numeric_limits<int>::max()) {
    *error = "write_png: image too wide";
    return false;
  }
  std::vector<uint8_t> bytes;
  const auto sink = [](void* context, void* data, int size) {
    auto* buffer = static_cast<std::vector<uint8_t>*>(context);
    const uint8_t* d = static_cast<const uint8_t*>(data);
    buffer->insert(buffer->end(), d, d + size);
  };
  if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(), image.width * 3) ||
      bytes.empty()) {
    *error = "write_png: PNG encoding failed for " + path;
    return false;
  }

  std::string temp = path + ".tmp-XXXXXX";
  const int fd = mkstemp(&temp[0]);
  if (fd < 0) {
    *error = "write_png: cannot create a temporary file next to " + path + ": " + std::strerror(errno);
    return false;
  }
  const auto fail = [&](const std::string& what) {
    *error = "write_png: " + what + " " + temp + ": " + std::strerror(errno);
    return false;
  };
  bool ok = true;
  size_t done = 0;
  while (ok && done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ok = fail("cannot write");
    else done += size_t(n);
  }
  if (ok && fchmod(fd, 0644) != 0) ok = fail("cannot set permissions of");
  if (ok && fsync(fd) != 0) ok = fail("cannot flush");
  if (::close(fd) != 0 && ok) ok = fail("cannot close");
  if (ok && std::rename(temp.c_str(), path.c_str()) != 0) {
    *error = "write_png: cannot rename " + temp + " to " + path + ": " + std::strerror(errno);
    ok = false;
  }
  if (!ok) ::unlink(temp.c_str());
  return ok;
}

std::vector<Rgb> flat_colors(size_t triangle_count, Rgb color) { return std::vector<Rgb>(triangle_count, color); }

std::vector<Rgb> random_colors(size_t triangle_count, uint32_t seed) {
  std::vector<Rgb> colors(triangle_count);
  const uint32_t salt = hash32(seed * 0x9E3779B9u + 0x632BE5ABu);
  for (size_t i = 0; i < triangle_count; ++i) {
    const uint64_t index = i;
    const uint32_t h = hash32(uint32_t(index) ^ hash32(uint32_t(index >> 32) ^ salt));
    const double hue = double(h & 0xFFFFu) / 65536.0;
    const double sat = 0.40 + 0.35 * double((h >> 16) & 0xFFu) / 255.0;
    const double val = 0.80 + 0.20 * double(h >> 24) / 255.0;
    colors[i] = hsv(hue, sat, val);
  }
  return colors;
}

std::vector<Rgb> area_colors(const std::vector<float>& positions, const std::vector<uint32_t>& indices,
                             double reference_area, double decades) {
  static const Stop kStops[] = {{0.00, 40, 70, 230},  {0.25, 40, 200, 230}, {0.50, 60, 200, 70},
                                {0.75, 245, 225, 50}, {1.00, 225, 40, 35}};
  const size_t vertex_count = positions.size() / 3;
  std::vector<Rgb> colors(indices.size() / 3);
  for (size_t t = 0; t < colors.size(); ++t) {
    const uint32_t i0 = indices[t * 3], i1 = indices[t * 3 + 1], i2 = indices[t * 3 + 2];
    double area = 0;
    if (i0 < vertex_count && i1 < vertex_count && i2 < vertex_count) {
      const V3 p0 = vertex(positions, i0);
      const V3 n = cross(vertex(positions, i1) - p0, vertex(positions, i2) - p0);
      area = 0.5 * std::sqrt(dot(n, n));
    }
    double value;
    if (!(area > 0)) value = 0;
    else if (!(reference_area > 0)) value = 1;  // no meaningful reference: everything is "large"
    else if (!(decades > 0)) value = area > reference_area ? 1 : 0;
    else value = std::log10(area / reference_area) / decades;
    colors[t] = ramp(kStops, value);
  }
  return colors;
}

std::vector<Rgb> heat_colors(const std::vector<float>& values, double max_value) {
  static const Stop kStops[] = {{0.0, 235, 240, 255}, {0.5, 255, 225, 60}, {1.0, 220, 30, 25}};
  std::vector<Rgb> colors(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    double t;
    if (max_value > 0) t = v / max_value;
    else t = v > 0 ? 1 : 0;
    colors[i] = ramp(kStops, t);
  }
  return colors;
}

}  // namespace poselod
