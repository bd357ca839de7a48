// The "foveated-clock" network: the foveated network that also reads the share of the
// observer's distance budget left (q_network.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/foveated_view.h"
#include "rl/ddqn_learner.h"
#include "test_maps.h"
#include "test_networks.h"

namespace lakewatch {
namespace {

// A foveated observation with every view value `level` / 255.
CompactObservation View(uint8_t level, float sd, float budget_left) {
  CompactObservation o;
  o.view.assign(kFoveatedSize, level);
  o.sd = sd;
  o.budget_left = budget_left;
  return o;
}

TEST(ClockedNetwork, ItsValuesDependOnTheBudgetLeftAndTheFoveatedOnesDoNot) {
  const GridMap map = testing::OpenLake(16, 16);
  const CompactObservation early = View(60, 0.1f, 1.0f), late = View(60, 0.1f, 0.05f);
  const std::unique_ptr<DdqnLearner> clocked = testing::FreshNetwork("foveated-clock", map);
  const std::unique_ptr<DdqnLearner> plain = testing::FreshNetwork("foveated", map);
  EXPECT_NE(clocked->Q({&early})[0], clocked->Q({&late})[0]);
  EXPECT_EQ(plain->Q({&early})[0], plain->Q({&late})[0]);
  // One more input to the first 256-wide layer: 256 more weights.
  EXPECT_EQ(clocked->parameter_count(), plain->parameter_count() + 256);
}

TEST(ClockedNetwork, TheTargetReadsTheNextObservationsBudget) {
  const GridMap map = testing::OpenLake(16, 16);
  const std::unique_ptr<DdqnLearner> learner = testing::FreshNetwork("foveated-clock", map);
  Transition t;
  t.observation = View(60, 0.1f, 0.9f);
  t.next_observation = View(80, 0.1f, 0.3f);
  t.action = 3;
  t.reward = 2.0f;
  // y = r + gamma^n Q_target(o', argmax_a Q_online(o', a)) with o' at its own budget (0.3).
  const std::vector<QValues> online = learner->Q({&t.next_observation});
  const std::vector<QValues> target = learner->TargetQ({&t.next_observation});
  const double y = learner->Targets({t})[0];
  EXPECT_NEAR(y, 2.0 + 0.99 * target[0][ArgMax(online[0])], 1e-5);
  // The same transition with o' read at o's budget gives another target.
  Transition at_start = t;
  at_start.next_observation.budget_left = 0.9f;
  EXPECT_GT(std::abs(learner->Targets({at_start})[0] - y), 1e-7);
}

TEST(ClockedNetwork, ItsFileNamesTheInputAndAnotherNetworkIsRefusedByName) {
  const GridMap map = testing::OpenLake(16, 16), other = testing::OpenLake(30, 20);
  const std::unique_ptr<DdqnLearner> clocked = testing::FreshNetwork("foveated-clock", map);
  const std::string path = testing::TempPolicyPath("clock");
  const std::string first_line = testing::SavedHeaderLine(*clocked, path);
  EXPECT_EQ(first_line.rfind("lakewatch-ddqn v2 architecture=foveated-clock "
                             "input=foveated-25x15x15+budget parameters=",
                             0),
            0u)
      << first_line;
  const Result<PolicyHeader> header = ReadPolicyHeader(path);
  ASSERT_TRUE(header.ok()) << header.message();
  EXPECT_TRUE(header.value().map_agnostic);
  EXPECT_NE(header.value().input.find("budget left"), std::string::npos) << header.value().input;

  // Any map: loaded on another lake, the same values.
  Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, other);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const CompactObservation o = View(90, 0.2f, 0.4f);
  EXPECT_EQ(loaded.value()->Q({&o})[0], clocked->Q({&o})[0]);

  const std::unique_ptr<DdqnLearner> plain = testing::FreshNetwork("foveated", map);
  const Status refused = plain->Load(path);
  EXPECT_NE(refused.message().find("the policy's network is foveated-clock but this run's is "
                                   "foveated"),
            std::string::npos)
      << refused.message();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lakewatch
