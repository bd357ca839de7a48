// A job on Slurm, from the server's side: its shared folder written and the job submitted,
// then watched (scontrol, the folder's files) on a thread of its own until Slurm says it
// ended; then its results are recorded as a local run records them.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/api_json.h"
#include "common/service_support.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/partial_result.h"
#include "jobs/cluster_task.h"
#include "jobs/job_service.h"
#include "jobs/slurm.h"
#include "render/figure_set.h"

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Slurm's view of the whole job: one state for all its tasks (and why).
struct SlurmSummary {
  std::string state, reason;
};

int Rank(const std::string& final_state) {
  if (final_state == "CANCELLED") return 3;
  if (final_state == "TIMEOUT") return 2;
  if (final_state == "COMPLETED") return 0;
  return 1;  // FAILED, NODE_FAIL, OUT_OF_MEMORY, ...
}

// The first line of a task's exit file ("0", or "1 why"); "" if it left none.
std::string ExitLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

SlurmSummary Summarize(const std::vector<SlurmTask>& tasks, const std::vector<std::string>& exits) {
  if (tasks.empty()) {
    // Slurm has forgotten the job (MinJobAge): the exit files tell how each task ended.
    for (size_t k = 0; k < exits.size(); ++k) {
      const std::string line = ExitLine(exits[k]);
      if (line.empty()) return {"FAILED", "task " + std::to_string(k) + " left no exit file"};
      if (line != "0") return {"FAILED", line.size() > 2 ? line.substr(2) : line};
    }
    return {"COMPLETED", "None"};
  }
  SlurmSummary waiting{"", ""};
  SlurmSummary final_state{"COMPLETED", "None"};
  bool all_final = true;
  for (const SlurmTask& t : tasks) {
    if (!t.pending_tasks.empty() || !SlurmStateIsFinal(t.state)) {
      all_final = false;
      if (t.state == "RUNNING" || t.state == "COMPLETING") waiting = {"RUNNING", t.reason};
      if (waiting.state.empty()) waiting = {t.state, t.reason};
      continue;
    }
    if (Rank(t.state) > Rank(final_state.state)) final_state = {t.state, t.reason};
  }
  return all_final ? final_state : waiting;
}

// The complete lines appended to `path` since `offset` (moved past them); a file that
// shrank (a resumed run cut its log back) is read again from the start.
std::vector<std::string> NewLines(const std::string& path, int64_t& offset) {
  std::vector<std::string> lines;
  std::error_code ec;
  const auto size = static_cast<int64_t>(fs::file_size(path, ec));
  if (ec) return lines;
  if (size < offset) offset = 0;
  if (size == offset) return lines;
  std::ifstream in(path, std::ios::binary);
  in.seekg(offset);
  std::string chunk(static_cast<size_t>(std::min<int64_t>(size - offset, 4 << 20)), '\0');
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  chunk.resize(static_cast<size_t>(in.gcount()));
  const size_t end = chunk.rfind('\n');
  if (end == std::string::npos) return lines;
  std::istringstream text(chunk.substr(0, end + 1));
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  offset += static_cast<int64_t>(end + 1);
  return lines;
}

std::vector<double> CsvNumbers(const std::string& line) {
  std::vector<double> values;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) values.push_back(std::atof(cell.c_str()));
  return values;
}

bool IsDataRow(const std::string& line) {
  return !line.empty() && (std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-');
}

// This binary's path, for nodes that share its file system.
std::string ThisBinary() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "lakewatch" : self.string();
}

}  // namespace

void JobService::StartOnCluster(const std::string& id, std::shared_ptr<Running> running) {
  std::lock_guard<std::mutex> lock(mutex_);
  running_[id] = running;
  cluster_watchers_.emplace_back([this, id, running] {
    WatchOnCluster(id, *running);
    recorder_.Forget(id);
    std::lock_guard<std::mutex> done(mutex_);
    running_.erase(id);
  });
}

bool JobService::PauseOrShutdown(const Running& running, double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool asked_to_stop = running.stop.load();
  wake_.wait_for(lock, std::chrono::duration<double>(seconds),
                 [&] { return stopping_ || running.stop.load() != asked_to_stop; });
  return stopping_;
}

