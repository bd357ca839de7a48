#include "rl/ddqn_learner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/map_library.h"
#include "core/scenario.h"
#include "evaluation/evaluation.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

// A compact observation on `map` with a uniform mean, one observer and one other agent.
CompactObservation Obs(const GridMap& map, uint16_t mean, Cell at, float sd) {
  CompactObservation o;
  o.mean.assign(map.water_cells().size(), mean);
  o.channel2.assign(map.water_cells().size(), 0);
  o.positions = {at, {3, 3}};
  o.knowledge = {0.8f, 0.5f};
  o.sd = sd;
  return o;
}

struct Toy {
  GridMap map = testing::OpenLake(16, 16);
  std::unique_ptr<DdqnLearner> learner;
  std::vector<Transition> batch;

  explicit Toy(LearnerConfig config = {}) {
    learner = DdqnLearner::Create(config, map).take();
    // Two transitions: one ends the agent's episode.
    Transition a, b;
    a.observation = Obs(map, 1000, {6, 6}, 0.05f);
    a.next_observation = Obs(map, 30000, {8, 6}, 0.05f);
    a.action = 0;
    a.reward = 2.5f;
    b.observation = Obs(map, 50000, {10, 10}, 0.3f);
    b.next_observation = Obs(map, 60000, {10, 12}, 0.3f);
    b.action = 2;
    b.reward = -1.0f;
    b.done = true;
    batch = {a, b};
  }
};

TEST(DdqnLearner, DoubleDqnTargetByHand) {
  Toy toy;
  const std::vector<const CompactObservation*> next = {&toy.batch[0].next_observation,
                                                       &toy.batch[1].next_observation};
  const std::vector<QValues> online = toy.learner->Q(next);
  const std::vector<QValues> target = toy.learner->TargetQ(next);
  const std::vector<double> y = toy.learner->Targets(toy.batch);
  // y_0 = r + gamma Q_target(o', argmax_a Q_online(o', a)); y_1 = r (done).
  const int best = ArgMax(online[0]);
  EXPECT_NEAR(y[0], 2.5 + 0.99 * target[0][best], 1e-5);
  EXPECT_NEAR(y[1], -1.0, 1e-6);
  // The target network starts as a copy of the online one.
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < kActionCount; ++a) EXPECT_NEAR(online[k][a], target[k][a], 1e-6);
}

TEST(DdqnLearner, UpdatesLowerTheLossAndPolyakMovesTheTargetByTau) {
  LearnerConfig config;
  config.learning_rate = 1e-3;
  Toy toy(config);
  const std::vector<const CompactObservation*> obs = {&toy.batch[0].observation};
  const double first = toy.learner->Update(toy.batch, {1.0, 1.0}).loss;
  double last = first;
  for (int i = 0; i < 30; ++i) last = toy.learner->Update(toy.batch, {1.0, 1.0}).loss;
  EXPECT_LT(last, first);
  // After updates the online network moved; the target followed only by tau per step.
  const double online = toy.learner->Q(obs)[0][0], target = toy.learner->TargetQ(obs)[0][0];
  EXPECT_NE(online, target);

  LearnerConfig frozen = config;
  frozen.target_update = TargetUpdate::kNone;  // the reference's bug: target never moves
  Toy t2(frozen);
  const double before = t2.learner->TargetQ(obs)[0][3];
  for (int i = 0; i < 5; ++i) t2.learner->Update(t2.batch, {1.0, 1.0});
  EXPECT_EQ(t2.learner->TargetQ(obs)[0][3], before);
}

TEST(DdqnLearner, RewardScaleScalesOnlyTheReward) {
  LearnerConfig config;
  config.reward_scale = 0.01;
  Toy toy(config);
  const std::vector<const CompactObservation*> next = {&toy.batch[0].next_observation};
  const int best = ArgMax(toy.learner->Q(next)[0]);
  const std::vector<double> y = toy.learner->Targets(toy.batch);
  EXPECT_NEAR(y[0], 0.01 * 2.5 + 0.99 * toy.learner->TargetQ(next)[0][best], 1e-5);
  EXPECT_NEAR(y[1], -0.01, 1e-7);
}

