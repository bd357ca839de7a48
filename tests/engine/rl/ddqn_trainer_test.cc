#include "rl/ddqn_trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "core/foveated_view.h"
#include "core/grid_symmetry.h"
#include "core/json_file.h"
#include "rl/training_json.h"
#include "rl/training_run.h"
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

  // A checkpoint written before a key existed resumes: the absent key reads as its default.
  Result<nlohmann::json> saved = ReadJsonFile(dir + "/trainer.json", "checkpoint");
  ASSERT_TRUE(saved.ok()) << saved.message();
  nlohmann::json older = saved.value();
  for (const char* key :
       {"bootstrap", "munchausen_temperature", "munchausen_alpha", "munchausen_clip"})
    ASSERT_EQ(older["config"]["learner"].erase(key), 1u) << key;
  { std::ofstream(dir + "/trainer.json") << older.dump(1); }
  std::unique_ptr<DdqnTrainer> upgraded = DdqnTrainer::Create(Tiny(), map).take();
  const Status resumed = upgraded->LoadCheckpoint(dir);
  EXPECT_TRUE(resumed.ok()) << resumed.message();
  EXPECT_EQ(upgraded->episode(), 3);
  // ... but not when the run now asks for another value of it.
  TrainingConfig munchausen = Tiny();
  munchausen.learner.bootstrap = Bootstrap::kMunchausen;
  std::unique_ptr<DdqnTrainer> changed = DdqnTrainer::Create(munchausen, map).take();
  EXPECT_NE(changed->LoadCheckpoint(dir).message().find("another training config"),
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
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"learner": {"bootstrap": "soft"}})"), c)
                .message(),
            "learner.bootstrap: \"soft\" is not one of double, munchausen");
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"learner": {"munchausen_clip": 1}})"), c)
                .message(),
            "learner.munchausen_clip: 1 is outside [-1e+06, 0]");
  TrainingConfig round;
  ASSERT_TRUE(ApplyTrainingJson(ToJson(Tiny()), round).ok());
  EXPECT_EQ(ToJson(round), ToJson(Tiny()));
  TrainingConfig munchausen = Tiny();
  munchausen.learner.bootstrap = Bootstrap::kMunchausen;
  munchausen.learner.munchausen_temperature = 0.01;
  ASSERT_TRUE(ApplyTrainingJson(ToJson(munchausen), round).ok());
  EXPECT_EQ(round.learner.bootstrap, Bootstrap::kMunchausen);
  EXPECT_EQ(ToJson(round), ToJson(munchausen));
}

// Every training config of the repository reads without error, alone (a whole config or a
// layer over the built-in defaults): configs/train, the shipped policies' recipes and config
// records, and the experiments' layers, so a renamed or removed key cannot linger in one.
TEST(DdqnTrainer, EveryTrainingConfigOfTheRepositoryReads) {
  int files = 0;
  const std::string root = LAKEWATCH_SOURCE_DIR;
  for (const char* folder : {"/configs/train", "/policies", "/experiments"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root + folder)) {
      const std::string path = entry.path().string();
      // Training configs: a run's config.json and every file of a folder of configs (the
      // other JSON there is evaluation results and sweep records).
      const std::string parent = entry.path().parent_path().filename().string();
      const bool config = entry.path().filename() == "config.json" || parent == "train" ||
                          parent == "configs" || parent == "recipe";
      if (entry.path().extension() != ".json" || !config) continue;
      ++files;
      Result<nlohmann::json> read = ReadJsonFile(path, "training config");
      ASSERT_TRUE(read.ok()) << read.message();
      TrainingConfig c;
      const Status st = ApplyTrainingJson(read.value(), c);
      EXPECT_TRUE(st.ok()) << path << ": " << st.message();
    }
  }
  EXPECT_GT(files, 60);
}

bool SameObservation(const CompactObservation& a, const CompactObservation& b) {
  if (a.positions.size() != b.positions.size()) return false;
  for (size_t k = 0; k < a.positions.size(); ++k)
    if (a.positions[k].row != b.positions[k].row || a.positions[k].col != b.positions[k].col)
      return false;
  return a.mean == b.mean && a.channel2 == b.channel2 && a.knowledge == b.knowledge &&
         a.view == b.view && a.sd == b.sd;
}

