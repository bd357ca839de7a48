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

}  // namespace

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
  // What only the map-agnostic network can do, refused in one wording for any other.
  auto needs_map_agnostic = [&config](const std::string& what) {
    return Status::InvalidArgument(
        what +
        " needs a map-agnostic network (network.architecture \"foveated\", "
        "\"foveated-clock\" or \"foveated-sigma\"); the " +
        config.learner.network.architecture + " network takes one map's size");
  };
  if (config.lakes.active() && !config.learner.network.map_agnostic())
    return needs_map_agnostic("lakes: training on many lakes");
  if (config.grid_views > 1 && !config.learner.network.map_agnostic())
    return needs_map_agnostic("grid_views: playing episodes through views of the grid");
  if (config.learner.network.map_agnostic()) {
    t->buffer_ = std::make_unique<ReplayBuffer>(ReplayBuffer::ForFoveatedViews(
        config.replay, config.learner.network.observation_channels()));
  } else {
    t->buffer_ = std::make_unique<ReplayBuffer>(
        config.replay, static_cast<int>(map.water_cells().size()), config.environment.num_agents());
  }
  for (const std::string& name : config.lakes.maps) {
    Result<GridMap> m = LoadBuiltinMap(name);
    if (!m.ok()) return Status::InvalidArgument("lakes.maps: " + m.message());
    t->builtin_maps_.emplace(name, m.take());
  }
  // Every fleet size of the mix must fit every map of it: checked once, here.
  if (config.lakes.active()) {
    for (int n = std::max(1, config.lakes.min_agents); n <= config.lakes.max_agents; ++n)
      for (const auto& [name, m] : t->builtin_maps_) {
        (void)m;
        if (Result<Scenario> sc = t->MakeScenario({name, n}); !sc.ok())
          return Status::InvalidArgument("lakes: " + std::to_string(n) + " vehicles on " + name +
                                         ": " + sc.message());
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

GridSymmetry DdqnTrainer::ViewOf(uint64_t index) const {
  if (config_.grid_views == 1) return {};
  Rng rng = Rng::ForStream(config_.environment.seed, index, Stream::kGridView);
  return GridSymmetries(config_.grid_views)[rng.UniformInt(config_.grid_views)];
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
  // The network reads the lake through `view` and its actions are stored as g a; the fleet
  // moves in the real lake (Q(o, a) = Q(g o, g a), ViewAveragedQ).
  const GridSymmetry view = ViewOf(index);
  Observation real;
  const KnowledgeChannel channel = e.config().observation.channel;
  const bool with_uncertainty = config_.learner.network.reads_uncertainty();
  auto observe = [&](int agent, Observation& seen) {
    if (view.identity()) {
      e.Observe(agent, seen, channel, with_uncertainty);
    } else {
      e.Observe(agent, real, channel, with_uncertainty);
      TransformObservation(view, real, seen);
    }
  };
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
  const bool per_agent = config_.exploration == ExplorationDraw::kPerAgent;
  while (!e.done()) {
    // o is read by the per-agent draw's Q values, and stored only on an agent's first step
    // (after it, the previous step's o' encoded is that o; MaskedDdqnActions observes alone).
    std::vector<int> acting;
    for (int i = 0; i < n; ++i) {
      if (!e.agents()[i].active) continue;
      acting.push_back(i);
      if (per_agent || !encoded[i]) observe(i, obs[i]);
    }
    // Exploration: one draw for the fleet (reference) or one per agent (Algorithm 1).
    std::vector<int> actions;
    if (!per_agent) {
      actions = MaskedDdqnActions(e, {learner_.get()}, rng_.Uniform() < log.epsilon, rng_, {view});
    } else {
      // Per agent: the greedy Q vector, replaced for the agents whose draw falls under epsilon.
      std::vector<const Observation*> ptrs;
      for (int i : acting) ptrs.push_back(&obs[i]);
      const std::vector<QValues> seen = learner_->Q(ptrs);  // in the view's actions
      std::vector<QValues> q(n);
      for (QValues& v : q) v.fill(0.0);
      for (size_t k = 0; k < acting.size(); ++k) {
        for (int a = 0; a < kActionCount; ++a) q[acting[k]][a] = seen[k][TransformAction(view, a)];
        if (rng_.Uniform() < log.epsilon)
          for (double& v : q[acting[k]]) v = rng_.Uniform();
      }
      actions = MaskedActions(e, std::move(q), /*no_go_back=*/true);
    }
    e.Step(actions);
    double reward = 0.0;
    for (int i : acting) {
      observe(i, next[i]);
      const double r = e.agents()[i].last_reward;
      const bool done = !e.agents()[i].active;  // the agent's own done flag
      std::deque<Pending>& queue = pending[i];
      queue.push_back({encoded[i] ? std::move(*encoded[i]) : learner_->Encode(obs[i]),
                       TransformAction(view, actions[i]), 0.0, 0});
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

EvaluationLog DdqnTrainer::Evaluate(const std::function<bool()>& should_stop) {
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
    if (should_stop && should_stop()) {
      log.stopped = true;
      return log;
    }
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
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());
  Status st = learner_->Save(dir + "/policy.pt");
  if (!st.ok()) return st;
  st = WriteFileAtomically(dir + "/replay.bin", buffer_->Serialize());
  if (!st.ok()) return st;
  const json state = ToJson(TrainerState{episode_, fleet_steps_, rng_.State(), ToJson(config_)});
  return WriteFileAtomically(dir + "/trainer.json", state.dump(1) + "\n");
}

Status DdqnTrainer::LoadCheckpoint(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/trainer.json"))
    return Status::InvalidArgument(dir + ": no checkpoint (trainer.json) to resume from");
  Result<json> read = ReadJsonFile(dir + "/trainer.json", "checkpoint");
  if (!read.ok()) return read.status();
  Result<TrainerState> state = TrainerStateFromJson(read.value(), dir + "/trainer.json");
  if (!state.ok()) return state.status();
  // The episode count may grow (train further); everything else must be the same. The saved
  // config is read back over the defaults first, so that a key this build added since the
  // checkpoint was written compares as its default, which is what that run trained with.
  TrainingConfig saved_config;
  const Status readable = ApplyTrainingJson(state.value().config, saved_config);
  if (!readable.ok())
    return Status::InvalidArgument(dir +
                                   "/trainer.json: its training config: " + readable.message());
  json saved = ToJson(saved_config), current = ToJson(config_);
  saved.erase("episodes");
  current.erase("episodes");
  if (saved != current)
    return Status::InvalidArgument(dir + ": the checkpoint was made with another training config");
  Status st = learner_->Load(dir + "/policy.pt");
  if (!st.ok()) return st;
  std::ifstream replay(dir + "/replay.bin", std::ios::binary);
  std::stringstream blob;
  blob << replay.rdbuf();
  st = buffer_->Deserialize(blob.str());
  if (!st.ok()) return Status::InvalidArgument(dir + "/replay.bin: " + st.message());
  episode_ = state.value().episode;
  fleet_steps_ = state.value().fleet_steps;
  rng_.Restore(state.value().rng);
  return Status::Ok();
}

}  // namespace lakewatch
