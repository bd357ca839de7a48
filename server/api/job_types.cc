#include "api/job_types.h"

#include "core/json_reader.h"

namespace lakewatch {

namespace {

constexpr std::array<EnumName<JobType>, 3> kJobTypes = {
    {{JobType::kTrain, "train"}, {JobType::kEvaluate, "evaluate"}, {JobType::kSweep, "sweep"}}};
constexpr std::array<EnumName<JobState>, 5> kJobStates = {{{JobState::kPending, "PENDING"},
                                                           {JobState::kRunning, "RUNNING"},
                                                           {JobState::kSucceeded, "SUCCEEDED"},
                                                           {JobState::kFailed, "FAILED"},
                                                           {JobState::kStopped, "STOPPED"}}};

}  // namespace

const char* NameOf(JobType type) { return NameOf(type, kJobTypes); }
const char* NameOf(JobState state) { return NameOf(state, kJobStates); }
std::optional<JobType> JobTypeNamed(const std::string& name) { return ValueOf(name, kJobTypes); }
std::optional<JobState> JobStateNamed(const std::string& name) { return ValueOf(name, kJobStates); }

}  // namespace lakewatch