// The Munchausen target by hand, in double precision, from the target network's Q values:
//   pi = softmax(Q_target / tau), y = c r + alpha clip(tau ln pi(a | o), l0, 0)
//        + gamma (1 - done) sum_a' pi(a' | o') (Q_target(o', a') - tau ln pi(a' | o')).
struct SoftPolicy {
  std::array<double, kActionCount> log_pi{};
  double soft_value = 0.0;  // sum_a pi(a) (q(a) - tau ln pi(a))
};
SoftPolicy Soft(const QValues& q, double tau) {
  double top = q[0];
  for (double v : q) top = std::max(top, v);
  double sum = 0.0;
  for (double v : q) sum += std::exp((v - top) / tau);
  SoftPolicy s;
  for (int a = 0; a < kActionCount; ++a) {
    s.log_pi[a] = (q[a] - top) / tau - std::log(sum);
    s.soft_value += std::exp(s.log_pi[a]) * (q[a] - tau * s.log_pi[a]);
  }
  return s;
}

TEST(DdqnLearner, MunchausenTargetByHand) {
  LearnerConfig config;
  config.bootstrap = Bootstrap::kMunchausen;
  config.reward_scale = 0.5;
  config.munchausen_temperature = 0.05;  // pi neither uniform nor greedy
  Toy toy(config);
  const std::vector<const CompactObservation*> obs = {&toy.batch[0].observation,
                                                      &toy.batch[1].observation};
  const std::vector<const CompactObservation*> next = {&toy.batch[0].next_observation,
                                                       &toy.batch[1].next_observation};
  const std::vector<QValues> q = toy.learner->TargetQ(obs), q_next = toy.learner->TargetQ(next);
  const double tau = config.munchausen_temperature, alpha = config.munchausen_alpha;
  const SoftPolicy now0 = Soft(q[0], tau), now1 = Soft(q[1], tau), then0 = Soft(q_next[0], tau);
  const double bonus0 = alpha * std::clamp(tau * now0.log_pi[0], -1.0, 0.0);
  const double bonus1 = alpha * std::clamp(tau * now1.log_pi[2], -1.0, 0.0);
  // The case is not degenerate: the bonus and the entropy term are both felt.
  ASSERT_LT(bonus0, -1e-3);
  ASSERT_LT(bonus1, -1e-3);
  const double greedy = *std::max_element(q_next[0].begin(), q_next[0].end());
  ASSERT_GT(std::abs(then0.soft_value - greedy), 1e-3);

  const std::vector<double> y = toy.learner->Targets(toy.batch);
  EXPECT_NEAR(y[0], 0.5 * 2.5 + bonus0 + 0.99 * then0.soft_value, 2e-5);
  EXPECT_NEAR(y[1], 0.5 * -1.0 + bonus1, 2e-5);  // done: no bootstrap

  // The clip: with l0 above tau ln pi the bonus is alpha l0.
  config.munchausen_clip = -1e-5;
  Toy clipped(config);
  const std::vector<double> yc = clipped.learner->Targets(clipped.batch);
  EXPECT_NEAR(yc[1], 0.5 * -1.0 + alpha * -1e-5, 1e-6);

  // Updates towards it lower the loss.
  config.learning_rate = 1e-3;
  Toy learning(config);
  const double first = learning.learner->Update(learning.batch, {1.0, 1.0}).loss;
  double last = first;
  for (int i = 0; i < 30; ++i) last = learning.learner->Update(learning.batch, {1.0, 1.0}).loss;
  EXPECT_LT(last, first);
}

TEST(EgocentricView, ShiftsTheObserverToTheCentre) {
  // 2 rows x 3 cols per channel would be too small to see the shift: use 4 x 5.
  const int rows = 4, cols = 5, hw = rows * cols;
  std::vector<float> in(kObservationChannels * hw), out(in.size(), -1.0f);
  for (size_t i = 0; i < in.size(); ++i) in[i] = static_cast<float>(i + 1);
  EgocentricView(in.data(), rows, cols, {0, 0}, out.data());
  // out(i, j) = in(i - 2, j - 2): the observer's cell (0, 0) lands on (2, 2).
  EXPECT_EQ(out[2 * cols + 2], in[0]);
  EXPECT_EQ(out[3 * cols + 4], in[1 * cols + 2]);
  EXPECT_EQ(out[0], 0.0f);                            // shifted in from outside the map
  EXPECT_EQ(out[1 * cols + 4], 0.0f);                 // row -1
  EXPECT_EQ(out[3 * cols + 1], 0.0f);                 // column -1
  EXPECT_EQ(out[4 * hw + 2 * cols + 2], in[4 * hw]);  // every channel moves alike
  // Centred already: unchanged.
  EgocentricView(in.data(), rows, cols, {2, 2}, out.data());
  EXPECT_EQ(out, in);
  // Bottom-right corner: out(i, j) = in(i + 1, j + 2).
  EgocentricView(in.data(), rows, cols, {3, 4}, out.data());
  EXPECT_EQ(out[0], in[1 * cols + 2]);
  EXPECT_EQ(out[2 * cols + 2], in[3 * cols + 4]);
  EXPECT_EQ(out[3 * cols + 0], 0.0f);  // row 4 is outside
}

