// The evaluation harness: many episodes of several planners on several fleets,
// aggregated as the paper's Table 4 (docs/implementation-notes.md §11). Every planner sees the same
// ground truths and deployments for a seed (they come from the episode's own RNG
// streams); results do not depend on the thread count (each episode is a function
// of its seed and index, and results are kept in job order).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/metrics.h"
#include "core/status.h"
#include "core/sweep_grid.h"
#include "planners/planner.h"

namespace lakewatch {

// Makes a planner by name for a fleet's configuration (MakePlanner by default; the CLI
// adds "ddqn", which lives in the torch library).
using PlannerMaker =
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>;

struct EvaluationSpec {
  EnvironmentConfig config;  // the base; each fleet replaces fleet.sensor_sds
  GridMap map;
  std::vector<std::vector<double>> sd_sets;  // one fleet per set
  std::vector<std::string> planners;         // names for MakePlanner
  int episodes = 100;
  uint64_t first_episode = 0;
  int threads = 0;            // 0: every core
  PlannerMaker make_planner;  // empty: MakePlanner
  // Set to true (from any thread) to stop: no new episode starts, the call fails with
  // "evaluate: stopped".
  const std::atomic<bool>* cancel = nullptr;
  // Sharding: this run does only its share of the work units (a unit is one episode, or
  // all the episodes of a (fleet, planner) whose planner carries state from one episode
  // to the next). Units are numbered in (fleet, planner, episode) order and unit u goes
  // to shard u mod shard_count, so the shards 0..count-1 together are the unsharded run.
  int shard_index = 0;
  int shard_count = 1;
  int64_t shard_offset = 0;  // the number of this run's first unit (sweeps: the units before it)
};

// The number of work units of a run (see shard_index), for numbering a sweep's runs.
Result<int64_t> WorkUnits(const EvaluationSpec& spec);

// A point of a sweep of evaluations (evaluation_json.h reads sweep files): the values
// that make it a point, and its suite (the map left to the caller, as for a suite file).
struct SweepPoint {
  GridSettings settings;
  EvaluationSpec spec;
};

// A suite file: an environment config with an optional "evaluation" section
// (configs/eval/paper-table4.json). The map is left to the caller.
Result<EvaluationSpec> LoadEvaluationSuite(const std::string& path);

// One episode of one planner on one fleet, step by step from step 0.
struct EpisodeOutcome {
  int set = 0;
  int planner = 0;
  uint64_t episode = 0;
  std::vector<StepMetrics> metrics;
  std::vector<double> mean_rewards;  // mean over agents; 0 at step 0
  std::vector<int> active;
  int land_collisions = 0;
  int collisions = 0;
  int samples = 0;                  // GP training-set size at the end
  double accumulated_reward = 0.0;  // sum over steps of the mean reward (the reference's return)
  std::vector<double> step_ms;      // wall time of each step (planner + simulator)

  int steps() const { return static_cast<int>(metrics.size()) - 1; }
};

// Aggregates of one (planner, fleet) over its episodes.
struct GroupSummary {
  std::string planner;
  std::vector<double> sds;
  int episodes = 0;
  // rmse_33/66/100, wrmse_peaks_33/66/100, mse_33/66/100, wmse_peaks_33/66/100, r2_100,
  // crmse, cmse, return: mean and CI95 over episodes.
  std::map<std::string, MeanCi> metrics;
  double steps_mean = 0.0;
  double land_collisions_mean = 0.0;
  double samples_mean = 0.0;
  double step_ms_median = 0.0;
  // For figures: the mean and CI95 over episodes at every step 0..horizon-1 (each episode
  // forward-filled), and each episode's value at 100%.
  std::map<std::string, std::vector<MeanCi>> series;       // rmse, wrmse_peaks
  std::map<std::string, std::vector<double>> per_episode;  // rmse_100, wrmse_peaks_100, return
};

// The table's aggregation of episodes: values at 33/66/100% by the index rule, the
// cumulative sums over `horizon` forward-filled entries (51 by default), then means
// and CI95 = 1.96 std / sqrt(n).
GroupSummary Summarize(const std::string& planner, const std::vector<double>& sds,
                       const std::vector<const EpisodeOutcome*>& episodes, int horizon);

// The settings that make two partial results parts of the same run: config, map (name,
// shape, water cells), fleets, planners, episodes and the first episode.
struct RunIdentity {
  EnvironmentConfig config;
  std::string map_name;
  int map_rows = 0, map_cols = 0;
  uint64_t water_hash = 0;  // FNV-1a over the water mask
  std::vector<std::vector<double>> sd_sets;
  std::vector<std::string> planners;
  int episodes = 0;
  uint64_t first_episode = 0;
};
RunIdentity IdentityOf(const EvaluationSpec& spec);
bool SameRun(const RunIdentity& a, const RunIdentity& b);

struct EvaluationResult {
  EnvironmentConfig config;  // the resolved base configuration
  std::vector<std::vector<double>> sd_sets;
  std::vector<std::string> planners;
  std::vector<GroupSummary> groups;      // fleet-major, then planner
  std::vector<EpisodeOutcome> episodes;  // (fleet, planner, episode) order
  int threads = 1;
  double wall_seconds = 0.0;
  // A shard's result holds only its episodes, and no groups (merge computes them).
  int shard_index = 0;
  int shard_count = 1;
  RunIdentity run;  // what identifies the whole run, for merging
};

// Called with (episodes done, total) as episodes finish, from worker threads but never
// two at once.
using EvaluationProgress = std::function<void(int, int)>;

Result<EvaluationResult> RunEvaluation(const EvaluationSpec& spec,
                                       const EvaluationProgress& progress = {});

}  // namespace lakewatch
