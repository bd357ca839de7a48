#include "rl/ddqn_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/episode.h"
#include "rl/ddqn_planner.h"

namespace lakewatch {

namespace {

using nlohmann::json;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Strict reading of one object: every key must be known.
Status CheckKeys(const json& j, const std::string& path, const std::set<std::string>& known) {
  if (!j.is_object()) return Status::Error(path + ": expected an object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()) && it.key() != "$comment")
      return Status::Error((path.empty() ? "" : path + ".") + it.key() + ": unknown key");
  return Status::Ok();
}

template <typename T>
Status Read(const json& j, const std::string& path, const std::string& key, T& out, double lo,
            double hi) {
  if (!j.contains(key)) return Status::Ok();
  const json& v = j[key];
  const std::string where = (path.empty() ? "" : path + ".") + key;
  if (!v.is_number()) return Status::Error(where + ": expected a number");
  if (std::is_integral<T>::value && !v.is_number_integer())
    return Status::Error(where + ": expected an integer");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) {
    std::ostringstream msg;
    msg << where << ": " << x << " is outside [" << lo << ", " << hi << "]";
    return Status::Error(msg.str());
  }
  out = static_cast<T>(v.get<double>());
  return Status::Ok();
}

#define LW_TRY(expr)                  \
  do {                                \
    ::lakewatch::Status _st = (expr); \
    if (!_st.ok()) return _st;        \
  } while (0)

Status ReadChoice(const json& j, const std::string& path, const std::string& key,
                  const std::vector<std::string>& names, int& out) {
  if (!j.contains(key)) return Status::Ok();
  const std::string where = (path.empty() ? "" : path + ".") + key;
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  if (!j[key].is_string()) return Status::Error(where + ": expected one of " + all);
  const auto it = std::find(names.begin(), names.end(), j[key].get<std::string>());
  if (it == names.end())
    return Status::Error(where + ": \"" + j[key].get<std::string>() + "\" is not one of " + all);
  out = static_cast<int>(it - names.begin());
  return Status::Ok();
}

}  // namespace

Status ApplyTrainingJson(const json& j, TrainingConfig& c) {
  LW_TRY(CheckKeys(
      j, "",
      {"environment", "network", "learner", "replay", "episodes", "batch_size", "train_every",
       "learning_starts", "epsilon", "beta", "exploration", "eval", "checkpoint_every"}));
  if (j.contains("environment")) {
    Status st = ApplyJson(j["environment"], c.environment);
    if (!st.ok()) return Status::Error("environment." + st.message());
  }
  if (j.contains("network")) {
    LW_TRY(CheckKeys(j["network"], "network", {"architecture"}));
    if (j["network"].contains("architecture")) {
      if (!j["network"]["architecture"].is_string())
        return Status::Error("network.architecture: expected a name");
      c.learner.network.architecture = j["network"]["architecture"].get<std::string>();
      QNetworkSpec spec = c.learner.network;
      spec.rows = spec.cols = 58;
      LW_TRY(spec.Validate());
    }
  }
  if (j.contains("learner")) {
    const json& l = j["learner"];
    LW_TRY(CheckKeys(
        l, "learner",
        {"learning_rate", "gamma", "tau", "target_update", "next_state", "seed", "reward_scale"}));
    LW_TRY(Read(l, "learner", "reward_scale", c.learner.reward_scale, 1e-9, 1e9));
    LW_TRY(Read(l, "learner", "learning_rate", c.learner.learning_rate, 0.0, 1.0));
    LW_TRY(Read(l, "learner", "gamma", c.learner.gamma, 0.0, 1.0));
    LW_TRY(Read(l, "learner", "tau", c.learner.tau, 0.0, 1.0));
    LW_TRY(Read(l, "learner", "seed", c.learner.seed, 0, 1e18));
    int v = static_cast<int>(c.learner.target_update);
    LW_TRY(ReadChoice(l, "learner", "target_update", {"polyak", "none"}, v));
    c.learner.target_update = static_cast<TargetUpdate>(v);
    v = static_cast<int>(c.learner.next_state);
    LW_TRY(ReadChoice(l, "learner", "next_state", {"true", "corrupted"}, v));
    c.learner.next_state = static_cast<NextStateStorage>(v);
  }
  if (j.contains("replay")) {
    const json& r = j["replay"];
    LW_TRY(CheckKeys(r, "replay", {"capacity", "alpha", "priority"}));
    LW_TRY(Read(r, "replay", "capacity", c.replay.capacity, 1, 2e7));
    LW_TRY(Read(r, "replay", "alpha", c.replay.alpha, 0.0, 1.0));
    int v = static_cast<int>(c.replay.priority);
    LW_TRY(ReadChoice(r, "replay", "priority", {"squared_error", "absolute_error"}, v));
    c.replay.priority = static_cast<PriorityForm>(v);
  }
  LW_TRY(Read(j, "", "episodes", c.episodes, 1, 1e8));
  LW_TRY(Read(j, "", "batch_size", c.batch_size, 1, 4096));
  LW_TRY(Read(j, "", "train_every", c.train_every, 1, 1e6));
  LW_TRY(Read(j, "", "learning_starts", c.learning_starts, 0, 1e8));
  LW_TRY(Read(j, "", "checkpoint_every", c.checkpoint_every, 0, 1e8));
  if (j.contains("epsilon")) {
    const json& e = j["epsilon"];
    LW_TRY(CheckKeys(e, "epsilon", {"start", "end", "fraction"}));
    LW_TRY(Read(e, "epsilon", "start", c.epsilon_start, 0.0, 1.0));
    LW_TRY(Read(e, "epsilon", "end", c.epsilon_end, 0.0, 1.0));
    LW_TRY(Read(e, "epsilon", "fraction", c.epsilon_fraction, 1e-9, 1.0));
  }
  if (j.contains("beta")) {
    const json& b = j["beta"];
    LW_TRY(CheckKeys(b, "beta", {"schedule", "start", "end", "fraction", "constant"}));
    int v = static_cast<int>(c.beta);
    LW_TRY(ReadChoice(b, "beta", "schedule", {"annealed", "constant"}, v));
    c.beta = static_cast<BetaSchedule>(v);
    LW_TRY(Read(b, "beta", "start", c.beta_start, 0.0, 1.0));
    LW_TRY(Read(b, "beta", "end", c.beta_end, 0.0, 1.0));
    LW_TRY(Read(b, "beta", "fraction", c.beta_fraction, 1e-9, 1.0));
    LW_TRY(Read(b, "beta", "constant", c.beta_constant, 0.0, 1.0));
  }
  int v = static_cast<int>(c.exploration);
  LW_TRY(ReadChoice(j, "", "exploration", {"per_fleet_step", "per_agent"}, v));
  c.exploration = static_cast<ExplorationDraw>(v);
  if (j.contains("eval")) {
    const json& e = j["eval"];
    LW_TRY(CheckKeys(e, "eval", {"every", "episodes", "seed", "sds"}));
    LW_TRY(Read(e, "eval", "every", c.eval_every, 0, 1e8));
    LW_TRY(Read(e, "eval", "episodes", c.eval_episodes, 1, 1e6));
    LW_TRY(Read(e, "eval", "seed", c.eval_seed, 0, 1e18));
    if (e.contains("sds")) {
      if (!e["sds"].is_array() || e["sds"].empty()) return Status::Error("eval.sds: expected SDs");
      c.eval_sds = e["sds"].get<std::vector<double>>();
    }
  }
  return Status::Ok();
}

json ToJson(const TrainingConfig& c) {
  return {{"environment", ToJson(c.environment)},
          {"network", {{"architecture", c.learner.network.architecture}}},
          {"learner",
           {{"learning_rate", c.learner.learning_rate},
            {"gamma", c.learner.gamma},
            {"tau", c.learner.tau},
            {"target_update", c.learner.target_update == TargetUpdate::kPolyak ? "polyak" : "none"},
            {"next_state", c.learner.next_state == NextStateStorage::kTrue ? "true" : "corrupted"},
            {"seed", c.learner.seed},
            {"reward_scale", c.learner.reward_scale}}},
          {"replay",
           {{"capacity", c.replay.capacity},
            {"alpha", c.replay.alpha},
            {"priority", c.replay.priority == PriorityForm::kSquaredError ? "squared_error"
                                                                          : "absolute_error"}}},
          {"episodes", c.episodes},
          {"batch_size", c.batch_size},
          {"train_every", c.train_every},
          {"learning_starts", c.learning_starts},
          {"epsilon",
           {{"start", c.epsilon_start}, {"end", c.epsilon_end}, {"fraction", c.epsilon_fraction}}},
          {"beta",
           {{"schedule", c.beta == BetaSchedule::kAnnealed ? "annealed" : "constant"},
            {"start", c.beta_start},
            {"end", c.beta_end},
            {"fraction", c.beta_fraction},
            {"constant", c.beta_constant}}},
          {"exploration",
           c.exploration == ExplorationDraw::kPerFleetStep ? "per_fleet_step" : "per_agent"},
          {"eval",
           {{"every", c.eval_every},
            {"episodes", c.eval_episodes},
            {"seed", c.eval_seed},
            {"sds", c.eval_sds}}},
          {"checkpoint_every", c.checkpoint_every}};
}

DdqnTrainer::DdqnTrainer(const TrainingConfig& config, Scenario scenario)
    : config_(config),
      scenario_(std::move(scenario)),
      rng_(Rng::ForStream(config.environment.seed, 0, Stream::kExploration)) {}

DdqnTrainer::~DdqnTrainer() = default;

Result<std::unique_ptr<DdqnTrainer>> DdqnTrainer::Create(const TrainingConfig& config,
                                                         GridMap map) {
  Result<Scenario> scenario = Scenario::Create(config.environment, map);
  if (!scenario.ok()) return scenario.status();
  Result<std::unique_ptr<DdqnLearner>> learner = DdqnLearner::Create(config.learner, map);
  if (!learner.ok()) return learner.status();
  std::unique_ptr<DdqnTrainer> t(new DdqnTrainer(config, scenario.take()));
  t->learner_ = std::shared_ptr<DdqnLearner>(learner.take());
  t->buffer_ = std::make_unique<ReplayBuffer>(
      config.replay, static_cast<int>(map.water_cells().size()), config.environment.num_agents());
  t->started_ = Now();
  return t;
}

void DdqnTrainer::BecomeActor(std::function<void(Transition)> sink, double fixed_epsilon,
                              uint64_t seed_offset) {
  sink_ = std::move(sink);
  fixed_epsilon_ = fixed_epsilon;
  seed_offset_ = seed_offset;
  rng_ = Rng::ForStream(config_.environment.seed, seed_offset, Stream::kExploration);
}

double DdqnTrainer::epsilon() const {
  if (fixed_epsilon_ >= 0.0) return fixed_epsilon_;
  const double p = static_cast<double>(episode_) / config_.episodes;
  const double e = config_.epsilon_start -
                   (config_.epsilon_start - config_.epsilon_end) * p / config_.epsilon_fraction;
  return std::max(config_.epsilon_end, e);
}

double ScheduledBeta(const TrainingConfig& c, double progress) {
  if (c.beta == BetaSchedule::kConstant) return c.beta_constant;
  return c.beta_start + (c.beta_end - c.beta_start) * std::min(1.0, progress / c.beta_fraction);
}

DdqnLearner::UpdateResult TrainOnReplay(DdqnLearner& learner, ReplayBuffer& buffer, int batch_size,
                                        double beta, Rng& rng) {
  const SampledBatch s = buffer.Sample(batch_size, beta, rng);
  std::vector<Transition> batch;
  for (int i : s.indices) batch.push_back(buffer.at(i));
  DdqnLearner::UpdateResult u = learner.Update(batch, s.weights);
  buffer.UpdatePriorities(s.indices, u.td_errors);
  return u;
}

double DdqnTrainer::beta() const {
  return ScheduledBeta(config_, static_cast<double>(episode_) / config_.episodes);
}

EpisodeLog DdqnTrainer::RunEpisode() {
  LW_CHECK(!done());
  const uint64_t index = seed_offset_ + static_cast<uint64_t>(episode_);
  if (!episode_state_) {
    episode_state_ = std::make_unique<Episode>(scenario_, index);
  } else {
    episode_state_->Reset(index);
  }
  Episode& e = *episode_state_;
  EpisodeLog log;
  log.episode = episode_;
  log.epsilon = epsilon();
  log.beta = beta();
  const GridMap& map = scenario_.map();
  const int n = scenario_.num_agents();
  std::vector<Observation> obs(n), next(n);
  double loss_sum = 0.0;
  while (!e.done()) {
    std::vector<int> acting;
    for (int i = 0; i < n; ++i)
      if (e.agents()[i].active) acting.push_back(i), e.Observe(i, obs[i]);
    // Exploration: one draw for the fleet (reference) or one per agent (Algorithm 1).
    std::vector<int> actions;
    if (config_.exploration == ExplorationDraw::kPerFleetStep) {
      actions = MaskedDdqnActions(e, *learner_, rng_.Uniform() < log.epsilon, rng_);
    } else {
      // Per agent: the greedy Q vector, replaced for the agents whose draw falls under epsilon.
      std::vector<const Observation*> ptrs;
      for (int i : acting) ptrs.push_back(&obs[i]);
      const std::vector<QValues> values = learner_->Q(ptrs);
      std::vector<QValues> q(n);
      for (QValues& v : q) v.fill(0.0);
      for (size_t k = 0; k < acting.size(); ++k) {
        q[acting[k]] = values[k];
        if (rng_.Uniform() < log.epsilon)
          for (double& v : q[acting[k]]) v = rng_.Uniform();
      }
      actions = MaskedActions(e, std::move(q), /*no_go_back=*/true);
    }
    e.Step(actions);
    double reward = 0.0;
    for (int i : acting) {
      e.Observe(i, next[i]);
      Transition t;
      t.observation = Compress(map, obs[i]);
      t.next_observation = Compress(map, next[i]);
      t.action = actions[i];
      t.reward = static_cast<float>(e.agents()[i].last_reward);
      t.done = !e.agents()[i].active;  // the agent's own done flag
      if (sink_) {
        sink_(std::move(t));
      } else {
        buffer_->Add(t);
      }
      reward += e.agents()[i].last_reward;
    }
    log.episode_return += reward / n;
    ++log.length;
    ++fleet_steps_;
    if (!sink_ && fleet_steps_ % config_.train_every == 0 && episode_ >= config_.learning_starts &&
        buffer_->size() >= config_.batch_size) {
      loss_sum += TrainOnReplay(*learner_, *buffer_, config_.batch_size, log.beta, rng_).loss;
      ++log.updates;
    }
  }
  log.loss = log.updates ? loss_sum / log.updates : 0.0;
  log.fleet_steps = fleet_steps_;
  log.buffer_size = buffer_->size();
  ++episode_;
  log.seconds = Now() - started_;
  return log;
}

EvaluationLog DdqnTrainer::Evaluate() {
  EnvironmentConfig config = config_.environment;
  config.seed = config_.eval_seed;
  config.fleet.random_sds = false;
  config.fleet.sensor_sds = config_.eval_sds;
  Result<Scenario> scenario = Scenario::Create(config, scenario_.map());
  LW_CHECK(scenario.ok());
  EvaluationLog log;
  log.episode = episode_;
  DdqnPlanner planner(learner_);
  for (int k = 0; k < config_.eval_episodes; ++k) {
    Episode e(scenario.value(), static_cast<uint64_t>(k));
    planner.Reset(e);
    double ret = 0.0;
    while (!e.done()) {
      e.Step(planner.Act(e));
      double r = 0.0;
      for (const AgentState& a : e.agents()) r += a.acted_last ? a.last_reward : 0.0;
      ret += r / static_cast<double>(e.agents().size());
    }
    log.rmse_100 += e.metrics().rmse / config_.eval_episodes;
    log.wrmse_peaks_100 += e.metrics().wrmse_peaks / config_.eval_episodes;
    log.episode_return += ret / config_.eval_episodes;
  }
  return log;
}

Status DdqnTrainer::SaveCheckpoint(const std::string& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(dir + ": cannot create: " + ec.message());
  Status st = learner_->Save(dir + "/policy.pt");
  if (!st.ok()) return st;
  st = WriteFileAtomically(dir + "/replay.bin", buffer_->Serialize());
  if (!st.ok()) return st;
  const json state = {{"episode", episode_},
                      {"fleet_steps", fleet_steps_},
                      {"rng", rng_.State()},
                      {"config", ToJson(config_)}};
  // Written last: a checkpoint counts once its state file is there.
  return WriteFileAtomically(dir + "/trainer.json", state.dump(1) + "\n");
}

Status DdqnTrainer::LoadCheckpoint(const std::string& dir) {
  std::ifstream in(dir + "/trainer.json");
  if (!in) return Status::Error(dir + ": no checkpoint (trainer.json) to resume from");
  json state;
  try {
    state = json::parse(in);
  } catch (const json::parse_error& e) {
    return Status::Error(dir + "/trainer.json: invalid JSON: " + e.what());
  }
  // The episode count may grow (train further); everything else must be the same.
  json saved = state.value("config", json()), current = ToJson(config_);
  saved.erase("episodes");
  current.erase("episodes");
  if (saved != current)
    return Status::Error(dir + ": the checkpoint was made with another training config");
  Status st = learner_->Load(dir + "/policy.pt");
  if (!st.ok()) return st;
  std::ifstream replay(dir + "/replay.bin", std::ios::binary);
  std::stringstream blob;
  blob << replay.rdbuf();
  st = buffer_->Deserialize(blob.str());
  if (!st.ok()) return Status::Error(dir + "/replay.bin: " + st.message());
  episode_ = state["episode"].get<int>();
  fleet_steps_ = state["fleet_steps"].get<int64_t>();
  rng_.Restore(state["rng"].get<std::vector<uint64_t>>());
  return Status::Ok();
}

}  // namespace lakewatch
