// SPDX-License-Identifier: MIT
#include "preview/png_file.h"

#include <cstdint>
#include <limits>
#include <string>

// Third-party single-header library, included from /usr/include (a system directory, so its
// warnings stay quiet). Static so that another translation unit may embed its own copy.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>

#include "files/staged_files.h"

namespace poselod {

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
  std::string bytes;
  const auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, image.width, image.height, 3, image.rgb.data(), image.width * 3) ||
      bytes.empty()) {
    *error = "write_png: PNG encoding failed for " + path;
    return false;
  }
  if (!write_file_atomic(path, bytes, error)) {
    *error = "write_png: " + *error;
    return false;
  }
  return true;
}

}  // namespace poselod
