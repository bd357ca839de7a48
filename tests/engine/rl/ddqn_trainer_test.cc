#include "rl/ddqn_trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "test_maps.h"

namespace lakewatch {
namespace {

// A tiny deterministic training: a 20x16 lake, 2 agents, budget 16, updates from the
// first episode on, batches of 16.
TrainingConfig Tiny() {
  TrainingConfig c;
  c.environment.fleet.sensor_sds = {0.1, 0.1};
  c.environment.fleet.random_sds = true;
  c.environment.fleet.deployment = Deployment::kRandom;
  c.environment.fleet.budget = 16;
  c.replay.capacity = 500;
  c.episodes = 6;
  c.batch_size = 16;
  c.learning_starts = 1;
  c.train_every = 2;
  c.eval_episodes = 2;
  c.eval_sds = {0.05, 0.3};
  return c;
}

std::string TempDir(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lakewatch_train_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(DdqnTrainer, SmokeTrainingLearnsAndLogs) {
  ConfigureTorchForCpu();
  std::unique_ptr<DdqnTrainer> t = DdqnTrainer::Create(Tiny(), testing::OpenLake(20, 16)).take();
  int updates = 0;
  while (!t->done()) {
    const EpisodeLog log = t->RunEpisode();
    EXPECT_GE(log.length, 6);  // 16 / 2.83 -> at least 6 steps
    EXPECT_TRUE(std::isfinite(log.episode_return));
    EXPECT_TRUE(std::isfinite(log.loss));
    EXPECT_LE(log.epsilon, 1.0);
    EXPECT_GE(log.epsilon, 0.05);
    updates += log.updates;
    if (log.episode == 0) {
      EXPECT_EQ(log.updates, 0);  // learning starts after episode 0
    }
  }
  EXPECT_GT(updates, 5);
  EXPECT_EQ(t->episode(), 6);
  const EvaluationLog e = t->Evaluate();
  EXPECT_GT(e.rmse_100, 0.0);
  EXPECT_LT(e.rmse_100, 1.0);
}

TEST(DdqnTrainer, EpsilonAndBetaSchedules) {
  TrainingConfig c = Tiny();
  c.episodes = 100;
  std::unique_ptr<DdqnTrainer> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16)).take();
  EXPECT_DOUBLE_EQ(t->epsilon(), 1.0);
  EXPECT_DOUBLE_EQ(t->beta(), 0.4);
  c.beta = BetaSchedule::kConstant;
  std::unique_ptr<DdqnTrainer> constant = DdqnTrainer::Create(c, testing::OpenLake(20, 16)).take();
  EXPECT_DOUBLE_EQ(constant->beta(), 0.6);  // the paper's Table 2
}

TEST(DdqnTrainer, ResumeEqualsUninterruptedTraining) {
  ConfigureTorchForCpu();
  const GridMap map = testing::OpenLake(20, 16);
  std::unique_ptr<DdqnTrainer> straight = DdqnTrainer::Create(Tiny(), map).take();
  std::vector<EpisodeLog> a;
  while (!straight->done()) a.push_back(straight->RunEpisode());

  const std::string dir = TempDir("resume");
  std::unique_ptr<DdqnTrainer> first = DdqnTrainer::Create(Tiny(), map).take();
  std::vector<EpisodeLog> b;
  for (int k = 0; k < 3; ++k) b.push_back(first->RunEpisode());
  ASSERT_TRUE(first->SaveCheckpoint(dir).ok());
  first.reset();
  std::unique_ptr<DdqnTrainer> second = DdqnTrainer::Create(Tiny(), map).take();
  const Status st = second->LoadCheckpoint(dir);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(second->episode(), 3);
  while (!second->done()) b.push_back(second->RunEpisode());

  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].episode_return, b[k].episode_return) << k;
    EXPECT_EQ(a[k].loss, b[k].loss) << k;
    EXPECT_EQ(a[k].updates, b[k].updates) << k;
    EXPECT_EQ(a[k].fleet_steps, b[k].fleet_steps) << k;
  }
  // Another config cannot resume this checkpoint.
  TrainingConfig other = Tiny();
  other.batch_size = 8;
  std::unique_ptr<DdqnTrainer> wrong = DdqnTrainer::Create(other, map).take();
  EXPECT_NE(wrong->LoadCheckpoint(dir).message().find("another training config"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(DdqnTrainer, ConfigJsonIsStrict) {
  TrainingConfig c;
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"epsilon": {"stop": 1}})"), c).message(),
            "epsilon.stop: unknown key");
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"batch_size": 0})"), c).message(),
            "batch_size: 0 is outside [1, 4096]");
  EXPECT_EQ(
      ApplyTrainingJson(nlohmann::json::parse(R"({"environment": {"fleet": {"budget": -2}}})"), c)
          .message()
          .rfind("environment.fleet.budget", 0),
      0u);
  TrainingConfig round;
  ASSERT_TRUE(ApplyTrainingJson(ToJson(Tiny()), round).ok());
  EXPECT_EQ(ToJson(round), ToJson(Tiny()));
}

}  // namespace
}  // namespace lakewatch
