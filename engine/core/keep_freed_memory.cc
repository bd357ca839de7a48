#include "core/keep_freed_memory.h"

#include <malloc.h>

#include <mutex>

namespace lakewatch {

namespace {
std::mutex holders_mutex;
int holders = 0;
}  // namespace

KeepFreedMemory::KeepFreedMemory() {
  std::lock_guard<std::mutex> lock(holders_mutex);
  if (holders++ > 0) return;
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

KeepFreedMemory::~KeepFreedMemory() {
  std::lock_guard<std::mutex> lock(holders_mutex);
  if (--holders > 0) return;
  // glibc's defaults (mallopt(3)): 65 536 mmapped blocks, trimmed above 128 KiB.
  mallopt(M_MMAP_MAX, 65536);
  mallopt(M_TRIM_THRESHOLD, 128 * 1024);
}

}  // namespace lakewatch
