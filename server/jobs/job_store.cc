#include "jobs/job_store.h"

#include <nlohmann/json.hpp>

#include "common/identifier.h"
#include "common/service_support.h"

namespace lakewatch {

namespace {

Status NoJob(const std::string& id) { return Status::NotFound("no job \"" + id + "\""); }

JobView JobOfRow(const SqlRow& r) {
  // JobStore::Columns().select: seq, id, submission_id, type, spec, state, reason, created,
  // started, finished, done, total, result, executor, cluster, name, tags, notes, archived
  JobView j;
  j.id = r.Text(1);
  // Written by this server from its own name tables; a name it does not know is a row of
  // another version, shown as failed.
  j.type = JobTypeNamed(r.Text(3)).value_or(JobType::kTrain);
  j.spec_json = r.Text(4);
  j.state = JobStateNamed(r.Text(5)).value_or(JobState::kFailed);
  // A stored document that no longer reads (edited by hand, a damaged disk) is shown as
  // such, a failed job with the reason, never a 500 for the whole list.
  auto reads = [](const std::string& text) {
    return !nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false).is_discarded();
  };
  const bool damaged = !reads(j.spec_json) || (!r.IsNull(12) && !reads(r.Text(12)));
  if (!reads(j.spec_json)) j.spec_json = "null";
  j.created = r.Real(7);
  if (!r.IsNull(2)) j.submission_id = r.Text(2);
  if (!r.IsNull(6)) j.reason = r.Text(6);
  if (!r.IsNull(8)) j.started = r.Real(8);
  if (!r.IsNull(9)) j.finished = r.Real(9);
  j.done = r.Int(10);
  j.total = r.Int(11);
  if (j.started) {
    const double end = j.finished ? *j.finished : WallClockSeconds();
    if (std::optional<JobPace> pace = PaceOf(j.done, j.total, *j.started, end)) {
      j.rate_per_s = pace->rate_per_s;
      j.eta_s = pace->eta_s;
    }
  }
  if (!r.IsNull(12) && reads(r.Text(12))) j.result_json = r.Text(12);
  if (damaged) {
    j.state = JobState::kFailed;
    j.reason = "damaged_record";
  }
  j.executor = r.Text(13);
  if (!r.IsNull(14)) {
    Result<ClusterRecord> record = ClusterRecordFromJson(r.Text(14));
    if (record.ok())
      j.cluster = ClusterView{record.value().slurm_job_id, record.value().slurm_state,
                              record.value().slurm_reason, record.value().attempt};
  }
  j.labels = {r.Text(15), TagsOfStored(r.Text(16)), r.Text(17), r.Int(18) != 0};
  return j;
}

}  // namespace

Status JobStore::Insert(const std::string& id, const JobRequest& request,
                        const std::optional<ClusterRecord>& cluster) {
  const std::string& submission = request.submission_id;
  return FromDatabase(
      db_.Execute("INSERT INTO jobs(id, submission_id, type, spec, state, created, total, executor,"
                  " cluster, name, tags, notes) VALUES(?1, ?2, ?3, ?4, 'PENDING', ?5, ?6, ?7, ?8,"
                  " ?9, ?10, ?11)",
                  {id, submission.empty() ? SqlValue(nullptr) : SqlValue(submission),
                   NameOf(TypeOf(request.spec)), request.spec_json, WallClockSeconds(),
                   TotalWork(request.spec), request.where.executor,
                   cluster ? SqlValue(ClusterRecordToJson(*cluster)) : SqlValue(nullptr),
                   request.labels.name, StoredTags(request.labels.tags), request.labels.notes})
          .status());
}

Result<std::optional<std::string>> JobStore::SubmittedBefore(const std::string& submission_id) {
  return lakewatch::SubmittedBefore(db_, "jobs", submission_id);
}

