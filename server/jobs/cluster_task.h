// A job run on a cluster, from the side of its tasks. The server writes the job's shared
// folder (cluster dir/<job id>/):
//   task.json   what to run: the job's type and spec as submitted, the shard count, the
//               actors, the policy to plan with (copied into policy/)
//   job.sbatch  the batch script: `lakewatch jobs task DIR` in every task (through srun
//               when a learner has actors)
// and each task, `lakewatch jobs task DIR` on a node, runs its part of the job from
// task.json exactly as the server's own workers run it:
//   evaluate  shard K of N (K from --task, SLURM_ARRAY_TASK_ID or a Kubernetes Indexed
//             Job's JOB_COMPLETION_INDEX) into part-K.json, its progress into progress-K.txt
//   train     the single-process trainer into train/, or with actors the Ape-X learner
//             (SLURM_PROCID 0) and actors (1..K) meeting at LAKEWATCH_RENDEZVOUS; a run
//             that finds its checkpoint resumes from it (a job resubmitted after its time
//             limit), and SIGTERM (Slurm's warning before the limit kills) checkpoints and ends
// Every task leaves exit-K.txt ("0" or "1 <why>"): the outcome outlives Slurm's memory.
#pragma once

#include <optional>
#include <string>

#include "core/status.h"
#include "jobs/job_spec.h"

namespace lakewatch {

struct ClusterTask {
  std::string job_id;
  JobType type = JobType::kTrain;  // train or evaluate
  std::string spec_json;           // as submitted
  int shards = 1;                  // evaluate: the array's size
  int actors = 0;                  // train: 0 runs the single-process trainer
  std::string policy;              // evaluate with ddqn: the policy file, relative to the folder
};

// task.json's document (also the Kubernetes manifest's ConfigMap).
std::string ClusterTaskToJson(const ClusterTask& task);
Status WriteClusterTask(const std::string& dir, const ClusterTask& task);
Result<ClusterTask> ReadClusterTask(const std::string& dir);

// The batch script every cluster job runs (arguments: the lakewatch binary, the folder).
std::string ClusterBatchScript();

// Where a task's part of the job lives in the folder.
std::string PartPath(const std::string& dir, int shard);
std::string ProgressPath(const std::string& dir, int shard);
std::string ExitPath(const std::string& dir, int task);
std::string TrainDir(const std::string& dir);

// Runs one task of the job in `dir` (see above); `task` overrides the index the
// environment gives. Writes the task's exit file either way.
Status RunClusterTask(const std::string& dir, std::optional<int> task);

}  // namespace lakewatch
