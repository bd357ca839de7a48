#include "cli/progress_bar.h"

#include <cstdio>
#include <utility>

namespace lakewatch {

ProgressBar::ProgressBar(std::ostream& out, bool terminal, std::string what, std::string unit,
                         bool enabled, Clock clock)
    : out_(out),
      what_(std::move(what)),
      unit_(std::move(unit)),
      enabled_(enabled),
      tty_(terminal),
      clock_(std::move(clock)),
      start_(clock_()),
      last_draw_(start_) {}

void ProgressBar::Update(int done, int total) {
  if (!enabled_ || total <= 0) return;
  const auto now = clock_();
  if (first_done_ < 0) {
    first_done_ = done;
    start_ = now;
  }
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int tenth = done * 10 / total;
  if (tty_) {
    if (drawn_ && done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else if (tenth == last_tenth_) {
    return;
  }
  last_draw_ = now;
  last_tenth_ = tenth;
  const double rate = elapsed > 0 ? (done - first_done_) / elapsed : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = done * kWidth / total;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  char pace[64] = "";  // none until this process has done some of the work
  if (rate > 0) std::snprintf(pace, sizeof pace, ", %.1f/s, ETA %.0f s", rate, eta);
  char line[256];
  std::snprintf(line, sizeof line, "%s%s [%s] %d/%d %s%s%s", tty_ ? "\r" : "", what_.c_str(),
                bar.c_str(), done, total, unit_.c_str(), pace, tty_ ? "\033[K" : "\n");
  out_ << line << std::flush;
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (enabled_ && tty_ && drawn_) out_ << "\n" << std::flush;
}

}  // namespace lakewatch
