// How many pixels the server draws at once: frames are drawn on the HTTP threads, each into
// its own buffer, so 32 parallel 4096 x 4096 renders would hold gigabytes. A render takes its
// pixels from the budget for as long as it draws; one that does not fit now is refused with
// 503 (Retry-After) instead of waited for, so that no request holds a thread in a queue.
#pragma once

#include <cstdint>
#include <mutex>

#include "core/status.h"

namespace lakewatch {

class RenderBudget {
 public:
  explicit RenderBudget(int64_t pixels) : left_(pixels), whole_(pixels) {}

  // Held while a frame is drawn; gives its pixels back when it goes.
  class Grant {
   public:
    Grant(RenderBudget* budget, int64_t pixels) : budget_(budget), pixels_(pixels) {}
    Grant(Grant&& other) noexcept : budget_(other.budget_), pixels_(other.pixels_) {
      other.budget_ = nullptr;
    }
    Grant(const Grant&) = delete;
    Grant& operator=(const Grant&) = delete;
    Grant& operator=(Grant&&) = delete;
    ~Grant() {
      if (budget_) budget_->Give(pixels_);
    }

   private:
    RenderBudget* budget_;
    int64_t pixels_;
  };

  // A grant for `pixels`, or Unavailable (reason renderer_busy) when the frames being drawn
  // leave too few. A frame larger than the whole budget is drawn alone.
  Result<Grant> Take(int64_t pixels) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t asked = pixels > whole_ ? whole_ : pixels;
    if (asked > left_)
      return Status::Unavailable("the server is drawing other large frames: ask again in a moment")
          .WithReason("renderer_busy");
    left_ -= asked;
    return Grant(this, asked);
  }

 private:
  void Give(int64_t pixels) {
    std::lock_guard<std::mutex> lock(mutex_);
    left_ += pixels;
  }
  std::mutex mutex_;
  int64_t left_;
  const int64_t whole_;
};

}  // namespace lakewatch