// The transitions one episode produces, as an actor (no gradient step changes the network,
// so runs with different n take the same actions).
std::vector<Transition> OneEpisode(int n_step) {
  TrainingConfig c = Tiny();
  c.learner.n_step = n_step;
  std::unique_ptr<DdqnTrainer> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16)).take();
  std::vector<Transition> out;
  t->BecomeActor([&](Transition tr) { out.push_back(std::move(tr)); }, 0.5, 0);
  t->RunEpisode();
  return out;
}

TEST(DdqnTrainer, NStepTransitionsSumDiscountedRewardsAlongEachVehiclesPath) {
  ConfigureTorchForCpu();
  const std::vector<Transition> one = OneEpisode(1), three = OneEpisode(3);
  ASSERT_GT(one.size(), 8u);
  ASSERT_EQ(three.size(), one.size());  // one transition per vehicle step either way
  const double gamma = TrainingConfig().learner.gamma;
  int bootstrapped = 0, ended = 0;
  for (const Transition& t : three) {
    // Follow the one-step chain from t's observation: up to 3 links, stopping at the end.
    auto find = [&](const CompactObservation& o) {
      for (size_t k = 0; k < one.size(); ++k)
        if (SameObservation(one[k].observation, o)) return static_cast<int>(k);
      return -1;
    };
    int k = find(t.observation);
    ASSERT_GE(k, 0);
    EXPECT_EQ(t.action, one[k].action);
    double expected = 0.0;
    bool done = false;
    CompactObservation last;
    for (int step = 0; step < 3 && !done; ++step) {
      ASSERT_GE(k, 0);
      expected += std::pow(gamma, step) * one[k].reward;
      done = one[k].done;
      last = one[k].next_observation;
      if (!done && step < 2) k = find(one[k].next_observation);
    }
    EXPECT_NEAR(t.reward, expected, 1e-4 * (1 + std::abs(expected)));
    EXPECT_EQ(t.done, done);
    EXPECT_TRUE(SameObservation(t.next_observation, last));
    (done ? ended : bootstrapped) += 1;
  }
  EXPECT_GT(bootstrapped, 0);
  EXPECT_GT(ended, 2);  // each vehicle's last steps end without a bootstrap
}

// The transitions of episode `index` played by an actor with `epsilon` through
// `grid_views` views (the foveated network, whose input does not depend on the map).
std::vector<Transition> EpisodeThroughViews(int grid_views, double epsilon, uint64_t index,
                                            ExplorationDraw exploration) {
  TrainingConfig c = Tiny();
  c.learner.network.architecture = "foveated";
  c.grid_views = grid_views;
  c.exploration = exploration;
  std::unique_ptr<DdqnTrainer> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16)).take();
  std::vector<Transition> out;
  t->BecomeActor([&](Transition tr) { out.push_back(std::move(tr)); }, epsilon, index);
  t->RunEpisode();
  return out;
}

// The finest level of a foveated view (a 15 x 15 window centred on the observer, one
// cell a block) seen through g: the same window of the lake seen through g.
std::vector<uint8_t> FinestLevelThrough(const GridSymmetry& g, const std::vector<uint8_t>& view) {
  const int w = kFoveatedWindow;
  std::vector<uint8_t> out(kObservationChannels * w * w);
  for (int ch = 0; ch < kObservationChannels; ++ch)
    for (int i = 0; i < w; ++i)
      for (int j = 0; j < w; ++j) {
        const Cell to = TransformCell(g, {i, j}, w, w);
        out[(ch * w + to.row) * w + to.col] = view[(ch * w + i) * w + j];
      }
  return out;
}

