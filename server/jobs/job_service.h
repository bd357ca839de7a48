// The jobs resource: training runs, evaluations and training sweeps with typed specs
// (never a command line), queued and run on the service's worker threads, PENDING ->
// RUNNING -> SUCCEEDED | FAILED | STOPPED. Progress, logs and metrics go to SQLite as they happen
// and to the job's WebSocket topic; artifacts (CSV, JSON, policies, checkpoints) are
// files under the data folder, indexed in SQLite and downloaded by id. A job that was
// RUNNING when the server died is FAILED with reason "server_restart" on the next start;
// PENDING jobs are queued again.
// A job whose executor is "slurm" (cluster_settings.h) is submitted to Slurm instead and
// watched from a thread of its own (cluster_runs.cc): its state follows Slurm's, its logs,
// metrics and progress are read from its shared folder as they appear, a stop cancels it,
// a time limit resubmits it to resume from its checkpoint, and a restarted server
// re-attaches to it.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/job_types.h"
#include "api/page.h"
#include "common/policy_cache.h"
#include "common/publisher.h"
#include "jobs/cluster_record.h"
#include "jobs/cluster_settings.h"
#include "jobs/job_recorder.h"
#include "jobs/job_spec.h"
#include "jobs/job_store.h"
#include "store/database.h"

namespace lakewatch {

class JobService {
 public:
  JobService(Database& db, Publisher& publisher, PolicyCache& policies, std::string jobs_dir,
             JobLimits limits, ClusterSettings cluster = {});
  ~JobService();  // stops the running jobs (STOPPED) and joins the workers
  Status Init();  // restart recovery, then the workers

  // What a request is read against (ReadJobRequest): this server's limits and cluster.
  const JobLimits& limits() const { return limits_; }
  const ClusterSettings& cluster() const { return cluster_; }

  // Each fails with a Status naming what was wrong (invalid argument, not found, conflict,
  // exhausted) or the database's failure (I/O).
  Result<JobView> Create(const JobRequest& request, bool* created);
  Result<CountedPage<JobView>> List(const ListQuery& query) { return store_.List(query); }
  Result<JobView> Label(const std::string& id, const RunLabelsEdit& edit) {
    LW_RETURN_IF_ERROR(store_.Label(id, edit));
    return store_.Get(id);
  }
  Result<JobView> Get(const std::string& id);
  Result<Page<JobEvent>> Events(const std::string& id, const std::string& kind,
                                const std::string& page_token, int limit);
  Result<std::vector<ArtifactView>> Artifacts(const std::string& id);
  Result<ArtifactFile> Artifact(const std::string& job_id, const std::string& artifact_id);
  Result<JobStop> Stop(const std::string& id);
  Status Delete(const std::string& id);

  // The policies that train and sweep jobs produced.
  Result<std::vector<TrainedPolicy>> TrainedPolicies();

 private:
  // The queue: jobs waiting for a worker, and every job running here or watched on a
  // cluster, with the flag that asks it to stop.
  struct Running {
    std::atomic<bool> stop{false};
    bool on_cluster = false;  // the server's shutdown leaves it running there
  };
  void Worker();
  void Execute(const std::string& id);
  // Waits `seconds`, or less when the job is stopped or the server stops; true if the
  // server is stopping.
  bool PauseOrShutdown(const Running& running, double seconds);

  // The local runs (job_runs.cc). Each ends at its first failure, returned; a stopped run
  // returns Ok.
  Status Run(const std::string& id, const JobSpec& spec, Running& running);
  Status RunTrain(const std::string& id, const TrainJobSpec& spec, Running& running);
  Status RunEvaluate(const std::string& id, const EvaluateJobSpec& spec, Running& running);
  Status RunSweep(const std::string& id, const SweepJobSpec& spec, Running& running);
  // Progress of a job made of parts: work done before this part, the job's total, its start.
  struct WorkDone {
    int64_t before = 0, total = 0;
    double started = 0.0;
  };
  // `spec` as `shards` shards on their own threads, merged.
  Result<EvaluationResult> EvaluateInShards(const std::string& id, EvaluationSpec spec, int shards,
                                            Running& running, const WorkDone& work);
  // result.json, table.md, steps.csv and figures into `dir`, as artifacts.
  Status RecordEvaluation(const std::string& id, const std::string& dir,
                          const EvaluationResult& evaluation);
  // An evaluate job's result document: the table's rows with their CIs, curves and
  // per-episode values.
  static std::string EvaluationSummary(const EvaluationResult& evaluation);
  // A training run's file as an artifact: its content type from its name.
  static const char* TrainingFileType(const std::string& file);

  // The cluster runs (cluster_runs.cc): a job watched on its own thread until it ends or
  // the server stops.
  void StartOnCluster(const std::string& id, std::shared_ptr<Running> running);
  void WatchOnCluster(const std::string& id, Running& running);
  // The shared folder written and the job submitted (or the tasks in `array` again).
  Status SubmitToCluster(const JobView& job, ClusterRecord& record, const std::string& array);
  // New log lines, metrics and progress from the shared folder.
  void ReadClusterFiles(const JobView& job, ClusterRecord& record);
  // A finished cluster job's results, as a local run records them.
  Status FinishEvaluateFromCluster(const JobView& job, const ClusterRecord& record);
  Status FinishTrainFromCluster(const JobView& job, const ClusterRecord& record);

  JobStore store_;
  JobRecorder recorder_;
  PolicyCache& policies_;
  std::string jobs_dir_;
  JobLimits limits_;
  ClusterSettings cluster_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> queue_;
  std::map<std::string, std::shared_ptr<Running>> running_;
  std::vector<std::thread> workers_;
  std::vector<std::thread> cluster_watchers_;
  bool stopping_ = false;
};

}  // namespace lakewatch
