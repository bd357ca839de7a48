#include "common/policy_cache.h"

#include <filesystem>

#include "common/identifier.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"

namespace lakewatch {

std::string PolicyCache::PathOf(const std::string& name) const {
  const std::string wanted = name.empty() ? kBundledPolicy : name;
  if (IsValidId(wanted, 'j')) {
    const std::string path = extra_dir_ + "/" + wanted + "/policy.pt";
    return std::filesystem::exists(path) ? path : "";
  }
  // A sweep job's point: "<job id>/point-K".
  const size_t slash = wanted.find('/');
  if (slash != std::string::npos && IsValidId(wanted.substr(0, slash), 'j')) {
    const std::string point = wanted.substr(slash + 1);
    const bool is_point = point.size() > 6 && point.size() <= 10 && point.rfind("point-", 0) == 0 &&
                          point.find_first_not_of("0123456789", 6) == std::string::npos;
    const std::string path = extra_dir_ + "/" + wanted + "/policy.pt";
    return is_point && std::filesystem::exists(path) ? path : "";
  }
  for (const PolicyInfo& p : ListPolicies())
    if (p.name == wanted) return p.policy_path;
  return "";
}

Result<std::shared_ptr<DdqnLearner>> PolicyCache::Get(const std::string& name, const GridMap& map) {
  const std::string path = PathOf(name);
  if (path.empty())
    return Status::InvalidArgument("policy: no policy named \"" + name +
                                   "\" (see GET /api/v1/policies)");
  // A map-agnostic network is one load for every map; a map-fixed one, one per map size.
  Result<PolicyHeader> header = ReadPolicyHeader(path);
  const bool any_map = header.ok() && header.value().map_agnostic;
  const std::string key =
      any_map ? path : path + "@" + std::to_string(map.rows()) + "x" + std::to_string(map.cols());
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = loaded_.find(key);
  if (it != loaded_.end()) return it->second;
  Result<std::unique_ptr<DdqnLearner>> learner = DdqnLearner::FromPolicyFile(path, map);
  if (!learner.ok())
    return Status::InvalidArgument(  // the message without the server's path
        "policy \"" + name + "\": " +
        (learner.message().rfind(path, 0) == 0 ? learner.message().substr(path.size() + 2)
                                               : learner.message()));
  std::shared_ptr<DdqnLearner> shared(learner.take());
  loaded_[key] = shared;
  return shared;
}

Result<PlannerMaker> PolicyCache::Maker(const std::string& policy, const GridMap& map,
                                        double epsilon, bool needs_ddqn) {
  // Loaded here, once, so that planners made on several threads share one network.
  std::shared_ptr<DdqnLearner> learner;
  if (needs_ddqn) {
    LW_ASSIGN_OR_RETURN(learner, Get(policy, map));
  }
  return PlannersWithDdqn(learner, epsilon);
}

}  // namespace lakewatch