TEST(DdqnTrainer, EpisodesPlayedThroughAViewStoreTheLakeAndTheMovesSeenThroughIt) {
  ConfigureTorchForCpu();
  TrainingConfig c = Tiny();
  c.learner.network.architecture = "foveated";
  c.grid_views = 8;
  std::unique_ptr<DdqnTrainer> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16)).take();
  std::map<std::tuple<bool, bool, bool>, int> drawn;
  std::map<std::tuple<bool, bool, bool>, uint64_t> first_of_view;
  for (uint64_t k = 0; k < 800; ++k) {
    const GridSymmetry g = t->ViewOf(k);
    ++drawn[{g.mirror_rows, g.mirror_cols, g.transpose}];
    first_of_view.emplace(std::tuple{g.mirror_rows, g.mirror_cols, g.transpose}, k);
  }
  ASSERT_EQ(drawn.size(), 8u);  // every view, about 100 times each
  for (const auto& [view, count] : drawn) EXPECT_NEAR(count, 100, 35);

  // Random moves (epsilon 1) do not read the network: the fleet takes the same path
  // with and without views, and each stored step is the real one seen through g. One
  // episode of each view, the quarter turns among them (g != g^-1: a stored action
  // turned the wrong way shows).
  for (const auto& [view, index] : first_of_view) {
    const GridSymmetry g = t->ViewOf(index);
    const std::vector<Transition> real =
        EpisodeThroughViews(1, 1.0, index, ExplorationDraw::kPerFleetStep);
    const std::vector<Transition> seen =
        EpisodeThroughViews(8, 1.0, index, ExplorationDraw::kPerFleetStep);
    ASSERT_EQ(seen.size(), real.size());
    ASSERT_GT(real.size(), 8u);
    const size_t finest = FinestLevelThrough(g, real[0].observation.view).size();
    for (size_t k = 0; k < real.size(); ++k) {
      EXPECT_EQ(seen[k].action, TransformAction(g, real[k].action)) << index << " " << k;
      EXPECT_EQ(seen[k].reward, real[k].reward);
      EXPECT_EQ(seen[k].done, real[k].done);
      for (const auto& [s, r] : {std::pair{&seen[k].observation, &real[k].observation},
                                 std::pair{&seen[k].next_observation, &real[k].next_observation}}) {
        const std::vector<uint8_t> expected = FinestLevelThrough(g, r->view);
        EXPECT_TRUE(std::equal(expected.begin(), expected.end(), s->view.begin()))
            << index << " " << k;
        EXPECT_EQ(s->view.size(), r->view.size());
        EXPECT_EQ(s->sd, r->sd);
      }
      EXPECT_LT(finest, seen[k].observation.view.size());
    }
  }

  // Greedy moves read the network through the view along two paths (the fleet's draw
  // observes the real lake and turns it; the agents' draw turns what it stores): the same
  // moves either way, in the real lake.
  for (const auto& [view, index] : first_of_view) {
    const std::vector<Transition> fleet =
        EpisodeThroughViews(8, 0.0, index, ExplorationDraw::kPerFleetStep);
    const std::vector<Transition> agents =
        EpisodeThroughViews(8, 0.0, index, ExplorationDraw::kPerAgent);
    ASSERT_EQ(fleet.size(), agents.size());
    for (size_t k = 0; k < fleet.size(); ++k) {
      EXPECT_EQ(fleet[k].action, agents[k].action) << index << " " << k;
      EXPECT_EQ(fleet[k].reward, agents[k].reward);
      EXPECT_EQ(fleet[k].observation.view, agents[k].observation.view);
    }
  }
}

TEST(DdqnTrainer, ViewsOfTheGridAreOneFourOrEightAndNeedTheMapAgnosticNetwork) {
  TrainingConfig parsed;
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"grid_views": 2})"), parsed).message(),
            "grid_views: expected 1, 4 or 8 views of the grid, got 2");
  EXPECT_FALSE(ToJson(Tiny()).contains("grid_views"));  // configs without views read the same
  TrainingConfig c = Tiny();
  c.learner.network.architecture = "foveated";
  c.grid_views = 4;
  ASSERT_TRUE(ApplyTrainingJson(ToJson(c), parsed).ok());
  EXPECT_EQ(parsed.grid_views, 4);
  c.learner.network.architecture = "egocentric";
  Result<std::unique_ptr<DdqnTrainer>> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16));
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find("grid_views: playing episodes through views of the grid needs a "
                             "map-agnostic network"),
            std::string::npos)
      << t.message();
}

// Many lakes: a tiny budget, the foveated network, generated lakes only.
TrainingConfig TinyAcrossLakes() {
  TrainingConfig c = Tiny();
  c.learner.network.architecture = "foveated";
  c.lakes.generated_fraction = 0.5;
  c.lakes.maps = {"ypacarai"};
  c.lakes.min_agents = 2;
  c.lakes.max_agents = 8;
  return c;
}

