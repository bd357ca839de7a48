// Running a job on a worker thread: training, a sharded evaluation or a training sweep into the
// job's folder, progress and metrics to SQLite and the job's topic, artifacts and figures.
#include <filesystem>
#include <optional>
#include <thread>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/atomic_file.h"
#include "core/sweep_grid_json.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/evaluation_report.h"
#include "evaluation/partial_result.h"
#include "jobs/job_service.h"
#include "jobs/job_spec.h"
#include "render/figure_set.h"
#include "rl/ddqn_planner.h"
#include "rl/training_json.h"
#include "rl/training_run.h"
#include "rl/training_sweep.h"

namespace lakewatch {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The metric events of a training episode and of a greedy evaluation (train and sweep jobs).
JobMetric EpisodeMetric(const EpisodeLog& e, std::optional<int> point = std::nullopt) {
  JobMetric m;
  m.episode = e.episode;
  m.episode_return = e.episode_return;
  m.loss = e.loss;
  m.epsilon = e.epsilon;
  m.beta = e.beta;
  m.length = e.length;
  m.point = point;
  return m;
}

JobMetric EvaluationMetric(const EvaluationLog& v, std::optional<int> point = std::nullopt) {
  JobMetric m;
  m.series = JobMetric::Series::kEval;
  m.episode = v.episode;
  m.episode_return = v.episode_return;
  m.rmse_100 = v.rmse_100;
  m.wrmse_peaks_100 = v.wrmse_peaks_100;
  m.point = point;
  return m;
}

}  // namespace

std::string JobService::EvaluationSummary(const EvaluationResult& evaluation) {
  const json result = ToJson(evaluation);
  json summary = {{"groups", result["results"]}, {"wall_seconds", result["wall_seconds"]}};
  for (const char* key : {"paired", "paired_error"})
    if (result.contains(key)) summary[key] = result[key];
  return summary.dump();
}

const char* JobService::TrainingFileType(const std::string& file) {
  if (file.size() > 3 && file.compare(file.size() - 3, 3, ".pt") == 0)
    return "application/octet-stream";
  if (file.size() > 4 && file.compare(file.size() - 4, 4, ".csv") == 0) return "text/csv";
  return "application/json";
}

void JobService::Worker() {
  while (true) {
    std::string id;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
    }
    Execute(id);
  }
}

void JobService::Execute(const std::string& id) {
  auto running = std::make_shared<Running>();
  JobView job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Result<JobView> found = Get(id);
    if (!found.ok()) return;  // deleted meanwhile
    job = found.take();
    if (job.state != JobState::kPending) return;  // stopped before it started
    running_[id] = running;
  }
  recorder_.SetState(id, JobState::kRunning, "");
  recorder_.Log(id, std::string("started ") + NameOf(job.type) + " job");
  Status st = Status::Ok();
  {
    // The stored spec, read by the reader that accepted it.
    Result<JobSpec> spec = ReadJobSpec(job.type, job.spec_json, limits_);
    // Failures come back as a Status; an exception from a library below (torch, the
    // standard library) is a bug, still recorded as the job's failure instead of ending the
    // worker.
    try {
      st = spec.ok() ? Run(id, spec.value(), *running) : spec.status().WithContext("stored spec");
    } catch (const std::exception& e) {
      st = Status::Internal(e.what());
    }
  }
  const bool stopped = running->stop.load();
  if (st.ok() || stopped) {
    recorder_.Log(id, stopped ? (st.ok() ? "stopped" : "stopped: " + st.message()) : "finished");
    recorder_.SetState(id, stopped ? JobState::kStopped : JobState::kSucceeded,
                       stopped ? "stop requested" : "");
  } else {
    recorder_.Log(id, "failed: " + st.message());
    recorder_.SetState(id, JobState::kFailed, st.message());
  }
  recorder_.Forget(id);
  std::lock_guard<std::mutex> lock(mutex_);
  running_.erase(id);
}

Status JobService::Run(const std::string& id, const JobSpec& spec, Running& running) {
  if (const auto* train = std::get_if<TrainJobSpec>(&spec)) return RunTrain(id, *train, running);
  if (const auto* evaluate = std::get_if<EvaluateJobSpec>(&spec))
    return RunEvaluate(id, *evaluate, running);
  return RunSweep(id, std::get<SweepJobSpec>(spec), running);
}

