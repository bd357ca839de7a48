#include "render/text.h"

#include <GL/gl.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <vector>

namespace lakewatch {

namespace {
constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

Result<std::unique_ptr<Font>> Font::Load(int pixel_size, const std::string& path) {
  const std::string file = path.empty() ? kDefaultFont : path;
  FT_Library library;
  if (FT_Init_FreeType(&library)) return Status::Internal("text: cannot start FreeType");
  FT_Face face;
  if (FT_New_Face(library, file.c_str(), 0, &face)) {
    FT_Done_FreeType(library);
    return Status::IoError(file + ": cannot load the font (install fonts-dejavu-core)");
  }
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixel_size));
  std::unique_ptr<Font> font(new Font());
  font->line_height_ = static_cast<int>(face->size->metrics.height >> 6);
  font->ascent_ = static_cast<int>(face->size->metrics.ascender >> 6);

  // Pack printable ASCII glyphs in one row-wrapped atlas.
  const int atlas_w = 16 * (pixel_size + 2), atlas_h = 8 * (font->line_height_ + 2);
  std::vector<uint8_t> atlas(static_cast<size_t>(atlas_w) * atlas_h, 0);
  int pen_x = 1, pen_y = 1, row_h = 0;
  for (int c = 32; c < 127; ++c) {
    if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_RENDER)) continue;
    const FT_Bitmap& bm = face->glyph->bitmap;
    if (pen_x + static_cast<int>(bm.width) + 1 >= atlas_w) pen_x = 1, pen_y += row_h + 1, row_h = 0;
    if (pen_y + static_cast<int>(bm.rows) + 1 >= atlas_h) break;
    for (unsigned r = 0; r < bm.rows; ++r)
      for (unsigned col = 0; col < bm.width; ++col)
        atlas[static_cast<size_t>(pen_y + r) * atlas_w + pen_x + col] =
            bm.buffer[r * static_cast<unsigned>(bm.pitch) + col];
    Glyph& g = font->glyphs_[c];
    g.width = static_cast<int>(bm.width);
    g.height = static_cast<int>(bm.rows);
    g.left = face->glyph->bitmap_left;
    g.top = face->glyph->bitmap_top;
    g.advance = static_cast<int>(face->glyph->advance.x >> 6);
    g.u0 = static_cast<float>(pen_x) / atlas_w;
    g.v0 = static_cast<float>(pen_y) / atlas_h;
    g.u1 = static_cast<float>(pen_x + g.width) / atlas_w;
    g.v1 = static_cast<float>(pen_y + g.height) / atlas_h;
    pen_x += g.width + 1;
    row_h = std::max(row_h, g.height);
  }
  FT_Done_Face(face);
  FT_Done_FreeType(library);

  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_ALPHA, atlas_w, atlas_h, 0, GL_ALPHA, GL_UNSIGNED_BYTE,
               atlas.data());
  font->texture_ = texture;
  return font;
}

Font::~Font() {
  if (texture_) {
    const GLuint t = texture_;
    glDeleteTextures(1, &t);
  }
}

int Font::Width(const std::string& text) const {
  int w = 0;
  for (unsigned char c : text) w += c < 128 ? glyphs_[c].advance : 0;
  return w;
}

void Font::Draw(const std::string& text, double x, double y, const Rgb& colour) const {
  glEnable(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glColor3ub(colour.r, colour.g, colour.b);
  glBegin(GL_QUADS);
  double pen = x;
  for (unsigned char c : text) {
    if (c >= 128) continue;
    const Glyph& g = glyphs_[c];
    const double x0 = pen + g.left, y0 = y - g.top;
    glTexCoord2f(g.u0, g.v0);
    glVertex2d(x0, y0);
    glTexCoord2f(g.u1, g.v0);
    glVertex2d(x0 + g.width, y0);
    glTexCoord2f(g.u1, g.v1);
    glVertex2d(x0 + g.width, y0 + g.height);
    glTexCoord2f(g.u0, g.v1);
    glVertex2d(x0, y0 + g.height);
    pen += g.advance;
  }
  glEnd();
  glDisable(GL_BLEND);
  glDisable(GL_TEXTURE_2D);
}

}  // namespace lakewatch
