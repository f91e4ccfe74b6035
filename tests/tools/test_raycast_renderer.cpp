// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "preview/face_colors.h"
#include "preview/png_file.h"
#include "preview/raycast_renderer.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

constexpr Rgb kRed{220, 40, 40};
constexpr Rgb kGreen{40, 200, 40};
constexpr Rgb kBlue{40, 60, 220};

Rgb pixel(const Image& image, int x, int y) {
  const uint8_t* p = image.rgb.data() + (size_t(y) * size_t(image.width) + size_t(x)) * 3;
  return {p[0], p[1], p[2]};
}

bool is_background(Rgb c) { return c.r == 200 && c.g == 200 && c.b == 200; }
int brightness(Rgb c) { return (int(c.r) + int(c.g) + int(c.b)) / 3; }

// One triangle around the origin in the z = 0 plane, counter-clockwise seen from +Z (front
// faces the default camera), in a frame of [-1, 1]^2 x [-0.1, 0.1].
PreviewPanel triangle_panel(Rgb color, bool flipped = false) {
  PreviewPanel panel;
  panel.positions = {-0.5f, -0.5f, 0.0f, 0.5f, -0.5f, 0.0f, 0.0f, 0.6f, 0.0f};
  panel.indices = flipped ? std::vector<uint32_t>{0, 2, 1} : std::vector<uint32_t>{0, 1, 2};
  panel.face_colors = {color};
  panel.frame_min[0] = -1, panel.frame_min[1] = -1, panel.frame_min[2] = -0.1f;
  panel.frame_max[0] = 1, panel.frame_max[1] = 1, panel.frame_max[2] = 0.1f;
  return panel;
}

RenderOptions front_view(int w = 120, int h = 120) {
  RenderOptions o;
  o.panel_width = w;
  o.panel_height = h;
  o.azimuth_degrees = 0;
  o.elevation_degrees = 0;
  return o;
}

// A closed octahedron, vertices at distance 1 from the origin, outward-facing.
PreviewPanel octahedron_panel() {
  PreviewPanel panel;
  panel.positions = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  panel.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  panel.face_colors = random_colors(8, 3);
  for (int a = 0; a < 3; ++a) panel.frame_min[a] = -1, panel.frame_max[a] = 1;
  return panel;
}

}  // namespace

TEST_CASE("A front-facing triangle covers the centre with its hue and leaves the corners empty", "[tools][preview]") {
  Image image;
  std::string error;
  REQUIRE(render_panels({triangle_panel(kRed)}, front_view(), &image, &error));
  CHECK(error.empty());
  REQUIRE(image.width == 120);
  REQUIRE(image.height == 120);
  REQUIRE(image.rgb.size() == size_t(120 * 120 * 3));
  const Rgb c = pixel(image, 60, 60);
  CHECK(c.r > 120);
  CHECK(c.r > 2 * c.g);
  CHECK(c.r > 2 * c.b);
  CHECK(c.r <= kRed.r);  // shaded, never brighter than the face colour
  CHECK(is_background(pixel(image, 0, 0)));
  CHECK(is_background(pixel(image, 119, 0)));
  CHECK(is_background(pixel(image, 0, 119)));
  CHECK(is_background(pixel(image, 119, 119)));
  // Up is +Y: the apex (y = 0.6) is above the centre, the base (y = -0.5) below; the frame of
  // half-size 1 spans 92% of the panel, so y = 0.55 maps to about row 60 - 0.55 * 55 = 30.
  CHECK(!is_background(pixel(image, 60, 32)));
  CHECK(is_background(pixel(image, 60, 20)));
  CHECK(!is_background(pixel(image, 60, 86)));
  CHECK(is_background(pixel(image, 60, 95)));
}

TEST_CASE("A triangle seen from behind gets the magenta back-face tint", "[tools][preview]") {
  Image front, back;
  std::string error;
  REQUIRE(render_panels({triangle_panel(kGreen)}, front_view(), &front, &error));
  REQUIRE(render_panels({triangle_panel(kGreen, true)}, front_view(), &back, &error));
  const Rgb f = pixel(front, 60, 60), b = pixel(back, 60, 60);
  CHECK(f.g > 2 * f.r);  // front: clearly green
  CHECK(b.r > b.g + 40); // back: magenta dominates the green face colour
  CHECK(b.b > b.g + 40);
  CHECK(brightness(b) < brightness(f));
}

