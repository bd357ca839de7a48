#include "rl/ddqn_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/episode.h"
#include "core/json_file.h"
#include "core/lake_generator.h"
#include "core/map_library.h"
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
       "learning_starts", "epsilon", "beta", "exploration", "eval", "checkpoint_every", "lakes"}));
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
    LW_TRY(CheckKeys(l, "learner",
                     {"learning_rate", "gamma", "tau", "target_update", "next_state", "seed",
                      "reward_scale", "n_step"}));
    LW_TRY(Read(l, "learner", "n_step", c.learner.n_step, 1, 100));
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
  if (j.contains("lakes")) {
    const json& l = j["lakes"];
    LW_TRY(CheckKeys(l, "lakes", {"maps", "generated_fraction", "generated_count", "agents"}));
    if (l.contains("maps")) {
      if (!l["maps"].is_array())
        return Status::Error("lakes.maps: expected a list of built-in map names");
      c.lakes.maps.clear();
      for (const json& m : l["maps"]) {
        if (!m.is_string())
          return Status::Error("lakes.maps: expected a list of built-in map names");
        c.lakes.maps.push_back(m.get<std::string>());
      }
    }
    LW_TRY(Read(l, "lakes", "generated_fraction", c.lakes.generated_fraction, 0.0, 1.0));
    LW_TRY(Read(l, "lakes", "generated_count", c.lakes.generated_count, 1, 4294967295.0));
    if (l.contains("agents")) {
      const json& a = l["agents"];
      if (!a.is_array() || a.size() != 2 || !a[0].is_number_integer() ||
          !a[1].is_number_integer() || a[0].get<int64_t>() < 1 || a[1].get<int64_t>() > 64 ||
          a[0].get<int64_t>() > a[1].get<int64_t>())
        return Status::Error(
            "lakes.agents: expected [min, max] fleet sizes, 1 <= min <= max <= 64");
      c.lakes.min_agents = a[0].get<int>();
      c.lakes.max_agents = a[1].get<int>();
    }
    if (!c.lakes.maps.empty() && c.lakes.generated_fraction >= 1.0)
      return Status::Error("lakes: generated_fraction 1 leaves no episode for lakes.maps");
  }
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
  json out = {
      {"environment", ToJson(c.environment)},
      {"network", {{"architecture", c.learner.network.architecture}}},
      {"learner",
       {{"learning_rate", c.learner.learning_rate},
        {"gamma", c.learner.gamma},
        {"tau", c.learner.tau},
        {"target_update", c.learner.target_update == TargetUpdate::kPolyak ? "polyak" : "none"},
        {"next_state", c.learner.next_state == NextStateStorage::kTrue ? "true" : "corrupted"},
        {"seed", c.learner.seed},
        {"reward_scale", c.learner.reward_scale},
        {"n_step", c.learner.n_step}}},
      {"replay",
       {{"capacity", c.replay.capacity},
        {"alpha", c.replay.alpha},
        {"priority",
         c.replay.priority == PriorityForm::kSquaredError ? "squared_error" : "absolute_error"}}},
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
      {"checkpoint_every", c.checkpoint_every},
      {"lakes",
       {{"maps", c.lakes.maps},
        {"generated_fraction", c.lakes.generated_fraction},
        {"generated_count", c.lakes.generated_count}}}};
  // Absent: each episode's fleet is the environment's.
  if (c.lakes.min_agents > 0) out["lakes"]["agents"] = {c.lakes.min_agents, c.lakes.max_agents};
  return out;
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
  if (config.lakes.active() && !config.learner.network.map_agnostic())
    return Status::Error(
        "lakes: training on many lakes needs the map-agnostic network "
        "(network.architecture \"foveated\"); the " +
        config.learner.network.architecture + " network takes one map's size");
  if (config.learner.network.map_agnostic()) {
    t->buffer_ = std::make_unique<ReplayBuffer>(ReplayBuffer::ForFoveatedViews(config.replay));
  } else {
    t->buffer_ = std::make_unique<ReplayBuffer>(
        config.replay, static_cast<int>(map.water_cells().size()), config.environment.num_agents());
  }
  for (const std::string& name : config.lakes.maps) {
    Result<GridMap> m = LoadBuiltinMap(name);
    if (!m.ok()) return Status::Error("lakes.maps: " + m.message());
    t->builtin_maps_.emplace(name, m.take());
  }
  // Every fleet size of the mix must fit every map of it: checked once, here.
  if (config.lakes.active()) {
    for (int n = std::max(1, config.lakes.min_agents); n <= config.lakes.max_agents; ++n)
      for (const auto& [name, m] : t->builtin_maps_) {
        (void)m;
        if (Result<Scenario> sc = t->MakeScenario({name, n}); !sc.ok())
          return Status::Error("lakes: " + std::to_string(n) + " vehicles on " + name + ": " +
                               sc.message());
      }
  }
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

