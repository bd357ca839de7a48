#include "api/mission_types.h"

namespace lakewatch {

namespace {

struct MissionStateName {
  MissionState state;
  const char* name;
};
constexpr MissionStateName kMissionStates[] = {{MissionState::kReady, "READY"},
                                               {MissionState::kRunning, "RUNNING"},
                                               {MissionState::kStopping, "STOPPING"},
                                               {MissionState::kFinished, "FINISHED"},
                                               {MissionState::kFailed, "FAILED"}};

}  // namespace

const char* NameOf(MissionState state) {
  for (const MissionStateName& s : kMissionStates)
    if (s.state == state) return s.name;
  return "?";
}

std::optional<MissionState> MissionStateNamed(const std::string& name) {
  for (const MissionStateName& s : kMissionStates)
    if (name == s.name) return s.state;
  return std::nullopt;
}

}  // namespace lakewatch