Status JobService::RunTrain(const std::string& id, const TrainJobSpec& spec, Running& running) {
  TrainJobSpec in = spec;
  const std::string dir = jobs_dir_ + "/" + id;
  const double started = WallClockSeconds();
  TrainingRunHooks hooks;
  hooks.on_episode = [&](const EpisodeLog& e) {
    recorder_.Metric(id, EpisodeMetric(e));
    recorder_.Progress(id, e.episode + 1, in.config.episodes, started,
                       e.episode + 1 == in.config.episodes);
  };
  hooks.on_evaluation = [&](const EvaluationLog& v) { recorder_.Metric(id, EvaluationMetric(v)); };
  hooks.should_stop = [&] { return running.stop.load(); };
  Result<TrainingRunResult> r =
      RunTraining(in.config, std::move(in.map), dir, TrainingStart{}, hooks);
  if (!r.ok()) return r.status();
  for (const char* file : {"config.json", "log.csv", "eval.csv", "policy.pt", "best.pt"})
    LW_RETURN_IF_ERROR(recorder_.AddArtifact(id, file, dir + "/" + file, TrainingFileType(file)));
  LW_RETURN_IF_ERROR(recorder_.AddArtifact(id, "checkpoint.pt", dir + "/checkpoint/policy.pt",
                                           "application/octet-stream"));
  recorder_.AddFigures(id, dir + "/figures",
                       [&](OffscreenContext& context, const FigureWriter& write) {
                         return DrawTrainingFigures(dir, context, 900, 560, write);
                       });
  const json result = {{"episodes", r.value().episodes_done},
                       {"parameters", r.value().parameters},
                       {"stopped", r.value().stopped}};
  return recorder_.SetResult(id, result.dump());
}

Result<EvaluationResult> JobService::EvaluateInShards(const std::string& id, EvaluationSpec spec,
                                                      int shards, Running& running,
                                                      const WorkDone& work) {
  spec.threads = 1;
  spec.cancel = &running.stop;
  // The evaluation as shards, one per core, each on its own thread; merged as
  // `lakewatch merge` merges (the result equals the unsharded run's).
  std::vector<Result<EvaluationResult>> results(shards, Status::InvalidArgument("not run"));
  std::vector<int> done_by(shards, 0);
  std::mutex progress_mutex;
  std::vector<std::thread> threads;
  for (int k = 0; k < shards; ++k)
    threads.emplace_back([&, k] {
      EvaluationSpec part = spec;
      part.shard_index = k;
      part.shard_count = shards;
      results[k] = RunEvaluation(part, [&, k](int done, int) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        done_by[k] = done;
        int64_t sum = work.before;
        for (int d : done_by) sum += d;
        recorder_.Progress(id, sum, work.total, work.started, sum == work.total);
      });
    });
  for (std::thread& t : threads) t.join();
  std::vector<NamedShard> parts;
  for (int k = 0; k < shards; ++k) {
    if (!results[k].ok()) return results[k].status();
    parts.push_back({"shard " + std::to_string(k), results[k].take()});
  }
  return MergeShards(parts);
}

Status JobService::RecordEvaluation(const std::string& id, const std::string& dir,
                                    const EvaluationResult& evaluation) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const json result = ToJson(evaluation);
  Status st = WriteFileAtomically(dir + "/result.json", result.dump(1) + "\n");
  if (st.ok()) st = WriteFileAtomically(dir + "/table.md", MarkdownTables(evaluation));
  if (st.ok()) st = WriteFileAtomically(dir + "/steps.csv", PerStepCsv(evaluation));
  LW_RETURN_IF_ERROR(st);
  LW_RETURN_IF_ERROR(
      recorder_.AddArtifact(id, "result.json", dir + "/result.json", "application/json"));
  LW_RETURN_IF_ERROR(recorder_.AddArtifact(id, "table.md", dir + "/table.md", "text/markdown"));
  LW_RETURN_IF_ERROR(recorder_.AddArtifact(id, "steps.csv", dir + "/steps.csv", "text/csv"));
  recorder_.AddFigures(id, dir + "/figures",
                       [&](OffscreenContext& context, const FigureWriter& write) {
                         return DrawEvaluationFigures(evaluation, context, 900, 560, write);
                       });
  return Status::Ok();
}

Status JobService::RunEvaluate(const std::string& id, const EvaluateJobSpec& spec,
                               Running& running) {
  EvaluateJobSpec in = spec;
  if (in.policies.empty()) {
    bool ddqn = false;
    for (const std::string& p : in.spec.planners) ddqn |= p == "ddqn";
    LW_ASSIGN_OR_RETURN(in.spec.make_planner, policies_.Maker(in.policy, in.spec.map, 0.0, ddqn));
  } else {
    std::vector<NamedPolicy> named;
    for (const std::string& name : in.policies) {
      const std::string path = policies_.PathOf(name);
      if (path.empty()) return Status::InvalidArgument("policy \"" + name + "\" is gone");
      named.push_back({"ddqn:" + name, {path}});
    }
    LW_ASSIGN_OR_RETURN(in.spec.make_planner, PlannersWithPolicies(named, in.spec.map, 0.0));
  }
  Result<EvaluationResult> r = EvaluateInShards(id, in.spec, in.shards, running,
                                                {0, EpisodesToRun(in.spec), WallClockSeconds()});
  if (!r.ok()) return running.stop ? Status::Ok() : r.status();
  LW_RETURN_IF_ERROR(RecordEvaluation(id, jobs_dir_ + "/" + id, r.value()));
  return recorder_.SetResult(id, EvaluationSummary(r.value()));
}