TEST_CASE("Azimuth turns the camera about +Y and elevation raises it", "[tools][preview]") {
  // A triangle in the x = 0 plane facing +X: seen head-on from azimuth 90, from behind at -90.
  PreviewPanel side;
  side.positions = {0, -0.5f, 0.5f, 0, -0.5f, -0.5f, 0, 0.6f, 0};
  side.indices = {0, 1, 2};
  side.face_colors = {kGreen};
  for (int a = 0; a < 3; ++a) side.frame_min[a] = -1, side.frame_max[a] = 1;
  Image image;
  std::string error;
  RenderOptions o = front_view();
  o.azimuth_degrees = 90;
  REQUIRE(render_panels({side}, o, &image, &error));
  Rgb c = pixel(image, 60, 60);
  CHECK(c.g > 2 * c.r);
  o.azimuth_degrees = -90;
  REQUIRE(render_panels({side}, o, &image, &error));
  c = pixel(image, 60, 60);
  CHECK(c.r > c.g + 40);

  // A floor facing +Y: front from above, back from below.
  PreviewPanel floor;
  floor.positions = {-0.5f, 0, 0.5f, 0.5f, 0, 0.5f, 0, 0, -0.6f};
  floor.indices = {0, 1, 2};
  floor.face_colors = {kBlue};
  for (int a = 0; a < 3; ++a) floor.frame_min[a] = -1, floor.frame_max[a] = 1;
  o.azimuth_degrees = 0;
  o.elevation_degrees = 40;
  REQUIRE(render_panels({floor}, o, &image, &error));
  c = pixel(image, 60, 60);
  CHECK(c.b > 2 * c.r);
  CHECK(c.b > 2 * c.g);
  o.elevation_degrees = -40;
  REQUIRE(render_panels({floor}, o, &image, &error));
  c = pixel(image, 60, 60);
  CHECK(c.r > c.g + 40);
}

TEST_CASE("Panels are laid out in a row-major grid", "[tools][preview]") {
  RenderOptions o = front_view(100, 80);
  o.columns = 2;
  Image image;
  std::string error;
  REQUIRE(render_panels({triangle_panel(kRed), triangle_panel(kBlue), triangle_panel(kGreen)}, o, &image, &error));
  REQUIRE(image.width == 200);
  REQUIRE(image.height == 160);
  const Rgb left = pixel(image, 50, 40), right = pixel(image, 150, 40), below = pixel(image, 50, 120);
  CHECK(left.r > 2 * left.b);
  CHECK(right.b > 2 * right.r);
  CHECK(below.g > 2 * below.r);
  CHECK(is_background(pixel(image, 150, 120)));  // no fourth panel
  // Between the two meshes (the right edge of the left panel) there is only background.
  CHECK(is_background(pixel(image, 97, 40)));
  CHECK(is_background(pixel(image, 103, 40)));
}

TEST_CASE("Captions and the title are drawn in dark pixels", "[tools][preview]") {
  PreviewPanel panel = triangle_panel(kRed);
  Image plain, captioned;
  std::string error;
  REQUIRE(render_panels({panel}, front_view(320, 240), &plain, &error));
  panel.caption = "Hello 123\nsecond line";
  REQUIRE(render_panels({panel}, front_view(320, 240), &captioned, &error));
  const auto dark_pixels = [](const Image& im, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += brightness(pixel(im, x, y)) < 40;
    return n;
  };
  CHECK(dark_pixels(plain, 0, 0, 120, 40) == 0);
  CHECK(dark_pixels(captioned, 0, 0, 120, 20) > 30);   // first line
  CHECK(dark_pixels(captioned, 0, 20, 120, 40) > 30);  // second line
  CHECK(dark_pixels(captioned, 200, 0, 320, 40) == 0); // short caption stays in the corner

  RenderOptions titled = front_view(320, 240);
  titled.title = "Title";
  Image with_title;
  REQUIRE(render_panels({panel}, titled, &with_title, &error));
  REQUIRE(with_title.height > 240);
  const int band = with_title.height - 240;
  CHECK(dark_pixels(with_title, 0, 0, with_title.width, band) > 30);
  // The panel sits below the band unchanged apart from the separator line.
  CHECK(pixel(with_title, 160, band + 120).r == pixel(captioned, 160, 120).r);
}

