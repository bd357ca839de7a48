#include "core/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/episode_record.h"
#include "core/map_library.h"
#include "planners/planner_factory.h"
#include "planners/random_walker.h"
#include "planners/run_episode.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

// A ReadingSource handing each agent's value in `pending` (nullopt: no reading), one each.
ReadingSource Reported(const std::vector<std::optional<double>>& pending) {
  return [&pending](int agent, const Cell&) -> std::optional<ReportedReading> {
    if (!pending[agent]) return std::nullopt;
    return ReportedReading{*pending[agent]};
  };
}

Scenario MakeScenario(EnvironmentConfig config, GridMap map) {
  Result<Scenario> s = Scenario::Create(std::move(config), std::move(map));
  LW_CHECK(s.ok());
  return s.take();
}

// A 30 x 30 open lake, agents deployed in its middle, a short budget.
EnvironmentConfig SmallLakeConfig() {
  EnvironmentConfig c;
  c.fleet.sensor_sds = {0.01, 0.2};
  c.fleet.deployment = Deployment::kAssigned;
  c.fleet.deployment_cells = {{14, 10}, {14, 20}};
  c.fleet.budget = 10;
  c.fleet.max_collisions = 1000;
  return c;
}

TEST(Episode, ResetSamplesTheStartCellsAndRecordsStepZero) {
  const Scenario s = MakeScenario(SmallLakeConfig(), testing::OpenLake(30, 30));
  Episode e(s, 0);
  EXPECT_EQ(e.t(), 0);
  EXPECT_FALSE(e.done());
  EXPECT_EQ(e.gp().num_samples(), 2);
  EXPECT_EQ(e.agents()[0].position, (Cell{14, 10}));
  EXPECT_DOUBLE_EQ(e.agents()[1].sd, 0.2);
  // The knowledge map is still empty at step 0: it lags the readings by one step.
  for (double k : e.knowledge().values()) EXPECT_EQ(k, 0.0);
  EXPECT_GT(e.metrics().rmse, 0.0);
}

TEST(Episode, BudgetGivesSixStraightOrFourDiagonalSteps) {
  // Budget 10, moves of 2: straight 2 x 5 = 10 is not > 10, so a 6th step happens;
  // diagonal 2.83 x 4 = 11.3 > 10 after the 4th.
  const Scenario s = MakeScenario(SmallLakeConfig(), testing::OpenLake(30, 30));
  Episode straight(s, 0);
  int steps = 0;
  while (!straight.done()) straight.Step({0, 4}), ++steps;
  EXPECT_EQ(steps, 6);
  EXPECT_EQ(straight.gp().num_samples(), 2 + 2 * 6);
  Episode diagonal(s, 0);
  steps = 0;
  while (!diagonal.done()) diagonal.Step({1, 3}), ++steps;
  EXPECT_EQ(steps, 4);
}

TEST(Episode, TheObservationCarriesTheShareOfTheBudgetLeft) {
  // b = clip(1 - distance / 10, 0, 1): 1 at the start, 1 - 2/10 after a straight move,
  // 1 - 2 sqrt(2) / 10 after a diagonal one, 0 once the budget is spent (5 straight moves).
  const Scenario s = MakeScenario(SmallLakeConfig(), testing::OpenLake(30, 30));
  Episode e(s, 0);
  Observation o;
  e.Observe(0, o);
  EXPECT_DOUBLE_EQ(o.budget_left, 1.0);
  e.Step({0, 1});
  e.Observe(0, o);
  EXPECT_NEAR(o.budget_left, 0.8, 1e-12);
  e.Observe(1, o);
  EXPECT_NEAR(o.budget_left, 1.0 - 2.0 * std::sqrt(2.0) / 10.0, 1e-12);
  for (int k = 0; k < 4; ++k) e.Step({0, 4});
  e.Observe(0, o);
  EXPECT_NEAR(o.budget_left, 0.0, 1e-12);
}