DdqnTrainer::EpisodeSetting DdqnTrainer::SettingOf(uint64_t index) const {
  const LakeMix& mix = config_.lakes;
  if (!mix.active()) return {config_.environment.map, config_.environment.num_agents()};
  Rng rng = Rng::ForStream(config_.environment.seed, index, Stream::kLake, 1);
  EpisodeSetting s;
  if (mix.maps.empty() || rng.Uniform() < mix.generated_fraction) {
    s.map = "lake-" + std::to_string(rng.UniformInt(mix.generated_count));
  } else {
    s.map = mix.maps[rng.UniformInt(mix.maps.size())];
  }
  const int lo = mix.min_agents > 0 ? mix.min_agents : config_.environment.num_agents();
  const int hi = mix.max_agents > 0 ? mix.max_agents : lo;
  s.agents = lo + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(hi - lo + 1)));
  return s;
}

Result<Scenario> DdqnTrainer::MakeScenario(const EpisodeSetting& setting) const {
  EnvironmentConfig env = config_.environment;
  env.map = setting.map;
  env.fleet.sensor_sds.assign(setting.agents, 0.5 * (env.fleet.sd_min + env.fleet.sd_max));
  env.fleet.random_sds = true;
  GridMap map;
  if (auto it = builtin_maps_.find(setting.map); it != builtin_maps_.end()) {
    map = it->second;
  } else {
    Result<GridMap> generated = GeneratedLakeByName(setting.map);
    if (!generated.ok()) return generated.status();
    map = generated.take();
  }
  // Each lake's own launch cells, permuted per episode; a fleet larger than them starts in
  // the area around them (built-in maps have 4, generated lakes 8).
  env.fleet.deployment_cells.clear();
  env.fleet.deployment = setting.agents > static_cast<int>(map.deployment_cells().size())
                             ? Deployment::kArea
                             : Deployment::kFixed;
  return Scenario::Create(env, std::move(map));
}

const Scenario& DdqnTrainer::ScenarioFor(uint64_t index) {
  if (!config_.lakes.active()) return scenario_;
  Result<Scenario> s = MakeScenario(SettingOf(index));
  LW_CHECK(s.ok());        // every setting of the mix was checked in Create
  episode_state_.reset();  // it points at the scenario it replaces
  drawn_ = std::make_unique<Scenario>(s.take());
  return *drawn_;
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
  const Scenario& scenario = ScenarioFor(index);
  if (!episode_state_) {
    episode_state_ = std::make_unique<Episode>(scenario, index);
  } else {
    episode_state_->Reset(index);
  }
  Episode& e = *episode_state_;
  EpisodeLog log;
  log.episode = episode_;
  log.epsilon = epsilon();
  log.beta = beta();
  const int n = scenario.num_agents();
  std::vector<Observation> obs(n), next(n);
  // n-step returns: each agent's last steps wait until n of them are known (or it is done).
  struct Pending {
    CompactObservation observation;
    int action = 0;
    double reward = 0.0;  // r_t + gamma r_t+1 + ... so far
    int steps = 0;
  };
  std::vector<std::deque<Pending>> pending(n);
  // o' of a step is the next step's o (nothing changes in between): encoded once.
  std::vector<std::optional<CompactObservation>> encoded(n);
  const int horizon = config_.learner.n_step;
  auto emit = [&](Pending& p, const CompactObservation& next_observation, bool done) {
    Transition t;
    t.observation = std::move(p.observation);
    t.next_observation = next_observation;
    t.action = p.action;
    t.reward = static_cast<float>(p.reward);
    t.done = done;
    if (sink_) {
      sink_(std::move(t));
    } else {
      buffer_->Add(t);
    }
  };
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
      const double r = e.agents()[i].last_reward;
      const bool done = !e.agents()[i].active;  // the agent's own done flag
      std::deque<Pending>& queue = pending[i];
      queue.push_back(
          {encoded[i] ? std::move(*encoded[i]) : learner_->Encode(obs[i]), actions[i], 0.0, 0});
      for (Pending& p : queue) p.reward += std::pow(config_.learner.gamma, p.steps++) * r;
      encoded[i] = learner_->Encode(next[i]);
      const CompactObservation& o_next = *encoded[i];
      if (done) {
        // No bootstrap past the end: every waiting step is emitted with its partial sum.
        for (Pending& p : queue) emit(p, o_next, true);
        queue.clear();
      } else if (queue.front().steps == horizon) {
        emit(queue.front(), o_next, false);
        queue.pop_front();
      }
      reward += r;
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
  if (!std::filesystem::exists(dir + "/trainer.json"))
    return Status::Error(dir + ": no checkpoint (trainer.json) to resume from");
  Result<json> read = ReadJsonFile(dir + "/trainer.json", "checkpoint");
  if (!read.ok()) return read.status();
  json state = read.take();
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
