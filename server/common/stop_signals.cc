#include "common/stop_signals.h"

namespace lakewatch {

namespace {
std::atomic<bool> stop_requested{false};  // lock-free, so safe to set in a handler
extern "C" void RequestStop(int) { stop_requested = true; }
}  // namespace

StopSignals::StopSignals(std::vector<int> signals, bool second_ends_at_once)
    : signals_(std::move(signals)), previous_(signals_.size()) {
  stop_requested = false;
  struct sigaction action {};
  action.sa_handler = RequestStop;
  action.sa_flags = second_ends_at_once ? SA_RESETHAND : 0;
  sigemptyset(&action.sa_mask);
  for (size_t k = 0; k < signals_.size(); ++k) sigaction(signals_[k], &action, &previous_[k]);
}

StopSignals::~StopSignals() {
  for (size_t k = 0; k < signals_.size(); ++k) sigaction(signals_[k], &previous_[k], nullptr);
}

const std::atomic<bool>* StopSignals::flag() { return &stop_requested; }

}  // namespace lakewatch
