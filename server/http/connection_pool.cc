#include "http/connection_pool.h"

#include <signal.h>

namespace lakewatch {

void ConnectionPool::enqueue(std::function<void()> serve) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(std::move(serve));
  // A thread for it unless one is free (or the ceiling is reached: it waits its turn).
  if (idle_ < queue_.size() && threads_.size() < max_threads_)
    threads_.emplace_back([this] { Work(); });
  wake_.notify_one();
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
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    --idle_;
    if (queue_.empty()) return;  // stopping, and nothing left to serve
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
}

}  // namespace lakewatch
