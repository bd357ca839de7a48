// The policy that ships in policies/ddqn-ypacarai: it loads by default, and on
// held-out episodes it maps the lake better than the random walker (the strongest
// heuristic on RMSE). The full 100-episode comparison is in the README.
#include <gtest/gtest.h>

#include "core/json_file.h"
#include "core/map_library.h"
#include "evaluation/evaluation.h"
#include "rl/ddqn_learner.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"

namespace lakewatch {
namespace {

TEST(BundledPolicy, IsListedWithItsTrainingRecord) {
  const std::vector<PolicyInfo> all = ListPolicies();
  ASSERT_FALSE(all.empty()) << "nothing in " << PoliciesDirectory();
  Result<std::string> path = BundledPolicyPath();
  ASSERT_TRUE(path.ok()) << path.message();
  for (const char* file : {"config.json", "log.csv", "eval.csv"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(path.value()).parent_path() / file))
        << file;
  EXPECT_NE(BundledPolicyPath("no-such-policy").message().find("no bundled policy"),
            std::string::npos);
}

TEST(BundledPolicy, BeatsTheRandomWalkerOnHeldOutEpisodes) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok()) << map.message();
  Result<std::string> path = BundledPolicyPath();
  ASSERT_TRUE(path.ok()) << path.message();
  ConfigureTorchForCpu();
  Result<std::unique_ptr<DdqnLearner>> loaded =
      DdqnLearner::FromPolicyFile(path.value(), map.value());
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  std::shared_ptr<DdqnLearner> learner(loaded.take());

  Result<EvaluationSpec> suite =
      LoadEvaluationSuite(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/eval/ddqn-table4.json");
  ASSERT_TRUE(suite.ok()) << suite.message();
  EvaluationSpec spec = suite.take();
  spec.map = map.take();
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}};  // combination 1
  spec.planners = {"ddqn", "random"};
  spec.episodes = 40;
  spec.make_planner = PlannersWithDdqn(learner, 0.0);
  Result<EvaluationResult> r = RunEvaluation(spec);
  ASSERT_TRUE(r.ok()) << r.message();
  const GroupSummary& ddqn = r.value().groups[0];
  const GroupSummary& walker = r.value().groups[1];
  ASSERT_EQ(ddqn.planner, "ddqn");
  // Measured on these 40 episodes: RMSE 0.032 vs 0.037, peaks 0.065 vs 0.209;
  // the margins leave room for float noise, not for a policy that stopped working.
  EXPECT_LT(ddqn.metrics.at("rmse_100").mean, walker.metrics.at("rmse_100").mean);
  EXPECT_LT(ddqn.metrics.at("wrmse_peaks_100").mean,
            0.7 * walker.metrics.at("wrmse_peaks_100").mean);
}

}  // namespace
}  // namespace lakewatch
