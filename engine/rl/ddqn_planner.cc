#include "rl/ddqn_planner.h"

#include <map>

#include "planners/planner_factory.h"

namespace lakewatch {

std::vector<int> MaskedDdqnActions(const Episode& episode,
                                   const std::vector<DdqnLearner*>& networks, bool random,
                                   Rng& rng) {
  const std::vector<AgentState>& fleet = episode.agents();
  const int n = static_cast<int>(fleet.size());
  std::vector<QValues> q(n);
  for (QValues& v : q) v.fill(0.0);
  std::vector<int> active_ids;
  for (int i = 0; i < n; ++i)
    if (fleet[i].active) active_ids.push_back(i);
  if (random) {
    for (int i : active_ids)
      for (double& v : q[i]) v = rng.Uniform();
  } else {
    const double share = 1.0 / static_cast<double>(networks.size());
    std::vector<Observation> obs(active_ids.size());
    std::vector<const Observation*> ptrs;
    for (size_t k = 0; k < active_ids.size(); ++k) ptrs.push_back(&obs[k]);
    std::optional<KnowledgeChannel> observed;  // the channel obs holds, if any yet
    for (DdqnLearner* network : networks) {
      const std::optional<KnowledgeChannel> trained = network->trained_channel();
      const KnowledgeChannel channel = trained ? *trained : episode.config().observation.channel;
      // An ensemble's networks mostly share a channel: observe once for all of them.
      if (observed != channel)
        for (size_t k = 0; k < active_ids.size(); ++k)
          episode.Observe(active_ids[k], obs[k], channel);
      observed = channel;
      const std::vector<QValues> values = network->Q(ptrs);
      for (size_t k = 0; k < active_ids.size(); ++k)
        for (int a = 0; a < kActionCount; ++a) q[active_ids[k]][a] += share * values[k][a];
    }
  }
  return MaskedActions(episode, std::move(q), /*no_go_back=*/true);
}

void DdqnPlanner::Reset(const Episode& episode) {
  rng_ = Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kExploration);
}

std::vector<int> DdqnPlanner::Act(const Episode& episode) {
  const bool random = epsilon_ > 0.0 && rng_.Uniform() < epsilon_;
  std::vector<DdqnLearner*> networks;
  for (const std::shared_ptr<DdqnLearner>& n : networks_) networks.push_back(n.get());
  return MaskedDdqnActions(episode, networks, random, rng_);
}

std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>
PlannersWithDdqn(std::shared_ptr<DdqnLearner> learner, double epsilon) {
  return [learner, epsilon](const std::string& name,
                            const EnvironmentConfig& config) -> Result<std::unique_ptr<Planner>> {
    if (name == "ddqn") {
      if (!learner) return Status::Error("planner ddqn: no policy loaded");
      return std::unique_ptr<Planner>(new DdqnPlanner(learner, epsilon));
    }
    return MakePlanner(name, config);
  };
}

Result<
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>>
PlannersWithPolicies(const std::vector<NamedPolicy>& policies, const GridMap& map, double epsilon) {
  ConfigureTorchForCpu();
  std::map<std::string, std::vector<std::shared_ptr<DdqnLearner>>> learners;
  for (const NamedPolicy& n : policies) {
    if (n.paths.empty()) return Status::Error(n.planner + ": no policy file");
    for (const std::string& path : n.paths) {
      Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, map);
      if (!loaded.ok()) return loaded.status().WithContext(n.planner);
      learners[n.planner].push_back(std::shared_ptr<DdqnLearner>(loaded.take()));
    }
  }
  return std::function<Result<std::unique_ptr<Planner>>(const std::string&,
                                                        const EnvironmentConfig&)>(
      [learners, epsilon](const std::string& name,
                          const EnvironmentConfig& config) -> Result<std::unique_ptr<Planner>> {
        const auto it = learners.find(name);
        if (it != learners.end())
          return std::unique_ptr<Planner>(new DdqnPlanner(it->second, epsilon));
        return MakePlanner(name, config);
      });
}

}  // namespace lakewatch
