// An environment config (configs/*.json, a mission's "config"): read strictly on top of
// the defaults; an accepted one written out and read again into fresh defaults is the same.
#include "core/config.h"
#include "core/config_json.h"
#include "core/json_file.h"
#include "fuzz/fuzz_target.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "fuzz");
  if (!parsed.ok()) return 0;
  EnvironmentConfig config;
  if (!ApplyJson(parsed.value(), config).ok()) return 0;
  const nlohmann::json written = ToJson(config);
  EnvironmentConfig again;
  fuzz::Require(ApplyJson(written, again).ok(), "a written config reads back");
  fuzz::Require(ToJson(again) == written, "a written config reads back the same");
  return 0;
}