Status JobService::SubmitToCluster(const JobView& job, ClusterRecord& record,
                                   const std::string& array) {
  const std::string& dir = record.dir;
  std::error_code ec;
  fs::create_directories(dir + "/logs", ec);
  if (ec) return Status::IoError(dir + ": cannot create the job's shared folder: " + ec.message());
  if (record.attempt == 0) {
    ClusterTask task;
    task.job_id = job.id;
    task.type = job.type;
    task.spec_json = job.spec_json;
    task.actors = record.request.actors;
    if (job.type == JobType::kEvaluate) {
      JobSpec read = TrainJobSpec{};
      LW_ASSIGN_OR_RETURN(read, ReadJobSpec(JobType::kEvaluate, job.spec_json, limits_));
      const EvaluateJobSpec& in = std::get<EvaluateJobSpec>(read);
      task.shards = in.shards;
      if (std::find(in.spec.planners.begin(), in.spec.planners.end(), "ddqn") !=
          in.spec.planners.end()) {
        // The nodes read the policy from the job's folder, beside its config (the
        // observation it was trained on).
        const std::string from = policies_.PathOf(in.policy);
        if (from.empty()) return Status::InvalidArgument("policy \"" + in.policy + "\" is gone");
        fs::create_directories(dir + "/policy", ec);
        fs::copy_file(from, dir + "/policy/policy.pt", fs::copy_options::overwrite_existing, ec);
        const fs::path config = fs::path(from).parent_path() / "config.json";
        if (!ec && fs::exists(config))
          fs::copy_file(config, dir + "/policy/config.json", fs::copy_options::overwrite_existing,
                        ec);
        if (ec) return Status::IoError(dir + "/policy: cannot copy the policy: " + ec.message());
        task.policy = "policy/policy.pt";
      }
    }
    record.shards = task.shards;
    LW_RETURN_IF_ERROR(WriteClusterTask(dir, task));
    LW_RETURN_IF_ERROR(WriteFileAtomically(dir + "/job.sbatch", ClusterBatchScript()));
  }
  SlurmSubmission s;
  s.script = dir + "/job.sbatch";
  s.chdir = dir;
  s.job_name = "lakewatch-" + job.id;
  const std::string attempt = std::to_string(record.attempt + 1);
  if (job.type == JobType::kEvaluate) {
    s.array = array.empty() ? "0-" + std::to_string(record.shards - 1) : array;
    s.output = dir + "/logs/task-%a-attempt-" + attempt + ".out";
  } else {
    s.tasks = 1 + record.request.actors;
    s.output = dir + "/logs/attempt-" + attempt + ".out";
  }
  s.cpus_per_task =
      record.request.cpus_per_task > 0 ? record.request.cpus_per_task : cluster_.cpus_per_task;
  s.partition = record.request.partition.empty() ? cluster_.partition : record.request.partition;
  s.account = record.request.account.empty() ? cluster_.account : record.request.account;
  s.time_limit =
      record.request.time_limit.empty() ? cluster_.time_limit : record.request.time_limit;
  s.script_args = {cluster_.binary.empty() ? ThisBinary() : cluster_.binary, dir};
  std::string slurm_id;
  LW_ASSIGN_OR_RETURN(slurm_id, SubmitToSlurm(s));
  record.slurm_job_id = slurm_id;
  ++record.attempt;
  record.slurm_state = "PENDING";
  record.slurm_reason = "";
  return store_.SetClusterRecord(job.id, record);
}

void JobService::ReadClusterFiles(const JobView& job, ClusterRecord& record) {
  const std::string& dir = record.dir;
  // The tasks' output, line by line, as log events ("[task-0-attempt-1] ...").
  std::vector<fs::path> logs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir + "/logs", ec))
    if (entry.path().extension() == ".out") logs.push_back(entry.path());
  std::sort(logs.begin(), logs.end());
  for (const fs::path& log : logs) {
    int64_t& offset = record.read_bytes["logs/" + log.filename().string()];
    for (const std::string& line : NewLines(log.string(), offset))
      recorder_.Log(job.id, "[" + log.stem().string() + "] " + line);
  }
  const double started = job.started.value_or(WallClockSeconds());
  if (job.type == JobType::kEvaluate) {
    int64_t done = 0;
    for (int k = 0; k < record.shards; ++k) {
      std::ifstream in(ProgressPath(dir, k));
      int64_t shard_done = 0;
      if (in >> shard_done) done += shard_done;
    }
    recorder_.Progress(job.id, std::min(done, job.total), job.total, started, false);
    return;
  }
  const std::string train = TrainDir(dir);
  const bool learner = record.request.actors > 0;
  for (const std::string& line : NewLines(train + "/log.csv", record.read_bytes["train/log.csv"])) {
    if (!IsDataRow(line)) continue;
    const std::vector<double> v = CsvNumbers(line);
    JobMetric metric;
    if (learner && v.size() >= 5) {
      // received, actor, actor_episode, return, length, ...
      metric.episode = static_cast<int64_t>(v[0]) - 1;
      metric.episode_return = v[3];
      metric.length = v[4];
      metric.actor = v[1];
    } else if (!learner && v.size() >= 7) {
      // episode, return, loss, updates, epsilon, beta, length, ...
      metric.episode = static_cast<int64_t>(v[0]);
      metric.episode_return = v[1];
      metric.loss = v[2];
      metric.epsilon = v[4];
      metric.beta = v[5];
      metric.length = v[6];
    } else {
      continue;
    }
    // Sent before a resume cut the log back.
    if (metric.episode < record.next_episode) continue;
    record.next_episode = metric.episode + 1;
    recorder_.Metric(job.id, metric);
  }
  for (const std::string& line :
       NewLines(train + "/eval.csv", record.read_bytes["train/eval.csv"])) {
    if (!IsDataRow(line)) continue;
    const std::vector<double> v = CsvNumbers(line);  // episode, rmse_100, wrmse_peaks_100, return
    if (v.size() < 4 || static_cast<int64_t>(v[0]) < record.next_evaluation) continue;
    record.next_evaluation = static_cast<int64_t>(v[0]) + 1;
    JobMetric metric;
    metric.series = JobMetric::Series::kEval;
    metric.episode = static_cast<int64_t>(v[0]);
    metric.rmse_100 = v[1];
    metric.wrmse_peaks_100 = v[2];
    metric.episode_return = v[3];
    recorder_.Metric(job.id, metric);
  }
  recorder_.Progress(job.id, std::min(record.next_episode, job.total), job.total, started,
                     record.next_episode >= job.total);
}

