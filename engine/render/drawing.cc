#include "render/drawing.h"

#include <GL/gl.h>

#include <map>
#include <memory>

#include "render/offscreen_context.h"

namespace lakewatch {

Status BeginPixelFrame(OffscreenContext& context, int width, int height, const Rgb& background) {
  Status st = context.Bind(width, height);
  if (!st.ok()) return st;
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, width, height, 0, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_DEPTH_TEST);
  glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  return Status::Ok();
}

void SetColour(const Rgb& c) { glColor3ub(c.r, c.g, c.b); }

void FillRect(double x0, double y0, double x1, double y1) {
  glBegin(GL_QUADS);
  glVertex2d(x0, y0);
  glVertex2d(x1, y0);
  glVertex2d(x1, y1);
  glVertex2d(x0, y1);
  glEnd();
}

Result<const Font*> FontForThisThread(int size) {
  thread_local std::map<int, std::unique_ptr<Font>> fonts;
  // Its glyph textures lived in the thread's context: a remade one has none of them.
  thread_local uint64_t made_in = OffscreenContext::ThisThreadsGeneration();
  if (made_in != OffscreenContext::ThisThreadsGeneration()) {
    // Called with the new context current, before any texture of its own is made: the old
    // fonts' glDeleteTextures name nothing there.
    fonts.clear();
    made_in = OffscreenContext::ThisThreadsGeneration();
  }
  auto it = fonts.find(size);
  if (it == fonts.end()) {
    Result<std::unique_ptr<Font>> font = Font::Load(size);
    if (!font.ok()) return font.status();
    it = fonts.emplace(size, font.take()).first;
  }
  return it->second.get();
}

}  // namespace lakewatch
