#include "http/connection_pool.h"

#include <pthread.h>
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>

namespace lakewatch {

namespace {
// A connection may take a thread deep (httplib's std::regex over a long Range header touches
// 1.5 MB of stack); those pages would stay with the thread while it lives, and a pool of
// hundreds of threads grows by each deep request one of them serves. Going idle, a worker
// gives back the part of its stack below the frame it waits in (MADV_DONTNEED: zero pages
// when touched again).
void ReleaseStackBelowHere() {
  pthread_attr_t attr;
  if (pthread_getattr_np(pthread_self(), &attr) != 0) return;
  void* lowest = nullptr;
  size_t size = 0;
  const int got = pthread_attr_getstack(&attr, &lowest, &size);
  pthread_attr_destroy(&attr);
  if (got != 0) return;
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  volatile char here = 0;
  // Kept: 64 KiB below this frame, for the calls the wait makes.
  const uintptr_t top = (reinterpret_cast<uintptr_t>(&here) - (64 << 10)) & ~(page - 1);
  const uintptr_t bottom = (reinterpret_cast<uintptr_t>(lowest) + page - 1) & ~(page - 1);
  if (top > bottom) madvise(reinterpret_cast<void*>(bottom), top - bottom, MADV_DONTNEED);
}
}  // namespace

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
    ReleaseStackBelowHere();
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
