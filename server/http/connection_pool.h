// The HTTP server's workers: a thread for each connection being served, started as
// connections arrive, up to a ceiling (serve --max-connections). A connection holds its
// thread while it is read, and a client that trickles its request holds it for as long as
// it keeps sending (httplib's read timeout is between two bytes), so a fixed pool of 16 is
// held by 16 slow clients and every other request waits; here they wait only beyond the
// ceiling. Threads that served stay for the next connections; beyond 16, one idle for a
// minute ends (after a burst of 512 connections, 512 threads would otherwise stay).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

// After the project's headers: <httplib.h> pulls in <resolv.h> (see api_server_impl.h).
#include <httplib.h>

namespace lakewatch {

class ConnectionPool : public httplib::TaskQueue {
 public:
  // Beyond `kept` threads, one idle for `retire_after` ends.
  explicit ConnectionPool(size_t max_threads,
                          std::chrono::milliseconds retire_after = std::chrono::seconds(60),
                          size_t kept = 16)
      : max_threads_(max_threads), retire_after_(retire_after), kept_(kept) {}
  ~ConnectionPool() override { shutdown(); }

  void enqueue(std::function<void()> serve) override;
  void shutdown() override;  // serves what is queued, then joins every thread
  size_t threads() {
    std::lock_guard<std::mutex> lock(mutex_);
    return threads_.size();
  }

 private:
  void Work();
  void JoinRetiredLocked();

  const size_t max_threads_;
  const std::chrono::milliseconds retire_after_;
  const size_t kept_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::thread> threads_;
  std::vector<std::thread> retired_;  // ended for idleness, joined by the next enqueue
  size_t idle_ = 0;
  bool stopping_ = false;
};

}  // namespace lakewatch
