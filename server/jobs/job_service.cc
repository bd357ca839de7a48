#include "jobs/job_service.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/atomic_file.h"
#include "core/json_reader.h"
#include "core/map_library.h"
#include "evaluation/evaluation.h"
#include "evaluation/evaluation_report.h"
#include "evaluation/partial_result.h"
#include "render/figure_set.h"
#include "rl/training_run.h"

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

Status NoJob(const std::string& id) { return Status::NotFound("no job \"" + id + "\""); }

JobView JobOfRow(const SqlRow& r) {
  // seq, id, submission_id, type, spec, state, reason, created, started, finished, done, total,
  // result, executor, cluster
  JobView j;
  j.id = r.Text(1);
  // Written by this server from its own name tables; a name it does not know is a row of
  // another version, shown as failed.
  j.type = JobTypeNamed(r.Text(3)).value_or(JobType::kTrain);
  j.spec_json = r.Text(4);
  j.state = JobStateNamed(r.Text(5)).value_or(JobState::kFailed);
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
  if (!r.IsNull(12)) j.result_json = r.Text(12);
  j.executor = r.Text(13);
  if (!r.IsNull(14)) {
    Result<ClusterRecord> record = ClusterRecordFromJson(r.Text(14));
    if (record.ok())
      j.cluster = ClusterView{record.value().slurm_job_id, record.value().slurm_state,
                              record.value().slurm_reason, record.value().attempt};
  }
  return j;
}

const char* kJobColumns =
    "seq, id, submission_id, type, spec, state, reason, created, started, finished, done, total,"
    " result, executor, cluster";

}  // namespace

JobService::JobService(Database& db, Publisher& publisher, PolicyCache& policies,
                       std::string jobs_dir, JobLimits limits, ClusterSettings cluster)
    : db_(db),
      publisher_(publisher),
      policies_(policies),
      jobs_dir_(std::move(jobs_dir)),
      limits_(limits),
      cluster_(std::move(cluster)) {}

JobService::~JobService() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    // Cluster jobs go on without the server: the next start re-attaches to them.
    for (auto& [id, r] : running_)
      if (!r->on_cluster) r->stop = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
  for (std::thread& t : cluster_watchers_) t.join();
}

Status JobService::Init() {
  // Restart recovery: a job that was running here died with the server; a cluster job
  // went on there and is watched again.
  Result<int64_t> failed = db_.Execute(
      "UPDATE jobs SET state = 'FAILED', reason = 'server_restart', finished = ?1"
      " WHERE state = 'RUNNING' AND executor = 'local'",
      {WallClockSeconds()});
  if (!failed.ok()) return failed.status();
  Result<std::vector<SqlRow>> pending = db_.Query(
      "SELECT id, executor FROM jobs WHERE state = 'PENDING' OR (state = 'RUNNING' AND executor"
      " != 'local') ORDER BY seq");
  if (!pending.ok()) return pending.status();
  std::error_code ec;
  fs::create_directories(jobs_dir_, ec);
  if (ec) return Status::IoError(jobs_dir_ + ": cannot create: " + ec.message());
  for (const SqlRow& r : pending.value()) {
    if (r.Text(1) == "local") {
      queue_.push_back(r.Text(0));
    } else {
      auto running = std::make_shared<Running>();
      running->on_cluster = true;
      StartOnCluster(r.Text(0), running);
    }
  }
  for (int i = 0; i < limits_.max_running; ++i) workers_.emplace_back([this] { Worker(); });
  return Status::Ok();
}

