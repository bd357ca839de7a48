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
#include "core/config_json.h"
#include "core/episode.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/lake_generator.h"
#include "core/map_library.h"
#include "rl/ddqn_planner.h"
#include "rl/training_json.h"

namespace lakewatch {

namespace {

using nlohmann::json;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr std::array<EnumName<TargetUpdate>, 2> kTargetUpdateNames = {
    {{TargetUpdate::kPolyak, "polyak"}, {TargetUpdate::kNone, "none"}}};
constexpr std::array<EnumName<NextStateStorage>, 2> kNextStateNames = {
    {{NextStateStorage::kTrue, "true"}, {NextStateStorage::kCorrupted, "corrupted"}}};
constexpr std::array<EnumName<PriorityForm>, 2> kPriorityNames = {
    {{PriorityForm::kSquaredError, "squared_error"},
     {PriorityForm::kAbsoluteError, "absolute_error"}}};
constexpr std::array<EnumName<BetaSchedule>, 2> kBetaNames = {
    {{BetaSchedule::kAnnealed, "annealed"}, {BetaSchedule::kConstant, "constant"}}};
constexpr std::array<EnumName<ExplorationDraw>, 2> kExplorationNames = {
    {{ExplorationDraw::kPerFleetStep, "per_fleet_step"},
     {ExplorationDraw::kPerAgent, "per_agent"}}};

}  // namespace

Status ApplyTrainingJson(const json& j, TrainingConfig& c) {
  JsonReader top(j, "");
  LW_RETURN_IF_ERROR(top.ExpectObject());
  if (const json* env = top.Find("environment")) {
    Status st = ApplyJson(*env, c.environment);
    // The environment's reader names keys from its own top: prefix its section.
    if (!st.ok()) return Status::Error("environment." + st.message());
  }
  const json* section = nullptr;
  LW_RETURN_IF_ERROR(top.Object("network", section));
  if (section) {
    JsonReader r(*section, "network");
    LW_RETURN_IF_ERROR(r.String("architecture", c.learner.network.architecture));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
    QNetworkSpec spec = c.learner.network;
    spec.rows = spec.cols = 58;
    LW_RETURN_IF_ERROR(spec.Validate());
  }
  LW_RETURN_IF_ERROR(top.Object("learner", section));
  if (section) {
    JsonReader r(*section, "learner");
    LearnerConfig& l = c.learner;
    LW_RETURN_IF_ERROR(r.Integer("n_step", l.n_step, 1, 100));
    LW_RETURN_IF_ERROR(r.Number("reward_scale", l.reward_scale, 1e-9, 1e9));
    LW_RETURN_IF_ERROR(r.Number("learning_rate", l.learning_rate, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("gamma", l.gamma, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("tau", l.tau, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Integer("seed", l.seed, 0, 1000000000000000000));
    LW_RETURN_IF_ERROR(r.Enum("target_update", l.target_update, kTargetUpdateNames));
    LW_RETURN_IF_ERROR(r.Enum("next_state", l.next_state, kNextStateNames));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Object("replay", section));
  if (section) {
    JsonReader r(*section, "replay");
    LW_RETURN_IF_ERROR(r.Integer("capacity", c.replay.capacity, 1, 20000000));
    LW_RETURN_IF_ERROR(r.Number("alpha", c.replay.alpha, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Enum("priority", c.replay.priority, kPriorityNames));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Integer("episodes", c.episodes, 1, 100000000));
  LW_RETURN_IF_ERROR(top.Integer("batch_size", c.batch_size, 1, 4096));
  LW_RETURN_IF_ERROR(top.Integer("train_every", c.train_every, 1, 1000000));
  LW_RETURN_IF_ERROR(top.Integer("learning_starts", c.learning_starts, 0, 100000000));
  LW_RETURN_IF_ERROR(top.Integer("checkpoint_every", c.checkpoint_every, 0, 100000000));
  LW_RETURN_IF_ERROR(top.Object("epsilon", section));
  if (section) {
    JsonReader r(*section, "epsilon");
    LW_RETURN_IF_ERROR(r.Number("start", c.epsilon_start, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("end", c.epsilon_end, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("fraction", c.epsilon_fraction, 1e-9, 1.0));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Object("beta", section));
  if (section) {
    JsonReader r(*section, "beta");
    LW_RETURN_IF_ERROR(r.Enum("schedule", c.beta, kBetaNames));
    LW_RETURN_IF_ERROR(r.Number("start", c.beta_start, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("end", c.beta_end, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Number("fraction", c.beta_fraction, 1e-9, 1.0));
    LW_RETURN_IF_ERROR(r.Number("constant", c.beta_constant, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  LW_RETURN_IF_ERROR(top.Enum("exploration", c.exploration, kExplorationNames));
  LW_RETURN_IF_ERROR(top.Object("lakes", section));
  if (section) {
    JsonReader r(*section, "lakes");
    LW_RETURN_IF_ERROR(r.Strings("maps", c.lakes.maps));
    LW_RETURN_IF_ERROR(r.Number("generated_fraction", c.lakes.generated_fraction, 0.0, 1.0));
    LW_RETURN_IF_ERROR(r.Integer("generated_count", c.lakes.generated_count, 1, 4294967295));
    LW_RETURN_IF_ERROR(r.Number("pond_fraction", c.lakes.pond_fraction, 0.0, 1.0));
    if (const json* a = r.Find("agents")) {
      if (!a->is_array() || a->size() != 2 || !(*a)[0].is_number_integer() ||
          !(*a)[1].is_number_integer() || (*a)[0].get<int64_t>() < 1 ||
          (*a)[1].get<int64_t>() > 64 || (*a)[0].get<int64_t>() > (*a)[1].get<int64_t>())
        return Status::Error(
            "lakes.agents: expected [min, max] fleet sizes, 1 <= min <= max <= 64");
      c.lakes.min_agents = (*a)[0].get<int>();
      c.lakes.max_agents = (*a)[1].get<int>();
    }
    LW_RETURN_IF_ERROR(r.RejectUnknown());
    if (!c.lakes.maps.empty() && c.lakes.generated_fraction >= 1.0)
      return Status::Error("lakes: generated_fraction 1 leaves no episode for lakes.maps");
  }
  LW_RETURN_IF_ERROR(top.Object("eval", section));
  if (section) {
    JsonReader r(*section, "eval");
    LW_RETURN_IF_ERROR(r.Integer("every", c.eval_every, 0, 100000000));
    LW_RETURN_IF_ERROR(r.Integer("episodes", c.eval_episodes, 1, 1000000));
    LW_RETURN_IF_ERROR(r.Integer("seed", c.eval_seed, 0, 1000000000000000000));
    if (const json* sds = r.Find("sds")) {
      if (!sds->is_array() || sds->empty()) return Status::Error("eval.sds: expected SDs");
      c.eval_sds.clear();
      for (const json& sd : *sds) {
        if (!sd.is_number()) return Status::Error("eval.sds: expected SDs");
        c.eval_sds.push_back(sd.get<double>());
      }
    }
    LW_RETURN_IF_ERROR(r.RejectUnknown());
  }
  return top.RejectUnknown();
}

json ToJson(const TrainingConfig& c) {
  json out = {
      {"environment", ToJson(c.environment)},
      {"network", {{"architecture", c.learner.network.architecture}}},
      {"learner",
       {{"learning_rate", c.learner.learning_rate},
        {"gamma", c.learner.gamma},
        {"tau", c.learner.tau},
        {"target_update", NameOf(c.learner.target_update, kTargetUpdateNames)},
        {"next_state", NameOf(c.learner.next_state, kNextStateNames)},
        {"seed", c.learner.seed},
        {"reward_scale", c.learner.reward_scale},
        {"n_step", c.learner.n_step}}},
      {"replay",
       {{"capacity", c.replay.capacity},
        {"alpha", c.replay.alpha},
        {"priority", NameOf(c.replay.priority, kPriorityNames)}}},
      {"episodes", c.episodes},
      {"batch_size", c.batch_size},
      {"train_every", c.train_every},
      {"learning_starts", c.learning_starts},
      {"epsilon",
       {{"start", c.epsilon_start}, {"end", c.epsilon_end}, {"fraction", c.epsilon_fraction}}},
      {"beta",
       {{"schedule", NameOf(c.beta, kBetaNames)},
        {"start", c.beta_start},
        {"end", c.beta_end},
        {"fraction", c.beta_fraction},
        {"constant", c.beta_constant}}},
      {"exploration", NameOf(c.exploration, kExplorationNames)},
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
  // Absent: no ponds (so the configs of runs made before ponds read back the same).
  if (c.lakes.pond_fraction > 0.0) out["lakes"]["pond_fraction"] = c.lakes.pond_fraction;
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
        "(network.architecture \"foveated\" or \"foveated-clock\"); the " +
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
                              uint64_t seed_offset, int first_episode) {
  sink_ = std::move(sink);
  fixed_epsilon_ = fixed_epsilon;
  seed_offset_ = seed_offset;
  episode_ = first_episode;
  rng_ = Rng::ForStream(config_.environment.seed,
                        seed_offset + static_cast<uint64_t>(first_episode), Stream::kExploration);
}

DdqnTrainer::EpisodeSetting DdqnTrainer::SettingOf(uint64_t index) const {
  const LakeMix& mix = config_.lakes;
  if (!mix.active()) return {config_.environment.map, config_.environment.num_agents()};
  Rng rng = Rng::ForStream(config_.environment.seed, index, Stream::kLake, 1);
  EpisodeSetting s;
  if (mix.maps.empty() || rng.Uniform() < mix.generated_fraction) {
    // A mix without ponds makes no draw for them, so it draws the lakes it always drew.
    const bool pond = mix.pond_fraction > 0.0 && rng.Uniform() < mix.pond_fraction;
    s.map = (pond ? "pond-" : "lake-") + std::to_string(rng.UniformInt(mix.generated_count));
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
      actions = MaskedDdqnActions(e, {learner_.get()}, rng_.Uniform() < log.epsilon, rng_);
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
  const json state = ToJson(TrainerState{episode_, fleet_steps_, rng_.State(), ToJson(config_)});
  return WriteFileAtomically(dir + "/trainer.json", state.dump(1) + "\n");
}

Status DdqnTrainer::LoadCheckpoint(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/trainer.json"))
    return Status::Error(dir + ": no checkpoint (trainer.json) to resume from");
  Result<json> read = ReadJsonFile(dir + "/trainer.json", "checkpoint");
  if (!read.ok()) return read.status();
  Result<TrainerState> state = TrainerStateFromJson(read.value(), dir + "/trainer.json");
  if (!state.ok()) return state.status();
  // The episode count may grow (train further); everything else must be the same.
  json saved = state.value().config, current = ToJson(config_);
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
  episode_ = state.value().episode;
  fleet_steps_ = state.value().fleet_steps;
  rng_.Restore(state.value().rng);
  return Status::Ok();
}

}  // namespace lakewatch
