#include "rl/ddqn_planner.h"

#include <map>
#include <optional>
#include <utility>

#include "core/grid_symmetry.h"
#include "planners/planner_factory.h"

namespace lakewatch {

std::vector<QValues> ViewAveragedQ(DdqnLearner& network,
                                   const std::vector<const Observation*>& observations,
                                   const std::vector<GridSymmetry>& views) {
  if (views.size() == 1 && views[0].identity()) return network.Q(observations);
  const size_t k = views.size();
  // seen[i * k + v]: observation i through view v (the identity is read as it is).
  std::vector<Observation> seen(observations.size() * k);
  std::vector<const Observation*> batch;
  for (size_t i = 0; i < observations.size(); ++i)
    for (size_t v = 0; v < k; ++v) {
      if (views[v].identity()) {
        batch.push_back(observations[i]);
      } else {
        TransformObservation(views[v], *observations[i], seen[i * k + v]);
        batch.push_back(&seen[i * k + v]);
      }
    }
  const std::vector<QValues> values = network.Q(batch);
  std::vector<QValues> mean(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    mean[i].fill(0.0);
    for (size_t v = 0; v < k; ++v)
      for (int a = 0; a < kActionCount; ++a)
        mean[i][a] += values[i * k + v][TransformAction(views[v], a)] / static_cast<double>(k);
  }
  return mean;
}

std::vector<QValues> ViewAveragedQ(DdqnLearner& network,
                                   const std::vector<const Observation*>& observations,
                                   int symmetries) {
  return ViewAveragedQ(network, observations, GridSymmetries(symmetries));
}

std::vector<int> MaskedDdqnActions(const Episode& episode,
                                   const std::vector<DdqnLearner*>& networks, bool random, Rng& rng,
                                   const std::vector<GridSymmetry>& views,
                                   const std::vector<std::vector<Cell>>& recent) {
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
    // What obs holds, if anything yet: the channel and whether the uncertainty plane.
    std::optional<std::pair<KnowledgeChannel, bool>> observed;
    for (DdqnLearner* network : networks) {
      const std::optional<KnowledgeChannel> trained = network->trained_channel();
      const KnowledgeChannel channel = trained ? *trained : episode.config().observation.channel;
      const bool with_uncertainty = network->config().network.reads_uncertainty();
      // An ensemble's networks mostly observe alike: observe once for all of them.
      if (observed != std::make_pair(channel, with_uncertainty))
        for (size_t k = 0; k < active_ids.size(); ++k)
          episode.Observe(active_ids[k], obs[k], channel, with_uncertainty);
      observed = std::make_pair(channel, with_uncertainty);
      const std::vector<QValues> values = ViewAveragedQ(*network, ptrs, views);
      for (size_t k = 0; k < active_ids.size(); ++k)
        for (int a = 0; a < kActionCount; ++a) q[active_ids[k]][a] += share * values[k][a];
    }
  }
  return MaskedActions(episode, std::move(q), /*no_go_back=*/true, recent);
}

void DdqnPlanner::Reset(const Episode& episode) {
  rng_ = Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kExploration);
  recent_.clear();
}

void DdqnPlanner::AgentJoined(const Episode& episode) { recent_.resize(episode.agents().size()); }

std::vector<int> DdqnPlanner::Act(const Episode& episode) {
  const bool random = epsilon_ > 0.0 && rng_.Uniform() < epsilon_;
  std::vector<DdqnLearner*> networks;
  for (const std::shared_ptr<DdqnLearner>& n : networks_) networks.push_back(n.get());
  if (revisit_steps_ <= 0)
    return MaskedDdqnActions(episode, networks, random, rng_, GridSymmetries(symmetries_));
  // Each agent's cells at its last revisit_steps_ decisions before this one, the newest last
  // (a blocked move repeats a cell).
  const std::vector<AgentState>& fleet = episode.agents();
  recent_.resize(fleet.size());  // empty before the first Act
  std::vector<std::vector<Cell>> before(fleet.size());
  for (size_t i = 0; i < fleet.size(); ++i) {
    std::vector<Cell>& cells = recent_[i];
    cells.push_back(fleet[i].position);
    if (static_cast<int>(cells.size()) > revisit_steps_ + 1) cells.erase(cells.begin());
    before[i].assign(cells.begin(), cells.end() - 1);
  }
  return MaskedDdqnActions(episode, networks, random, rng_, GridSymmetries(symmetries_), before);
}

Status SymmetriesFit(int symmetries, const DdqnLearner& network, const std::string& path) {
  if (symmetries != 1 && symmetries != 4 && symmetries != 8)
    return Status::InvalidArgument("symmetries: expected 1, 4 or 8, got " +
                                   std::to_string(symmetries));
  if (symmetries == 8 && !network.config().network.map_agnostic())
    return Status::InvalidArgument(
        path +
        " takes a map of fixed size, which 8 symmetries would transpose; "
        "use 1 or 4 with it");
  return Status::Ok();
}

std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>
PlannersWithDdqn(std::shared_ptr<DdqnLearner> learner, double epsilon, std::optional<int> views) {
  const int symmetries = views.value_or(learner ? learner->trained_views() : 1);
  return [learner, epsilon, symmetries](
             const std::string& name,
             const EnvironmentConfig& config) -> Result<std::unique_ptr<Planner>> {
    if (name == "ddqn") {
      if (!learner) return Status::InvalidArgument("planner ddqn: no policy loaded");
      return std::unique_ptr<Planner>(
          new DdqnPlanner({learner}, epsilon, symmetries, config.planners.ddqn_revisit_steps));
    }
    return MakePlanner(name, config);
  };
}

Result<
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>>
PlannersWithPolicies(const std::vector<NamedPolicy>& policies, const GridMap& map, double epsilon,
                     std::optional<int> symmetries) {
  ConfigureTorchForCpu();
  struct Ensemble {
    std::vector<std::shared_ptr<DdqnLearner>> networks;
    int views = 1;
  };
  std::map<std::string, Ensemble> ensembles;
  for (const NamedPolicy& n : policies) {
    if (n.paths.empty()) return Status::InvalidArgument(n.planner + ": no policy file");
    Ensemble& ensemble = ensembles[n.planner];
    for (const std::string& path : n.paths) {
      Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, map);
      if (!loaded.ok()) return loaded.status().WithContext(n.planner);
      if (ensemble.networks.empty())
        ensemble.views = symmetries.value_or(loaded.value()->trained_views());
      LW_RETURN_IF_ERROR(
          SymmetriesFit(ensemble.views, *loaded.value(), path).WithContext(n.planner));
      ensemble.networks.push_back(std::shared_ptr<DdqnLearner>(loaded.take()));
    }
  }
  return std::function<Result<std::unique_ptr<Planner>>(const std::string&,
                                                        const EnvironmentConfig&)>(
      [ensembles, epsilon](const std::string& name,
                           const EnvironmentConfig& config) -> Result<std::unique_ptr<Planner>> {
        const auto it = ensembles.find(name);
        if (it != ensembles.end())
          return std::unique_ptr<Planner>(new DdqnPlanner(
              it->second.networks, epsilon, it->second.views, config.planners.ddqn_revisit_steps));
        return MakePlanner(name, config);
      });
}

}  // namespace lakewatch
