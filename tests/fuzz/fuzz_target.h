// A fuzz target is one function of bytes (libFuzzer's interface). It must never crash,
// hang or leak whatever the bytes; it may check properties of what it parsed (a value
// read, written and read again is the same) and abort when one fails. `make fuzz` runs the
// targets under libFuzzer with AddressSanitizer and UndefinedBehaviorSanitizer; `make test`
// runs each on its committed corpus and a few thousand inputs mutated from it
// (replay_main.cc).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace lakewatch::fuzz {

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A property the target checks: when it fails the input is a finding, kept by the fuzzer.
inline void Require(bool holds, const char* what) {
  if (holds) return;
  std::fprintf(stderr, "fuzz: property failed: %s\n", what);
  std::abort();
}

}  // namespace lakewatch::fuzz
