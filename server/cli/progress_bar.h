// A progress bar on stderr for long work: done / total, rate and ETA. On a
// terminal it redraws one line (at most 10 times a second); otherwise it prints a
// line at every tenth of the work, so logs stay readable. The rate counts the work
// done since the first update, so a resumed run's ETA is not flattered by the work
// an earlier process did.
#pragma once

#include <chrono>
#include <functional>
#include <ostream>
#include <string>

namespace lakewatch {

class ProgressBar {
 public:
  // `terminal`: `out` is a terminal (redraw in place) rather than a log or pipe.
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  ProgressBar(std::ostream& out, bool terminal, std::string what, std::string unit, bool enabled,
              Clock clock = std::chrono::steady_clock::now);
  void Update(int done, int total);
  void Finish();

 private:
  std::ostream& out_;
  std::string what_, unit_;
  bool enabled_, tty_;
  Clock clock_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int first_done_ = -1;  // `done` at the first update: where this process started
  int last_tenth_ = -1;
  bool drawn_ = false;
};

}  // namespace lakewatch