Result<JobView> JobService::Create(const JobRequest& request, bool* created) {
  *created = false;
  const std::string& submission = request.submission_id;
  if (!submission.empty()) {
    std::optional<std::string> before;
    LW_ASSIGN_OR_RETURN(before, SubmittedBefore(db_, "jobs", submission));
    if (before) return Get(*before);
  }
  // An evaluation with ddqn is refused now when its policy cannot plan on its map.
  if (const auto* evaluate = std::get_if<EvaluateJobSpec>(&request.spec)) {
    bool ddqn = false;
    for (const std::string& p : evaluate->spec.planners) ddqn |= p == "ddqn";
    if (ddqn) LW_RETURN_IF_ERROR(policies_.Get(evaluate->policy, evaluate->spec.map).status());
  }
  const int64_t total = TotalWork(request.spec);
  const std::string type = NameOf(TypeOf(request.spec));
  const ClusterRequest& where = request.where;
  const bool on_cluster = where.executor != "local";
  const std::string id = NewId('j');
  SqlValue cluster_record(nullptr);
  if (on_cluster) {
    ClusterRecord record;
    record.request = where;
    record.dir = cluster_.dir + "/" + id;
    cluster_record = ClusterRecordToJson(record);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!on_cluster && static_cast<int>(queue_.size()) >= limits_.max_queued)
      return Status::Exhausted(std::to_string(queue_.size()) + " jobs are waiting: try again later")
          .WithReason("queue_full");
    Result<int64_t> insert = db_.Execute(
        "INSERT INTO jobs(id, submission_id, type, spec, state, created, total, executor, cluster)"
        " VALUES(?1, ?2, ?3, ?4, 'PENDING', ?5, ?6, ?7, ?8)",
        {id, submission.empty() ? SqlValue(nullptr) : SqlValue(submission), type, request.spec_json,
         WallClockSeconds(), total, where.executor, cluster_record});
    if (!insert.ok()) {
      // Two retries raced: the other one's job stands.
      std::optional<std::string> before;
      LW_ASSIGN_OR_RETURN(before, SubmittedBefore(db_, "jobs", submission));
      if (before) return Get(*before);
      return FromDatabase(insert.status());
    }
    if (!on_cluster) queue_.push_back(id);
  }
  if (on_cluster) {
    auto running = std::make_shared<Running>();
    running->on_cluster = true;
    StartOnCluster(id, running);
  }
  wake_.notify_one();
  *created = true;
  return Get(id);
}

Result<Page<JobView>> JobService::List(int limit, const std::string& page_token) {
  int64_t after = 0;
  LW_ASSIGN_OR_RETURN(after, ParsePageToken(page_token));
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(rows,
                      FromDatabase(db_.Query(std::string("SELECT ") + kJobColumns +
                                                 " FROM jobs WHERE seq > ?1 ORDER BY seq LIMIT ?2",
                                             {after, static_cast<int64_t>(limit + 1)})));
  return PageOf<JobView>(rows, limit, JobOfRow);
}

