#include "cli/train_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/evaluate_command.h"
#include "cli/mission_command.h"
#include "rl/ddqn_learner.h"
#include "server/cli/command_run.h"

namespace lakewatch {
namespace {

using testing::Call;
using testing::CommandRun;

// A fresh run folder of this test process, named after the test.
std::string RunDir(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("lakewatch_" + name + "_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(TrainCommand, TrainsResumesAndThePolicyPlans) {
  const std::string dir = RunDir("traincmd");
  const std::string config = std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/paper-ok-r2.json";
  CommandRun r =
      Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"config.json", "log.csv", "eval.csv", "policy.pt",
                        "checkpoint/trainer.json", "checkpoint/replay.bin", "checkpoint/policy.pt"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  // A second run into the same folder must say --resume.
  r = Call(TrainCommand, "train", {"--config", config.c_str(), "--out", dir.c_str(), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("use --resume"), std::string::npos) << r.err;
  // Resuming to 3 episodes trains one more and appends its log line.
  r = Call(
      TrainCommand, "train",
      {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", "3", "--resume", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream log(dir + "/log.csv");
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  EXPECT_EQ(lines, 1 + 3);

  const std::string policy = dir + "/policy.pt";
  r = Call(MissionCommand, "mission", {"--planner", "ddqn", "--policy", policy.c_str(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("planner ddqn"), std::string::npos);
  r = Call(EvaluateCommand, "evaluate",
           {"--planners", "ddqn,random", "--policy", policy.c_str(), "--episodes", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| ddqn |"), std::string::npos) << r.out;
  // A missing policy file, or a policy for another map, is a clear refusal.
  r = Call(MissionCommand, "mission", {"--planner", "ddqn", "--policy", "/nonexistent.pt"});
  EXPECT_NE(r.err.find("/nonexistent.pt: cannot open policy file"), std::string::npos) << r.err;
  // The run's other files (best.pt, snapshots) exist when evaluations ran: none here.
  EXPECT_FALSE(std::filesystem::exists(dir + "/best.pt"));
  r = Call(MissionCommand, "mission",
           {"--planner", "ddqn", "--policy", policy.c_str(), "--map", "acoruna", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("trained for maps of 58x38 cells"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot plan on map \"acoruna\" (62x46)"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

int LogLines(const std::string& path) {
  std::ifstream log(path);
  int lines = 0;
  for (std::string line; std::getline(log, line);) ++lines;
  return lines;
}

TEST(TrainCommand, ASignalStopsAfterAnEpisodeWithACheckpointAndResumeGoesOn) {
  const std::string dir = RunDir("trainsig");
  const std::string config = std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/paper-ok-r2.json";
  // SIGTERM to this process once the run has logged three episodes (a header and 3 rows).
  std::thread signaller([&dir] {
    for (int k = 0; k < 6000 && LogLines(dir + "/log.csv") < 4; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::kill(::getpid(), SIGTERM);
  });
  CommandRun r =
      Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", "400", "--quiet"});
  signaller.join();
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("train: stopped by a signal after "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("go on with --resume"), std::string::npos) << r.out;
  const int stopped_at = LogLines(dir + "/log.csv") - 1;
  EXPECT_GE(stopped_at, 3);
  EXPECT_LT(stopped_at, 400);
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint/trainer.json"));
  // The handlers were put back: SIGTERM is this process's default again.
  struct sigaction now {};
  sigaction(SIGTERM, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
  // The checkpoint holds every logged episode: a resume to one more episode adds one row.
  const std::string next = std::to_string(stopped_at + 1);
  r = Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", next.c_str(),
            "--resume", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(LogLines(dir + "/log.csv"), 1 + stopped_at + 1);
  EXPECT_NE(r.out.find("train: done, " + next + " episodes"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(TrainCommand, MaxSecondsStopsWithACheckpointOnceTheTimeIsSpent) {
  const std::string dir = RunDir("trainmax");
  const std::string config = std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/paper-ok-r2.json";
  // A millisecond is spent by the first episode: the run stops after it.
  CommandRun r = Call(TrainCommand, "train",
                      {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", "50",
                       "--max-seconds", "0.001", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("train: stopped at --max-seconds after 1 episodes"), std::string::npos)
      << r.out;
  EXPECT_EQ(LogLines(dir + "/log.csv"), 1 + 1);
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint/trainer.json"));
  r = Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--max-seconds", "0", "--resume"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("max-seconds"), std::string::npos) << r.err;
  r = Call(
      TrainCommand, "train",
      {"--config", config.c_str(), "--out", dir.c_str(), "--actors", "2", "--max-seconds", "5"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--max-seconds is for a single-process run"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

TEST(TrainCommand, ThreadsSetsTheLearnersTorchThreadsForASingleProcessRunOnly) {
  const std::string dir = RunDir("trainthreads");
  const std::string config = std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/paper-ok-r2.json";
  CommandRun r = Call(TrainCommand, "train",
                      {"--config", config.c_str(), "--out", dir.c_str(), "--episodes", "1",
                       "--threads", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("), 2 torch threads, episodes 0..0"), std::string::npos) << r.out;
  EXPECT_EQ(TorchThreads(), 2);
  ConfigureTorchForCpu();
  EXPECT_EQ(TorchThreads(), 1);
  std::filesystem::remove_all(dir);

  r = Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--threads", "0", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/log.csv"));
  r = Call(TrainCommand, "train",
           {"--config", config.c_str(), "--out", dir.c_str(), "--actors", "2", "--threads", "2"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--threads is for a single-process run"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

// Several --config files apply in order, each changing only the keys it names.
TEST(TrainCommand, LayeredConfigsApplyEachOverTheLast) {
  const std::string dir = RunDir("trainlayers");
  const std::string base = std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/paper-ok-r2.json";
  const std::string middle = dir + "-middle.json", top = dir + "-top.json";
  std::ofstream(middle) << R"({"learner": {"gamma": 0.9, "learning_rate": 0.002},
                              "environment": {"reward": {"c3": 50}}})";
  std::ofstream(top) << R"({"learner": {"learning_rate": 0.0005},
                           "environment": {"fleet": {"num_agents": 3}}})";
  CommandRun r = Call(TrainCommand, "train",
                      {"--config", base.c_str(), "--config", middle.c_str(), "--config",
                       top.c_str(), "--out", dir.c_str(), "--episodes", "1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir + "/config.json");
  const nlohmann::json resolved = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(resolved["learner"]["learning_rate"].get<double>(), 0.0005);  // top
  EXPECT_EQ(resolved["environment"]["fleet"]["num_agents"].get<int>(), 3);       // top
  EXPECT_DOUBLE_EQ(resolved["learner"]["gamma"].get<double>(), 0.9);             // middle
  EXPECT_DOUBLE_EQ(resolved["environment"]["reward"]["c3"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(resolved["learner"]["reward_scale"].get<double>(), 0.01);  // base (default 1)
  EXPECT_EQ(resolved["episodes"].get<int>(), 1);                              // the flag, last

  // A bad value in a later file is refused with that file's path and the key.
  std::ofstream(top) << R"({"learner": {"gamma": 2}})";
  r = Call(TrainCommand, "train",
           {"--config", base.c_str(), "--config", top.c_str(), "--out", (dir + "-2").c_str(),
            "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(top + ": learner.gamma"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "-2/config.json"));
  for (const std::string& f : {middle, top}) std::filesystem::remove(f);
  std::filesystem::remove_all(dir);
}

TEST(TrainCommand, BadInput) {
  CommandRun r = Call(TrainCommand, "train", {"--episodes", "2"});
  EXPECT_EQ(r.err, "lakewatch: train: --out DIR is required\n");
  r = Call(TrainCommand, "train", {"--out", "/tmp/x", "--config", "/nonexistent.json"});
  EXPECT_NE(r.err.find("/nonexistent.json: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace lakewatch
