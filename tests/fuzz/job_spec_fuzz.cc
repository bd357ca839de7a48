// The spec of POST /api/v1/jobs, read as each job type's spec (train, evaluate, sweep).
#include "core/json_file.h"
#include "fuzz/fuzz_target.h"
#include "jobs/job_spec.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<nlohmann::json> parsed = ParseJson(fuzz::Text(data, size), "spec");
  if (!parsed.ok()) return 0;
  const JobLimits limits;
  (void)ReadTrainJobSpec(parsed.value(), limits);
  Result<EvaluateJobSpec> evaluate = ReadEvaluateJobSpec(parsed.value(), limits);
  if (evaluate.ok())
    fuzz::Require(EpisodesToRun(evaluate.value().spec) <= limits.max_evaluation_episodes,
                  "an accepted evaluation is within the episode bound");
  (void)ReadSweepJobSpec(parsed.value(), limits);
  return 0;
}
