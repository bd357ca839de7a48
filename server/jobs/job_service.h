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
#include "jobs/job_spec.h"
#include "render/figure_set.h"
#include "store/database.h"

namespace lakewatch {

class JobService {
 public:
  JobService(Database& db, Publisher& publisher, PolicyCache& policies, std::string jobs_dir,
             JobLimits limits, ClusterSettings cluster = {});
  ~JobService();  // stops the running jobs (STOPPED) and joins the workers
  Status Init();  // tables, restart recovery, workers

  // What a request is read against (ReadJobRequest): this server's limits and cluster.
  const JobLimits& limits() const { return limits_; }
  const ClusterSettings& cluster() const { return cluster_; }

  // Each fails with a Status naming what was wrong (invalid argument, not found, conflict,
  // exhausted) or the database's failure (I/O).
  Result<JobView> Create(const JobRequest& request, bool* created);
  Result<Page<JobView>> List(int limit, const std::string& page_token);
  Result<JobView> Get(const std::string& id);
  Result<Page<JobEvent>> Events(const std::string& id, const std::string& kind,
                                const std::string& page_token, int limit);
  Result<std::vector<ArtifactView>> Artifacts(const std::string& id);
  // The file of an artifact: its path on disk, content type and download name.
  struct ArtifactFile {
    std::string path, content_type, name;
  };
  Result<ArtifactFile> Artifact(const std::string& job_id, const std::string& artifact_id);
  Result<JobStop> Stop(const std::string& id);
  Status Delete(const std::string& id);

  // The policies that train and sweep jobs produced.
  Result<std::vector<TrainedPolicy>> TrainedPolicies();

 private:
  struct Running {
    std::atomic<bool> stop{false};
    bool on_cluster = false;  // the server's shutdown leaves it running there
  };
  void Worker();
  void Execute(const std::string& id);
  // Each ends at its first failure, returned; a stopped run returns Ok.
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
  // The job's result column (a JSON document).
  Status SetResult(const std::string& id, const std::string& result_json);
  // A training run's file as an artifact: its content type from its name.
  static const char* TrainingFileType(const std::string& file);
  // A database write whose failure cannot fail anything further (a log line, a final
  // state): reported on stderr with what it was.
  void ReportIfFailed(const std::string& id, const std::string& what,
                      const Result<int64_t>& written);
  void SetState(const std::string& id, JobState state, const std::string& reason);
  void Progress(const std::string& id, int64_t done, int64_t total, double started, bool force);
  // Events, stored and streamed: a log line, a metric.
  void Log(const std::string& id, const std::string& line);
  void Metric(const std::string& id, const JobMetric& metric);
  void Event(const std::string& id, const std::string& kind, const std::string& body_json);
  // An artifact not written (no evaluation ran, say) is not offered: Ok.
  Status AddArtifact(const std::string& id, const std::string& name, const std::string& path,
                     const std::string& content_type);
  // Draws figures into `dir` and registers each PNG as an artifact.
  void AddFigures(const std::string& id, const std::string& dir,
                  const std::function<Status(OffscreenContext&, const FigureWriter&)>& draw);
  // A cluster job, watched on its own thread until it ends or the server stops.
  void StartOnCluster(const std::string& id, std::shared_ptr<Running> running);
  void WatchOnCluster(const std::string& id, Running& running);
  // The shared folder written and the job submitted (or the tasks in `array` again).
  Status SubmitToCluster(const JobView& job, ClusterRecord& record, const std::string& array);
  Status SaveClusterRecord(const std::string& id, const ClusterRecord& record);
  // New log lines, metrics and progress from the shared folder.
  void ReadClusterFiles(const JobView& job, ClusterRecord& record);
  // A finished cluster job's results, as a local run records them.
  Status FinishEvaluateFromCluster(const JobView& job, const ClusterRecord& record);
  Status FinishTrainFromCluster(const JobView& job, const ClusterRecord& record);
  // Waits `seconds`, or less when the job is stopped or the server stops; true if the
  // server is stopping.
  bool PauseOrShutdown(const Running& running, double seconds);

  Database& db_;
  Publisher& publisher_;
  PolicyCache& policies_;
  std::string jobs_dir_;
  JobLimits limits_;
  ClusterSettings cluster_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> queue_;
  std::map<std::string, std::shared_ptr<Running>> running_;
  std::map<std::string, double> last_progress_;
  std::vector<std::thread> workers_;
  std::vector<std::thread> cluster_watchers_;
  bool stopping_ = false;
};

}  // namespace lakewatch
