#include "evaluation/paired_comparison.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/map_library.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"

namespace lakewatch {
namespace {

TEST(PairedOf, ByHand) {
  // d = {-0.02, -0.01, -0.05, +0.02}: mean -0.015, population SD 0.025,
  // CI95 = 1.96 * 0.025 / sqrt(4) = 0.0245, which holds 0.
  const PairedDifference p = PairedOf({0.10, 0.20, 0.30, 0.40}, {0.12, 0.21, 0.35, 0.38});
  EXPECT_EQ(p.episodes, 4);
  EXPECT_NEAR(p.difference.mean, -0.015, 1e-12);
  EXPECT_NEAR(p.difference.ci95, 0.0245, 1e-12);
  EXPECT_EQ(p.lower, 3);
  EXPECT_EQ(p.verdict, PairedVerdict::kUnresolved);
}

TEST(PairedOf, AShiftMuchLargerThanItsSpreadIsResolved) {
  // d = {-0.010, -0.012, -0.008, -0.010}: mean -0.010, SD sqrt(2e-6), CI95 0.0013859.
  const std::vector<double> b = {0.30, 0.05, 0.20, 0.12};
  const std::vector<double> a = {0.29, 0.038, 0.192, 0.11};
  const PairedDifference lower = PairedOf(a, b);
  EXPECT_NEAR(lower.difference.mean, -0.010, 1e-12);
  EXPECT_NEAR(lower.difference.ci95, 1.96 * std::sqrt(2e-6) / 2.0, 1e-12);
  EXPECT_EQ(lower.verdict, PairedVerdict::kLower);
  EXPECT_EQ(PairedOf(b, a).verdict, PairedVerdict::kHigher);
  EXPECT_STREQ(VerdictName(PairedOf(b, a).verdict), "higher");
}

GroupSummary Group(const std::string& planner, std::vector<double> rmse,
                   std::vector<double> peaks) {
  GroupSummary g;
  g.planner = planner;
  g.sds = {0.1, 0.2};
  g.episodes = static_cast<int>(rmse.size());
  g.per_episode["rmse_100"] = std::move(rmse);
  g.per_episode["wrmse_peaks_100"] = std::move(peaks);
  return g;
}

TEST(FirstAgainstEachOther, OneRowPerOtherPlannerAndMetric) {
  EvaluationResult r;
  r.planners = {"ddqn", "random", "pso"};
  r.sd_sets = {{0.1, 0.2}};
  r.groups = {Group("ddqn", {0.1, 0.2}, {0.3, 0.4}), Group("random", {0.2, 0.2}, {0.2, 0.2}),
              Group("pso", {0.1, 0.1}, {0.5, 0.5})};
  const std::vector<PairedDifference> rows = FirstAgainstEachOther(r).take();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].other, "random");
  EXPECT_EQ(rows[0].metric, "rmse_100");
  EXPECT_NEAR(rows[0].difference.mean, -0.05, 1e-12);  // (-0.1 + 0) / 2
  EXPECT_EQ(rows[0].lower, 1);
  EXPECT_EQ(rows[1].metric, "wrmse_peaks_100");
  EXPECT_NEAR(rows[1].difference.mean, 0.15, 1e-12);  // (0.1 + 0.2) / 2
  EXPECT_EQ(rows[2].other, "pso");
  EXPECT_NEAR(rows[2].difference.mean, 0.05, 1e-12);
  EXPECT_NEAR(rows[3].difference.mean, -0.15, 1e-12);
  EXPECT_EQ(rows[3].lower, 2);
  for (const PairedDifference& p : rows) EXPECT_EQ(p.planner, "ddqn");

  r.planners = {"ddqn"};
  r.groups.resize(1);
  EXPECT_TRUE(FirstAgainstEachOther(r).value().empty());
}

TEST(FirstAgainstEachOther, GroupsOfDifferentLengthsAreRefusedByName) {
  EvaluationResult r;
  r.planners = {"ddqn", "random"};
  r.sd_sets = {{0.1, 0.2}};
  r.groups = {Group("ddqn", {0.1, 0.2}, {0.3, 0.4}), Group("random", {0.2}, {0.2})};
  const Result<std::vector<PairedDifference>> rows = FirstAgainstEachOther(r);
  ASSERT_FALSE(rows.ok());
  EXPECT_EQ(rows.message(),
            "paired comparison: ddqn has 2 episodes of rmse_100 and random 1; pairs need the "
            "same episodes");
  EXPECT_EQ(ToJson(r)["paired_error"], rows.message());
  EXPECT_FALSE(ToJson(r).contains("paired"));
}

// A real run: the lawn mower against the random walker on the same Ypacarai episodes.
TEST(FirstAgainstEachOther, OnARealRunTheMeanOfDifferencesIsTheDifferenceOfMeans) {
  EvaluationSpec spec;
  spec.config.fleet.collisions_within_fleet = false;
  spec.config.fleet.max_collisions = 1000;
  spec.map = LoadBuiltinMap("ypacarai").take();
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}};
  spec.planners = {"lawnmower", "random"};
  spec.episodes = 8;
  spec.threads = 2;
  const EvaluationResult r = RunEvaluation(spec).take();
  const std::vector<PairedDifference> rows = FirstAgainstEachOther(r).take();
  ASSERT_EQ(rows.size(), 2u);
  for (const PairedDifference& p : rows) {
    const std::vector<double>& a = r.groups[0].per_episode.at(p.metric);
    const std::vector<double>& b = r.groups[1].per_episode.at(p.metric);
    ASSERT_EQ(a.size(), 8u);
    int lower = 0;
    for (size_t i = 0; i < a.size(); ++i) lower += a[i] < b[i];
    EXPECT_EQ(p.lower, lower) << p.metric;
    EXPECT_NEAR(p.difference.mean,
                r.groups[0].metrics.at(p.metric).mean - r.groups[1].metrics.at(p.metric).mean,
                1e-12)
        << p.metric;
    EXPECT_GT(p.difference.ci95, 0.0) << p.metric;
  }
  const std::string table = MarkdownTables(r);
  EXPECT_NE(table.find("Paired on the same episodes: d = lawnmower - other"), std::string::npos);
  EXPECT_NE(table.find("| [0.007, 0.020, 0.056, 0.091] | random | "), std::string::npos);
  const nlohmann::json j = ToJson(r);
  ASSERT_EQ(j["paired"].size(), 2u);
  EXPECT_EQ(j["paired"][0]["other"], "random");
  EXPECT_EQ(j["paired"][0]["metric"], "rmse_100");
  EXPECT_EQ(j["paired"][0]["lower"], rows[0].lower);
  EXPECT_EQ(j["paired"][1]["verdict"], VerdictName(rows[1].verdict));
}

}  // namespace
}  // namespace lakewatch
