// The jobs' tables in SQLite: each job's row (type, spec, state, progress, result, where it
// runs), its events (log lines, metrics) and its artifacts (files under the data folder,
// downloaded by id). Typed in, typed out; every failure is the database's Status, coded as
// FromDatabase codes it. Publishing to streams is not its business (job_recorder.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/job_types.h"
#include "api/list_query.h"
#include "api/page.h"
#include "api/run_labels.h"
#include "core/status.h"
#include "jobs/cluster_record.h"
#include "jobs/job_spec.h"
#include "store/database.h"
#include "store/listing.h"

namespace lakewatch {

// The file behind an artifact: its path on disk, content type and download name.
struct ArtifactFile {
  std::string path, content_type, name;
};

// A finished train or sweep job, as the policy list reads it.
struct TrainedJob {
  std::string id;
  JobType type = JobType::kTrain;
  std::string spec_json, result_json;  // result "null" when it has none
  std::string name;                    // the name people gave it ("" = none)
};

// A job a restarted server takes up again: waiting here, or still on its cluster.
struct JobToResume {
  std::string id;
  bool on_cluster = false;
};

class JobStore {
 public:
  explicit JobStore(Database& db) : db_(db) {}

  // A new PENDING job; fails (conflict) when its submission id is taken meanwhile.
  Status Insert(const std::string& id, const JobRequest& request,
                const std::optional<ClusterRecord>& cluster);
  // The job a submission id made before, if any.
  Result<std::optional<std::string>> SubmittedBefore(const std::string& submission_id);
  Result<JobView> Get(const std::string& id);
  // A page of the runs table: filters type, state, executor; sorts created, name, type,
  // state, progress, duration.
  Result<CountedPage<JobView>> List(const ListQuery& query);
  static const ListingColumns& Columns();
  // Its name, tags, notes, archived (NotFound when there is no such job).
  Status Label(const std::string& id, const RunLabelsEdit& edit);
  Result<Page<JobEvent>> Events(const std::string& id, const std::string& kind,
                                const std::string& page_token, int limit);
  Result<std::vector<ArtifactView>> Artifacts(const std::string& id);
  // NotFound unless the artifact is the job's.
  Result<ArtifactFile> Artifact(const std::string& job_id, const std::string& artifact_id);
  Result<std::vector<TrainedJob>> FinishedTrainings();

  // A state stamps its time: started when RUNNING, finished when it ends.
  Status SetState(const std::string& id, JobState state, const std::string& reason);
  Status SetReason(const std::string& id, const std::string& reason);
  Status SetProgress(const std::string& id, int64_t done, int64_t total);
  Status SetResult(const std::string& id, const std::string& result_json);
  Status AddEvent(const std::string& id, const std::string& kind, const std::string& body_json);
  Status AddArtifact(const std::string& id, const std::string& name, const std::string& path,
                     const std::string& content_type, int64_t bytes);
  Status SetClusterRecord(const std::string& id, const ClusterRecord& record);
  Result<ClusterRecord> ClusterRecordOf(const std::string& id);
  // A PENDING job stopped before it started; nothing when it has started meanwhile.
  Status StopPending(const std::string& id);
  // The job, its events and its artifacts' rows.
  Status Delete(const std::string& id);

  // After a restart: the jobs that ran here died with the server (FAILED, server_restart);
  // returns the waiting ones and those still on a cluster, oldest first.
  Result<std::vector<JobToResume>> Recover();

 private:
  Database& db_;
};

}  // namespace lakewatch