TEST(Episode, LandCollisionStaysPutSpendsBudgetAndCostsOne) {
  EnvironmentConfig c = SmallLakeConfig();
  c.fleet.deployment_cells = {{2, 10}, {14, 20}};
  const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
  Episode e(s, 0);
  e.Step({4, 0});  // agent 0 heads north into the land border
  EXPECT_EQ(e.agents()[0].position, (Cell{2, 10}));
  EXPECT_EQ(e.agents()[0].collisions, 1);
  EXPECT_DOUBLE_EQ(e.agents()[0].distance, 2.0);
  EXPECT_DOUBLE_EQ(e.agents()[0].last_reward, -1.0);
  EXPECT_EQ(e.agents()[1].position, (Cell{16, 20}));
  EXPECT_EQ(e.total_collisions(), 1);
}

TEST(Episode, DeploymentCellsOnLandAreRefusedWithTheWayOut) {
  EnvironmentConfig c = SmallLakeConfig();
  c.fleet.deployment_cells = {{14, 10}, {0, 3}};  // row 0 is the land border
  Result<Scenario> s = Scenario::Create(c, testing::OpenLake(30, 30));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("fleet.deployment_cells[1]: (0, 3) is not a water cell of map"),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("leave fleet.deployment_cells out"), std::string::npos) << s.message();
}

TEST(Episode, SharedDestinationsCollideOnlyWhenChecked) {
  EnvironmentConfig c = SmallLakeConfig();
  c.fleet.deployment_cells = {{14, 10}, {14, 14}};
  {
    const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
    Episode e(s, 0);
    e.Step({2, 6});  // both to (14, 12)
    EXPECT_EQ(e.agents()[0].position, (Cell{14, 10}));
    EXPECT_EQ(e.agents()[1].position, (Cell{14, 14}));
    EXPECT_EQ(e.total_collisions(), 2);
  }
  c.fleet.collisions_within_fleet = false;
  const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
  Episode e(s, 0);
  e.Step({2, 6});
  EXPECT_EQ(e.agents()[0].position, (Cell{14, 12}));
  EXPECT_EQ(e.agents()[1].position, (Cell{14, 12}));
  EXPECT_EQ(e.total_collisions(), 0);
}

TEST(Episode, TooManyCollisionsEndTheFleet) {
  EnvironmentConfig c = SmallLakeConfig();
  c.fleet.budget = 100;
  c.fleet.max_collisions = 2;
  c.fleet.deployment_cells = {{2, 10}, {2, 20}};
  const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
  Episode e(s, 0);
  e.Step({4, 0});  // 1 collision
  e.Step({4, 0});  // 2: not more than 2
  EXPECT_FALSE(e.done());
  e.Step({4, 0});  // 3 > 2: everyone done
  EXPECT_TRUE(e.done());
  EXPECT_EQ(e.num_active(), 0);
}

TEST(Episode, KnowledgeMapLagsOneStep) {
  const Scenario s = MakeScenario(SmallLakeConfig(), testing::OpenLake(30, 30));
  Episode e(s, 0);
  e.Step({0, 0});
  // The start cells enter at the first step; the new cells not yet.
  EXPECT_NEAR(e.knowledge().at({14, 10}), e.agents()[0].knowledge, 1e-15);
  EXPECT_NEAR(e.knowledge().at({14, 20}), e.agents()[1].knowledge, 1e-15);
  EXPECT_EQ(e.knowledge().at({16, 10}), 0.0);
  Observation o;
  e.Observe(0, o);
  EXPECT_NEAR(o.at(2, 14, 10), e.agents()[0].knowledge, 1e-6);
  EXPECT_NEAR(o.at(3, 16, 10), e.agents()[0].knowledge, 1e-6);
  EXPECT_NEAR(o.at(4, 16, 20), e.agents()[1].knowledge, 1e-6);
  EXPECT_EQ(o.channels, 5);

  // With the uncertainty plane: channel 5 is the episode's scaled uncertainty map, low
  // where the fleet has sampled and 1 far from it.
  Observation six;
  e.Observe(0, six, KnowledgeChannel::kKnowledge, /*with_uncertainty=*/true);
  ASSERT_EQ(six.channels, 6);
  const GridMap& map = e.map();
  for (int k = 0; k < map.size(); ++k)
    ASSERT_FLOAT_EQ(six.data[5 * map.size() + k], static_cast<float>(e.uncertainty_map()[k]));
  float far = 0.0f;
  for (int k = 0; k < map.size(); ++k) far = std::max(far, six.data[5 * map.size() + k]);
  EXPECT_LT(six.at(5, 16, 10), 0.5f * far);  // an agent's cell, against the least known
}

