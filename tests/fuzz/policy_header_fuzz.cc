// A policy file's first line, which names its network before any weights are read.
#include "fuzz/fuzz_target.h"
#include "rl/policy_header.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<PolicyHeader> header = ParsePolicyHeader(fuzz::Text(data, size), "fuzz.pt");
  if (!header.ok()) return 0;
  fuzz::Require(!header.value().architecture.empty(), "a header names its network");
  fuzz::Require(
      header.value().map_agnostic || (header.value().rows >= 0 && header.value().cols >= 0),
      "a map-fixed header names a map size");
  return 0;
}
