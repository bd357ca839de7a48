#include "evaluation/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/map_library.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"

namespace lakewatch {
namespace {

// The paper-era heuristic settings of docs/implementation-notes.md §11
// (configs/eval/paper-table4.json).
EnvironmentConfig PaperEra() {
  EnvironmentConfig c;
  c.fleet.deployment = Deployment::kFixed;
  c.fleet.deployment_cells = {{46, 28}, {46, 31}, {49, 28}, {49, 31}};
  c.fleet.collisions_within_fleet = false;
  c.fleet.max_collisions = 1000;
  c.planners.random_walker_shared_seed = true;
  c.planners.random_walker_carry_direction = true;
  c.planners.pso_carry_velocity = true;
  return c;
}

EvaluationSpec SmallSpec(int threads) {
  EvaluationSpec spec;
  spec.config = PaperEra();
  spec.map = LoadBuiltinMap("ypacarai").take();
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}, {0.2, 0.3}};
  spec.planners = {"random", "lawnmower", "pso"};
  spec.episodes = 3;
  spec.threads = threads;
  return spec;
}

// With and without planners that carry state from one episode to the next.
class ThreadCount : public ::testing::TestWithParam<bool> {};

TEST_P(ThreadCount, ResultsDoNotDependOnIt) {
  EvaluationSpec spec1 = SmallSpec(1), spec2 = SmallSpec(2);
  for (EvaluationSpec* spec : {&spec1, &spec2}) {
    spec->config.planners.random_walker_carry_direction = GetParam();
    spec->config.planners.pso_carry_velocity = GetParam();
  }
  const EvaluationResult one = RunEvaluation(spec1).take();
  const EvaluationResult two = RunEvaluation(spec2).take();
  ASSERT_EQ(one.episodes.size(), 2u * 3u * 3u);
  ASSERT_EQ(one.episodes.size(), two.episodes.size());
  for (size_t i = 0; i < one.episodes.size(); ++i) {
    const EpisodeOutcome &a = one.episodes[i], &b = two.episodes[i];
    EXPECT_EQ(a.set, b.set);
    EXPECT_EQ(a.planner, b.planner);
    EXPECT_EQ(a.episode, b.episode);
    ASSERT_EQ(a.metrics.size(), b.metrics.size());
    for (size_t t = 0; t < a.metrics.size(); ++t) {
      EXPECT_EQ(a.metrics[t].rmse, b.metrics[t].rmse);
      EXPECT_EQ(a.metrics[t].wrmse_peaks, b.metrics[t].wrmse_peaks);
    }
    EXPECT_EQ(a.accumulated_reward, b.accumulated_reward);
  }
  for (size_t g = 0; g < one.groups.size(); ++g)
    for (const auto& [name, m] : one.groups[g].metrics) {
      EXPECT_EQ(m.mean, two.groups[g].metrics.at(name).mean) << name;
      EXPECT_EQ(m.ci95, two.groups[g].metrics.at(name).ci95) << name;
    }
}
INSTANTIATE_TEST_SUITE_P(CarryState, ThreadCount, ::testing::Bool());

TEST(Evaluation, CarriedStateChangesOnlyLaterEpisodes) {
  EvaluationSpec fresh = SmallSpec(2), carried = SmallSpec(2);
  fresh.config.planners.pso_carry_velocity = false;
  fresh.config.planners.random_walker_carry_direction = false;
  const EvaluationResult a = RunEvaluation(fresh).take(), b = RunEvaluation(carried).take();
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    if (a.planners[a.episodes[i].planner] == "lawnmower") continue;  // carries nothing
    // The first episode starts from the same (empty) state either way.
    if (a.episodes[i].episode == 0) {
      EXPECT_TRUE(a.episodes[i].metrics == b.episodes[i].metrics) << i;
    }
  }
  bool any_differs = false;
  for (size_t i = 0; i < a.episodes.size(); ++i)
    any_differs |= a.episodes[i].metrics.back().rmse != b.episodes[i].metrics.back().rmse;
  EXPECT_TRUE(any_differs);
}

