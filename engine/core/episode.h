// Episode: the mutable state of one mission (the MuJoCo "data"): the ground
// truth, the fleet, the GP surrogate, the knowledge map and the RNG streams.
// It advances one fleet step at a time, so a server or trainer can drive it.
//
// One fleet step (docs/implementation-notes.md §3-§6), for the agents active at its start:
//   1. K(x) = max(K(x), k_agent) at each agent's current cell (before moving);
//   2. move: spend the intended distance, stay put on a collision (land, off-grid,
//      or -- when enabled -- a destination shared with another agent);
//   3. read clip(Y + N(0, SD), 0, 1) at the new cell and add it to the GP;
//   4. fit the GP hyperparameters and predict mean and std;
//   5. reward each agent (reward.h);
//   6. an agent is done when its distance exceeds the budget; the fleet is done when
//      total collisions exceed max_collisions.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/action_mask.h"
#include "core/gp_model.h"
#include "core/knowledge_map.h"
#include "core/metrics.h"
#include "core/observation.h"
#include "core/reward.h"
#include "core/rng.h"
#include "core/scenario.h"

namespace lakewatch {

struct AgentState {
  Cell position;
  double sd = 0.0;          // sensor SD
  double knowledge = 0.0;   // k_agent
  double distance = 0.0;    // cells travelled, blocked moves included
  int collisions = 0;       // all blocked moves
  int land_collisions = 0;  // blocked by land or the grid's edge
  bool active = true;
  int last_action = -1;     // the action of the last step it took, -1 before its first
  bool acted_last = false;  // took part in the last step
  bool collided_last = false;
  bool sampled_last = false;  // its reading entered the GP in the last step
  double last_reading = 0.0;
  double last_reward = 0.0;
};

// Where an episode's readings come from: by default the simulated sensor (the ground
// truth at the cell plus the agent's noise, docs/implementation-notes.md §3); or the caller, for
// missions on real water where the vehicles report what they measured (field mode). Called once per
// sampling agent, in agent order, with the agent's index and the cell it is on; nullopt:
// that agent has no reading (a field mission before its vehicles' first reports).
// A reported value may be the mean of `count` readings taken at the cell in a row: it
// enters the GP with their variance SD² / count, the precision of all of them.
struct ReportedReading {
  double value = 0.0;
  int count = 1;
};
using ReadingSource = std::function<std::optional<ReportedReading>(int agent, const Cell& cell)>;

class Episode {
 public:
  // The episode `episode_index` of a run seeded with scenario.config().seed. With a
  // `readings` source no sensor noise is drawn: the source's values are the readings.
  Episode(const Scenario& scenario, uint64_t episode_index, ReadingSource readings = {});

  // Starts episode `episode_index` afresh (draws ground truth, SDs, deployment;
  // takes the first readings and fits the GP).
  void Reset(uint64_t episode_index);

  // Advances one fleet step. `actions[i]` in 0..7 for each active agent; entries
  // of inactive agents are ignored.
  void Step(const std::vector<int>& actions);

  // Field mode: advances one fleet step to the cells the vehicles reported (water cells;
  // nullopt: that vehicle did not report, so it neither moves nor samples this step).
  // The distance spent is the straight line between the cells, the action recorded the
  // direction of the move; readings come from the ReadingSource.
  void StepTo(const std::vector<std::optional<Cell>>& cells);

  // Where readings come from from now on (a copy of a field episode rolled forward with
  // the GP's mean standing in for the readings to come).
  void set_readings(ReadingSource readings) { readings_ = std::move(readings); }

  // Field mode, before the first step (t = 0): readings the vehicles took at their start
  // cells, without moving (what Reset does for all agents in simulation).
  void AddStartReadings(const std::vector<int>& agents);

  // Field mode: a vehicle joins the fleet at `start` (a water cell no active agent is on)
  // with sensor SD `sd`, as the last agent; it acts from the next step on. Returns its
  // index. A planner of the episode is told (Planner::AgentJoined).
  int AddAgent(const Cell& start, double sd);

  // Takes an agent out of the mission (a vehicle the operator retires): it no longer
  // acts; the episode is done when no agent is left.
  void Retire(int agent);

  bool done() const { return done_; }
  int t() const { return t_; }
  uint64_t episode_index() const { return episode_index_; }
  const Scenario& scenario() const { return *scenario_; }
  const GridMap& map() const { return scenario_->map(); }
  const EnvironmentConfig& config() const { return scenario_->config(); }
  const std::vector<AgentState>& agents() const { return agents_; }
  int num_active() const;
  int total_collisions() const { return total_collisions_; }
  int land_collisions() const;

  // Full-grid maps, row-major, land 0.
  const std::vector<double>& ground_truth() const { return truth_; }
  const std::vector<double>& mean_map() const { return mean_; }                // clipped to [0, 1]
  const std::vector<double>& std_map() const { return std_; }                  // posterior std
  const std::vector<double>& uncertainty_map() const { return uncertainty_; }  // clip(std/0.19)
  const KnowledgeMap& knowledge() const { return knowledge_; }
  const GpModel& gp() const { return *gp_; }

  const StepMetrics& metrics() const { return metrics_; }
  const std::vector<RewardTerms>& last_reward_terms() const { return reward_terms_; }

  // What planners see.
  FleetView fleet_view() const;
  void Observe(int agent, Observation& out) const;  // with the config's channel
  // With a given channel: a trained network is fed the channel it learnt on; with
  // `with_uncertainty`, also the uncertainty plane (observation.h, channel 5).
  void Observe(int agent, Observation& out, KnowledgeChannel channel,
               bool with_uncertainty = false) const;
  ActionSet SafeActions(int agent) const;

 private:
  void SampleAndFit(const std::vector<int>& samplers);
  // Steps 3-6 of a fleet step (readings and fit, rewards, termination, metrics) once
  // the acting agents have moved.
  void FinishStep(const std::vector<int>& acting, const std::vector<int>& actions,
                  const std::vector<bool>& collided);
  void UpdateMaps();

  const Scenario* scenario_;
  ReadingSource readings_;
  uint64_t episode_index_ = 0;
  Rng noise_rng_{0};
  std::vector<AgentState> agents_;
  std::vector<double> truth_;
  GpModelHandle gp_;
  KnowledgeMap knowledge_;
  std::vector<double> mean_, std_, uncertainty_;
  std::vector<double> mean_before_, uncertainty_before_;
  StepMetrics metrics_;
  std::vector<RewardTerms> reward_terms_;
  int t_ = 0;
  int total_collisions_ = 0;
  bool done_ = false;
};

}  // namespace lakewatch