Result<JobView> JobService::Get(const std::string& id) {
  if (!IsValidId(id, 'j')) return NoJob(id);
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query(
                std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?1", {id})));
  if (rows.empty()) return NoJob(id);
  return JobOfRow(rows[0]);
}

Result<Page<JobEvent>> JobService::Events(const std::string& id, const std::string& kind,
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

Result<std::vector<ArtifactView>> JobService::Artifacts(const std::string& id) {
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

Result<JobService::ArtifactFile> JobService::Artifact(const std::string& job_id,
                                                      const std::string& artifact_id) {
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

Result<JobStop> JobService::Stop(const std::string& id) {
  JobView job;
  LW_ASSIGN_OR_RETURN(job, Get(id));
  if (IsTerminal(job.state))
    return Status::Conflict("job " + id + " is already " + NameOf(job.state));
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = running_.find(id);
  if (it != running_.end()) {
    // A local worker ends it at the next episode, a cluster watcher cancels it: STOPPED.
    it->second->stop = true;
    wake_.notify_all();
  } else {
    // Still waiting: it never starts.
    for (auto q = queue_.begin(); q != queue_.end(); ++q)
      if (*q == id) {
        queue_.erase(q);
        break;
      }
    LW_RETURN_IF_ERROR(FromDatabase(
        db_.Execute("UPDATE jobs SET state = 'STOPPED', reason = 'stopped before it started',"
                    " finished = ?2 WHERE id = ?1 AND state = 'PENDING'",
                    {id, WallClockSeconds()})
            .status()));
  }
  return JobStop{id, job.state};
}

Status JobService::Delete(const std::string& id) {
  JobView job;
  LW_ASSIGN_OR_RETURN(job, Get(id));
  if (!IsTerminal(job.state))
    return Status::Conflict("job " + id + " is " + NameOf(job.state) +
                            ": stop it first, then delete it");
  LW_RETURN_IF_ERROR(FromDatabase(db_.Transaction([&](Database& db) {
    for (const char* sql :
         {"DELETE FROM job_events WHERE job_id = ?1", "DELETE FROM artifacts WHERE job_id = ?1",
          "DELETE FROM jobs WHERE id = ?1"}) {
      Result<int64_t> r = db.Execute(sql, {id});
      if (!r.ok()) return r.status();
    }
    return Status::Ok();
  })));
  std::error_code ec;
  fs::remove_all(jobs_dir_ + "/" + id, ec);
  if (job.executor != "local" && cluster_.has_cluster())
    fs::remove_all(cluster_.dir + "/" + id, ec);
  return Status::Ok();
}

Result<std::vector<TrainedPolicy>> JobService::TrainedPolicies() {
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query(
                "SELECT id, type, spec, result FROM jobs WHERE type IN ('train', 'sweep') AND "
                "state IN ('SUCCEEDED', 'STOPPED') ORDER BY seq")));
  std::vector<TrainedPolicy> out;
  for (const SqlRow& r : rows) {
    const std::string result = r.IsNull(3) ? "null" : r.Text(3);
    if (r.Text(1) == "train") {
      if (policies_.PathOf(r.Text(0)).empty()) continue;
      out.push_back({r.Text(0), "job", r.Text(2), result});
      continue;
    }
    // A sweep: each trained point, with the values that make it a point.
    const json sweep = json::parse(result);
    if (!sweep.is_object() || !sweep.contains("points")) continue;
    for (const json& point : sweep["points"]) {
      const std::string name = r.Text(0) + "/point-" + std::to_string(point["point"].get<int>());
      if (policies_.PathOf(name).empty()) continue;
      out.push_back(
          {name, "sweep", point["values"].dump(), point.value("last_eval", json()).dump()});
    }
  }
  return out;
}

void JobService::ReportIfFailed(const std::string& id, const std::string& what,
                                const Result<int64_t>& written) {
  if (!written.ok())
    std::fprintf(stderr, "lakewatch: job %s: could not record %s: %s\n", id.c_str(), what.c_str(),
                 written.message().c_str());
}

void JobService::SetState(const std::string& id, JobState state, const std::string& reason) {
  const bool terminal = IsTerminal(state);
  // Called on the way out of a failed job too, so it reports a failed write instead of
  // throwing it; the stream still carries the new state.
  ReportIfFailed(
      id, std::string("its state ") + NameOf(state),
      db_.Execute(terminal ? "UPDATE jobs SET state = ?2, reason = ?3, finished = ?4 WHERE id = ?1"
                           : "UPDATE jobs SET state = ?2, reason = ?3, started = ?4 WHERE id = ?1",
                  {id, NameOf(state), reason.empty() ? SqlValue(nullptr) : SqlValue(reason),
                   WallClockSeconds()}));
  publisher_.Publish("jobs/" + id, JobStateMessage(id, state, reason));
}

void JobService::Progress(const std::string& id, int64_t done, int64_t total, double started,
                          bool force) {
  // At most four writes a second: an evaluation finishes many episodes a second.
  const double now = WallClockSeconds();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    double& last = last_progress_[id];
    if (!force && now - last < 0.25) return;
    last = now;
  }
  ReportIfFailed(
      id, "its progress",
      db_.Execute("UPDATE jobs SET done = ?2, total = ?3 WHERE id = ?1", {id, done, total}));
  publisher_.Publish("jobs/" + id,
                     JobProgressMessage(id, done, total, PaceOf(done, total, started, now)));
}

void JobService::Event(const std::string& id, const std::string& kind,
                       const std::string& body_json) {
  ReportIfFailed(
      id, "a " + kind + " event",
      db_.Execute("INSERT INTO job_events(job_id, kind, time, body) VALUES(?1, ?2, ?3, ?4)",
                  {id, kind, WallClockSeconds(), body_json}));
  publisher_.Publish("jobs/" + id, JobEventMessage(id, kind, body_json));
}

void JobService::Log(const std::string& id, const std::string& line) {
  Event(id, "log", json{{"line", line}}.dump());
}

void JobService::Metric(const std::string& id, const JobMetric& metric) {
  Event(id, "metric", ToJson(metric).dump());
}

Status JobService::AddArtifact(const std::string& id, const std::string& name,
                               const std::string& path, const std::string& content_type) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) return Status::Ok();  // not written (e.g. no evaluation ran): nothing to offer
  // A job whose files cannot be offered has failed.
  return FromDatabase(
             db_.Execute("INSERT INTO artifacts(id, job_id, name, path, content_type,"
                         " bytes) VALUES(?1, ?2, ?3, ?4, ?5, ?6)",
                         {NewId('a'), id, name, path, content_type, static_cast<int64_t>(bytes)})
                 .status())
      .WithContext("database");
}

Status JobService::SetResult(const std::string& id, const std::string& result_json) {
  return FromDatabase(
      db_.Execute("UPDATE jobs SET result = ?2 WHERE id = ?1", {id, result_json}).status());
}

}  // namespace lakewatch
