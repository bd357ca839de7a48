// The evaluation files read back: a result (figures from a finished run), a partial
// result of a shard (merged later), an evaluation suite and a sweep.
#include "core/json_file.h"
#include "evaluation/evaluation_json.h"
#include "fuzz/fuzz_target.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "fuzz");
  if (!parsed.ok()) return 0;
  const nlohmann::json& document = parsed.value();
  (void)EvaluationFromJson(document, "fuzz");
  Result<EvaluationResult> partial = PartialFromJson(document, "fuzz");
  if (partial.ok()) (void)MergePartials({{"a", document}, {"b", document}});
  (void)EvaluationSuiteFromJson(document);
  (void)ExpandSweep(document);
  return 0;
}
