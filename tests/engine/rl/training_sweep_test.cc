#include "rl/training_sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sweep_grid_json.h"
#include "rl/ddqn_learner.h"
#include "rl/training_json.h"

namespace lakewatch {
namespace {

using nlohmann::json;

// Two tiny trainings on Ypacarai that differ in their seed.
const json kSweep = json::parse(R"({
  "base": {
    "environment": {"map": "ypacarai",
                    "fleet": {"num_agents": 2, "deployment": "random", "budget": 16}},
    "replay": {"capacity": 500}, "episodes": 6, "batch_size": 16, "learning_starts": 1,
    "train_every": 2, "eval": {"every": 3, "episodes": 2, "sds": [0.05, 0.3]},
    "checkpoint_every": 1
  },
  "grid": {"environment.seed": [0, 1]}
})");

std::string TempDir(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("lakewatch_sweep_" + std::to_string(::getpid()) + "_" + name))
                              .string();
  std::filesystem::remove_all(dir);
  return dir;
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// log.csv without its last column (wall-clock seconds).
std::string LogWithoutTimes(const std::string& path) {
  std::stringstream in(Read(path)), out;
  for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
  return out.str();
}

TrainingConfig Defaults() {
  TrainingConfig c;
  c.environment.fleet.random_sds = true;
  return c;
}

TEST(TrainingSweep, PointsAreTheGridOverTheBaseReadStrictly) {
  const std::vector<TrainingSweepPoint> points = ReadTrainingSweep(kSweep, Defaults()).take();
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(SettingsToJson(points[0].settings), json({{"environment.seed", 0}}));
  EXPECT_EQ(points[1].config.environment.seed, 1u);
  EXPECT_EQ(points[1].config.episodes, 6);
  json bad = kSweep;
  bad["grid"]["learner.n_stepz"] = {1};
  const Result<std::vector<TrainingSweepPoint>> refused = ReadTrainingSweep(bad, Defaults());
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("learner.n_stepz: unknown key"), std::string::npos)
      << refused.message();
  EXPECT_NE(ReadTrainingSweep(json::object(), Defaults()).message().find("\"base\""),
            std::string::npos);
}

TEST(TrainingSweep, AnInterruptedSweepRunAgainEndsAsAnUninterruptedOne) {
  ConfigureTorchForCpu();
  const std::vector<TrainingSweepPoint> points = ReadTrainingSweep(kSweep, Defaults()).take();
  const std::string straight = TempDir("straight"), interrupted = TempDir("interrupted");
  ASSERT_TRUE(PrepareSweepDir(points, straight).ok());
  for (int k = 0; k < 2; ++k) ASSERT_TRUE(RunSweepPoint(points, k, straight).ok()) << k;

  // Point 0 stops half way (as a killed job would, after its last checkpoint); then the
  // whole sweep runs again: point 0 goes on from its checkpoint, point 1 starts.
  ASSERT_TRUE(PrepareSweepDir(points, interrupted).ok());
  TrainingRunHooks stop_half_way;
  int episodes = 0;
  stop_half_way.on_episode = [&](const EpisodeLog&) { ++episodes; };
  stop_half_way.should_stop = [&] { return episodes >= 3; };
  const TrainingRunResult half = RunSweepPoint(points, 0, interrupted, stop_half_way).take();
  EXPECT_TRUE(half.stopped);
  EXPECT_EQ(half.episodes_done, 3);
  for (int k = 0; k < 2; ++k) {
    const Result<TrainingRunResult> r = RunSweepPoint(points, k, interrupted);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r.value().episodes_done, 6);
  }
  // Run once more: every point is finished, nothing changes.
  const std::string policy_before = Read(SweepPointDir(interrupted, 1) + "/policy.pt");
  ASSERT_TRUE(RunSweepPoint(points, 1, interrupted).ok());
  EXPECT_EQ(Read(SweepPointDir(interrupted, 1) + "/policy.pt"), policy_before);

  for (int k = 0; k < 2; ++k) {
    const std::string a = SweepPointDir(straight, k), b = SweepPointDir(interrupted, k);
    EXPECT_EQ(LogWithoutTimes(a + "/log.csv"), LogWithoutTimes(b + "/log.csv")) << k;
    EXPECT_EQ(Read(a + "/eval.csv"), Read(b + "/eval.csv")) << k;
    EXPECT_EQ(Read(a + "/policy.pt"), Read(b + "/policy.pt")) << k;
  }
  // The seeds differ, so do the points.
  EXPECT_NE(Read(SweepPointDir(straight, 0) + "/eval.csv"),
            Read(SweepPointDir(straight, 1) + "/eval.csv"));

  // A folder holds one sweep; points are named within it.
  json other = kSweep;
  other["grid"]["environment.seed"] = {5, 6};
  const Status conflict = PrepareSweepDir(ReadTrainingSweep(other, Defaults()).take(), straight);
  EXPECT_EQ(conflict.code(), StatusCode::kConflict);
  EXPECT_NE(conflict.message().find("holds another sweep"), std::string::npos);
  EXPECT_NE(RunSweepPoint(points, 2, straight).message().find("point 2 is outside [0, 1]"),
            std::string::npos);
  std::filesystem::remove_all(straight);
  std::filesystem::remove_all(interrupted);
}

}  // namespace
}  // namespace lakewatch
