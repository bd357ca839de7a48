#include "jobs/cluster_task.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/stop_signals.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "evaluation/evaluation_json.h"
#include "rl/ddqn_planner.h"
#include "rl/distributed_training.h"
#include "rl/training_run.h"

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// An integer from the environment, or none.
std::optional<int> EnvInt(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return std::nullopt;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*end != '\0' || n < 0 || n > 1000000) return std::nullopt;
  return static_cast<int>(n);
}

Status RunEvaluateTask(const std::string& dir, const ClusterTask& task, int shard) {
  if (shard < 0 || shard >= task.shards)
    return Status::InvalidArgument("task " + std::to_string(shard) + ": the job has shards 0.." +
                                   std::to_string(task.shards - 1));
  JobLimits limits;  // the server checked the spec against its own limits at submission
  limits.max_evaluation_episodes = 1 << 30;
  JobSpec read = TrainJobSpec{};
  LW_ASSIGN_OR_RETURN(read, ReadJobSpec(JobType::kEvaluate, task.spec_json, limits));
  EvaluateJobSpec in = std::get<EvaluateJobSpec>(std::move(read));
  std::shared_ptr<DdqnLearner> learner;
  if (!task.policy.empty()) {
    std::unique_ptr<DdqnLearner> loaded;
    LW_ASSIGN_OR_RETURN(loaded, DdqnLearner::FromPolicyFile(dir + "/" + task.policy, in.spec.map));
    learner = std::move(loaded);
  }
  in.spec.make_planner = PlannersWithDdqn(learner, 0.0);
  in.spec.threads = EnvInt("SLURM_CPUS_PER_TASK").value_or(1);
  in.spec.shard_index = shard;
  in.spec.shard_count = task.shards;
  in.spec.cancel = StopSignals::flag();
  auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
  const std::string progress = ProgressPath(dir, shard);
  EvaluationResult result;
  LW_ASSIGN_OR_RETURN(result, RunEvaluation(in.spec, [&](int done, int total) {
                        const auto now = std::chrono::steady_clock::now();
                        if (done < total && now - last < std::chrono::seconds(1)) return;
                        last = now;
                        (void)WriteFileAtomically(
                            progress, std::to_string(done) + " " + std::to_string(total) + "\n");
                      }));
  return WriteFileAtomically(PartPath(dir, shard), PartialToJson(result).dump() + "\n");
}

Status RunTrainTask(const std::string& dir, const ClusterTask& task) {
  JobLimits limits;
  limits.max_train_episodes = 1 << 30;
  limits.max_replay_capacity = 1 << 30;
  JobSpec read = TrainJobSpec{};
  LW_ASSIGN_OR_RETURN(read, ReadJobSpec(JobType::kTrain, task.spec_json, limits));
  TrainJobSpec in = std::get<TrainJobSpec>(std::move(read));
  const std::string out = TrainDir(dir);
  const bool resume = fs::exists(out + "/checkpoint/policy.pt");
  if (task.actors == 0) {
    TrainingRunHooks hooks;
    hooks.should_stop = [] { return StopSignals::flag()->load(); };
    const bool single_resume = fs::exists(out + "/checkpoint/trainer.json");
    TrainingRunResult r;
    LW_ASSIGN_OR_RETURN(
        r, RunTraining(in.config, std::move(in.map), out, TrainingStart{single_resume, ""}, hooks));
    std::printf("train: %d episodes%s\n", r.episodes_done, r.stopped ? " (stopped: SIGTERM)" : "");
    return r.stopped ? Status::Unavailable("stopped by SIGTERM after a checkpoint") : Status::Ok();
  }
  DistributedOptions o;
  const char* rendezvous = std::getenv("LAKEWATCH_RENDEZVOUS");
  if (rendezvous == nullptr)
    return Status::InvalidArgument("a learner with actors needs LAKEWATCH_RENDEZVOUS");
  LW_RETURN_IF_ERROR(ParseRendezvous(rendezvous, o));
  o.world_size = task.actors + 1;
  o.rank = EnvInt("SLURM_PROCID").value_or(0);
  if (o.rank >= o.world_size)
    return Status::InvalidArgument("rank " + std::to_string(o.rank) + " of a world of " +
                                   std::to_string(o.world_size));
  if (o.rank > 0) {
    TrainingConfig actor = in.config;
    actor.episodes = 1 << 30;  // an actor plays until the learner stops it
    ActorReport a;
    LW_ASSIGN_OR_RETURN(a, RunActor(actor, std::move(in.map), o));
    std::printf("actor %d: %d episodes, %d weight updates\n", o.rank, a.episodes,
                a.weights_received);
    return Status::Ok();
  }
  o.resume = resume;
  LearnerHooks hooks;
  hooks.should_stop = [] { return StopSignals::flag()->load(); };
  hooks.on_actor_lost = [](int rank, const std::string& why) {
    std::printf("actor %d lost (%s); going on with the rest\n", rank, why.c_str());
  };
  LearnerReport r;
  LW_ASSIGN_OR_RETURN(r, RunLearner(in.config, std::move(in.map), out, o, hooks));
  std::printf("learner: %d episodes, %d updates%s\n", r.episodes, r.updates,
              r.stopped ? " (stopped: SIGTERM)" : "");
  return r.stopped ? Status::Unavailable("stopped by SIGTERM after a checkpoint") : Status::Ok();
}

}  // namespace

