// Rendered frames kept in memory, least recently used first out, bounded in bytes: a
// finished step's image never changes, so scrubbing back and forth renders each once.
// Keys name everything an image depends on (mission, step, layers, size, and for a step
// that may still change, the mission's revision).
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace lakewatch {

class FrameCache {
 public:
  explicit FrameCache(size_t max_bytes) : max_bytes_(max_bytes) {}

  // The image under `key`, or null.
  std::shared_ptr<const std::string> Get(const std::string& key);
  // Keeps `png` (an image larger than the whole budget is not kept).
  void Put(const std::string& key, std::shared_ptr<const std::string> png);

  size_t bytes() const;
  size_t size() const;

 private:
  using Entry = std::pair<std::string, std::shared_ptr<const std::string>>;
  const size_t max_bytes_;
  mutable std::mutex mutex_;
  std::list<Entry> order_;  // most recent first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  size_t bytes_ = 0;
};

}  // namespace lakewatch
