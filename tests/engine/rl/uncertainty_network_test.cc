// The "foveated-sigma" network: the foveated network that also reads the GP's uncertainty
// (observation.h, channel 5), and its start from a foveated network (DdqnLearner::InitFrom).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/foveated_view.h"
#include "core/scenario.h"
#include "rl/ddqn_learner.h"
#include "rl/ddqn_planner.h"
#include "test_maps.h"
#include "test_networks.h"

namespace lakewatch {
namespace {

// A foveated view of five channels with varied values, and the same with an uncertainty
// plane of value `uncertainty` inserted after each level's five channels.
struct Views {
  CompactObservation five, six;
};
Views MakeViews(uint8_t uncertainty) {
  constexpr int kPlane = kFoveatedWindow * kFoveatedWindow;
  Views v;
  v.five.sd = v.six.sd = 0.05f;
  for (int level = 0; level < kFoveatedLevels; ++level)
    for (int ch = 0; ch < 6; ++ch)
      for (int k = 0; k < kPlane; ++k) {
        const uint8_t value =
            ch == 5 ? uncertainty : static_cast<uint8_t>((level * 37 + ch * 11 + k * 7) % 256);
        if (ch < 5) v.five.view.push_back(value);
        v.six.view.push_back(value);
      }
  return v;
}

TEST(UncertaintyNetwork, ItReadsThirtyPlanesAndItsValuesDependOnTheUncertainty) {
  const GridMap map = testing::OpenLake(16, 16);
  const std::unique_ptr<DdqnLearner> sigma = testing::FreshNetwork("foveated-sigma", map);
  const std::unique_ptr<DdqnLearner> plain = testing::FreshNetwork("foveated", map);
  EXPECT_EQ(sigma->config().network.observation_channels(), 6);
  // conv1 takes 5 more planes: 32 filters x 5 x 3 x 3 more weights.
  EXPECT_EQ(sigma->parameter_count(), plain->parameter_count() + 32 * 5 * 9);
  const Views low = MakeViews(10), high = MakeViews(240);
  EXPECT_NE(sigma->Q({&low.six})[0], sigma->Q({&high.six})[0]);
}

TEST(UncertaintyNetwork, AFoveatedNetworkStartsItWithTheSameValuesWhateverTheUncertainty) {
  const GridMap map = testing::OpenLake(16, 16);
  const std::unique_ptr<DdqnLearner> plain = testing::FreshNetwork("foveated", map, 7);
  const std::string path = testing::TempPolicyPath("plain");
  ASSERT_FALSE(testing::SavedHeaderLine(*plain, path).empty());
  const Result<PolicyHeader> header = ReadPolicyHeader(path);
  ASSERT_TRUE(header.ok()) << header.message();

  const std::unique_ptr<DdqnLearner> sigma = testing::FreshNetwork("foveated-sigma", map, 8);
  EXPECT_TRUE(DdqnLearner::Widens(header.value(), sigma->config().network));
  EXPECT_FALSE(DdqnLearner::Widens(header.value(), plain->config().network));
  ASSERT_TRUE(sigma->InitFrom(path).ok());
  for (uint8_t u : {0, 90, 255}) {
    const Views v = MakeViews(u);
    const QValues want = plain->Q({&v.five})[0], online = sigma->Q({&v.six})[0],
                  target = sigma->TargetQ({&v.six})[0];
    for (int a = 0; a < kActionCount; ++a) {
      EXPECT_NEAR(online[a], want[a], 1e-5) << "uncertainty " << int(u) << " action " << a;
      EXPECT_NEAR(target[a], want[a], 1e-5) << "uncertainty " << int(u) << " action " << a;
    }
  }
  // A plain Load refuses it by name: widening is for the start of a run only.
  const std::unique_ptr<DdqnLearner> other = testing::FreshNetwork("foveated-sigma", map);
  const Status refused = other->Load(path);
  EXPECT_NE(refused.message().find("the policy's network is foveated but this run's is "
                                   "foveated-sigma"),
            std::string::npos)
      << refused.message();
  std::filesystem::remove(path);
}

TEST(UncertaintyNetwork, ItsFileNamesTheInputAndItPlansAMissionOnAnyLake) {
  const GridMap map = testing::OpenLake(16, 16), other = testing::OpenLake(30, 20);
  const std::unique_ptr<DdqnLearner> sigma = testing::FreshNetwork("foveated-sigma", map);
  const std::string path = testing::TempPolicyPath("sigma");
  const std::string first_line = testing::SavedHeaderLine(*sigma, path);
  EXPECT_EQ(first_line.rfind("lakewatch-ddqn v2 architecture=foveated-sigma "
                             "input=foveated-30x15x15 parameters=",
                             0),
            0u)
      << first_line;
  const Result<PolicyHeader> header = ReadPolicyHeader(path);
  ASSERT_TRUE(header.ok()) << header.message();
  EXPECT_TRUE(header.value().map_agnostic);
  EXPECT_NE(header.value().input.find("uncertainty"), std::string::npos) << header.value().input;

  // Planned on another lake, each step's actions are the network's on six-channel
  // observations of that lake.
  Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, other);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  std::shared_ptr<DdqnLearner> network(loaded.take());
  EnvironmentConfig config;
  config.seed = 3;
  config.fleet.deployment = Deployment::kRandom;
  Result<Scenario> scenario = Scenario::Create(config, other);
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  Episode episode(scenario.value(), 0);
  int steps = 0;
  while (!episode.done()) {
    std::vector<QValues> q(episode.agents().size());
    for (size_t i = 0; i < q.size(); ++i) {
      q[i].fill(0.0);
      if (!episode.agents()[i].active) continue;
      Observation o;
      episode.Observe(static_cast<int>(i), o, KnowledgeChannel::kKnowledge, true);
      q[i] = network->Q({&o})[0];
    }
    const std::vector<int> by_hand = MaskedActions(episode, q, /*no_go_back=*/true);
    Rng rng(1);
    const std::vector<int> planned =
        MaskedDdqnActions(episode, {network.get()}, false, rng, GridSymmetries(1));
    ASSERT_EQ(planned, by_hand) << "step " << steps;
    episode.Step(planned);
    ++steps;
  }
  EXPECT_GT(steps, 10);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lakewatch
