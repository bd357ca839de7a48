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

JobService::JobService(Database& db, Publisher& publisher, PolicyCache& policies,
                       std::string jobs_dir, JobLimits limits, ClusterSettings cluster)
    : store_(db),
      recorder_(store_, publisher),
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
  std::vector<JobToResume> resume;
  LW_ASSIGN_OR_RETURN(resume, store_.Recover());
  std::error_code ec;
  fs::create_directories(jobs_dir_, ec);
  if (ec) return Status::IoError(jobs_dir_ + ": cannot create: " + ec.message());
  for (const JobToResume& job : resume) {
    if (!job.on_cluster) {
      queue_.push_back(job.id);
    } else {
      auto running = std::make_shared<Running>();
      running->on_cluster = true;
      StartOnCluster(job.id, running);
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
    LW_ASSIGN_OR_RETURN(before, store_.SubmittedBefore(submission));
    if (before) return Get(*before);
  }
  // An evaluation with ddqn is refused now when its policy cannot plan on its map.
  if (const auto* evaluate = std::get_if<EvaluateJobSpec>(&request.spec)) {
    bool ddqn = false;
    for (const std::string& p : evaluate->spec.planners) ddqn |= p == "ddqn";
    if (ddqn) LW_RETURN_IF_ERROR(policies_.Get(evaluate->policy, evaluate->spec.map).status());
    for (const std::string& name : evaluate->policies)
      LW_RETURN_IF_ERROR(
          policies_.Get(name, evaluate->spec.map).status().WithContext("spec.policies"));
    if (!evaluate->policies.empty() && request.where.executor != "local")
      return Status::InvalidArgument(
          "spec.policies: an evaluation of several policies runs on this server (executor "
          "\"local\"); a cluster evaluation takes one (spec.policy)");
  }
  const bool on_cluster = request.where.executor != "local";
  const std::string id = NewId('j');
  std::optional<ClusterRecord> cluster_record;
  if (on_cluster) {
    cluster_record = ClusterRecord{};
    cluster_record->request = request.where;
    cluster_record->dir = cluster_.dir + "/" + id;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!on_cluster && static_cast<int>(queue_.size()) >= limits_.max_queued)
      return Status::Exhausted(std::to_string(queue_.size()) + " jobs are waiting: try again later")
          .WithReason("queue_full");
    if (const Status inserted = store_.Insert(id, request, cluster_record); !inserted.ok()) {
      // Two retries raced: the other one's job stands.
      std::optional<std::string> before;
      LW_ASSIGN_OR_RETURN(before, store_.SubmittedBefore(submission));
      if (before) return Get(*before);
      return inserted;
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

Result<JobView> JobService::Get(const std::string& id) { return store_.Get(id); }

Result<Page<JobEvent>> JobService::Events(const std::string& id, const std::string& kind,
                                          const std::string& page_token, int limit) {
  return store_.Events(id, kind, page_token, limit);
}

Result<std::vector<ArtifactView>> JobService::Artifacts(const std::string& id) {
  return store_.Artifacts(id);
}

Result<ArtifactFile> JobService::Artifact(const std::string& job_id,
                                          const std::string& artifact_id) {
  return store_.Artifact(job_id, artifact_id);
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
    LW_RETURN_IF_ERROR(store_.StopPending(id));
  }
  return JobStop{id, job.state};
}

Status JobService::Delete(const std::string& id) {
  JobView job;
  LW_ASSIGN_OR_RETURN(job, Get(id));
  if (!IsTerminal(job.state))
    return Status::Conflict("job " + id + " is " + NameOf(job.state) +
                            ": stop it first, then delete it");
  LW_RETURN_IF_ERROR(store_.Delete(id));
  std::error_code ec;
  fs::remove_all(jobs_dir_ + "/" + id, ec);
  if (job.executor != "local" && cluster_.has_cluster())
    fs::remove_all(cluster_.dir + "/" + id, ec);
  return Status::Ok();
}

Result<std::vector<TrainedPolicy>> JobService::TrainedPolicies() {
  std::vector<TrainedJob> jobs;
  LW_ASSIGN_OR_RETURN(jobs, store_.FinishedTrainings());
  std::vector<TrainedPolicy> out;
  for (const TrainedJob& job : jobs) {
    if (job.type == JobType::kTrain) {
      if (policies_.PathOf(job.id).empty()) continue;
      out.push_back({job.id, job.name, "job", job.spec_json, job.result_json});
      continue;
    }
    // A sweep: each trained point, with the values that make it a point.
    const json sweep = json::parse(job.result_json, nullptr, /*allow_exceptions=*/false);
    if (!sweep.is_object() || !sweep.contains("points")) continue;
    for (const json& point : sweep["points"]) {
      const std::string name = job.id + "/point-" + std::to_string(point["point"].get<int>());
      if (policies_.PathOf(name).empty()) continue;
      const std::string point_name = "point-" + std::to_string(point["point"].get<int>());
      out.push_back({name, job.name.empty() ? "" : job.name + " " + point_name, "sweep",
                     point["values"].dump(), point.value("last_eval", json()).dump()});
    }
  }
  return out;
}

}  // namespace lakewatch