TEST(Episode, InactiveAgentsNeitherMoveNorSample) {
  EnvironmentConfig c = SmallLakeConfig();
  const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
  Episode e(s, 0);
  // Agent 0 goes diagonal (done after 4 steps), agent 1 straight (6 steps).
  for (int i = 0; i < 4; ++i) e.Step({1, 0});
  EXPECT_FALSE(e.agents()[0].active);
  const Cell parked = e.agents()[0].position;
  const int samples = e.gp().num_samples();
  e.Step({1, 0});
  EXPECT_EQ(e.agents()[0].position, parked);
  EXPECT_EQ(e.agents()[0].last_reward, 0.0);
  EXPECT_EQ(e.gp().num_samples(), samples + 1);
}

TEST(Episode, FixedDeploymentPermutesTheFourCells) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  const Scenario s = MakeScenario(EnvironmentConfig{}, map.take());
  std::set<std::vector<int>> orders;
  for (uint64_t k = 0; k < 30; ++k) {
    Episode e(s, k);
    std::vector<int> order;
    for (const AgentState& a : e.agents()) {
      const auto& cells = s.deployment_cells();
      order.push_back(
          static_cast<int>(std::find(cells.begin(), cells.end(), a.position) - cells.begin()));
    }
    std::set<int> distinct(order.begin(), order.end());
    EXPECT_EQ(distinct.size(), 4u);
    EXPECT_EQ(*distinct.rbegin(), 3);
    orders.insert(order);
  }
  EXPECT_GT(orders.size(), 10u);
}

TEST(Episode, RandomSdsAreDrawnPerEpisodeInRange) {
  EnvironmentConfig c = SmallLakeConfig();
  c.fleet.random_sds = true;
  const Scenario s = MakeScenario(c, testing::OpenLake(30, 30));
  Episode a(s, 0), b(s, 1);
  for (const AgentState& agent : a.agents()) {
    EXPECT_GE(agent.sd, 0.005);
    EXPECT_LT(agent.sd, 0.5);
  }
  EXPECT_NE(a.agents()[0].sd, b.agents()[0].sd);
}

TEST(Episode, GroundTruthDependsOnlyOnSeedAndEpisode) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  EnvironmentConfig other = EnvironmentConfig{};
  other.fleet.sensor_sds = {0.3, 0.3};
  other.fleet.deployment = Deployment::kRandom;
  const Scenario s1 = MakeScenario(EnvironmentConfig{}, map.value());
  const Scenario s2 = MakeScenario(other, map.value());
  EXPECT_EQ(Episode(s1, 5).ground_truth(), Episode(s2, 5).ground_truth());
  EXPECT_NE(Episode(s1, 5).ground_truth(), Episode(s1, 6).ground_truth());
}

// FNV-1a of the trajectory alone: every step's cells, actions and active flags. The
// random walker's moves do not depend on the GP, so this is the same on every machine;
// Fingerprint() also hashes readings, rewards and metrics to 9 digits, whose last ones
// differ between CPUs for the same code and libraries (a fitted GP amplifies a last-bit
// difference to about 1e-7 relative), so the GP is pinned below with a tolerance instead.
uint64_t TrajectoryFingerprint(const EpisodeRecord& r) {
  uint64_t h = 0xcbf29ce484222325ULL;
  char buf[64];
  for (const StepRecord& s : r.steps)
    for (size_t i = 0; i < s.positions.size(); ++i) {
      std::snprintf(buf, sizeof buf, "t%d:%d,%d,%d,%d|", s.t, s.positions[i].row,
                    s.positions[i].col, s.actions[i], static_cast<int>(s.active[i]));
      for (const char* p = buf; *p; ++p)
        h = (h ^ static_cast<unsigned char>(*p)) * 0x100000001b3ULL;
    }
  return h;
}