std::string PartPath(const std::string& dir, int shard) {
  return dir + "/part-" + std::to_string(shard) + ".json";
}
std::string ProgressPath(const std::string& dir, int shard) {
  return dir + "/progress-" + std::to_string(shard) + ".txt";
}
std::string ExitPath(const std::string& dir, int task) {
  return dir + "/exit-" + std::to_string(task) + ".txt";
}
std::string TrainDir(const std::string& dir) { return dir + "/train"; }

std::string ClusterTaskToJson(const ClusterTask& task) {
  return json{{"lakewatch_cluster_task", 1}, {"job", task.job_id},
              {"type", NameOf(task.type)},   {"spec", json::parse(task.spec_json)},
              {"shards", task.shards},       {"actors", task.actors},
              {"policy", task.policy}}
      .dump();
}

Status WriteClusterTask(const std::string& dir, const ClusterTask& task) {
  return WriteFileAtomically(dir + "/task.json", ClusterTaskToJson(task) + "\n");
}

Result<ClusterTask> ReadClusterTask(const std::string& dir) {
  json j;
  LW_ASSIGN_OR_RETURN(j, ReadJsonFile(dir + "/task.json", "cluster task"));
  const std::string where = dir + "/task.json";
  if (!j.is_object() || j.value("lakewatch_cluster_task", 0) != 1)
    return Status::InvalidArgument(where +
                                   ": not a Lakewatch cluster task (lakewatch_cluster_task: 1)");
  JsonReader r(j, where);
  LW_RETURN_IF_ERROR(
      r.OnlyKeys({"lakewatch_cluster_task", "job", "type", "spec", "shards", "actors", "policy"}));
  ClusterTask t;
  if (!j.contains("type") || !j["type"].is_string() || !j.contains("spec") ||
      !j["spec"].is_object())
    return Status::InvalidArgument(where + ": needs \"type\" and \"spec\"");
  const std::optional<JobType> type = JobTypeNamed(j["type"].get<std::string>());
  if (type != JobType::kTrain && type != JobType::kEvaluate)
    return Status::InvalidArgument(where + ": type: expected \"train\" or \"evaluate\"");
  t.type = *type;
  t.spec_json = j["spec"].dump();
  t.job_id = j.value("job", "");
  if (!j.value("shards", json(1)).is_number_integer() ||
      !j.value("actors", json(0)).is_number_integer() || !j.value("policy", json("")).is_string())
    return Status::InvalidArgument(where + ": shards and actors are integers, policy a path");
  t.shards = j.value("shards", 1);
  t.actors = j.value("actors", 0);
  t.policy = j.value("policy", "");
  if (t.shards < 1 || t.shards > 4096 || t.actors < 0 || t.actors > 256)
    return Status::InvalidArgument(where + ": shards in [1, 4096], actors in [0, 256]");
  if (t.policy.find("..") != std::string::npos || (!t.policy.empty() && t.policy[0] == '/'))
    return Status::InvalidArgument(where + ": policy: a path inside the job's folder");
  return t;
}

std::string ClusterBatchScript() {
  return R"sh(#!/bin/sh
# A Lakewatch job on Slurm, written by `lakewatch serve --executor slurm`.
# Arguments: the lakewatch binary (on every node) and the job's shared folder.
# Each task runs `lakewatch jobs task FOLDER`; a learner and its actors run as one
# step of SLURM_NTASKS tasks, meeting on the job's first node.
set -eu
bin=$1
dir=$2
if [ "${SLURM_NTASKS:-1}" -gt 1 ]; then
  first=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)
  LAKEWATCH_RENDEZVOUS="$first:$((20000 + SLURM_JOB_ID % 40000))"
  export LAKEWATCH_RENDEZVOUS
  exec srun --kill-on-bad-exit=0 "$bin" jobs task "$dir"
fi
exec "$bin" jobs task "$dir"
)sh";
}

Status RunClusterTask(const std::string& dir, std::optional<int> task) {
  // Slurm's SIGTERM before a time limit: checkpoint and end, to be resubmitted.
  const StopSignals stop({SIGTERM}, /*second_ends_at_once=*/false);
  Result<ClusterTask> read = ReadClusterTask(dir);
  if (!read.ok()) return read.status();
  const ClusterTask& t = read.value();
  int index = 0;
  if (task) {
    index = *task;
  } else if (t.type == JobType::kEvaluate) {
    const std::optional<int> from_env = EnvInt("SLURM_ARRAY_TASK_ID");
    index = from_env ? *from_env : EnvInt("JOB_COMPLETION_INDEX").value_or(0);
  } else {
    index = EnvInt("SLURM_PROCID").value_or(0);
  }
  Status st = Status::Ok();
  try {
    st = t.type == JobType::kEvaluate ? RunEvaluateTask(dir, t, index) : RunTrainTask(dir, t);
  } catch (const std::exception& e) {
    st = Status::Internal(e.what());
  }
  const std::string outcome = st.ok() ? "0\n" : "1 " + st.message() + "\n";
  if (t.type == JobType::kEvaluate || index == 0)
    (void)WriteFileAtomically(ExitPath(dir, index), outcome);
  return st;
}

}  // namespace lakewatch