TEST(Evaluation, EveryPlannerSeesTheSameGroundTruthsAndDeployments) {
  const EvaluationResult r = RunEvaluation(SmallSpec(2)).take();
  // Step 0 (ground truth, deployment, first readings, first fit) is the planner's no business.
  for (const EpisodeOutcome& a : r.episodes)
    for (const EpisodeOutcome& b : r.episodes)
      if (a.set == b.set && a.episode == b.episode) {
        EXPECT_EQ(a.metrics[0].rmse, b.metrics[0].rmse);
        EXPECT_EQ(a.metrics[0].r2, b.metrics[0].r2);
      }
}

TEST(Evaluation, JsonFollowsItsSchema) {
  EvaluationSpec spec = SmallSpec(2);
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}};
  spec.episodes = 5;
  const nlohmann::json j = ToJson(RunEvaluation(spec).take());
  ASSERT_TRUE(j["config"].is_object());
  EXPECT_EQ(j["config"]["fleet"]["max_collisions"], 1000);
  ASSERT_EQ(j["results"].size(), 3u);
  for (const nlohmann::json& r : j["results"]) {
    EXPECT_TRUE(r["planner"].is_string());
    EXPECT_EQ(r["sds"].size(), 4u);
    EXPECT_EQ(r["episodes"], 5);
    for (const char* key :
         {"rmse_33", "rmse_66", "rmse_100", "wrmse_peaks_33", "wrmse_peaks_66", "wrmse_peaks_100",
          "mse_100", "wmse_peaks_100", "r2_100", "crmse", "cmse"}) {
      ASSERT_TRUE(r["metrics"].contains(key)) << key;
      EXPECT_TRUE(r["metrics"][key]["mean"].is_number()) << key;
      EXPECT_GE(r["metrics"][key]["ci95"].get<double>(), 0.0) << key;
    }
    // MSE is RMSE squared per episode, so its mean is at least the squared mean RMSE.
    EXPECT_GE(r["metrics"]["mse_100"]["mean"].get<double>() + 1e-15,
              std::pow(r["metrics"]["rmse_100"]["mean"].get<double>(), 2));
    for (const char* key : {"steps_mean", "land_collisions_mean", "samples_mean", "step_ms_median"})
      EXPECT_TRUE(r[key].is_number()) << key;
    EXPECT_GE(r["steps_mean"].get<double>(), 36.0);
    EXPECT_LE(r["steps_mean"].get<double>(), 51.0);
  }
  EXPECT_EQ(j["results"][0]["land_collisions_mean"], 0.0);  // the random walker never hits land
}

TEST(Evaluation, CsvHasOneRowPerStep) {
  EvaluationSpec spec = SmallSpec(2);
  spec.episodes = 2;
  const EvaluationResult r = RunEvaluation(spec).take();
  size_t rows = 0;
  for (const EpisodeOutcome& e : r.episodes) rows += e.metrics.size();
  const std::string csv = PerStepCsv(r);
  EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), rows + 1);
  EXPECT_EQ(csv.rfind("planner,sds,episode,step,", 0), 0u);
}

TEST(Evaluation, FullActionMaskKeepsTheLawnMowerOffLand) {
  EvaluationSpec spec = SmallSpec(2);
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}};
  spec.planners = {"lawnmower"};
  spec.episodes = 10;
  // As the reference: no mask, so it drives into land at corners (docs/implementation-notes.md
  // §10: 2.9 per episode).
  const double raw = RunEvaluation(spec).take().groups[0].land_collisions_mean;
  EXPECT_GT(raw, 1.0);
  EXPECT_LT(raw, 5.0);
  spec.config.fleet.full_action_mask = true;
  EXPECT_EQ(RunEvaluation(spec).take().groups[0].land_collisions_mean, 0.0);
}

TEST(Evaluation, CancelStopsBeforeTheNextEpisode) {
  EvaluationSpec spec = SmallSpec(1);
  std::atomic<bool> cancel{false};
  spec.cancel = &cancel;
  int seen = 0;
  // Cancelled from the progress callback after the second episode: no third one runs.
  Result<EvaluationResult> r = RunEvaluation(spec, [&](int done, int) {
    seen = done;
    if (done == 2) cancel = true;
  });
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "evaluate: stopped");
  EXPECT_EQ(seen, 2);
}