TEST(DdqnLearner, EgocentricNetworkIsTheCompactOneOnTheShiftedView) {
  // Same layers, so the same seed gives the same weights: with the observer already at
  // the centre (8, 8) of a 16 x 16 map the view is unchanged and Q is identical; with the
  // observer elsewhere the egocentric input differs and so does Q.
  const GridMap map = testing::OpenLake(16, 16);
  const CompactObservation centred = Obs(map, 20000, {8, 8}, 0.1f);
  const CompactObservation corner = Obs(map, 20000, {3, 12}, 0.1f);
  LearnerConfig ego;
  ego.network.architecture = "egocentric";
  std::unique_ptr<DdqnLearner> e = DdqnLearner::Create(ego, map).take();
  LearnerConfig compact;
  compact.network.architecture = "compact";
  std::unique_ptr<DdqnLearner> c = DdqnLearner::Create(compact, map).take();
  EXPECT_EQ(e->parameter_count(), c->parameter_count());
  EXPECT_EQ(e->Q({&centred})[0], c->Q({&centred})[0]);
  EXPECT_NE(e->Q({&corner})[0], c->Q({&corner})[0]);
}

TEST(DdqnLearner, NetworkOnlyPolicyFileIsSmallAndLoadsTheSameNetwork) {
  Toy toy;
  toy.learner->Update(toy.batch, {1.0, 1.0});
  const std::string base =
      (std::filesystem::temp_directory_path() / ("lakewatch_small_" + std::to_string(::getpid())))
          .string();
  ASSERT_TRUE(toy.learner->Save(base + "_full.pt").ok());
  ASSERT_TRUE(toy.learner->Save(base + "_net.pt", /*training_state=*/false).ok());
  const auto full = std::filesystem::file_size(base + "_full.pt");
  const auto net = std::filesystem::file_size(base + "_net.pt");
  EXPECT_LT(net * 3, full);  // online only, vs online + target + Adam's two moments
  Result<std::unique_ptr<DdqnLearner>> loaded =
      DdqnLearner::FromPolicyFile(base + "_net.pt", toy.map);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const std::vector<const CompactObservation*> obs = {&toy.batch[1].observation};
  EXPECT_EQ(loaded.value()->Q(obs)[0], toy.learner->Q(obs)[0]);
  // Its target starts as the online network.
  EXPECT_EQ(loaded.value()->TargetQ(obs)[0], toy.learner->Q(obs)[0]);
  std::filesystem::remove(base + "_full.pt");
  std::filesystem::remove(base + "_net.pt");
}

TEST(DdqnLearner, CheckpointRoundTripAndMismatchRefused) {
  Toy toy;
  toy.learner->Update(toy.batch, {1.0, 1.0});
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("lakewatch_policy_" + std::to_string(::getpid()) + ".pt"))
                               .string();
  ASSERT_TRUE(toy.learner->Save(path).ok());
  Toy other;
  LearnerConfig seeded;
  seeded.seed = 99;
  other.learner = DdqnLearner::Create(seeded, other.map).take();
  const std::vector<const CompactObservation*> obs = {&toy.batch[1].observation};
  EXPECT_NE(other.learner->Q(obs)[0][0], toy.learner->Q(obs)[0][0]);
  ASSERT_TRUE(other.learner->Load(path).ok());
  EXPECT_EQ(other.learner->Q(obs)[0][0], toy.learner->Q(obs)[0][0]);

  // Another map size, or the paper's architecture: refused, naming both.
  const GridMap bigger = testing::OpenLake(20, 16);
  std::unique_ptr<DdqnLearner> wrong_map = DdqnLearner::Create({}, bigger).take();
  const Status st = wrong_map->Load(path);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("trained for maps of 16x16 cells and this map is 20x16"),
            std::string::npos)
      << st.message();
  EXPECT_NE(st.message().find("map-agnostic"), std::string::npos) << st.message();
  LearnerConfig paper;
  paper.network.architecture = "paper";
  std::unique_ptr<DdqnLearner> wrong_arch = DdqnLearner::Create(paper, toy.map).take();
  EXPECT_NE(wrong_arch->Load(path).message().find("the policy's network is egocentric but this "
                                                  "run's is paper"),
            std::string::npos)
      << wrong_arch->Load(path).message();
  EXPECT_FALSE(wrong_arch->Load("/nonexistent/policy.pt").ok());
  std::filesystem::remove(path);
}