Status JobService::RunSweep(const std::string& id, const SweepJobSpec& spec, Running& running) {
  const SweepJobSpec& in = spec;
  const std::string dir = jobs_dir_ + "/" + id;
  LW_RETURN_IF_ERROR(PrepareSweepDir(in.points, dir));
  LW_RETURN_IF_ERROR(
      recorder_.AddArtifact(id, "sweep.json", dir + "/sweep.json", "application/json"));
  const WorkDone work{0, in.TotalWork(), WallClockSeconds()};
  int64_t trained = 0;
  // Every point from the start (the page lists them), each "pending", "running", "done",
  // "stopped" or "failed".
  json points = json::array();
  for (size_t k = 0; k < in.points.size(); ++k)
    points.push_back(
        {{"point", k}, {"values", SettingsToJson(in.points[k].settings)}, {"state", "pending"}});
  const auto record = [&](const std::string& evaluation_json) {
    json result = {{"points", points}};
    if (!evaluation_json.empty()) result["evaluation"] = json::parse(evaluation_json);
    return recorder_.SetResult(id, result.dump());
  };
  for (size_t k = 0; k < in.points.size() && !running.stop; ++k) {
    const TrainingSweepPoint& point = in.points[k];
    const std::string name = "point-" + std::to_string(k);
    recorder_.Log(id, name + ": " + SettingsText(point.settings));
    points[k]["state"] = "running";
    LW_RETURN_IF_ERROR(record(""));
    std::optional<EvaluationLog> last;
    TrainingRunHooks hooks;
    hooks.on_episode = [&](const EpisodeLog& e) {
      recorder_.Metric(id, EpisodeMetric(e, static_cast<int>(k)));
      const int64_t done = trained + e.episode + 1;
      recorder_.Progress(id, done, work.total, work.started, done == work.total);
    };
    hooks.on_evaluation = [&](const EvaluationLog& v) {
      last = v;
      recorder_.Metric(id, EvaluationMetric(v, static_cast<int>(k)));
    };
    hooks.should_stop = [&] { return running.stop.load(); };
    Result<TrainingRunResult> r = RunSweepPoint(in.points, static_cast<int>(k), dir, hooks);
    if (!r.ok()) {
      points[k]["state"] = "failed";
      LW_RETURN_IF_ERROR(record(""));
      return r.status().WithContext(name);
    }
    const std::string point_dir = SweepPointDir(dir, static_cast<int>(k));
    for (const char* file : {"config.json", "log.csv", "eval.csv", "policy.pt", "best.pt"})
      LW_RETURN_IF_ERROR(recorder_.AddArtifact(id, name + "/" + file, point_dir + "/" + file,
                                               TrainingFileType(file)));
    json& entry = points[k];
    entry["state"] = r.value().stopped ? "stopped" : "done";
    entry["episodes"] = r.value().episodes_done;
    if (last)
      entry["last_eval"] = {{"episode", last->episode},
                            {"rmse_100", last->rmse_100},
                            {"wrmse_peaks_100", last->wrmse_peaks_100}};
    trained += point.config.episodes;
    LW_RETURN_IF_ERROR(record(""));
  }
  if (running.stop || !in.evaluate) return Status::Ok();
  // Every point's policy under one protocol, beside the heuristics named.
  std::vector<NamedPolicy> named;
  for (size_t k = 0; k < in.points.size(); ++k)
    named.push_back({"ddqn:point-" + std::to_string(k),
                     {SweepPointDir(dir, static_cast<int>(k)) + "/policy.pt"}});
  EvaluationSpec suite = in.evaluate->spec;
  Result<PlannerMaker> maker = PlannersWithPolicies(named, suite.map, 0.0);
  if (!maker.ok()) return maker.status().WithContext("evaluate");
  suite.make_planner = maker.take();
  recorder_.Log(id, "evaluating " + std::to_string(named.size()) + " policies");
  Result<EvaluationResult> r = EvaluateInShards(id, suite, in.evaluate->shards, running,
                                                {trained, work.total, work.started});
  if (!r.ok()) return running.stop ? Status::Ok() : r.status().WithContext("evaluate");
  LW_RETURN_IF_ERROR(RecordEvaluation(id, dir + "/evaluation", r.value()));
  return record(EvaluationSummary(r.value()));
}

}  // namespace lakewatch
