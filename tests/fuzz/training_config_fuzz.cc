// Training configs (configs/train/*.json, a train job's spec) and training sweeps: read
// strictly; an accepted config written out reads back the same.
#include "core/json_file.h"
#include "fuzz/fuzz_target.h"
#include "rl/training_json.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "fuzz");
  if (!parsed.ok()) return 0;
  (void)ReadTrainingSweep(parsed.value(), TrainingConfig{});
  TrainingConfig config;
  if (!ApplyTrainingJson(parsed.value(), config).ok()) return 0;
  const nlohmann::json written = ToJson(config);
  TrainingConfig again;
  fuzz::Require(ApplyTrainingJson(written, again).ok(), "a written training config reads back");
  fuzz::Require(ToJson(again) == written, "a written training config reads back the same");
  return 0;
}
