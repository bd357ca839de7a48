// Ape-X on loopback: a learner in this process, two actor processes (the lakewatch binary,
// --role actor). Both actors' episodes reach the learner's replay, the learner's weights
// reach the actors, and an actor killed mid-run leaves the run going.
#include "rl/distributed_training.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/map_library.h"
#include "rl/actor_message.h"

namespace lakewatch {
namespace {

pid_t StartActor(int port, int rank, const std::string& config) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    const std::string rendezvous = "127.0.0.1:" + std::to_string(port);
    const std::string r = std::to_string(rank);
    ::execl(LAKEWATCH_TEST_BINARY, LAKEWATCH_TEST_BINARY, "train", "--role", "actor",
            "--rendezvous", rendezvous.c_str(), "--world-size", "3", "--rank", r.c_str(),
            "--config", config.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

struct ApexRun {
  std::string dir, config;
  TrainingConfig training;
  ApexRun() {
    dir = (std::filesystem::temp_directory_path() /
           ("lakewatch_apex_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
              .string();
    std::filesystem::create_directories(dir);
    config = dir + ".json";
    std::ofstream(config) << R"({"episodes": 40, "batch_size": 32, "learning_starts": 0,
                                 "replay": {"capacity": 20000}})";
    training.environment.fleet.random_sds = true;
    training.episodes = 40;
    training.batch_size = 32;
    training.learning_starts = 0;
    training.replay.capacity = 20000;
  }
  ~ApexRun() {
    std::filesystem::remove_all(dir);
    std::filesystem::remove(config);
  }
  static inline int counter = 0;
};

TEST(DistributedTraining, TwoActorsFeedOneLearnerAndGetItsWeights) {
  ApexRun run;
  DistributedOptions o;
  o.port = FreeLoopbackPort().value();
  o.world_size = 3;
  o.weights_every = 5;
  o.timeout_s = 60;
  const pid_t a1 = StartActor(o.port, 1, run.config), a2 = StartActor(o.port, 2, run.config);
  Result<LearnerReport> r = RunLearner(run.training, LoadBuiltinMap("ypacarai").take(), run.dir, o);
  int s1 = 0, s2 = 0;
  ::waitpid(a1, &s1, 0);
  ::waitpid(a2, &s2, 0);
  ASSERT_TRUE(r.ok()) << r.message();
  const LearnerReport& report = r.value();
  EXPECT_EQ(report.episodes, 40);
  EXPECT_GT(report.episodes_by_actor.at(1), 0);  // the replay holds both actors' episodes
  EXPECT_GT(report.episodes_by_actor.at(2), 0);
  EXPECT_GT(report.transitions, 40 * 4 * 30);  // at least 36 steps x 4 agents an episode
  EXPECT_GT(report.updates, 0);
  EXPECT_GT(report.weights_sent, 0);
  int newest = 0;
  for (const auto& [actor, version] : report.latest_weights_version_by_actor)
    newest = std::max(newest, version);
  EXPECT_GT(newest, 0) << "no actor played with weights the learner sent after training";
  EXPECT_TRUE(report.lost_actors.empty());
  EXPECT_TRUE(WIFEXITED(s1) && WEXITSTATUS(s1) == 0);
  EXPECT_TRUE(WIFEXITED(s2) && WEXITSTATUS(s2) == 0);
  EXPECT_TRUE(std::filesystem::exists(run.dir + "/policy.pt"));
  EXPECT_TRUE(std::filesystem::exists(run.dir + "/checkpoint/replay.bin"));
}

TEST(DistributedTraining, AKilledActorIsReportedAndTheRunGoesOn) {
  ApexRun run;
  DistributedOptions o;
  o.port = FreeLoopbackPort().value();
  o.world_size = 3;
  o.timeout_s = 60;
  const pid_t a1 = StartActor(o.port, 1, run.config), a2 = StartActor(o.port, 2, run.config);
  LearnerHooks hooks;
  int from_first = 0;
  hooks.on_episode = [&](const ActorEpisode& e) {
    if (e.actor == 1 && ++from_first == 3) ::kill(a1, SIGKILL);
  };
  std::vector<int> lost;
  hooks.on_actor_lost = [&](int rank, const std::string&) { lost.push_back(rank); };
  Result<LearnerReport> r =
      RunLearner(run.training, LoadBuiltinMap("ypacarai").take(), run.dir, o, hooks);
  ::waitpid(a1, nullptr, 0);
  ::waitpid(a2, nullptr, 0);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r.value().episodes, 40);  // finished its budget with the other actor
  EXPECT_EQ(lost, std::vector<int>{1});
  EXPECT_EQ(r.value().lost_actors, std::vector<int>{1});
  EXPECT_GT(r.value().episodes_by_actor.at(2), 40 - 3 - 3);
}

// A learner stopped (SIGTERM before a Slurm time limit) checkpoints; resumed with new
// actors, it goes on from its counters to the whole budget, its log holds each received
// episode once, and each actor counts its episodes on from where the learner had them.
TEST(DistributedTraining, AStoppedLearnerResumesFromItsCheckpointAndTheActorsCountOn) {
  ApexRun run;
  DistributedOptions o;
  o.port = FreeLoopbackPort().value();
  o.world_size = 3;
  o.weights_every = 5;
  o.timeout_s = 60;
  pid_t a1 = StartActor(o.port, 1, run.config), a2 = StartActor(o.port, 2, run.config);
  LearnerHooks hooks;
  int received = 0;
  hooks.on_episode = [&](const ActorEpisode&) { ++received; };
  hooks.should_stop = [&] { return received >= 15; };
  Result<LearnerReport> first =
      RunLearner(run.training, LoadBuiltinMap("ypacarai").take(), run.dir, o, hooks);
  ::waitpid(a1, nullptr, 0);
  ::waitpid(a2, nullptr, 0);
  ASSERT_TRUE(first.ok()) << first.message();
  EXPECT_TRUE(first.value().stopped);
  const int before = first.value().episodes;
  EXPECT_GE(before, 15);
  EXPECT_LT(before, 40);
  ASSERT_TRUE(std::filesystem::exists(run.dir + "/checkpoint/learner.json"));

  o.port = FreeLoopbackPort().value();
  o.resume = true;
  a1 = StartActor(o.port, 1, run.config);
  a2 = StartActor(o.port, 2, run.config);
  Result<LearnerReport> second =
      RunLearner(run.training, LoadBuiltinMap("ypacarai").take(), run.dir, o);
  ::waitpid(a1, nullptr, 0);
  ::waitpid(a2, nullptr, 0);
  ASSERT_TRUE(second.ok()) << second.message();
  EXPECT_FALSE(second.value().stopped);
  EXPECT_EQ(second.value().episodes, 40);
  EXPECT_GE(second.value().updates, first.value().updates);
  // log.csv: received 1..40 once each; no actor's episode number twice.
  std::ifstream log(run.dir + "/log.csv");
  std::string line;
  std::getline(log, line);
  int row = 0;
  std::map<int, std::set<int>> episodes_of;
  while (std::getline(log, line)) {
    int n = 0, actor = 0, episode = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%d", &n, &actor, &episode), 3) << line;
    EXPECT_EQ(n, ++row);
    EXPECT_TRUE(episodes_of[actor].insert(episode).second)
        << "actor " << actor << " played episode " << episode << " twice";
  }
  EXPECT_EQ(row, 40);
  // Resuming without a checkpoint is refused in words.
  ApexRun empty;
  o.port = FreeLoopbackPort().value();
  Result<LearnerReport> none =
      RunLearner(empty.training, LoadBuiltinMap("ypacarai").take(), empty.dir, o);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no learner checkpoint"), std::string::npos) << none.message();
}

TEST(ActorMessage, RoundTripsAndRefusesDamage) {
  ActorEpisode e;
  e.actor = 2;
  e.episode = 7;
  e.episode_return = 123.5;
  e.length = 44;
  e.weights_version = 3;
  Transition t;
  t.observation.mean = {1, 2, 3};
  t.observation.channel2 = {4, 5, 6};
  t.observation.positions = {{1, 2}, {3, 4}};
  t.observation.knowledge = {0.5f, 0.25f};
  t.observation.sd = 0.1f;
  t.next_observation = t.observation;
  t.next_observation.positions[0] = {5, 6};
  t.next_observation.budget_left = 0.25f;
  t.action = 6;
  t.reward = -1.0f;
  t.done = true;
  e.transitions = {t, t};
  e.td_errors = {0.5, -2.0};
  const std::string bytes = EncodeActorEpisode(e);
  Result<ActorEpisode> back = DecodeActorEpisode(bytes);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back.value().actor, 2);
  EXPECT_EQ(back.value().weights_version, 3);
  EXPECT_EQ(back.value().td_errors, e.td_errors);
  ASSERT_EQ(back.value().transitions.size(), 2u);
  EXPECT_EQ(back.value().transitions[1].next_observation.positions[0], (Cell{5, 6}));
  EXPECT_EQ(back.value().transitions[0].observation.mean, t.observation.mean);
  EXPECT_EQ(back.value().transitions[0].action, 6);
  EXPECT_FLOAT_EQ(back.value().transitions[0].observation.budget_left, 1.0f);
  EXPECT_FLOAT_EQ(back.value().transitions[0].next_observation.budget_left, 0.25f);
  EXPECT_TRUE(back.value().transitions[0].done);
  EXPECT_FALSE(DecodeActorEpisode(bytes.substr(0, bytes.size() - 3)).ok());
  EXPECT_FALSE(DecodeActorEpisode(bytes + "x").ok());
  EXPECT_FALSE(DecodeActorEpisode("nonsense").ok());
  EXPECT_DOUBLE_EQ(ApeXEpsilon(0, 1), 0.4);
  EXPECT_DOUBLE_EQ(ApeXEpsilon(0, 8), 0.4);
  EXPECT_NEAR(ApeXEpsilon(7, 8), std::pow(0.4, 8.0), 1e-12);
  DistributedOptions o;
  EXPECT_TRUE(ParseRendezvous("10.0.0.2:29501", o).ok());
  EXPECT_EQ(o.host, "10.0.0.2");
  EXPECT_EQ(o.port, 29501);
  EXPECT_FALSE(ParseRendezvous("nohost", o).ok());
  EXPECT_FALSE(ParseRendezvous("h:99999", o).ok());
}

}  // namespace
}  // namespace lakewatch
