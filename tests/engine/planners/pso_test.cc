#include "planners/pso.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(Pso, ScoresPointAlongTheVelocity) {
  const QValues south = Pso::Scores(1.5, 0.0);
  EXPECT_TRUE(std::isinf(south[0]));
  for (int a = 1; a < kActionCount; ++a) EXPECT_TRUE(std::isfinite(south[a]));
  // 1 / |dir - d|: the neighbours of S (SE, SW) score 1 / (2 sin(pi/8)).
  EXPECT_NEAR(south[1], 1.0 / (2 * std::sin(M_PI / 8)), 1e-12);
  EXPECT_NEAR(south[7], south[1], 1e-12);
  EXPECT_NEAR(south[4], 0.5, 1e-12);  // the opposite direction
  // SE: cos(pi/4) and 2/sqrt(8) differ in the last bit, so huge rather than infinite.
  const QValues se = Pso::Scores(2.0, 2.0);
  EXPECT_GT(se[1], 1e12);
  EXPECT_EQ(ArgMax(se), 1);
}

TEST(Pso, ZeroVelocityIsNanAndTakesTheFirstUnmaskedAction) {
  const QValues q = Pso::Scores(0.0, 0.0);
  for (double v : q) EXPECT_TRUE(std::isnan(v));
  // In the south-east corner S, SE, E and NE are blocked: the first unmasked action, N,
  // wins (numpy's argmax of NaNs is the first one).
  const GridMap map = testing::AsciiMap(R"(
    ~~~~~~
    ~~~~~~
    ~~~~~~
    ~~~~~~
    ~~~~~~
    ~~~~~#)");
  std::vector<QValues> scores = {q};
  EXPECT_EQ(ConsensusActions(map, {{4, 5}}, {true}, scores, 1)[0], 4);
  // Agents with no preference order last: the one with a preference decides first.
  std::vector<QValues> two = {q, Pso::Scores(0.0, -1.0)};  // agent 1 heads W
  const std::vector<int> a = ConsensusActions(map, {{2, 2}, {2, 4}}, {true, true}, two, 1);
  EXPECT_EQ(a[1], 6);
  EXPECT_EQ(a[0], 0);
}

// One PSO decision on an open lake episode; velocities stay within the limit.
void CheckVelocityLimit(PsoVelocity mode) {
  EnvironmentConfig c;
  c.fleet.deployment = Deployment::kRandom;
  c.planners.pso_velocity = mode;
  Result<Scenario> s = Scenario::Create(c, testing::OpenLake(40, 30));
  ASSERT_TRUE(s.ok()) << s.message();
  for (uint64_t ep = 0; ep < 5; ++ep) {
    Episode e(s.value(), ep);
    Pso pso(c.planners);
    pso.Reset(e);
    for (int t = 0; t < 10 && !e.done(); ++t) {
      const std::vector<int> actions = pso.Act(e);
      for (const Pso::Particle& p : pso.particles()) {
        if (mode == PsoVelocity::kPaper) {
          EXPECT_LE(std::abs(p.v[0]), 2.0 + 1e-12);
          EXPECT_LE(std::abs(p.v[1]), 2.0 + 1e-12);
        } else {
          EXPECT_LE(std::hypot(p.v[0], p.v[1]), 2.0 + 1e-12);
        }
      }
      for (size_t i = 0; i < actions.size(); ++i) {
        if (e.agents()[i].active) {
          EXPECT_TRUE(e.SafeActions(static_cast<int>(i))[actions[i]]);
        }
      }
      e.Step(actions);
    }
  }
}

TEST(Pso, PaperVelocityClipsEachComponent) { CheckVelocityLimit(PsoVelocity::kPaper); }
TEST(Pso, HeadVelocityRescalesTheNorm) { CheckVelocityLimit(PsoVelocity::kHead); }

TEST(Pso, PersonalBestFollowsTheBestReadingTiesIncluded) {
  EnvironmentConfig c;
  c.fleet.sensor_sds = {0.005};
  c.fleet.deployment = Deployment::kAssigned;
  c.fleet.deployment_cells = {{10, 10}};
  Result<Scenario> s = Scenario::Create(c, testing::OpenLake(30, 30));
  ASSERT_TRUE(s.ok());
  Episode e(s.value(), 0);
  Pso pso(c.planners);
  pso.Reset(e);
  pso.Act(e);
  EXPECT_EQ(pso.particles()[0].pbest, (Cell{10, 10}));
  EXPECT_DOUBLE_EQ(pso.particles()[0].pbest_value, e.agents()[0].last_reading);
}

}  // namespace
}  // namespace lakewatch