TEST(DdqnLearner, NetworkShapesAndBadArchitecture) {
  QNetworkSpec spec;  // egocentric (compact layers) on Ypacarai: 58x38 -> 28x18 -> 13x8 -> 6x3
  EXPECT_EQ(spec.architecture, "egocentric");
  EXPECT_EQ(spec.feature_count(), 16 * 6 * 3);
  spec.architecture = "paper";
  EXPECT_EQ(spec.feature_count(), 26624);  // 16 x 52 x 32 (docs/implementation-notes.md §8)
  spec.architecture = "huge";
  EXPECT_EQ(spec.Validate().message(),
            "network.architecture: \"huge\" is not one of compact, egocentric, foveated, "
            "foveated-clock, foveated-sigma, paper");
  LearnerConfig config;
  config.network.architecture = "huge";
  EXPECT_FALSE(DdqnLearner::Create(config, testing::OpenLake(16, 16)).ok());
}

// A loaded policy is fed the observation it was trained on (its run's config.json), not the
// episode's: the bundled network with a record saying O_sigma, on an O_K episode, acts as the
// same network with no record on an O_sigma episode.
TEST(DdqnLearner, APolicyIsFedTheObservationItWasTrainedOn) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lw-channel-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "sigma" / "snapshots");
  fs::create_directories(dir / "bare");
  const std::string bundled = BundledPolicyPath().value();
  fs::copy_file(bundled, dir / "sigma" / "policy.pt");
  fs::copy_file(bundled, dir / "bare" / "policy.pt");
  auto write = [](const fs::path& path, const std::string& text) { std::ofstream(path) << text; };
  write(dir / "sigma" / "config.json",
        R"({"environment": {"observation": {"channel": "uncertainty"}}})");
  EXPECT_EQ(ReadTrainedSettings((dir / "sigma" / "policy.pt").string()).value().channel,
            KnowledgeChannel::kUncertainty);
  EXPECT_EQ(
      ReadTrainedSettings((dir / "sigma" / "snapshots" / "episode_5.pt").string()).value().channel,
      KnowledgeChannel::kUncertainty);
  EXPECT_FALSE(
      ReadTrainedSettings((dir / "bare" / "policy.pt").string()).value().channel.has_value());
  EXPECT_EQ(ReadTrainedSettings(bundled).value().channel, KnowledgeChannel::kKnowledge);
  // A bare file name, from inside the snapshots folder, finds the run's config too.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir / "sigma" / "snapshots");
  const Result<TrainedSettings> relative = ReadTrainedSettings("episode_5.pt");
  fs::current_path(cwd);
  EXPECT_EQ(relative.value().channel, KnowledgeChannel::kUncertainty);

  const GridMap map = LoadBuiltinMap("ypacarai").take();
  auto learner = [&](const char* which) {
    Result<std::unique_ptr<DdqnLearner>> l =
        DdqnLearner::FromPolicyFile((dir / which / "policy.pt").string(), map);
    EXPECT_TRUE(l.ok()) << l.message();
    return std::shared_ptr<DdqnLearner>(l.take());
  };
  const std::shared_ptr<DdqnLearner> sigma = learner("sigma"), bare = learner("bare");
  EXPECT_EQ(sigma->trained_channel(), KnowledgeChannel::kUncertainty);
  EXPECT_FALSE(bare->trained_channel().has_value());
  auto actions = [&](const std::shared_ptr<DdqnLearner>& l, KnowledgeChannel channel) {
    EnvironmentConfig config;
    config.seed = 7;
    config.observation.channel = channel;
    const Scenario scenario = Scenario::Create(config, map).take();
    Episode episode(scenario, 0);
    DdqnPlanner planner(l);
    planner.Reset(episode);
    std::vector<std::vector<int>> all;
    for (int t = 0; t < 25 && !episode.done(); ++t) {
      all.push_back(planner.Act(episode));
      episode.Step(all.back());
    }
    return all;
  };
  const auto fed_sigma = actions(bare, KnowledgeChannel::kUncertainty);
  EXPECT_EQ(actions(sigma, KnowledgeChannel::kKnowledge), fed_sigma);
  // The test can fail: fed the other channel, the same network moves otherwise.
  EXPECT_NE(actions(bare, KnowledgeChannel::kKnowledge), fed_sigma);
  write(dir / "sigma" / "config.json", R"({"environment": {"observation": {"channel": "sky"}}})");
  Result<TrainedSettings> bad = ReadTrainedSettings((dir / "sigma" / "policy.pt").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("environment.observation.channel: \"sky\""), std::string::npos)
      << bad.message();
  fs::remove_all(dir);
}

