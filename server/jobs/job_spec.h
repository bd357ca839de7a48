// What a job runs, typed: a train job's training config with its map, an evaluate job's
// suite with its policy and shard count, a sweep job's points, bounded by the server's
// limits; and a client's whole request. The JSON they are read from, at the route and again
// from the store by the worker, is read in one place: ReadJobRequest and ReadJobSpec below.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "api/job_types.h"
#include "api/run_labels.h"
#include "core/grid_map.h"
#include "core/status.h"
#include "evaluation/evaluation.h"
#include "jobs/cluster_settings.h"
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
  std::string policy;  // the network of planner "ddqn" ("": the bundled default)
  // Several networks compared at once, each its own planner "ddqn:NAME" (spec.planners
  // holds them before the heuristics); never together with "ddqn" itself.
  std::vector<std::string> policies;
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

// One job's spec, whichever its type.
using JobSpec = std::variant<TrainJobSpec, EvaluateJobSpec, SweepJobSpec>;
JobType TypeOf(const JobSpec& spec);
// The job's progress total: episodes to train, or fleets x planners x episodes to evaluate.
int64_t TotalWork(const JobSpec& spec);

// What a client asks for in POST /api/v1/jobs, read and checked.
struct JobRequest {
  JobSpec spec;
  std::string spec_json;      // the spec as submitted: stored, shown, and read again to run
  std::string submission_id;  // "": none (a retried submission returns the first job)
  ClusterRequest where;       // where it runs
  RunLabels labels;           // name, tags, notes: never part of the spec
};

// POST /api/v1/jobs's body ({"type", "spec", "submission_id", "executor", "cluster", "name",
// "tags", "notes"}): the spec
// read and checked against `limits`, where it runs against `cluster`'s settings. A failure
// names the key ("spec.episodes: at most 100000"); JSON that does not parse has the reason
// "invalid_json".
Result<JobRequest> ReadJobRequest(const std::string& body_json, const JobLimits& limits,
                                  const ClusterSettings& cluster);
// A stored spec read again to run it, by the same reader as ReadJobRequest's.
Result<JobSpec> ReadJobSpec(JobType type, const std::string& spec_json, const JobLimits& limits);

}  // namespace lakewatch
