#include "cli/progress_bar.h"

#include <cstdio>

namespace lakewatch {

ProgressBar::ProgressBar(std::ostream& out, bool terminal, std::string what, std::string unit,
                         bool enabled)
    : out_(out),
      what_(std::move(what)),
      unit_(std::move(unit)),
      enabled_(enabled),
      tty_(terminal),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::Update(int done, int total) {
  if (!enabled_ || total <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int tenth = done * 10 / total;
  if (tty_) {
    if (done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else if (tenth == last_tenth_) {
    return;
  }
  last_draw_ = now;
  last_tenth_ = tenth;
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = done * kWidth / total;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  char line[256];
  std::snprintf(line, sizeof line, "%s%s [%s] %d/%d %s, %.1f/s, ETA %.0f s%s", tty_ ? "\r" : "",
                what_.c_str(), bar.c_str(), done, total, unit_.c_str(), rate, eta,
                tty_ ? "\033[K" : "\n");
  out_ << line << std::flush;
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (enabled_ && tty_ && drawn_) out_ << "\n" << std::flush;
}

}  // namespace lakewatch