// Golden fingerprint of a seeded random-walk episode on the built-in Ypacarai map
// (seed 3, episode 0, reference GP fit). A change here means behaviour changed:
// explain it in the commit that updates the number.
TEST(Episode, DeterminismGoldenFingerprint) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  const Scenario s = MakeScenario(EnvironmentConfig{}, map.take());
  auto run = [&](uint64_t episode) {
    Episode e(s, episode);
    RandomWalker walker;
    return RunEpisodeToEnd(e, walker);
  };
  const EpisodeRecord a = run(0), b = run(0);
  EXPECT_EQ(Fingerprint(a), Fingerprint(b));
  EXPECT_NE(Fingerprint(a), Fingerprint(run(1)));
  // Between 36 (all diagonal) and 51 (all straight) steps, plus step 0.
  EXPECT_GE(a.steps.size(), 37u);
  EXPECT_LE(a.steps.size(), 52u);
  EXPECT_EQ(TrajectoryFingerprint(a), 0xf4a39f0a87c7e3f7ULL)
      << std::hex << TrajectoryFingerprint(a);
  // The GP's end state: RMSE, weighted peak RMSE and R2 after the last step (tolerance 1e-6,
  // ten times what fused multiply-adds in the whole core move them).
  EXPECT_NEAR(a.steps.back().metrics.rmse, 0.0336594137, 1e-6);
  EXPECT_NEAR(a.steps.back().metrics.wrmse_peaks, 0.2528233383, 1e-6);
  EXPECT_NEAR(a.steps.back().metrics.r2, 0.9517751750, 1e-6);
}

// Field mode in miniature: an episode whose readings are supplied (here by a simulated
// twin with the same seed, as a vehicle would report them) follows the twin exactly:
// same cells, same GP maps, same rewards, and it draws no sensor noise of its own.
TEST(Episode, SuppliedReadingsReproduceTheSimulatedEpisode) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  const Scenario s = MakeScenario(EnvironmentConfig{}, map.take());
  Episode sim(s, 4);
  int calls = 0;
  Episode field(s, 4, [&](int agent, const Cell& cell) -> std::optional<ReportedReading> {
    ++calls;
    EXPECT_EQ(cell, sim.agents()[agent].position);  // asked for the cell the vehicle is on
    return ReportedReading{sim.agents()[agent].last_reading};
  });
  EXPECT_EQ(calls, 4);  // the start cells
  RandomWalker walker;
  walker.Reset(sim);
  while (!sim.done()) {
    const std::vector<int> actions = walker.Act(sim);
    sim.Step(actions);
    field.Step(actions);
    ASSERT_EQ(field.done(), sim.done());
    for (size_t i = 0; i < sim.agents().size(); ++i) {
      EXPECT_EQ(field.agents()[i].position, sim.agents()[i].position);
      EXPECT_EQ(field.agents()[i].last_reading, sim.agents()[i].last_reading);
      EXPECT_EQ(field.agents()[i].last_reward, sim.agents()[i].last_reward);
    }
    ASSERT_EQ(field.mean_map(), sim.mean_map()) << "step " << sim.t();
    ASSERT_EQ(field.std_map(), sim.std_map()) << "step " << sim.t();
  }
  EXPECT_GT(calls, 4 * 36);
}

