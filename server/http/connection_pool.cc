#include "http/connection_pool.h"

#include <signal.h>

#include <algorithm>

namespace lakewatch {

void ConnectionPool::enqueue(std::function<void()> serve) {
  std::lock_guard<std::mutex> lock(mutex_);
  JoinRetiredLocked();
  queue_.push_back(std::move(serve));
  // A thread for it unless one is free (or the ceiling is reached: it waits its turn).
  if (idle_ < queue_.size() && threads_.size() < max_threads_)
    threads_.emplace_back([this] { Work(); });
  wake_.notify_one();
}

void ConnectionPool::JoinRetiredLocked() {
  // A retired thread has left Work() or is about to: joining it is brief.
  for (std::thread& t : retired_) t.join();
  retired_.clear();
}

void ConnectionPool::Work() {
  // A write to a client that went away answers EPIPE here instead of ending the process:
  // OpenSSL writes with write(2), which cannot say MSG_NOSIGNAL.
  sigset_t pipe;
  sigemptyset(&pipe);
  sigaddset(&pipe, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe, nullptr);
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    ++idle_;
    const bool woken =
        wake_.wait_for(lock, retire_after_, [this] { return stopping_ || !queue_.empty(); });
    --idle_;
    if (!woken && threads_.size() > kept_) {
      // Idle for long after a burst: this thread goes, and the next enqueue joins it.
      const auto self = std::find_if(threads_.begin(), threads_.end(), [](const std::thread& t) {
        return t.get_id() == std::this_thread::get_id();
      });
      if (self != threads_.end()) {
        retired_.push_back(std::move(*self));
        threads_.erase(self);
        return;
      }
    }
    if (queue_.empty()) {
      if (stopping_) return;  // nothing left to serve
      continue;
    }
    std::function<void()> serve = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    serve();
    lock.lock();
  }
}

void ConnectionPool::shutdown() {
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    threads.swap(threads_);
  }
  wake_.notify_all();
  for (std::thread& t : threads) t.join();
  std::lock_guard<std::mutex> lock(mutex_);
  JoinRetiredLocked();
}

}  // namespace lakewatch
