#include "api/mission_types.h"

#include "core/json_reader.h"

namespace lakewatch {

namespace {

constexpr std::array<EnumName<MissionState>, 5> kMissionStates = {
    {{MissionState::kReady, "READY"},
     {MissionState::kRunning, "RUNNING"},
     {MissionState::kStopping, "STOPPING"},
     {MissionState::kFinished, "FINISHED"},
     {MissionState::kFailed, "FAILED"}}};

}  // namespace

const char* NameOf(MissionState state) { return NameOf(state, kMissionStates); }
std::optional<MissionState> MissionStateNamed(const std::string& name) {
  return ValueOf(name, kMissionStates);
}

}  // namespace lakewatch