const ListingColumns& JobStore::Columns() {
  static const ListingColumns columns = {
      "jobs",
      "seq, id, submission_id, type, spec, state, reason, created, started, finished, done, total,"
      " result, executor, cluster, name, tags, notes, archived",
      {{"created", "created"},
       {"name", "name COLLATE NOCASE"},
       {"type", "type"},
       {"state", "state"},
       {"progress", "CAST(done AS REAL) / max(total, 1)"},
       {"duration", "coalesce(finished, started) - started"}},
      {{"type", "type"}, {"state", "state"}, {"executor", "executor"}},
      {"id", "name", "notes", "tags", "type"}};
  return columns;
}

Result<CountedPage<JobView>> JobStore::List(const ListQuery& query) {
  Listing listing;
  LW_ASSIGN_OR_RETURN(listing, QueryListing(db_, Columns(), query));
  return CountedPageOf<JobView>(listing, JobOfRow);
}

Status JobStore::Label(const std::string& id, const RunLabelsEdit& edit) {
  LW_RETURN_IF_ERROR(Get(id).status());
  return FromDatabase(SaveLabels(db_, Columns(), id, edit));
}

Result<JobView> JobStore::Get(const std::string& id) {
  if (!IsValidId(id, 'j')) return NoJob(id);
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(rows, FromDatabase(db_.Query(
                                "SELECT " + Columns().select + " FROM jobs WHERE id = ?1", {id})));
  if (rows.empty()) return NoJob(id);
  return JobOfRow(rows[0]);
}

Result<Page<JobEvent>> JobStore::Events(const std::string& id, const std::string& kind,
                                        const std::string& page_token, int limit) {
  int64_t after = 0;
  LW_ASSIGN_OR_RETURN(after, ParsePageToken(page_token));
  LW_RETURN_IF_ERROR(Get(id).status());
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows,
      FromDatabase(db_.Query(
          "SELECT seq, time, body FROM job_events WHERE job_id = ?1 AND kind = ?2 AND seq > ?3"
          " ORDER BY seq LIMIT ?4",
          {id, kind, after, static_cast<int64_t>(limit + 1)})));
  return PageOf<JobEvent>(rows, limit, [](const SqlRow& r) {
    return JobEvent{r.Int(0), r.Real(1), r.Text(2)};
  });
}

Result<std::vector<ArtifactView>> JobStore::Artifacts(const std::string& id) {
  LW_RETURN_IF_ERROR(Get(id).status());
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query("SELECT id, name, content_type, bytes FROM artifacts WHERE"
                                   " job_id = ?1 ORDER BY seq",
                                   {id})));
  std::vector<ArtifactView> items;
  for (const SqlRow& r : rows)
    items.push_back({r.Text(0), r.Text(1), r.Text(2), r.Int(3),
                     "/api/v1/jobs/" + id + "/artifacts/" + r.Text(0)});
  return items;
}

Result<ArtifactFile> JobStore::Artifact(const std::string& job_id, const std::string& artifact_id) {
  if (!IsValidId(job_id, 'j')) return NoJob(job_id);
  const Status none = Status::NotFound("no artifact \"" + artifact_id + "\"");
  if (!IsValidId(artifact_id, 'a')) return none;
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query(
                "SELECT path, content_type, name FROM artifacts WHERE job_id = ?1 AND id = ?2",
                {job_id, artifact_id})));
  if (rows.empty()) return none;
  return ArtifactFile{rows[0].Text(0), rows[0].Text(1), rows[0].Text(2)};
}

Result<std::vector<TrainedJob>> JobStore::FinishedTrainings() {
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows,
      FromDatabase(db_.Query(
          "SELECT id, type, spec, result, name FROM jobs WHERE type IN ('train', 'sweep') AND "
          "state IN ('SUCCEEDED', 'STOPPED') ORDER BY seq")));
  std::vector<TrainedJob> out;
  for (const SqlRow& r : rows)
    out.push_back({r.Text(0), JobTypeNamed(r.Text(1)).value_or(JobType::kTrain), r.Text(2),
                   r.IsNull(3) ? "null" : r.Text(3), r.Text(4)});
  return out;
}