Status JobService::FinishEvaluateFromCluster(const JobView& job, const ClusterRecord& record) {
  std::vector<NamedShard> parts;
  for (int k = 0; k < record.shards; ++k) {
    const std::string path = PartPath(record.dir, k);
    Result<json> read = ReadJsonFile(path, "partial result");
    if (!read.ok()) return read.status().WithContext("shard " + std::to_string(k));
    Result<EvaluationResult> part = PartialFromJson(read.value(), path);
    if (!part.ok()) return part.status();
    parts.push_back({"shard " + std::to_string(k), part.take()});
  }
  Result<EvaluationResult> merged = MergeShards(parts);
  if (!merged.ok()) return merged.status();
  LW_RETURN_IF_ERROR(RecordEvaluation(job.id, jobs_dir_ + "/" + job.id, merged.value()));
  return recorder_.SetResult(job.id, EvaluationSummary(merged.value()));
}

Status JobService::FinishTrainFromCluster(const JobView& job, const ClusterRecord& record) {
  const std::string train = TrainDir(record.dir);
  // The policy beside the server's own jobs' (missions and evaluations name it by job id).
  const std::string own = jobs_dir_ + "/" + job.id;
  std::error_code ec;
  fs::create_directories(own, ec);
  for (const char* file : {"policy.pt", "config.json"})
    if (fs::exists(train + "/" + file))
      fs::copy_file(train + "/" + file, own + "/" + file, fs::copy_options::overwrite_existing, ec);
  if (ec) return Status::IoError(own + ": cannot copy the trained policy: " + ec.message());
  for (const char* file : {"config.json", "log.csv", "eval.csv", "policy.pt", "best.pt"})
    LW_RETURN_IF_ERROR(
        recorder_.AddArtifact(job.id, file, train + "/" + file, TrainingFileType(file)));
  LW_RETURN_IF_ERROR(recorder_.AddArtifact(job.id, "checkpoint.pt", train + "/checkpoint/policy.pt",
                                           "application/octet-stream"));
  if (record.request.actors == 0)
    recorder_.AddFigures(job.id, own + "/figures",
                         [&](OffscreenContext& context, const FigureWriter& write) {
                           return DrawTrainingFigures(train, context, 900, 560, write);
                         });
  const json result = {{"episodes", record.next_episode},
                       {"stopped", false},
                       {"attempts", record.attempt},
                       {"actors", record.request.actors}};
  return recorder_.SetResult(job.id, result.dump());
}

