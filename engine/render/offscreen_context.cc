#include "render/offscreen_context.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

namespace lakewatch {

Result<std::unique_ptr<OffscreenContext>> OffscreenContext::Create() {
  std::unique_ptr<OffscreenContext> c(new OffscreenContext());
  c->context_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  if (!c->context_) return Status::Unavailable("render: cannot create an OSMesa context");
  return c;
}

Result<OffscreenContext*> OffscreenContext::ForThisThread() {
  thread_local std::unique_ptr<OffscreenContext> context;
  if (!context) {
    Result<std::unique_ptr<OffscreenContext>> made = Create();
    if (!made.ok()) return made.status();
    context = made.take();
  }
  return context.get();
}

OffscreenContext::~OffscreenContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

Status OffscreenContext::Bind(int width, int height) {
  if (!context_) return Status::Unavailable("render: cannot create an OSMesa context");
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    return Status::InvalidArgument("render: image size " + std::to_string(width) + "x" +
                                   std::to_string(height) + " is outside 1..8192");
  if (width_ != width || height_ != height) {
    width_ = width;
    height_ = height;
    // A new vector, not assign(): a smaller target gives the larger one's memory back.
    rgba_ = std::vector<uint8_t>(static_cast<size_t>(width) * height * 4, 0);
  }
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), rgba_.data(), GL_UNSIGNED_BYTE,
                         width, height))
    return Status::Unavailable("render: cannot make the OSMesa context current");
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 at the top, as images are stored
  glViewport(0, 0, width, height);
  return Status::Ok();
}

namespace {
thread_local uint64_t generation = 0;
}  // namespace

uint64_t OffscreenContext::ThisThreadsGeneration() { return generation; }

void OffscreenContext::ReleaseIfLarger(size_t keep_bytes) {
  if (rgba_.capacity() <= keep_bytes) return;
  OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  ++generation;
  std::vector<uint8_t>().swap(rgba_);
  width_ = height_ = 0;
}

Image OffscreenContext::Read() const {
  glFinish();
  Image out;
  out.width = width_;
  out.height = height_;
  out.rgb.resize(static_cast<size_t>(width_) * height_ * 3);
  for (size_t p = 0, n = static_cast<size_t>(width_) * height_; p < n; ++p) {
    out.rgb[3 * p] = rgba_[4 * p];
    out.rgb[3 * p + 1] = rgba_[4 * p + 1];
    out.rgb[3 * p + 2] = rgba_[4 * p + 2];
  }
  return out;
}

}  // namespace lakewatch