// A policy trained through the views of the grid (grid_views in its run's config.json)
// plans through them unless told otherwise: the bundled network with a record saying 8
// views plans as the same network with no record told to plan through 8.
TEST(DdqnLearner, APolicyPlansThroughTheViewsItWasTrainedThrough) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lw-views-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (const char* which : {"views", "bare"}) {
    fs::create_directories(dir / which);
    fs::copy_file(BundledPolicyPath().value(), dir / which / "policy.pt");
  }
  auto write = [](const fs::path& path, const std::string& text) { std::ofstream(path) << text; };
  write(dir / "views" / "config.json", R"({"grid_views": 8})");
  const std::string views = (dir / "views" / "policy.pt").string();
  const std::string bare = (dir / "bare" / "policy.pt").string();
  EXPECT_EQ(ReadTrainedSettings(views).value().grid_views, 8);
  EXPECT_EQ(ReadTrainedSettings(bare).value().grid_views, 1);

  const GridMap map = LoadBuiltinMap("ypacarai").take();
  auto load = [&](const std::string& path) {
    Result<std::unique_ptr<DdqnLearner>> l = DdqnLearner::FromPolicyFile(path, map);
    EXPECT_TRUE(l.ok()) << l.message();
    return std::shared_ptr<DdqnLearner>(l.take());
  };
  const std::shared_ptr<DdqnLearner> trained = load(views), plain = load(bare);
  EXPECT_EQ(trained->trained_views(), 8);
  EXPECT_EQ(plain->trained_views(), 1);
  EnvironmentConfig config;
  config.seed = 7;
  const Scenario scenario = Scenario::Create(config, map).take();
  auto play = [&](const PlannerMaker& maker, const std::string& name) {
    Episode episode(scenario, 0);
    std::unique_ptr<Planner> planner = maker(name, config).take();
    planner->Reset(episode);
    std::vector<std::vector<int>> all;
    for (int t = 0; t < 25 && !episode.done(); ++t) {
      all.push_back(planner->Act(episode));
      episode.Step(all.back());
    }
    return all;
  };
  const auto through_eight = play(PlannersWithDdqn(plain, 0.0, 8), "ddqn");
  EXPECT_EQ(play(PlannersWithDdqn(trained, 0.0), "ddqn"), through_eight);
  // The test can fail: through one view the same network moves otherwise.
  EXPECT_NE(play(PlannersWithDdqn(trained, 0.0, 1), "ddqn"), through_eight);
  Result<PlannerMaker> named = PlannersWithPolicies({{"ddqn:views", {views}}}, map, 0.0);
  ASSERT_TRUE(named.ok()) << named.message();
  EXPECT_EQ(play(named.value(), "ddqn:views"), through_eight);

  write(dir / "views" / "config.json", R"({"grid_views": 3})");
  Result<std::unique_ptr<DdqnLearner>> bad = DdqnLearner::FromPolicyFile(views, map);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("grid_views: 3 is not 1, 4 or 8"), std::string::npos)
      << bad.message();
  write(dir / "views" / "config.json", "[8]");
  Result<TrainedSettings> not_an_object = ReadTrainedSettings(views);
  ASSERT_FALSE(not_an_object.ok());
  EXPECT_NE(not_an_object.message().find("is a JSON object"), std::string::npos)
      << not_an_object.message();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lakewatch
