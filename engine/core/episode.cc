#include "core/episode.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/ground_truth.h"
#include "core/sensor.h"
#include "core/status.h"

namespace lakewatch {

Episode::Episode(const Scenario& scenario, uint64_t episode_index, ReadingSource readings)
    : scenario_(&scenario),
      readings_(std::move(readings)),
      gp_(MakeGpModel(scenario.config().gp, scenario.map().rows(), scenario.map().cols(),
                      scenario.map().water_cells(), scenario.sample_capacity())),
      knowledge_(scenario.map()) {
  Reset(episode_index);
}

int Episode::land_collisions() const {
  int n = 0;
  for (const AgentState& a : agents_) n += a.land_collisions;
  return n;
}

int Episode::num_active() const {
  int n = 0;
  for (const AgentState& a : agents_) n += a.active;
  return n;
}

void Episode::Reset(uint64_t episode_index) {
  const EnvironmentConfig& cfg = config();
  const GridMap& map = scenario_->map();
  const uint64_t seed = cfg.seed;
  episode_index_ = episode_index;
  const int n = cfg.num_agents();

  Rng truth_rng = Rng::ForStream(seed, episode_index, Stream::kGroundTruth);
  truth_ = NormalizedShekelField(
      DrawShekelPeaks(cfg.ground_truth, map.rows(), map.cols(), truth_rng), map);

  agents_.assign(n, AgentState{});
  Rng sd_rng = Rng::ForStream(seed, episode_index, Stream::kSensorSds);
  const std::vector<double> sds =
      cfg.fleet.random_sds ? DrawSensorSds(n, cfg.fleet, sd_rng) : cfg.fleet.sensor_sds;
  for (int i = 0; i < n; ++i) {
    AgentState& a = agents_[i];
    a.sd = sds[i];
    a.knowledge = AgentKnowledgeValue(a.sd, cfg.fleet, cfg.observation.agent_knowledge);
  }

  Rng deploy_rng = Rng::ForStream(seed, episode_index, Stream::kDeployment);
  const std::vector<Cell>& cells = scenario_->deployment_cells();
  switch (cfg.fleet.deployment) {
    case Deployment::kAssigned:
      for (int i = 0; i < n; ++i) agents_[i].position = cells[i];
      break;
    case Deployment::kFixed: {
      const std::vector<int> perm = deploy_rng.Permutation(static_cast<int>(cells.size()));
      for (int i = 0; i < n; ++i) agents_[i].position = cells[perm[i]];
      break;
    }
    case Deployment::kArea:
    case Deployment::kRandom: {
      const std::vector<Cell>& pool = cfg.fleet.deployment == Deployment::kArea
                                          ? scenario_->deployment_area()
                                          : map.water_cells();
      const std::vector<int> perm = deploy_rng.Permutation(static_cast<int>(pool.size()));
      for (int i = 0; i < n; ++i) agents_[i].position = pool[perm[i]];
      break;
    }
  }

  noise_rng_ = Rng::ForStream(seed, episode_index, Stream::kSensorNoise);
  gp_->Reset();
  knowledge_.Clear();
  mean_.assign(map.size(), 0.0);
  std_.assign(map.size(), 0.0);
  uncertainty_.assign(map.size(), 0.0);
  reward_terms_.assign(n, RewardTerms{});
  t_ = 0;
  total_collisions_ = 0;
  done_ = false;

  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  SampleAndFit(all);  // with a ReadingSource, only the agents it has readings for
  for (AgentState& a : agents_) a.acted_last = true;
  metrics_ = ComputeStepMetrics(truth_, mean_, map.water_indices(), cfg.metrics);
}

void Episode::SampleAndFit(const std::vector<int>& samplers) {
  std::vector<GpSample> batch;
  batch.reserve(samplers.size());
  for (int i : samplers) {
    AgentState& a = agents_[i];
    const std::optional<ReportedReading> reading =
        readings_ ? readings_(i, a.position)
                  : ReportedReading{SensorReading(truth_[map().index(a.position)], a.sd, noise_rng_,
                                                  config().fleet.sensor_noise)};
    a.sampled_last = reading.has_value();
    if (!reading) continue;
    a.last_reading = reading->value;
    batch.push_back({a.position, a.last_reading, a.sd * a.sd / std::max(1, reading->count)});
  }
  if (batch.empty()) {
    // No reading yet (a field mission before its first report): the prior, mean 0 and
    // std sqrt(s). A later empty batch leaves the fitted maps as they are.
    if (gp_->num_samples() == 0) {
      for (int i : map().water_indices()) {
        mean_[i] = 0.0;
        std_[i] = std::sqrt(gp_->output_scale());
        uncertainty_[i] = std::clamp(std_[i] / config().gp.uncertainty_scale, 0.0, 1.0);
      }
    }
    return;
  }
  // Reported cells (field mode) may outnumber the moves the budget was sized by: room for
  // every new sample, doubling, never past the water cells.
  const int needed = gp_->num_samples() + static_cast<int>(batch.size());
  if (needed > gp_->capacity())
    gp_->Reserve(std::min(static_cast<int>(map().water_cells().size()),
                          std::max(needed, 2 * gp_->capacity())));
  gp_->AddSamples(batch);
  gp_->Fit();
  gp_->Predict();
  UpdateMaps();
}

void Episode::UpdateMaps() {
  const std::vector<int>& water = map().water_indices();
  const double scale = config().gp.uncertainty_scale;
  for (size_t p = 0; p < water.size(); ++p) {
    const int i = water[p];
    mean_[i] = std::clamp(gp_->mean()[p], 0.0, 1.0);
    std_[i] = gp_->stddev()[p];
    uncertainty_[i] = std::clamp(std_[i] / scale, 0.0, 1.0);
  }
}

void Episode::Step(const std::vector<int>& actions) {
  LW_CHECK(!done_);
  const EnvironmentConfig& cfg = config();
  const GridMap& map = scenario_->map();
  const int n = static_cast<int>(agents_.size());
  LW_CHECK(static_cast<int>(actions.size()) == n);

  std::vector<int> acting;
  for (int i = 0; i < n; ++i) {
    agents_[i].acted_last = agents_[i].active;
    agents_[i].sampled_last = false;
    if (agents_[i].active) acting.push_back(i);
  }

  // 1. Knowledge at the pre-move cells.
  for (int i : acting) knowledge_.Record(agents_[i].position, agents_[i].knowledge);

  // 2. Move.
  std::vector<Cell> dest(n);
  std::vector<bool> collided(n, false), on_land(n, false);
  for (int i : acting) {
    const int a = actions[i];
    LW_CHECK(a >= 0 && a < kActionCount);
    agents_[i].distance += ActionDistance(a, cfg.fleet.movement_length);
    dest[i] = ActionDestination(agents_[i].position, a, cfg.fleet.movement_length);
    collided[i] = on_land[i] = !map.IsWater(dest[i]);
  }
  if (cfg.fleet.collisions_within_fleet) {
    std::map<Cell, int> count;
    for (int i : acting) ++count[dest[i]];
    for (int i : acting)
      if (count[dest[i]] > 1) collided[i] = true;
  }
  for (int i : acting) {
    AgentState& a = agents_[i];
    a.last_action = actions[i];
    a.collided_last = collided[i];
    if (collided[i]) {
      ++a.collisions;
      a.land_collisions += on_land[i];
      ++total_collisions_;
    } else {
      a.position = dest[i];
    }
  }

  FinishStep(acting, actions, collided);
}

void Episode::StepTo(const std::vector<std::optional<Cell>>& cells) {
  LW_CHECK(!done_);
  const int n = static_cast<int>(agents_.size());
  LW_CHECK(static_cast<int>(cells.size()) == n);
  std::vector<int> acting, actions(n, 0);
  for (int i = 0; i < n; ++i) {
    agents_[i].acted_last = agents_[i].active && cells[i].has_value();
    agents_[i].sampled_last = false;
    if (agents_[i].acted_last) acting.push_back(i);
  }
  // 1. Knowledge at the pre-move cells, as in Step.
  for (int i : acting) knowledge_.Record(agents_[i].position, agents_[i].knowledge);
  // 2. The vehicles are where they say: the distance is the straight line in cells, the
  //    action the direction of the move (what no-go-back and the reward's cost use).
  for (int i : acting) {
    AgentState& a = agents_[i];
    const Cell to = *cells[i];
    LW_CHECK(map().IsWater(to));
    const double dr = to.row - a.position.row, dc = to.col - a.position.col;
    a.distance += std::sqrt(dr * dr + dc * dc);
    // A vehicle that stayed keeps its heading (no-go-back still refers to its last move).
    if (!(to == a.position)) a.last_action = ActionTowards(a.position, to);
    actions[i] = std::max(0, a.last_action);
    a.collided_last = false;
    a.position = to;
  }
  FinishStep(acting, actions, std::vector<bool>(n, false));
}

void Episode::FinishStep(const std::vector<int>& acting, const std::vector<int>& actions,
                         const std::vector<bool>& collided) {
  const EnvironmentConfig& cfg = config();
  const GridMap& map = scenario_->map();
  const int n = static_cast<int>(agents_.size());
  // 3-4. Read, fit, predict; keep the maps from before for the reward.
  mean_before_ = mean_;
  uncertainty_before_ = uncertainty_;
  SampleAndFit(acting);

  // 5. Rewards.
  RewardInputs in;
  in.map = &map;
  in.influence_radius = cfg.fleet.influence_radius;
  in.mean_before = &mean_before_;
  in.mean_after = &mean_;
  in.uncertainty_before = &uncertainty_before_;
  in.uncertainty_after = &uncertainty_;
  in.knowledge = &knowledge_;
  in.truth = &truth_;
  in.peak_threshold = cfg.metrics.peak_threshold;
  in.acting.assign(n, false);
  in.collided = collided;
  in.actions.assign(n, 0);
  in.readings.assign(n, 0.0);
  for (const AgentState& a : agents_) {
    in.positions.push_back(a.position);
    in.sds.push_back(a.sd);
    in.knowledge_values.push_back(a.knowledge);
  }
  for (int i : acting) {
    in.acting[i] = true;
    in.actions[i] = actions[i];
    in.readings[i] = agents_[i].last_reading;
  }
  const std::vector<double> rewards = ComputeRewards(in, cfg.reward, &reward_terms_);
  for (int i = 0; i < n; ++i) agents_[i].last_reward = rewards[i];

  // 6. Termination.
  for (int i : acting)
    if (agents_[i].distance > cfg.fleet.budget) agents_[i].active = false;
  if (total_collisions_ > cfg.fleet.max_collisions)
    for (AgentState& a : agents_) a.active = false;
  done_ = num_active() == 0;
  ++t_;
  metrics_ = ComputeStepMetrics(truth_, mean_, map.water_indices(), cfg.metrics);
}

void Episode::AddStartReadings(const std::vector<int>& agents) {
  LW_CHECK(t_ == 0 && !done_);
  SampleAndFit(agents);
  metrics_ = ComputeStepMetrics(truth_, mean_, map().water_indices(), config().metrics);
}

int Episode::AddAgent(const Cell& start, double sd) {
  LW_CHECK(!done_ && map().IsWater(start));
  const EnvironmentConfig& cfg = config();
  AgentState a;
  a.position = start;
  a.sd = sd;
  a.knowledge = AgentKnowledgeValue(sd, cfg.fleet, cfg.observation.agent_knowledge);
  a.acted_last = false;  // it took no part in the step the fleet is at
  agents_.push_back(a);
  reward_terms_.emplace_back();
  gp_->Reserve(scenario_->SampleCapacity(static_cast<int>(agents_.size())));
  return static_cast<int>(agents_.size()) - 1;
}

void Episode::Retire(int agent) {
  LW_CHECK(agent >= 0 && agent < static_cast<int>(agents_.size()));
  agents_[agent].active = false;
  done_ = num_active() == 0;
}

FleetView Episode::fleet_view() const {
  FleetView v;
  for (const AgentState& a : agents_) {
    v.positions.push_back(a.position);
    v.knowledge_values.push_back(a.knowledge);
    v.sds.push_back(a.sd);
    v.active.push_back(a.active);
  }
  return v;
}

void Episode::Observe(int agent, Observation& out) const {
  Observe(agent, out, config().observation.channel);
}

void Episode::Observe(int agent, Observation& out, KnowledgeChannel channel,
                      bool with_uncertainty) const {
  // Channel 2 of O (Eq. 9): the knowledge map (O_K) or the GP's uncertainty (O_sigma).
  const std::vector<double>& ch2 =
      channel == KnowledgeChannel::kKnowledge ? knowledge_.values() : uncertainty_;
  BuildObservation(map(), mean_, ch2, fleet_view(), agent, out,
                   with_uncertainty ? &uncertainty_ : nullptr);
  const double budget = config().fleet.budget;
  out.budget_left =
      budget > 0.0 ? std::clamp(1.0 - agents_[agent].distance / budget, 0.0, 1.0) : 0.0;
}

ActionSet Episode::SafeActions(int agent) const {
  return lakewatch::SafeActions(map(), agents_[agent].position, config().fleet.movement_length);
}

}  // namespace lakewatch
