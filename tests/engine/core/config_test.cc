#include "core/config.h"

#include <gtest/gtest.h>

#include "core/config_json.h"

namespace lakewatch {
namespace {

using nlohmann::json;

Status Apply(const std::string& text, EnvironmentConfig& c) {
  return ApplyJson(json::parse(text), c);
}

TEST(Config, DefaultsAreTheReferenceValues) {
  EnvironmentConfig c;
  EXPECT_TRUE(Validate(c).ok());
  EXPECT_EQ(c.fleet.movement_length, 2);
  EXPECT_DOUBLE_EQ(c.fleet.budget, 100.0);
  EXPECT_EQ(c.fleet.influence_radius, 6);
  EXPECT_DOUBLE_EQ(c.gp.length_scale_init, 5.0);
  EXPECT_DOUBLE_EQ(c.gp.length_scale_min, 0.1);
  EXPECT_DOUBLE_EQ(c.gp.length_scale_max, 20.0);
  EXPECT_DOUBLE_EQ(c.fleet.sd_min, 0.005);
  EXPECT_DOUBLE_EQ(c.fleet.sd_max, 0.5);
  EXPECT_DOUBLE_EQ(c.reward.c1, 10.0);
  EXPECT_DOUBLE_EQ(c.reward.c2, 0.0);
  EXPECT_DOUBLE_EQ(c.reward.c3, 100.0);
  EXPECT_EQ(c.max_steps(), 51);
  EXPECT_EQ(c.num_agents(), 4);
}

TEST(Config, UnknownKeysAreRejectedByPath) {
  EnvironmentConfig c;
  Status st = Apply(R"({"gp": {"lenght_scale_init": 3}})", c);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "gp.lenght_scale_init: unknown key");
  st = Apply(R"({"budgett": 3})", c);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "budgett: unknown key");
}

TEST(Config, OutOfRangeAndBadTypesNameTheKey) {
  struct Case {
    const char* json;
    const char* message_start;
  };
  const Case cases[] = {
      {R"({"fleet": {"budget": -1}})", "fleet.budget: -1 is outside"},
      {R"({"gp": {"length_scale_init": 30}})", "gp.length_scale_init: 30 is outside"},
      {R"({"fleet": {"movement_length": 2.5}})", "fleet.movement_length: expected an integer"},
      {R"({"reward": {"share_weights": "equal"}})",
       "reward.share_weights: \"equal\" is not one of"},
      {R"({"fleet": {"sensor_sds": [0.1, 0.9]}})", "fleet.sensor_sds[1]: 0.9 is outside"},
      {R"({"fleet": {"sensor_sds": [0.1, 0.2], "num_agents": 3}})",
       "fleet.num_agents: 3 does not match"},
      {R"({"observation": {"channel": 3}})", "observation.channel: expected one of"},
      {R"({"ground_truth": {"c_range": [2, 1]}})", "ground_truth.c_range: needs 0 < lo <= hi"},
      {R"({"fleet": {"deployment_cells": [[1, 2, 3]]}})", "fleet.deployment_cells[0]: expected"},
      {R"({"seed": -3})", "seed: expected a non-negative integer"},
      {R"({"reward": {"c2_sd_cutoff": -0.1}})", "reward.c2_sd_cutoff: -0.1 is outside"},
      {R"({"fleet": {"sd_draw": "normal"}})", "fleet.sd_draw: \"normal\" is not one of"},
      {R"({"fleet": {"sd_log_uniform_share": 1.5}})", "fleet.sd_log_uniform_share: 1.5 is outside"},
      {R"([1, 2])", "config: expected a JSON object"},
  };
  for (const Case& k : cases) {
    EnvironmentConfig c;
    Status st = Apply(k.json, c);
    ASSERT_FALSE(st.ok()) << k.json;
    EXPECT_EQ(st.message().rfind(k.message_start, 0), 0u) << st.message();
  }
}

TEST(Config, NamedOptionsApply) {
  EnvironmentConfig c;
  ASSERT_TRUE(Apply(R"({"ground_truth": {"c_range": "paper"},
                        "fleet": {"sensor_sds": "random", "num_agents": 3, "deployment": "area",
                                  "sd_draw": "uniform_or_log_uniform",
                                  "sd_log_uniform_share": 0.25},
                        "gp": {"fit": "exact"},
                        "observation": {"channel": "uncertainty", "agent_knowledge": "inverse"},
                        "reward": {"share_weights": "paper_eq10", "knowledge_weight": "paper_eq13"},
                        "metrics": {"peak_error": "paper"}})",
                    c)
                  .ok());
  EXPECT_DOUBLE_EQ(c.ground_truth.c_min, 0.5);
  EXPECT_DOUBLE_EQ(c.ground_truth.c_max, 1.5);
  EXPECT_TRUE(c.fleet.random_sds);
  EXPECT_EQ(c.num_agents(), 3);
  EXPECT_EQ(c.fleet.deployment, Deployment::kArea);
  EXPECT_EQ(c.fleet.sd_draw, SdDraw::kUniformOrLogUniform);
  EXPECT_DOUBLE_EQ(c.fleet.sd_log_uniform_share, 0.25);
  EXPECT_EQ(c.gp.fit, HyperparameterFit::kExact);
  EXPECT_EQ(c.observation.channel, KnowledgeChannel::kUncertainty);
  EXPECT_EQ(c.observation.agent_knowledge, AgentKnowledge::kInverse);
  EXPECT_EQ(c.reward.share_weights, ShareWeights::kPaperEq10);
  EXPECT_EQ(c.reward.knowledge_weight, KnowledgeWeight::kPaperEq13);
  EXPECT_EQ(c.metrics.peak_error, PeakError::kPaper);
}

TEST(Config, ResolvedJsonRoundTrips) {
  EnvironmentConfig a;
  a.seed = 11;
  a.fleet.sensor_sds = {0.2, 0.3};
  a.fleet.deployment_cells = {{3, 4}, {5, 6}};
  a.reward.c2 = 5;
  a.reward.error_weight = 3;
  a.reward.error_peak_weight = 7;
  a.reward.c2_sd_cutoff = 0.25;
  a.fleet.sd_draw = SdDraw::kLogUniform;
  a.fleet.sd_log_uniform_share = 0.3;
  EnvironmentConfig b;
  ASSERT_TRUE(ApplyJson(ToJson(a), b).ok());
  EXPECT_EQ(ToJson(a), ToJson(b));
}

TEST(Config, ShippedEnvironmentConfigIsTheDefaults) {
  EnvironmentConfig c;
  Status st = ApplyJsonFile(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/environment.json", c);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToJson(c), ToJson(EnvironmentConfig{}));
}

TEST(Config, FileErrorsNameTheFile) {
  EnvironmentConfig c;
  Status st = ApplyJsonFile("/nonexistent/env.json", c);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("/nonexistent/env.json"), std::string::npos);
}

}  // namespace
}  // namespace lakewatch
