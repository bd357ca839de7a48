// Several networks planning as one (ddqn_planner.h): Q(o, a) = the mean of the networks'
// Q(o, a), then the same masks as one network.
#include <gtest/gtest.h>

#include "core/scenario.h"
#include "planners/planner.h"
#include "rl/ddqn_planner.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

std::shared_ptr<DdqnLearner> Network(uint64_t seed, const GridMap& map) {
  LearnerConfig config;
  config.network.architecture = "foveated";
  config.seed = seed;
  Result<std::unique_ptr<DdqnLearner>> learner = DdqnLearner::Create(config, map);
  EXPECT_TRUE(learner.ok()) << learner.message();
  return std::shared_ptr<DdqnLearner>(learner.take());
}

// The fleet's actions over one episode of `planner`, and by hand at each step: each
// active agent's Q values averaged over `networks`, then MaskedActions.
struct Played {
  std::vector<std::vector<int>> planned, by_hand;
};
Played Play(DdqnPlanner planner, const std::vector<std::shared_ptr<DdqnLearner>>& networks,
            const GridMap& map) {
  EnvironmentConfig config;
  config.seed = 5;
  config.fleet.deployment = Deployment::kRandom;
  Result<Scenario> scenario = Scenario::Create(config, map);
  EXPECT_TRUE(scenario.ok()) << scenario.message();
  if (!scenario.ok()) return {};
  Episode episode(scenario.value(), 0);
  planner.Reset(episode);
  Played played;
  while (!episode.done()) {
    const std::vector<AgentState>& fleet = episode.agents();
    std::vector<QValues> mean(fleet.size());
    for (size_t i = 0; i < fleet.size(); ++i) {
      mean[i].fill(0.0);
      if (!fleet[i].active) continue;
      Observation o;
      episode.Observe(static_cast<int>(i), o);
      for (const std::shared_ptr<DdqnLearner>& n : networks) {
        const QValues q = n->Q({&o})[0];
        for (int a = 0; a < kActionCount; ++a) mean[i][a] += q[a] / networks.size();
      }
    }
    played.by_hand.push_back(MaskedActions(episode, mean, /*no_go_back=*/true));
    played.planned.push_back(planner.Act(episode));
    episode.Step(played.planned.back());
  }
  return played;
}

TEST(EnsemblePlanner, PlansOnTheMeanOfItsNetworksQValues) {
  const GridMap map = testing::OpenLake(24, 20);
  const std::vector<std::shared_ptr<DdqnLearner>> networks = {Network(1, map), Network(2, map),
                                                              Network(6, map)};
  const Played ensemble = Play(DdqnPlanner(networks, 0.0), networks, map);
  ASSERT_GT(ensemble.planned.size(), 10u);
  // Q values within 1e-6 of each other may order differently under another summation
  // order; with random networks the means are far apart, so the actions match exactly.
  EXPECT_EQ(ensemble.planned, ensemble.by_hand);
  // The test can fail: each network alone moves otherwise than the three together (seeds
  // chosen so that no random network's Q values are large enough to decide alone).
  for (size_t k = 0; k < networks.size(); ++k)
    EXPECT_NE(Play(DdqnPlanner(networks[k]), {networks[k]}, map).planned, ensemble.planned)
        << "network " << k;
}

TEST(EnsemblePlanner, OneNetworkTwiceIsThatNetwork) {
  const GridMap map = testing::OpenLake(24, 20);
  const std::shared_ptr<DdqnLearner> n = Network(4, map);
  EXPECT_EQ(Play(DdqnPlanner({n, n}, 0.0), {n}, map).planned,
            Play(DdqnPlanner(n), {n}, map).planned);
}

}  // namespace
}  // namespace lakewatch