TEST(DdqnTrainer, EachEpisodeDrawsItsLakeAndFleetFromItsOwnStream) {
  const TrainingConfig c = TinyAcrossLakes();
  Result<std::unique_ptr<DdqnTrainer>> made = DdqnTrainer::Create(c, testing::OpenLake(20, 16));
  ASSERT_TRUE(made.ok()) << made.message();
  std::unique_ptr<DdqnTrainer> t = made.take();
  int generated = 0;
  std::set<int> fleets;
  std::set<std::string> lakes;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const DdqnTrainer::EpisodeSetting s = t->SettingOf(k);
    EXPECT_EQ(s.map, t->SettingOf(k).map);  // the same episode, the same lake
    generated += s.map != "ypacarai";
    lakes.insert(s.map);
    fleets.insert(s.agents);
  }
  EXPECT_NEAR(generated / static_cast<double>(n), 0.5, 0.05);
  EXPECT_GT(lakes.size(), 900u);  // about 1000 distinct generated lakes and Ypacarai
  EXPECT_EQ(fleets, (std::set<int>{2, 3, 4, 5, 6, 7, 8}));
}

TEST(DdqnTrainer, PondsAreDrawnAtTheirShareOfGeneratedLakesAndOnlyWhenAskedFor) {
  TrainingConfig c = TinyAcrossLakes();
  c.lakes.pond_fraction = 0.5;
  TrainingConfig parsed;
  ASSERT_TRUE(ApplyTrainingJson(ToJson(c), parsed).ok());
  EXPECT_DOUBLE_EQ(parsed.lakes.pond_fraction, 0.5);
  EXPECT_FALSE(ToJson(TinyAcrossLakes())["lakes"].contains("pond_fraction"));
  TrainingConfig refused;
  nlohmann::json too_many = ToJson(c);
  too_many["lakes"]["pond_fraction"] = 1.5;
  EXPECT_FALSE(ApplyTrainingJson(too_many, refused).ok());

  const GridMap map = testing::OpenLake(20, 16);
  std::unique_ptr<DdqnTrainer> with = DdqnTrainer::Create(c, map).take();
  std::unique_ptr<DdqnTrainer> without = DdqnTrainer::Create(TinyAcrossLakes(), map).take();
  int ponds = 0, generated = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const std::string drawn = with->SettingOf(k).map;
    ponds += drawn.rfind("pond-", 0) == 0;
    generated += drawn != "ypacarai";
    EXPECT_EQ(without->SettingOf(k).map.rfind("pond-", 0), std::string::npos);
  }
  // Half the episodes are generated (generated_fraction), half of those ponds.
  EXPECT_NEAR(ponds / static_cast<double>(n), 0.25, 0.04);
  EXPECT_NEAR(generated / static_cast<double>(n), 0.5, 0.05);
}

TEST(DdqnTrainer, TrainsAcrossLakesAndResumesExactly) {
  ConfigureTorchForCpu();
  const GridMap map = testing::OpenLake(20, 16);
  std::unique_ptr<DdqnTrainer> straight = DdqnTrainer::Create(TinyAcrossLakes(), map).take();
  std::vector<EpisodeLog> a;
  while (!straight->done()) a.push_back(straight->RunEpisode());
  const std::string dir = TempDir("lakes");
  std::unique_ptr<DdqnTrainer> first = DdqnTrainer::Create(TinyAcrossLakes(), map).take();
  std::vector<EpisodeLog> b;
  for (int k = 0; k < 3; ++k) b.push_back(first->RunEpisode());
  ASSERT_TRUE(first->SaveCheckpoint(dir).ok());
  first.reset();
  std::unique_ptr<DdqnTrainer> second = DdqnTrainer::Create(TinyAcrossLakes(), map).take();
  ASSERT_TRUE(second->LoadCheckpoint(dir).ok());
  while (!second->done()) b.push_back(second->RunEpisode());
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].episode_return, b[k].episode_return) << k;
    EXPECT_EQ(a[k].loss, b[k].loss) << k;
  }
  EXPECT_GT(a.back().updates, 0);
  std::filesystem::remove_all(dir);
}

