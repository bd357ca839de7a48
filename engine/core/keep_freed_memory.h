// KeepFreedMemory: while one lives, glibc keeps what is freed instead of giving it back
// (no mmap for large blocks, no trimming below 1 GB). Fresh pages for every large buffer
// cost ~180 ms per 66 MB of tensors in training, and a 62.5 m mission's maps made its
// steps 1.6x slower (docs/performance.md). For batch work: the CLI's commands and a
// training run hold one; the server does not (a long-lived process that kept it grew by
// fragmentation, docs/server.md). Nested holders share one setting.
#pragma once

namespace lakewatch {

class KeepFreedMemory {
 public:
  KeepFreedMemory();
  ~KeepFreedMemory();
  KeepFreedMemory(const KeepFreedMemory&) = delete;
  KeepFreedMemory& operator=(const KeepFreedMemory&) = delete;
};

}  // namespace lakewatch