Status JobStore::SetState(const std::string& id, JobState state, const std::string& reason) {
  return FromDatabase(
      db_.Execute(IsTerminal(state)
                      ? "UPDATE jobs SET state = ?2, reason = ?3, finished = ?4 WHERE id = ?1"
                      : "UPDATE jobs SET state = ?2, reason = ?3, started = ?4 WHERE id = ?1",
                  {id, NameOf(state), reason.empty() ? SqlValue(nullptr) : SqlValue(reason),
                   WallClockSeconds()})
          .status());
}

Status JobStore::SetReason(const std::string& id, const std::string& reason) {
  return FromDatabase(db_.Execute("UPDATE jobs SET reason = ?2 WHERE id = ?1",
                                  {id, reason.empty() ? SqlValue(nullptr) : SqlValue(reason)})
                          .status());
}

Status JobStore::SetProgress(const std::string& id, int64_t done, int64_t total) {
  return FromDatabase(
      db_.Execute("UPDATE jobs SET done = ?2, total = ?3 WHERE id = ?1", {id, done, total})
          .status());
}

Status JobStore::SetResult(const std::string& id, const std::string& result_json) {
  return FromDatabase(
      db_.Execute("UPDATE jobs SET result = ?2 WHERE id = ?1", {id, result_json}).status());
}

Status JobStore::AddEvent(const std::string& id, const std::string& kind,
                          const std::string& body_json) {
  return FromDatabase(
      db_.Execute("INSERT INTO job_events(job_id, kind, time, body) VALUES(?1, ?2, ?3, ?4)",
                  {id, kind, WallClockSeconds(), body_json})
          .status());
}

Status JobStore::AddArtifact(const std::string& id, const std::string& name,
                             const std::string& path, const std::string& content_type,
                             int64_t bytes) {
  return FromDatabase(db_.Execute("INSERT INTO artifacts(id, job_id, name, path, content_type,"
                                  " bytes) VALUES(?1, ?2, ?3, ?4, ?5, ?6)",
                                  {NewId('a'), id, name, path, content_type, bytes})
                          .status());
}

Status JobStore::SetClusterRecord(const std::string& id, const ClusterRecord& record) {
  return FromDatabase(
      db_.Execute("UPDATE jobs SET cluster = ?2 WHERE id = ?1", {id, ClusterRecordToJson(record)})
          .status());
}

Result<ClusterRecord> JobStore::ClusterRecordOf(const std::string& id) {
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(rows,
                      FromDatabase(db_.Query("SELECT cluster FROM jobs WHERE id = ?1", {id})));
  if (rows.empty() || rows[0].IsNull(0)) return Status::Internal("no cluster record");
  return ClusterRecordFromJson(rows[0].Text(0));
}

Status JobStore::StopPending(const std::string& id) {
  return FromDatabase(
      db_.Execute("UPDATE jobs SET state = 'STOPPED', reason = 'stopped before it started',"
                  " finished = ?2 WHERE id = ?1 AND state = 'PENDING'",
                  {id, WallClockSeconds()})
          .status());
}

Status JobStore::Delete(const std::string& id) {
  return FromDatabase(db_.Transaction([&](Database& db) {
    for (const char* sql :
         {"DELETE FROM job_events WHERE job_id = ?1", "DELETE FROM artifacts WHERE job_id = ?1",
          "DELETE FROM jobs WHERE id = ?1"}) {
      Result<int64_t> r = db.Execute(sql, {id});
      if (!r.ok()) return r.status();
    }
    return Status::Ok();
  }));
}

Result<std::vector<JobToResume>> JobStore::Recover() {
  LW_RETURN_IF_ERROR(FromDatabase(
      db_.Execute("UPDATE jobs SET state = 'FAILED', reason = 'server_restart', finished = ?1"
                  " WHERE state = 'RUNNING' AND executor = 'local'",
                  {WallClockSeconds()})
          .status()));
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query("SELECT id, executor FROM jobs WHERE state = 'PENDING' OR"
                                   " (state = 'RUNNING' AND executor != 'local') ORDER BY seq")));
  std::vector<JobToResume> out;
  for (const SqlRow& r : rows) out.push_back({r.Text(0), r.Text(1) != "local"});
  return out;
}

}  // namespace lakewatch
