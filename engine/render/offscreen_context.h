// An off-screen OpenGL context (OSMesa, llvmpipe) that renders into memory. It renders
// RGBA and hands out RGB: llvmpipe's 3-byte RGB target draws primitives with a 4-byte
// stride (measured: a quad left every third pixel wrong), and alpha is dropped anyway.
// One per thread: a context is current on the thread that made it; use
// OffscreenContext::ForThisThread() from render code, which creates it once.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/status.h"
#include "render/image.h"

namespace lakewatch {

class OffscreenContext {
 public:
  static Result<std::unique_ptr<OffscreenContext>> Create();
  // The calling thread's context, created on first use (never per frame).
  static Result<OffscreenContext*> ForThisThread();
  ~OffscreenContext();

  // Makes the context current with a width x height target (reallocated only when
  // the size changes).
  Status Bind(int width, int height);
  // The target's pixels, top row first.
  Image Read() const;
  // Gives back a target larger than `keep_bytes` (a large frame's: a thread that drew one
  // 4096 x 4096 image would otherwise hold about 150 MB for good, OSMesa keeping a buffer of
  // every size it was bound to until its context goes): the context is made anew, and the
  // thread's GL objects with it (ThisThreadsGeneration() tells the font cache).
  void ReleaseIfLarger(size_t keep_bytes);
  // Counts the calling thread's context remakes: GL objects made before a change are gone.
  static uint64_t ThisThreadsGeneration();
  size_t target_bytes() const { return rgba_.capacity(); }

 private:
  OffscreenContext() = default;
  void* context_ = nullptr;  // OSMesaContext
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> rgba_;
};

}  // namespace lakewatch