TEST(Evaluation, BadSpecsAreRefusedUpFront) {
  EvaluationSpec spec = SmallSpec(1);
  spec.planners = {"random", "oracle"};
  EXPECT_NE(RunEvaluation(spec).message().find("planner \"oracle\": unknown"), std::string::npos);
  spec = SmallSpec(1);
  spec.sd_sets = {{0.1, 0.2}, {0.1, 0.9}};
  EXPECT_EQ(RunEvaluation(spec).message().rfind("fleet 2: fleet.sensor_sds[1]", 0), 0u);
}

TEST(Evaluation, ShippedTable4SuiteHoldsThePaperEraSettings) {
  Result<EvaluationSpec> suite =
      LoadEvaluationSuite(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/eval/paper-table4.json");
  ASSERT_TRUE(suite.ok()) << suite.message();
  const EvaluationSpec& s = suite.value();
  EXPECT_EQ(s.sd_sets.size(), 3u);
  EXPECT_EQ(s.sd_sets[1], (std::vector<double>{0.213, 0.381, 0.130, 0.197}));
  EXPECT_EQ(s.planners, (std::vector<std::string>{"random", "lawnmower", "pso"}));
  EXPECT_EQ(s.episodes, 100);
  EXPECT_EQ(s.config.seed, 3u);
  EXPECT_EQ(s.config.fleet.deployment, Deployment::kFixed);
  EXPECT_FALSE(s.config.fleet.collisions_within_fleet);
  EXPECT_EQ(s.config.fleet.max_collisions, 1000);
  EXPECT_TRUE(s.config.planners.random_walker_shared_seed);
  EXPECT_EQ(s.config.planners.pso_velocity, PsoVelocity::kPaper);
  EvaluationSpec spec;
  EXPECT_EQ(ApplyEvaluationSection(nlohmann::json::parse(R"({"episodez": 3})"), spec).message(),
            "evaluation.episodez: unknown key");
}

// A smaller version of the Table 4 comparison (the full one is in the README): on the
// reference grid, 20 episodes of combination 1, each heuristic's RMSE and weighted peak
// RMSE at 100% lie within the combined 95% interval of the paper's row.
TEST(Evaluation, SmallTable4MatchesThePaper) {
  const std::string grid = std::string(LAKEWATCH_SHARED_DIR) + "/reference/maps/ypacarai_58x38.csv";
  if (!std::filesystem::exists(grid)) GTEST_SKIP() << "no " << grid;
  EvaluationSpec spec;
  spec.config = PaperEra();
  spec.map = LoadMapFile(grid).take();
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}};
  spec.planners = {"random", "lawnmower", "pso"};
  spec.episodes = 20;
  const EvaluationResult r = RunEvaluation(spec).take();
  struct Row {
    double rmse, rmse_ci, peaks, peaks_ci;
  };
  const Row paper[3] = {{0.0393, 0.0044, 0.2051, 0.0381},   // RWPP
                        {0.0637, 0.0078, 0.3404, 0.0570},   // LMPP
                        {0.0707, 0.0070, 0.2241, 0.0657}};  // PSO
  for (int p = 0; p < 3; ++p) {
    const MeanCi rmse = r.groups[p].metrics.at("rmse_100");
    const MeanCi peaks = r.groups[p].metrics.at("wrmse_peaks_100");
    EXPECT_LE(std::abs(rmse.mean - paper[p].rmse), std::hypot(rmse.ci95, paper[p].rmse_ci))
        << r.groups[p].planner << " RMSE " << rmse.mean;
    EXPECT_LE(std::abs(peaks.mean - paper[p].peaks), std::hypot(peaks.ci95, paper[p].peaks_ci))
        << r.groups[p].planner << " peak RMSE " << peaks.mean;
  }
}

}  // namespace
}  // namespace lakewatch
