// The spec of POST /api/v1/jobs, read as each job type's spec (train, evaluate, sweep).
#include "fuzz/fuzz_target.h"
#include "jobs/job_spec.h"

using namespace lakewatch;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = fuzz::Text(data, size);
  const JobLimits limits;
  for (JobType type : {JobType::kTrain, JobType::kEvaluate, JobType::kSweep}) {
    Result<JobSpec> spec = ReadJobSpec(type, text, limits);
    if (!spec.ok()) continue;
    fuzz::Require(TypeOf(spec.value()) == type, "a spec is read as the type asked for");
    if (type == JobType::kEvaluate)
      fuzz::Require(TotalWork(spec.value()) <= limits.max_evaluation_episodes,
                    "an accepted evaluation is within the episode bound");
  }
  // The same text as a whole request's body, and as the spec of one.
  (void)ReadJobRequest(text, limits, ClusterSettings{});
  return 0;
}