// StepTo (field mode: the vehicles say where they are) on the cells an action-driven step
// reaches gives that step exactly when nothing collides; a vehicle that does not report
// neither moves nor samples.
TEST(Episode, StepToReportedCellsMatchesStepAndSkipsSilentVehicles) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  EnvironmentConfig config;
  config.fleet.collisions_within_fleet = false;
  const Scenario s = MakeScenario(config, map.take());
  Episode a(s, 2), b(s, 2);
  RandomWalker walker;
  walker.Reset(a);
  int steps = 0;
  while (!a.done() && steps < 15) {
    const std::vector<int> actions = walker.Act(a);
    bool lands = true;  // only steps whose moves all stay on water
    for (size_t i = 0; i < actions.size(); ++i)
      if (a.agents()[i].active)
        lands &= s.map().IsWater(ActionDestination(a.agents()[i].position, actions[i], 2));
    if (!lands) break;
    a.Step(actions);
    std::vector<std::optional<Cell>> cells;
    for (const AgentState& agent : a.agents()) cells.push_back(agent.position);
    b.StepTo(cells);
    ++steps;
    for (size_t i = 0; i < a.agents().size(); ++i) {
      EXPECT_EQ(b.agents()[i].position, a.agents()[i].position);
      EXPECT_DOUBLE_EQ(b.agents()[i].distance, a.agents()[i].distance);
      EXPECT_EQ(b.agents()[i].last_action, a.agents()[i].last_action);
      EXPECT_EQ(b.agents()[i].last_reward, a.agents()[i].last_reward);
    }
    ASSERT_EQ(b.mean_map(), a.mean_map());
  }
  EXPECT_GE(steps, 3);
  // Vehicle 1 is silent this step: it stays, takes no reading, spends no budget.
  const Cell before = b.agents()[1].position;
  const double spent = b.agents()[1].distance;
  const int samples = b.gp().num_samples();
  std::vector<std::optional<Cell>> cells;
  for (const AgentState& agent : b.agents()) cells.push_back(agent.position);
  cells[1] = std::nullopt;
  b.StepTo(cells);
  EXPECT_EQ(b.agents()[1].position, before);
  EXPECT_EQ(b.agents()[1].distance, spent);
  EXPECT_FALSE(b.agents()[1].acted_last);
  EXPECT_TRUE(b.agents()[0].acted_last);
  EXPECT_LE(b.gp().num_samples(), samples + 3);  // three readings at most (repeats replace)
}

// Field mode before the first reports: no reading yet means the GP prior (mean 0,
// std sqrt(s) on every water cell); start readings enter without moving anyone; a retired
// vehicle no longer acts, and the episode ends when every vehicle is out.
TEST(Episode, FieldStartWithoutReadingsIsThePriorAndRetiringEveryVehicleEndsIt) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  const Scenario s = MakeScenario(EnvironmentConfig{}, map.take());
  std::vector<std::optional<double>> pending(4);
  Episode field(s, 0, Reported(pending));
  EXPECT_EQ(field.gp().num_samples(), 0);
  const double prior_std = std::sqrt(field.gp().output_scale());
  for (int i : s.map().water_indices()) {
    ASSERT_EQ(field.mean_map()[i], 0.0);
    ASSERT_DOUBLE_EQ(field.std_map()[i], prior_std);
  }
  for (const AgentState& a : field.agents()) EXPECT_FALSE(a.sampled_last);
  const std::vector<Cell> starts = {field.agents()[0].position, field.agents()[1].position};
  pending[0] = 0.25;
  pending[1] = 0.5;
  field.AddStartReadings({0, 1});
  EXPECT_EQ(field.t(), 0);
  EXPECT_EQ(field.gp().num_samples(), 2);
  EXPECT_EQ(field.agents()[0].position, starts[0]);
  EXPECT_TRUE(field.agents()[1].sampled_last);
  EXPECT_EQ(field.agents()[1].last_reading, 0.5);
  EXPECT_LT(field.std_map()[s.map().index(starts[0])], prior_std);
  for (int i = 0; i < 3; ++i) {
    field.Retire(i);
    EXPECT_FALSE(field.done());
  }
  EXPECT_FALSE(field.agents()[0].active);
  field.Retire(3);
  EXPECT_TRUE(field.done());
}

