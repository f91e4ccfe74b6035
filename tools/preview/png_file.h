// SPDX-License-Identifier: MIT
#pragma once

// Preview pictures as PNG files.

#include <string>

#include "preview/raycast_renderer.h"

namespace poselod {

// Writes an 8-bit RGB PNG (stb_image_write) whole or not at all (files/staged_files.h: a
// temporary file in the same folder, flushed and renamed; removed on failure and on SIGINT,
// SIGTERM, SIGHUP). False, with a message naming the file, for a malformed image or a failed write.
bool write_png(const Image& image, const std::string& path, std::string* error);

}  // namespace poselod