TEST_CASE("Edges darken the pixels along triangle borders", "[tools][preview]") {
  // A square of two triangles; the diagonal runs through the centre.
  PreviewPanel quad;
  quad.positions = {-0.8f, -0.8f, 0, 0.8f, -0.8f, 0, 0.8f, 0.8f, 0, -0.8f, 0.8f, 0};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.face_colors = flat_colors(2, {230, 230, 230});
  quad.frame_min[0] = -1, quad.frame_min[1] = -1, quad.frame_min[2] = -0.1f;
  quad.frame_max[0] = 1, quad.frame_max[1] = 1, quad.frame_max[2] = 0.1f;
  Image without, with;
  std::string error;
  REQUIRE(render_panels({quad}, front_view(101, 101), &without, &error));
  quad.edges = true;
  REQUIRE(render_panels({quad}, front_view(101, 101), &with, &error));
  int darker_on_diagonal = 0, darker_inside = 0;
  for (int i = 20; i < 80; ++i) {
    // The diagonal (-0.8,-0.8)-(0.8,0.8) runs from bottom-left to top-right: row = 100 - column.
    bool any = false;
    for (int d = -1; d <= 1; ++d) any |= brightness(pixel(with, i, 100 - i + d)) < brightness(pixel(without, i, 100 - i + d)) - 40;
    darker_on_diagonal += any;
    darker_inside += brightness(pixel(with, i, i)) < brightness(pixel(without, i, i)) - 40 && std::abs(i - 50) > 3;
  }
  CHECK(darker_on_diagonal == 60);  // an unbroken line
  CHECK(darker_inside == 0);
}

TEST_CASE("Empty panels render as background and rendering is deterministic", "[tools][preview]") {
  PreviewPanel empty;
  empty.caption = "empty";
  RenderOptions o = front_view(160, 120);
  o.columns = 3;
  o.azimuth_degrees = 25;
  o.elevation_degrees = 10;
  o.title = "determinism";
  PreviewPanel edged = octahedron_panel();
  edged.edges = true;
  Image a, b;
  std::string error;
  REQUIRE(render_panels({octahedron_panel(), empty, edged}, o, &a, &error));
  REQUIRE(render_panels({octahedron_panel(), empty, edged}, o, &b, &error));
  CHECK(a.rgb == b.rgb);
  const int band = a.height - 120;
  CHECK(is_background(pixel(a, 160 + 80, band + 60)));
  CHECK(!is_background(pixel(a, 80, band + 60)));
  CHECK(!is_background(pixel(a, 320 + 80, band + 60)));
}

TEST_CASE("Malformed input fails with a message", "[tools][preview]") {
  Image image;
  std::string error;
  PreviewPanel bad_index = triangle_panel(kRed);
  bad_index.indices[2] = 3;
  CHECK_FALSE(render_panels({bad_index}, front_view(), &image, &error));
  CHECK(error.find("out of range") != std::string::npos);

  PreviewPanel bad_colors = triangle_panel(kRed);
  bad_colors.face_colors.push_back(kBlue);
  error.clear();
  CHECK_FALSE(render_panels({bad_colors}, front_view(), &image, &error));
  CHECK(error.find("colour") != std::string::npos);

  PreviewPanel bad_position = triangle_panel(kRed);
  bad_position.positions[4] = std::nanf("");
  error.clear();
  CHECK_FALSE(render_panels({bad_position}, front_view(), &image, &error));
  CHECK(error.find("finite") != std::string::npos);

  RenderOptions bad_layout = front_view();
  bad_layout.columns = 0;
  error.clear();
  CHECK_FALSE(render_panels({triangle_panel(kRed)}, bad_layout, &image, &error));
  CHECK_FALSE(error.empty());

  error.clear();
  CHECK_FALSE(render_panels({}, front_view(), &image, &error));
  CHECK_FALSE(error.empty());
}

