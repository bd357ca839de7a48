#include "api/job_types.h"

namespace lakewatch {

namespace {

struct JobTypeName {
  JobType type;
  const char* name;
};
constexpr JobTypeName kJobTypes[] = {
    {JobType::kTrain, "train"}, {JobType::kEvaluate, "evaluate"}, {JobType::kSweep, "sweep"}};
struct JobStateName {
  JobState state;
  const char* name;
};
constexpr JobStateName kJobStates[] = {{JobState::kPending, "PENDING"},
                                       {JobState::kRunning, "RUNNING"},
                                       {JobState::kSucceeded, "SUCCEEDED"},
                                       {JobState::kFailed, "FAILED"},
                                       {JobState::kStopped, "STOPPED"}};

}  // namespace

const char* NameOf(JobType type) {
  for (const JobTypeName& t : kJobTypes)
    if (t.type == type) return t.name;
  return "?";
}

const char* NameOf(JobState state) {
  for (const JobStateName& s : kJobStates)
    if (s.state == state) return s.name;
  return "?";
}

std::optional<JobType> JobTypeNamed(const std::string& name) {
  for (const JobTypeName& t : kJobTypes)
    if (name == t.name) return t.type;
  return std::nullopt;
}

std::optional<JobState> JobStateNamed(const std::string& name) {
  for (const JobStateName& s : kJobStates)
    if (name == s.name) return s.state;
  return std::nullopt;
}

}  // namespace lakewatch
