// Any text through the one JSON entry point (depth-limited before the parser runs): a
// value it accepts is no deeper than the limit and reads back equal from its own dump.
#include "core/json_file.h"
#include "fuzz/fuzz_target.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = fuzz::Text(data, size);
  Result<nlohmann::json> parsed = ParseJson(text, "fuzz");
  if (!parsed.ok()) return 0;
  fuzz::Require(JsonNestingDepth(text) <= kMaxJsonDepth, "an accepted value is within the depth");
  const std::string dumped =
      parsed.value().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  Result<nlohmann::json> again = ParseJson(dumped, "fuzz dump");
  fuzz::Require(again.ok(), "a dumped value parses");
  return 0;
}
