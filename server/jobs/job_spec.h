// What a job runs, typed: a train job's training config with its map, an evaluate job's
// suite with its policy and shard count, a sweep job's points; read from the job's JSON spec and
// bounded by the server's limits. Errors name the key under "spec." (the HTTP layer answers them
// 400).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"
#include "evaluation/evaluation.h"
#include "rl/ddqn_trainer.h"
#include "rl/training_sweep.h"

namespace lakewatch {

struct JobLimits {
  int max_running = 1;  // worker threads
  int max_queued = 16;  // PENDING jobs (429 beyond)
  int max_train_episodes = 100000;
  int max_replay_capacity = 1000000;
  int max_evaluation_episodes = 20000;  // fleets x planners x episodes
  int max_sweep_points = 64;
};

struct TrainJobSpec {
  TrainingConfig config;  // SDs drawn per episode unless the spec fixes them
  GridMap map;
};

// A suite (configs/eval/*.json: environment keys and an "evaluation" section) plus an
// optional "policy" for ddqn and "shards".
struct EvaluateJobSpec {
  EvaluationSpec spec;
  std::string policy;
  int shards = 1;  // run as this many shards on the machine's cores, then merged
};

// A training sweep, as `lakewatch train --sweep` reads it ({"base": TRAINING CONFIG, "grid":
// {"dotted.key": [values]}}), on built-in maps, plus an optional "evaluate" section: an
// evaluate job's spec whose planners (heuristics only, none by default) are compared with
// every point's trained policy, planner "ddqn:point-K", once all points are trained.
struct SweepJobSpec {
  std::vector<TrainingSweepPoint> points;
  std::optional<EvaluateJobSpec> evaluate;
  // Episodes to train (all points) plus episodes to evaluate: the job's progress total.
  int64_t TotalWork() const;
};

// The episodes an evaluation runs: fleets x planners x episodes (a job's progress total).
int64_t EpisodesToRun(const EvaluationSpec& spec);

Result<TrainJobSpec> ReadTrainJobSpec(const nlohmann::json& spec, const JobLimits& limits);
Result<EvaluateJobSpec> ReadEvaluateJobSpec(const nlohmann::json& spec, const JobLimits& limits);
Result<SweepJobSpec> ReadSweepJobSpec(const nlohmann::json& spec, const JobLimits& limits);

}  // namespace lakewatch