TEST_CASE("write_png writes a PNG through a temporary file", "[tools][preview]") {
  const std::string dir = test::temp_dir("raycast_renderer");
  Image image;
  std::string error;
  REQUIRE(render_panels({triangle_panel(kRed)}, front_view(64, 48), &image, &error));
  const std::string path = dir + "/picture.png";
  REQUIRE(write_png(image, path, &error));
  CHECK(error.empty());
  const std::string bytes = test::read_file(path);
  REQUIRE(bytes.size() > 8);
  CHECK(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  CHECK(test::list_dir(dir) == std::vector<std::string>{"picture.png"});
  // Overwrites in place.
  REQUIRE(write_png(image, path, &error));
  CHECK(test::list_dir(dir) == std::vector<std::string>{"picture.png"});

  CHECK_FALSE(write_png(image, dir + "/missing/folder/picture.png", &error));
  CHECK(error.find("missing") != std::string::npos);
  Image broken = image;
  broken.rgb.pop_back();
  CHECK_FALSE(write_png(broken, dir + "/broken.png", &error));
  CHECK(test::list_dir(dir) == std::vector<std::string>{"picture.png"});
}

TEST_CASE("Colour helpers map their ends", "[tools][preview]") {
  // Two right triangles: area 0.5 (the reference) and 500 (1000x).
  const float s = std::sqrt(1000.0f);
  const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, s, 0, 0, 0, s, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 3, 4, 5};
  const std::vector<Rgb> area = area_colors(positions, indices, 0.5, 3.0);
  REQUIRE(area.size() == 2);
  CHECK(area[0].b > 180);
  CHECK(area[0].r < 80);
  CHECK(area[0].g < 100);
  CHECK(area[1].r > 180);
  CHECK(area[1].g < 80);
  CHECK(area[1].b < 80);
  // Smaller than the reference stays blue; halfway in decades is green.
  const std::vector<float> mid = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0, 0, 0, 0, std::sqrt(31.62f), 0, 0, 0, std::sqrt(31.62f), 0};
  const std::vector<Rgb> area_mid = area_colors(mid, indices, 0.5, 3.0);
  CHECK(area_mid[0].b == area[0].b);
  CHECK(area_mid[1].g > 150);
  CHECK(area_mid[1].g > area_mid[1].r + 60);
  CHECK(area_mid[1].g > area_mid[1].b + 60);

  const std::vector<Rgb> heat = heat_colors({0.0f, 1.0f, 2.0f, 5.0f}, 2.0);
  REQUIRE(heat.size() == 4);
  CHECK(heat[0].r > 220);
  CHECK(heat[0].g > 220);
  CHECK(heat[0].b > 220);
  CHECK(heat[1].r > 200);  // yellow
  CHECK(heat[1].g > 180);
  CHECK(heat[1].b < 120);
  CHECK(heat[2].r > 180);
  CHECK(heat[2].g < 80);
  CHECK(heat[2].b < 80);
  CHECK(heat[3].r == heat[2].r);  // clamped at max
  CHECK(heat[3].g == heat[2].g);

  const std::vector<Rgb> flat = flat_colors(3, {1, 2, 3});
  REQUIRE(flat.size() == 3);
  CHECK((flat[2].r == 1 && flat[2].g == 2 && flat[2].b == 3));

  const std::vector<Rgb> r1 = random_colors(100, 7), r2 = random_colors(100, 7), r3 = random_colors(100, 8);
  REQUIRE(r1.size() == 100);
  int same_as_other_seed = 0, distinct_neighbours = 0, bright = 0;
  for (size_t i = 0; i < r1.size(); ++i) {
    CHECK((r1[i].r == r2[i].r && r1[i].g == r2[i].g && r1[i].b == r2[i].b));
    same_as_other_seed += r1[i].r == r3[i].r && r1[i].g == r3[i].g && r1[i].b == r3[i].b;
    if (i > 0) distinct_neighbours += !(r1[i].r == r1[i - 1].r && r1[i].g == r1[i - 1].g && r1[i].b == r1[i - 1].b);
    bright += std::max({r1[i].r, r1[i].g, r1[i].b}) >= 200;
  }
  CHECK(same_as_other_seed < 5);
  CHECK(distinct_neighbours == 99);
  CHECK(bright == 100);
}
