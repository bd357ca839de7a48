// An RGB image in memory (row 0 at the top), and PNG encoding with libpng.
// RGB, not RGBA: blending into RGBA leaves partial alpha on smoothed lines
// (toolchain notes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace lakewatch {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& lhs, const Rgb& rhs) {
    return lhs.r == rhs.r && lhs.g == rhs.g && lhs.b == rhs.b;
  }
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, top row first

  Rgb at(int x, int y) const {
    const size_t i = (static_cast<size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// PNG bytes: 8-bit RGB, no filtering, zlib level 1 (about 6 ms for 760x1160 here).
Result<std::string> EncodePng(const Image& image);
// Decodes a PNG written by EncodePng (8-bit RGB); for tests and tools.
Result<Image> DecodePng(const std::string& bytes);

}  // namespace lakewatch
