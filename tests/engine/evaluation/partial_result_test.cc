#include "evaluation/partial_result.h"

#include <gtest/gtest.h>

#include "core/map_library.h"
#include "core/sweep_grid_json.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"

namespace lakewatch {
namespace {

EvaluationSpec Spec() {
  EvaluationSpec spec;
  spec.config.fleet.collisions_within_fleet = false;
  spec.config.planners.random_walker_carry_direction = true;  // whole-group units too
  spec.config.planners.pso_carry_velocity = true;
  spec.map = LoadBuiltinMap("ypacarai").take();
  spec.sd_sets = {{0.007, 0.020, 0.056, 0.091}, {0.2, 0.3}};
  spec.planners = {"random", "lawnmower", "pso"};
  spec.episodes = 3;
  spec.threads = 2;
  return spec;
}

// Runs the spec as N shards, each through its JSON file form, and merges them.
std::vector<NamedPartial> Shards(int n) {
  std::vector<NamedPartial> parts;
  for (int i = 0; i < n; ++i) {
    EvaluationSpec spec = Spec();
    spec.shard_index = i;
    spec.shard_count = n;
    const nlohmann::json j = PartialToJson(RunEvaluation(spec).take());
    parts.push_back({"part" + std::to_string(i) + ".json", nlohmann::json::parse(j.dump())});
  }
  return parts;
}

class ShardCount : public ::testing::TestWithParam<int> {};

TEST_P(ShardCount, MergedShardsEqualTheUnshardedRun) {
  const EvaluationResult whole = RunEvaluation(Spec()).take();
  Result<EvaluationResult> merged = MergePartials(Shards(GetParam()));
  ASSERT_TRUE(merged.ok()) << merged.message();
  const EvaluationResult& m = merged.value();
  ASSERT_EQ(m.episodes.size(), whole.episodes.size());
  for (size_t i = 0; i < whole.episodes.size(); ++i) {
    const EpisodeOutcome &a = whole.episodes[i], &b = m.episodes[i];
    EXPECT_EQ(a.set, b.set);
    EXPECT_EQ(a.planner, b.planner);
    EXPECT_EQ(a.episode, b.episode);
    ASSERT_EQ(a.metrics.size(), b.metrics.size());
    for (size_t t = 0; t < a.metrics.size(); ++t) EXPECT_EQ(a.metrics[t], b.metrics[t]);
    EXPECT_EQ(a.mean_rewards, b.mean_rewards);
    EXPECT_EQ(a.accumulated_reward, b.accumulated_reward);
  }
  ASSERT_EQ(m.groups.size(), whole.groups.size());
  for (size_t g = 0; g < whole.groups.size(); ++g) {
    for (const auto& [name, v] : whole.groups[g].metrics) {
      EXPECT_EQ(m.groups[g].metrics.at(name).mean, v.mean) << name;
      EXPECT_EQ(m.groups[g].metrics.at(name).ci95, v.ci95) << name;
    }
    EXPECT_EQ(m.groups[g].per_episode, whole.groups[g].per_episode);
  }
  // The tables are the same text, row for row.
  EXPECT_EQ(MarkdownTables(m), MarkdownTables(whole));
}
INSTANTIATE_TEST_SUITE_P(Merge, ShardCount, ::testing::Values(1, 3, 7));

TEST(MergePartials, MissingDuplicatedAndForeignPartsAreRefusedByName) {
  std::vector<NamedPartial> parts = Shards(3);
  std::vector<NamedPartial> missing = {parts[0], parts[2]};
  EXPECT_EQ(MergePartials(missing).message(), "merge: missing shard(s) 1 of 3");
  std::vector<NamedPartial> twice = {parts[0], parts[1], parts[1], parts[2]};
  twice[2].name = "copy.json";
  EXPECT_EQ(MergePartials(twice).message(),
            "merge: shard 1 of 3 is given twice: part1.json and copy.json");
  std::vector<NamedPartial> foreign = parts;
  foreign[1].json["run"]["episodes"] = 4;
  EXPECT_NE(MergePartials(foreign).message().find("part1.json: a part of another run"),
            std::string::npos);
  std::vector<NamedPartial> other_count = parts;
  other_count[2].json["shard"]["count"] = 4;
  EXPECT_NE(MergePartials(other_count).message().find("part2.json: shard 2 of 4"),
            std::string::npos);
  EXPECT_NE(MergePartials({{"x.json", nlohmann::json::object()}})
                .message()
                .find("x.json: not a partial evaluation result"),
            std::string::npos);
  EvaluationSpec bad = Spec();
  bad.shard_index = 3;
  bad.shard_count = 3;
  EXPECT_EQ(RunEvaluation(bad).message(), "evaluate: shard 3 of 3 does not exist");
}

TEST(Sweep, ExpandsTheGridInOrderOverTheBase) {
  const nlohmann::json sweep = {{"base", {{"seed", 3}, {"evaluation", {{"episodes", 2}}}}},
                                {"grid", {{"reward.c3", {25, 100}}, {"seed", {1, 2, 3}}}}};
  Result<std::vector<SweepPoint>> points = ExpandSweep(sweep);
  ASSERT_TRUE(points.ok()) << points.message() << " " << sweep.dump();
  ASSERT_EQ(points.value().size(), 6u);
  // Keys in sorted order, the last varying fastest.
  EXPECT_EQ(SettingsToJson(points.value()[0].settings),
            (nlohmann::json{{"reward.c3", 25}, {"seed", 1}}));
  EXPECT_EQ(SettingsToJson(points.value()[1].settings),
            (nlohmann::json{{"reward.c3", 25}, {"seed", 2}}));
  EXPECT_EQ(SettingsToJson(points.value()[5].settings),
            (nlohmann::json{{"reward.c3", 100}, {"seed", 3}}));
  EXPECT_EQ(points.value()[5].spec.config.reward.c3, 100);
  EXPECT_EQ(points.value()[5].spec.episodes, 2);  // the base stays
  EXPECT_FALSE(ExpandSweep({{"base", nlohmann::json::object()}}).ok());
  EXPECT_NE(ExpandSweep(
                {{"base", nlohmann::json::object()}, {"grid", {{"seed", nlohmann::json::array()}}}})
                .message()
                .find("sweep.grid.seed"),
            std::string::npos);
  // A point that is not a valid suite is named.
  EXPECT_NE(ExpandSweep({{"base", nlohmann::json::object()}, {"grid", {{"reward.c9", {1}}}}})
                .message()
                .find("sweep point {\"reward.c9\":1}"),
            std::string::npos);
}

TEST(Sweep, UnitsNumberedAcrossRunsSplitThemExactly) {
  // Two runs numbered one after the other: every unit lands in exactly one of 3 shards.
  EvaluationSpec a = Spec(), b = Spec();
  b.config.seed = 11;
  const int64_t units_a = WorkUnits(a).value();
  EXPECT_EQ(units_a, 2 * (1 + 3 + 1));  // per fleet: walker (carried) 1, lawn mower 3, PSO 1
  size_t episodes = 0;
  for (int i = 0; i < 3; ++i) {
    for (EvaluationSpec* s : {&a, &b}) {
      EvaluationSpec part = *s;
      part.shard_index = i;
      part.shard_count = 3;
      part.shard_offset = s == &b ? units_a : 0;
      episodes += RunEvaluation(part).value().episodes.size();
    }
  }
  EXPECT_EQ(episodes, 2u * 2u * 3u * 3u);  // 2 runs x 2 fleets x 3 planners x 3 episodes
}

}  // namespace
}  // namespace lakewatch
