// The trained networks the server plans with, loaded once per (policy, map size) and
// shared read-only by every mission and evaluation that names them. Policies are
// named (the folders of the bundled policies, a train job's id, or a sweep job's
// "<id>/point-K"), never by path.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/grid_map.h"
#include "evaluation/evaluation.h"
#include "rl/ddqn_learner.h"

namespace lakewatch {

class PolicyCache {
 public:
  // `extra_dir`: where train jobs leave their policies (<dir>/<job id>/policy.pt, and
  // <dir>/<job id>/point-K/policy.pt for a sweep's points).
  explicit PolicyCache(std::string extra_dir) : extra_dir_(std::move(extra_dir)) {}

  // name "" means the bundled default; an error names what is wrong.
  Result<std::shared_ptr<DdqnLearner>> Get(const std::string& name, const GridMap& map);
  // Every planner by name, "ddqn" through Get(policy) (loaded now if needs_ddqn; fails
  // like Get).
  Result<PlannerMaker> Maker(const std::string& policy, const GridMap& map, double epsilon,
                             bool needs_ddqn);
  std::string PathOf(const std::string& name) const;  // "" if none

 private:
  std::string extra_dir_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<DdqnLearner>> loaded_;
};

}  // namespace lakewatch
