// Signals that ask the work under way to stop instead of killing the process: while a
// StopSignals lives, each of its signals sets one flag that a run polls between episodes
// (then checkpoints and ends); the handlers it replaced come back when it goes. With
// `second_ends_at_once`, a second signal takes the default action (a stuck Ctrl-C still ends).
// One at a time per process: the flag is shared.
#pragma once

#include <atomic>
#include <csignal>
#include <vector>

namespace lakewatch {

class StopSignals {
 public:
  StopSignals(std::vector<int> signals, bool second_ends_at_once);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  bool requested() const { return flag()->load(); }
  // For work that takes a cancel pointer (an evaluation's spec).
  static const std::atomic<bool>* flag();

 private:
  std::vector<int> signals_;
  std::vector<struct sigaction> previous_;
};

}  // namespace lakewatch