// A vehicle that joins a field episode midway: it is the last agent, with its SD's
// knowledge value and its own budget; it took no part in the step the fleet is at; it moves
// and samples from the next step on, past the GP capacity the first fleet was given.
TEST(Episode, AVehicleJoinsMidwayAndSamplesFromTheNextStep) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  EnvironmentConfig config;
  config.fleet.sensor_sds = {0.05};
  config.fleet.deployment = Deployment::kAssigned;  // the map's first deployment cell
  config.fleet.budget = 40;
  const Scenario s = MakeScenario(config, map.take());
  std::vector<std::optional<double>> pending(1, 0.5);
  Episode field(s, 0, Reported(pending));
  const int first_capacity = field.gp().capacity();
  RandomWalker walker;
  walker.Reset(field);
  auto step = [&] {
    std::vector<std::optional<Cell>> cells;
    const std::vector<int> actions = walker.Act(field);
    for (size_t i = 0; i < field.agents().size(); ++i)
      cells.push_back(actions[i] < 0 ? std::nullopt
                                     : std::optional<Cell>(ActionDestination(
                                           field.agents()[i].position, actions[i], 2)));
    field.StepTo(cells);
  };
  for (int k = 0; k < 5; ++k) step();
  // Where it joins: a water cell nobody is on.
  Cell start = s.map().water_cells()[s.map().water_cells().size() / 2];
  ASSERT_FALSE(start == field.agents()[0].position);
  const std::vector<double> mean_before = field.mean_map();
  const int index = field.AddAgent(start, 0.01);
  pending.push_back(0.75);
  walker.AgentJoined(field);
  EXPECT_EQ(index, 1);
  ASSERT_EQ(field.agents().size(), 2u);
  const AgentState& joined = field.agents()[1];
  EXPECT_EQ(joined.position, start);
  EXPECT_TRUE(joined.active);
  EXPECT_FALSE(joined.acted_last);
  EXPECT_EQ(joined.distance, 0.0);
  EXPECT_GT(joined.knowledge, field.agents()[0].knowledge);  // the better sensor
  EXPECT_EQ(field.mean_map(), mean_before);                  // it has read nothing yet
  EXPECT_GT(field.gp().capacity(), first_capacity);
  const int t = field.t();
  while (!field.done() && field.t() < t + 25) step();
  EXPECT_TRUE(field.agents()[1].acted_last || !field.agents()[1].active);
  EXPECT_GT(field.agents()[1].distance, 0.0);
  EXPECT_GT(field.gp().num_samples(), first_capacity);  // room made by AddAgent
  Observation o;
  field.Observe(1, o);  // the joined vehicle is observed like any other
  EXPECT_EQ(o.observer, field.agents()[1].position);
}

// Each planner makes the state of a vehicle that joins and keeps the others' as they were.
TEST(Episode, EveryHeuristicPlansForAVehicleThatJoined) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok());
  EnvironmentConfig config;
  config.fleet.full_action_mask = true;
  const Scenario s = MakeScenario(config, map.take());
  for (const char* name : {"random", "lawnmower", "pso"}) {
    Episode e(s, 1);
    Result<std::unique_ptr<Planner>> made = MakePlanner(name, s.config());
    ASSERT_TRUE(made.ok()) << made.message();
    std::unique_ptr<Planner> planner = made.take();
    planner->Reset(e);
    for (int k = 0; k < 3; ++k) e.Step(planner->Act(e));
    std::set<Cell> taken;
    for (const AgentState& a : e.agents()) taken.insert(a.position);
    Cell start = s.map().water_cells().front();
    for (const Cell& c : s.map().water_cells())
      if (!taken.count(c) && s.map().IsWater({c.row + 2, c.col + 2})) {
        start = c;
        break;
      }
    e.AddAgent(start, 0.03);
    planner->AgentJoined(e);
    for (int k = 0; k < 4 && !e.done(); ++k) {
      const std::vector<int> actions = planner->Act(e);
      ASSERT_EQ(actions.size(), 5u) << name;
      for (size_t i = 0; i < actions.size(); ++i) {
        if (e.agents()[i].active) {
          ASSERT_TRUE(e.SafeActions(i)[actions[i]]) << name << " agent " << i;
        }
      }
      e.Step(actions);
    }
    EXPECT_GT(e.agents()[4].distance, 0.0) << name;
  }
}

// gp.refit_every 0 (the default) is the map's choice: every step on the paper's lakes (their
// tables unchanged), every 10th on a fine grid; a number given is kept.
TEST(Scenario, TheRefitScheduleFollowsTheMapUnlessGiven) {
  EnvironmentConfig config;
  config.fleet.deployment = Deployment::kRandom;
  EXPECT_EQ(config.gp.refit_every, 0);
  EXPECT_EQ(MakeScenario(config, LoadBuiltinMap("ypacarai").take()).config().gp.refit_every, 1);
  EXPECT_EQ(MakeScenario(config, testing::OpenLake(80, 80)).config().gp.refit_every, 10);
  config.gp.refit_every = 3;
  EXPECT_EQ(MakeScenario(config, testing::OpenLake(80, 80)).config().gp.refit_every, 3);
}

}  // namespace
}  // namespace lakewatch