TEST(DdqnTrainer, ManyLakesNeedTheMapAgnosticNetworkAndKnownMaps) {
  TrainingConfig c = TinyAcrossLakes();
  c.learner.network.architecture = "egocentric";
  Result<std::unique_ptr<DdqnTrainer>> t = DdqnTrainer::Create(c, testing::OpenLake(20, 16));
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find("needs a map-agnostic network"), std::string::npos) << t.message();
  c = TinyAcrossLakes();
  c.lakes.maps = {"atlantis"};
  t = DdqnTrainer::Create(c, testing::OpenLake(20, 16));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.message().rfind("lakes.maps: map \"atlantis\"", 0), 0u) << t.message();
  TrainingConfig parsed;
  EXPECT_EQ(ApplyTrainingJson(nlohmann::json::parse(R"({"lakes": {"agents": [3, 1]}})"), parsed)
                .message(),
            "lakes.agents: expected [min, max] fleet sizes, 1 <= min <= max <= 64");
  ASSERT_TRUE(ApplyTrainingJson(ToJson(TinyAcrossLakes()), parsed).ok());
  EXPECT_EQ(ToJson(parsed), ToJson(TinyAcrossLakes()));
}

TEST(TrainingRun, WarmStartsFromAPolicysWeightsAndRefusesToAlsoResume) {
  ConfigureTorchForCpu();
  const GridMap map = testing::OpenLake(20, 16);
  const std::string first = TempDir("warm_a"), second = TempDir("warm_b");
  TrainingConfig c = Tiny();
  c.episodes = 2;
  ASSERT_TRUE(RunTraining(c, map, first, TrainingStart{}).ok());
  std::unique_ptr<DdqnLearner> trained =
      DdqnLearner::FromPolicyFile(first + "/policy.pt", map).take();
  std::vector<float> at_start;
  TrainingRunHooks hooks;
  hooks.on_start = [&](DdqnTrainer& t) { at_start = t.learner().FlatParameters(); };
  c.learner.seed = 7;  // another initialisation, replaced by the policy's weights
  Result<TrainingRunResult> warm =
      RunTraining(c, map, second, TrainingStart{false, first + "/policy.pt"}, hooks);
  ASSERT_TRUE(warm.ok()) << warm.message();
  EXPECT_EQ(at_start, trained->FlatParameters());
  const Result<TrainingRunResult> both =
      RunTraining(c, map, second, TrainingStart{true, first + "/policy.pt"});
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.message().find("give one of them"), std::string::npos) << both.message();
  std::filesystem::remove_all(first);
  std::filesystem::remove_all(second);
}

// A run killed between checkpoints (a Slurm time limit) left log lines for episodes
// after its checkpoint: resuming plays them again and writes each episode's line once,
// the same as an uninterrupted run's.
TEST(TrainingRun, AResumeAfterAKillBetweenCheckpointsWritesEachEpisodeOnce) {
  ConfigureTorchForCpu();
  const GridMap map = testing::OpenLake(20, 16);
  const std::string whole = TempDir("cut_whole"), cut = TempDir("cut_resumed");
  TrainingConfig c = Tiny();
  c.episodes = 8;
  c.checkpoint_every = 3;
  c.eval_every = 2;
  ASSERT_TRUE(RunTraining(c, map, whole, TrainingStart{}).ok());
  // The killed run: stopped at its checkpoint after episode 6 of 8...
  TrainingRunHooks hooks;
  int played = 0;
  hooks.on_episode = [&](const EpisodeLog&) { ++played; };
  hooks.should_stop = [&] { return played == 6; };
  ASSERT_TRUE(RunTraining(c, map, cut, TrainingStart{}, hooks).ok());
  // ...then on to a line for episode 6 and an evaluation after it, never checkpointed.
  std::ofstream(cut + "/log.csv", std::ios::app) << "6,1,1,1,0.1,0.4,16,64,100,0.1\n";
  std::ofstream(cut + "/eval.csv", std::ios::app) << "8,0.1,0.2,3\n";
  ASSERT_TRUE(RunTraining(c, map, cut, TrainingStart{true, ""}).ok());
  auto column = [](const std::string& path, int columns) {
    std::ifstream in(path);
    std::vector<std::string> rows;
    for (std::string line; std::getline(in, line);) {
      std::string kept;
      std::stringstream cells(line);
      std::string cell;
      for (int k = 0; k < columns && std::getline(cells, cell, ','); ++k) kept += cell + ",";
      rows.push_back(kept);
    }
    return rows;
  };
  const std::vector<std::string> a = column(whole + "/log.csv", 2), b = column(cut + "/log.csv", 2);
  EXPECT_EQ(a.size(), 9u);  // the header and 8 episodes
  EXPECT_EQ(a, b);          // episode and return, line for line
  EXPECT_EQ(column(whole + "/eval.csv", 3), column(cut + "/eval.csv", 3));
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(cut);
}

}  // namespace
}  // namespace lakewatch
