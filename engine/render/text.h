// Text in images: FreeType rasterizes DejaVu Sans glyphs (ASCII and the few
// symbols figures use) once into a glyph atlas, a GL texture; strings are drawn
// as textured quads blended over the image. One Font per context/thread.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "core/status.h"
#include "render/image.h"

namespace lakewatch {

class Font {
 public:
  // `pixel_size`: the em height in pixels. The font file defaults to DejaVu Sans.
  static Result<std::unique_ptr<Font>> Load(int pixel_size, const std::string& path = "");
  ~Font();

  // Width in pixels of `text` (one line, ASCII).
  int Width(const std::string& text) const;
  int line_height() const { return line_height_; }
  int ascent() const { return ascent_; }
  // Draws `text` with its baseline at y, starting at x (pixel coordinates, y down),
  // in the current GL context, which must have a pixel-coordinate projection.
  void Draw(const std::string& text, double x, double y, const Rgb& colour) const;

 private:
  Font() = default;
  struct Glyph {
    int width = 0, height = 0, left = 0, top = 0, advance = 0;
    float u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  };
  std::array<Glyph, 128> glyphs_{};
  unsigned texture_ = 0;
  int line_height_ = 0, ascent_ = 0;
};

}  // namespace lakewatch
