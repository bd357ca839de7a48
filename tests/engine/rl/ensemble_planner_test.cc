// Several networks planning as one (ddqn_planner.h): Q(o, a) = the mean of the networks'
// Q(o, a), then the same masks as one network; and one network over several views of the
// grid, Q(o, a) = (1 / k) sum_g Q(g o, g a).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/grid_symmetry.h"
#include "core/scenario.h"
#include "planners/planner.h"
#include "planners/random_walker.h"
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

// The largest |Q_k(h o, h a) - Q_k(o, a)| over the actions and the first `moved_by` views h,
// Q_k averaged over the first `averaged_over` = k views: zero (to float rounding) when those
// views form a group holding every h, since sum_g Q(g h o, g h a) runs over the same views
// as sum_g Q(g o, g a).
double LargestChange(DdqnLearner& network, const Observation& o, int moved_by, int averaged_over) {
  const QValues base = ViewAveragedQ(network, {&o}, averaged_over)[0];
  double largest = 0.0;
  for (const GridSymmetry& h : GridSymmetries(moved_by)) {
    Observation moved;
    TransformObservation(h, o, moved);
    const QValues q = ViewAveragedQ(network, {&moved}, averaged_over)[0];
    for (int a = 0; a < kActionCount; ++a)
      largest = std::max(largest, std::abs(q[TransformAction(h, a)] - base[a]));
  }
  return largest;
}

TEST(EnsemblePlanner, ViewsOfTheGridAverageToValuesThatTheViewsDoNotChange) {
  const GridMap map = testing::OpenLake(24, 20);
  const std::shared_ptr<DdqnLearner> network = Network(3, map);
  EnvironmentConfig config;
  config.seed = 8;
  config.fleet.deployment = Deployment::kRandom;
  Result<Scenario> scenario = Scenario::Create(config, map);
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  Episode episode(scenario.value(), 0);
  RandomWalker walker;
  walker.Reset(episode);
  for (int step = 0; step < 6; ++step) episode.Step(walker.Act(episode));
  Observation o;
  episode.Observe(0, o);
  // One view: a random network is no symmetric function, so its values move (the test of
  // the two below can fail).
  EXPECT_GT(LargestChange(*network, o, 8, 1), 1e-3);
  // The four shape-keeping views and all eight are groups: their averages do not move.
  EXPECT_LT(LargestChange(*network, o, 4, 4), 1e-5);
  EXPECT_LT(LargestChange(*network, o, 8, 8), 1e-5);
}

TEST(EnsemblePlanner, APlannerOverViewsPlansOtherwiseThanOverOneAndRefusesWhatCannotBeRead) {
  const GridMap map = testing::OpenLake(24, 20);
  const std::shared_ptr<DdqnLearner> n = Network(4, map);
  const std::vector<std::vector<int>> one = Play(DdqnPlanner({n}, 0.0, 1), {n}, map).planned;
  EXPECT_EQ(one, Play(DdqnPlanner(n), {n}, map).planned);
  EXPECT_NE(Play(DdqnPlanner({n}, 0.0, 8), {n}, map).planned, one);
  EXPECT_TRUE(SymmetriesFit(8, *n, "foveated.pt").ok());
  EXPECT_FALSE(SymmetriesFit(3, *n, "foveated.pt").ok());
  LearnerConfig fixed;
  fixed.network.architecture = "egocentric";
  fixed.network.rows = 24;
  fixed.network.cols = 20;
  Result<std::unique_ptr<DdqnLearner>> egocentric = DdqnLearner::Create(fixed, map);
  ASSERT_TRUE(egocentric.ok()) << egocentric.message();
  EXPECT_TRUE(SymmetriesFit(4, *egocentric.value(), "fixed.pt").ok());
  const Status eight = SymmetriesFit(8, *egocentric.value(), "fixed.pt");
  ASSERT_FALSE(eight.ok());
  EXPECT_NE(eight.message().find("fixed.pt takes a map of fixed size"), std::string::npos)
      << eight.message();
}

// Moves onto one of the cells the vehicle stood on at its last three decisions, over one
// episode of `planner` on `map`.
int Revisits(DdqnPlanner planner, const GridMap& map) {
  EnvironmentConfig config;
  config.seed = 5;
  config.fleet.deployment = Deployment::kRandom;
  Scenario scenario = Scenario::Create(config, map).take();
  Episode episode(scenario, 0);
  planner.Reset(episode);
  std::vector<std::vector<Cell>> cells(episode.agents().size());
  int revisits = 0;
  while (!episode.done()) {
    const std::vector<int> actions = planner.Act(episode);
    for (size_t i = 0; i < actions.size(); ++i) {
      if (actions[i] < 0) continue;
      const Cell here = episode.agents()[i].position;
      const Cell to = ActionDestination(here, actions[i], config.fleet.movement_length);
      for (size_t k = cells[i].size() > 3 ? cells[i].size() - 3 : 0; k < cells[i].size(); ++k)
        if (cells[i][k] == to) {
          ++revisits;
          break;
        }
      cells[i].push_back(here);
    }
    episode.Step(actions);
  }
  return revisits;
}

// The revisit mask makes such moves a last resort (taken where land, the other vehicles'
// destinations and the mask leave nothing else); without it, the plain masks, as before.
TEST(EnsemblePlanner, TheRevisitMaskKeepsVehiclesOffTheirLastCells) {
  const GridMap map = testing::OpenLake(30, 30);
  const std::shared_ptr<DdqnLearner> n = Network(4, map);
  EXPECT_EQ(Play(DdqnPlanner({n}, 0.0, 1, 0), {n}, map).planned,
            Play(DdqnPlanner(n), {n}, map).planned);
  const int without = Revisits(DdqnPlanner({n}, 0.0, 1, 0), map);
  const int with = Revisits(DdqnPlanner({n}, 0.0, 1, 3), map);
  // Measured: 107 such moves without the mask (an untrained network circles), 3 with it.
  EXPECT_GT(without, 50);
  EXPECT_LE(with, 5);
}

}  // namespace
}  // namespace lakewatch
