// A progress bar on stderr for long work: done / total, rate and ETA. On a
// terminal it redraws one line (at most 10 times a second); otherwise it prints a
// line at every tenth of the work, so logs stay readable.
#pragma once

#include <chrono>
#include <ostream>
#include <string>

namespace lakewatch {

class ProgressBar {
 public:
  // `terminal`: `out` is a terminal (redraw in place) rather than a log or pipe.
  ProgressBar(std::ostream& out, bool terminal, std::string what, std::string unit, bool enabled);
  void Update(int done, int total);
  void Finish();

 private:
  std::ostream& out_;
  std::string what_, unit_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_tenth_ = -1;
  bool drawn_ = false;
};

}  // namespace lakewatch
