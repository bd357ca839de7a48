// The policies that ship in policies/: the default ddqn (ddqn-any-lake, map-agnostic) loads
// on any map and, on held-out episodes, maps the lake better than every heuristic on the
// built-in maps and on hold-out lakes it never trained on; the Ypacarai specialist
// (ddqn-ypacarai) beats the random walker on its map. The 100-episode comparisons are in
// the README (experiments/tools/learned-planner).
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
  for (const char* name : {kBundledPolicy, "ddqn-ypacarai"}) {
    Result<std::string> path = BundledPolicyPath(name);
    ASSERT_TRUE(path.ok()) << path.message();
    for (const char* file : {"config.json", "log.csv", "eval.csv"})
      EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(path.value()).parent_path() / file))
          << name << " " << file;
  }
  // The default's folder holds its last stage; its recipe folder holds every config layer,
  // the first two stages' records and the two warm-start networks
  // (policies/ddqn-any-lake/README.md).
  const std::filesystem::path recipe =
      std::filesystem::path(PoliciesDirectory()) / kBundledPolicy / "recipe";
  for (const char* stage : {"stage1", "stage2"})
    for (const char* file : {"config.json", "log.csv", "eval.csv"})
      EXPECT_TRUE(std::filesystem::exists(recipe / stage / file)) << stage << "/" << file;
  for (const char* file :
       {"stage1/average.pt", "stage2/episode_4000.pt", "stage1.json", "stage2.json", "stage3.json",
        "stage3-c2-3.json", "sd-mix.json", "seed1.json", "views8.json", "munchausen.json",
        "munchausen-t0.1.json", "uncertainty-plane.json"})
    EXPECT_TRUE(std::filesystem::exists(recipe / file)) << file;
  for (const char* warm_start : {"stage1/average.pt", "stage2/episode_4000.pt"}) {
    Result<PolicyHeader> stage = ReadPolicyHeader((recipe / warm_start).string());
    EXPECT_TRUE(stage.ok()) << warm_start << ": " << stage.message();
  }
  Result<PolicyHeader> header = ReadPolicyHeader(BundledPolicyPath().value());
  ASSERT_TRUE(header.ok()) << header.message();
  EXPECT_TRUE(header.value().map_agnostic);
  EXPECT_NE(BundledPolicyPath("no-such-policy").message().find("no bundled policy"),
            std::string::npos);
}

// A short held-out comparison: `episodes` episodes of one fleet, ddqn and the heuristics.
struct Comparison {
  double ddqn_rmse = 0, ddqn_peaks = 0;
  double best_rmse = 1e9, best_peaks = 1e9;  // the best heuristic's mean on each metric
};
Comparison Compare(const std::string& policy, const std::string& suite_file, const std::string& map,
                   const std::vector<double>& sds, int episodes) {
  Comparison c;
  Result<GridMap> m = LoadBuiltinMap(map);
  EXPECT_TRUE(m.ok()) << m.message();
  if (!m.ok()) return c;
  ConfigureTorchForCpu();
  Result<std::unique_ptr<DdqnLearner>> loaded =
      DdqnLearner::FromPolicyFile(BundledPolicyPath(policy).value(), m.value());
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  if (!loaded.ok()) return c;
  Result<EvaluationSpec> suite =
      LoadEvaluationSuite(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/eval/" + suite_file);
  EXPECT_TRUE(suite.ok()) << suite.message();
  if (!suite.ok()) return c;
  EvaluationSpec spec = suite.take();
  spec.map = m.take();
  if (!sds.empty()) spec.sd_sets = {sds};
  spec.planners = {"ddqn", "random", "lawnmower", "pso"};
  spec.episodes = episodes;
  spec.make_planner = PlannersWithDdqn(std::shared_ptr<DdqnLearner>(loaded.take()), 0.0);
  Result<EvaluationResult> r = RunEvaluation(spec);
  EXPECT_TRUE(r.ok()) << r.message();
  if (!r.ok()) return c;
  for (const GroupSummary& g : r.value().groups) {
    const double rmse = g.metrics.at("rmse_100").mean, peaks = g.metrics.at("wrmse_peaks_100").mean;
    if (g.planner == "ddqn") {
      c.ddqn_rmse = rmse, c.ddqn_peaks = peaks;
    } else {
      c.best_rmse = std::min(c.best_rmse, rmse), c.best_peaks = std::min(c.best_peaks, peaks);
    }
  }
  return c;
}

const std::vector<double> kCombination1 = {0.007, 0.020, 0.056, 0.091};

// The margins are fractions of the best heuristic's mean: RMSE below 0.8x, weighted peak
// RMSE below 0.7x. Over these 30 episodes the default policy measures RMSE 0.61x and peaks
// 0.52x on Ypacarai (combination 1), 0.59x and 0.67x on A Coruna, 0.51x and 0.38x on the
// arms lake (over 100 held-out episodes: 0.58x / 0.41x, 0.53x / 0.46x, 0.54x / 0.33x); R2
// alone (no uncertainty term) measured 0.76x / 0.82x on Ypacarai and an untrained network is
// 2-4x worse than the random walker, so a policy that stopped planning fails.
TEST(BundledPolicy, DefaultBeatsEveryHeuristicOnYpacarai) {
  const Comparison c = Compare(kBundledPolicy, "ddqn-heldout.json", "ypacarai", kCombination1, 30);
  EXPECT_LT(c.ddqn_rmse, 0.8 * c.best_rmse);
  EXPECT_LT(c.ddqn_peaks, 0.7 * c.best_peaks);
}

TEST(BundledPolicy, DefaultBeatsEveryHeuristicOnACoruna) {
  const Comparison c =
      Compare(kBundledPolicy, "acoruna-ddqn.json", "acoruna", {0.008, 0.170, 0.030, 0.095}, 30);
  EXPECT_LT(c.ddqn_rmse, 0.8 * c.best_rmse);
  EXPECT_LT(c.ddqn_peaks, 0.7 * c.best_peaks);
}

TEST(BundledPolicy, DefaultBeatsEveryHeuristicOnAHoldOutLake) {
  const Comparison c =
      Compare(kBundledPolicy, "holdout-lakes.json", "holdout-arms", kCombination1, 30);
  EXPECT_LT(c.ddqn_rmse, 0.8 * c.best_rmse);
  EXPECT_LT(c.ddqn_peaks, 0.7 * c.best_peaks);
}

// On the small pond, where the random walker's straight runs cover 171 cells many times over
// in the budget, the policy beats it on both metrics thanks to the revisit mask
// (planners.ddqn.revisit_steps; without it, RMSE 1.26x over these 30 episodes: vehicles
// circling 4-move loops). Over these 30 episodes 0.97x and 0.76x (over 100: 0.93x, 0.67x).
TEST(BundledPolicy, DefaultBeatsEveryHeuristicOnTheSmallPond) {
  const Comparison c =
      Compare(kBundledPolicy, "holdout-lakes.json", "holdout-pond", kCombination1, 30);
  EXPECT_LT(c.ddqn_rmse, c.best_rmse);
  EXPECT_LT(c.ddqn_peaks, 0.85 * c.best_peaks);
}

TEST(BundledPolicy, YpacaraiSpecialistBeatsTheRandomWalker) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  ASSERT_TRUE(map.ok()) << map.message();
  Result<std::string> path = BundledPolicyPath("ddqn-ypacarai");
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
  spec.sd_sets = {kCombination1};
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