void JobService::WatchOnCluster(const std::string& id, Running& running) {
  Result<JobView> found = Get(id);
  if (!found.ok()) return;
  if (IsTerminal(found.value().state)) return;
  JobView job = found.take();
  Result<ClusterRecord> read = store_.ClusterRecordOf(id);
  if (!read.ok()) {
    recorder_.SetState(id, JobState::kFailed, read.message());
    return;
  }
  ClusterRecord record = read.take();
  if (record.slurm_job_id.empty()) {
    if (running.stop) {
      recorder_.SetState(id, JobState::kStopped, "stop requested");
      return;
    }
    if (Status st = SubmitToCluster(job, record, ""); !st.ok()) {
      recorder_.Log(id, "failed: " + st.message());
      recorder_.SetState(id, JobState::kFailed, st.message());
      return;
    }
    recorder_.Log(id, "submitted to Slurm as job " + record.slurm_job_id +
                          (job.type == JobType::kEvaluate
                               ? " (an array of " + std::to_string(record.shards) + " tasks)"
                               : " (" + std::to_string(1 + record.request.actors) + " tasks)"));
  } else {
    recorder_.Log(id, "re-attached to Slurm job " + record.slurm_job_id);
  }
  bool cancel_sent = false;
  std::string last_query_error;
  while (true) {
    if (running.stop && !cancel_sent) {
      Status st = CancelSlurmJob(record.slurm_job_id);
      recorder_.Log(id, st.ok() ? "scancel " + record.slurm_job_id : st.message());
      cancel_sent = st.ok();
    }
    Result<std::vector<SlurmTask>> tasks = QuerySlurm(record.slurm_job_id);
    if (!tasks.ok()) {
      // The controller may be restarting: said once, asked again.
      if (tasks.message() != last_query_error)
        recorder_.Log(id, "asking Slurm: " + tasks.message());
      last_query_error = tasks.message();
      if (PauseOrShutdown(running, cluster_.poll_seconds)) return;
      continue;
    }
    last_query_error.clear();
    std::vector<std::string> exits;
    const int task_count = job.type == JobType::kEvaluate ? record.shards : 1;
    for (int k = 0; k < task_count; ++k) exits.push_back(ExitPath(record.dir, k));
    const SlurmSummary now = Summarize(tasks.value(), exits);
    if (now.state != record.slurm_state || now.reason != record.slurm_reason) {
      record.slurm_state = now.state;
      record.slurm_reason = now.reason;
      const JobState api = ApiStateOfSlurm(now.state);
      if (api == JobState::kRunning && job.state != JobState::kRunning) {
        recorder_.SetState(id, JobState::kRunning, "");
        job.started = WallClockSeconds();
        job.state = JobState::kRunning;
      } else if (api == JobState::kPending || api == JobState::kRunning) {
        // Waiting in Slurm's queue (at first, or resubmitted): Slurm's reason is the job's
        // until a task runs.
        const std::string reason =
            api == JobState::kPending ? "Slurm: " + now.state + " (" + now.reason + ")" : "";
        recorder_.SetReason(id, job.state, reason);
      }
    }
    ReadClusterFiles(job, record);
    if (const Status saved = store_.SetClusterRecord(id, record); !saved.ok())
      recorder_.Log(id, "could not record its cluster record: " + saved.message());
    if (SlurmStateIsFinal(now.state)) {
      if (now.state == "TIMEOUT" && !running.stop && record.attempt <= cluster_.max_resubmits) {
        // Evaluate: the shards without a part; train: the run, resumed from its checkpoint.
        std::string missing;
        for (int k = 0; job.type == JobType::kEvaluate && k < record.shards; ++k)
          if (!fs::exists(PartPath(record.dir, k)))
            missing += (missing.empty() ? "" : ",") + std::to_string(k);
        recorder_.Log(id, "Slurm job " + record.slurm_job_id +
                              " reached its time limit: resubmitting it to resume");
        if (Status st = SubmitToCluster(job, record, missing); !st.ok()) {
          recorder_.SetState(id, JobState::kFailed,
                             "resubmitting after the time limit: " + st.message());
          return;
        }
        recorder_.Log(id, "resubmitted as Slurm job " + record.slurm_job_id + " (attempt " +
                              std::to_string(record.attempt) + ")");
        continue;
      }
      const std::string why = "Slurm: " + now.state + " (" + now.reason + ")";
      if (now.state == "COMPLETED") {
        const Status finished = job.type == JobType::kEvaluate
                                    ? FinishEvaluateFromCluster(job, record)
                                    : FinishTrainFromCluster(job, record);
        if (finished.ok()) {
          recorder_.Log(id, "finished");
          recorder_.SetState(id, JobState::kSucceeded, "");
        } else {
          recorder_.Log(id, "failed: " + finished.message());
          recorder_.SetState(id, JobState::kFailed, finished.message());
        }
      } else if (now.state == "CANCELLED") {
        recorder_.Log(id, "stopped: " + why);
        recorder_.SetState(id, JobState::kStopped,
                           running.stop ? "stop requested" : why + ", outside Lakewatch");
      } else {
        std::string detail;
        for (const std::string& exit : exits)
          if (const std::string line = ExitLine(exit); line.size() > 2) detail = line.substr(2);
        recorder_.Log(id, "failed: " + why + (detail.empty() ? "" : ": " + detail));
        recorder_.SetState(id, JobState::kFailed, why + (detail.empty() ? "" : ": " + detail));
      }
      return;
    }
    if (PauseOrShutdown(running, cluster_.poll_seconds)) return;
  }
}

}  // namespace lakewatch
