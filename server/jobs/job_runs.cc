// Running a job on a worker thread: training, a sharded evaluation or a training sweep into the
// job's folder, progress and metrics to SQLite and the job's topic, artifacts and figures.
#include <filesystem>
#include <optional>
#include <thread>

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

// A job's run ends at its first failure: thrown here, recorded as FAILED by Execute.
template <typename T>
T OrFail(Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.message());
  return r.take();
}

// The metric events of a training episode and of a greedy evaluation (train and sweep jobs).
json EpisodeMetric(const EpisodeLog& e) {
  return {{"series", "train"}, {"episode", e.episode}, {"return", e.episode_return},
          {"loss", e.loss},    {"epsilon", e.epsilon}, {"beta", e.beta},
          {"length", e.length}};
}

json EvaluationMetric(const EvaluationLog& v) {
  return {{"series", "eval"},
          {"episode", v.episode},
          {"rmse_100", v.rmse_100},
          {"wrmse_peaks_100", v.wrmse_peaks_100},
          {"return", v.episode_return}};
}

}  // namespace

json JobService::EvaluationSummary(const EvaluationResult& evaluation) {
  const json result = ToJson(evaluation);
  json summary = {{"groups", result["results"]}, {"wall_seconds", result["wall_seconds"]}};
  for (const char* key : {"paired", "paired_error"})
    if (result.contains(key)) summary[key] = result[key];
  return summary;
}

const char* JobService::TrainingFileType(const std::string& file) {
  if (file.size() > 3 && file.compare(file.size() - 3, 3, ".pt") == 0)
    return "application/octet-stream";
  if (file.size() > 4 && file.compare(file.size() - 4, 4, ".csv") == 0) return "text/csv";
  return "application/json";
}

void JobService::AddFigures(
    const std::string& id, const std::string& dir,
    const std::function<Status(OffscreenContext&, const FigureWriter&)>& draw) {
  // Figures are a courtesy of a finished job: a renderer that cannot start is logged,
  // and the job's other results stand.
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok()) {
    Event(id, "log", {{"line", "no figures: " + context.message()}});
    return;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  // Each figure as NAME.png, beside it NAME.svg and NAME.csv where it has them.
  auto add = [&](const std::string& file, const std::string& bytes, const char* type) {
    const std::string path = dir + "/" + file;
    Status written = WriteFileAtomically(path, bytes);
    if (written.ok()) AddArtifact(id, file, path, type);
    return written;
  };
  Status st = draw(*context.value(), [&](const Figure& figure) {
    if (!figure.image.ok()) return figure.image.status();
    Result<std::string> png = EncodePng(figure.image.value());
    if (!png.ok()) return png.status();
    LW_RETURN_IF_ERROR(add(figure.name + ".png", png.value(), "image/png"));
    if (!figure.svg.empty())
      LW_RETURN_IF_ERROR(add(figure.name + ".svg", figure.svg, "image/svg+xml"));
    if (!figure.csv.empty()) LW_RETURN_IF_ERROR(add(figure.name + ".csv", figure.csv, "text/csv"));
    return Status::Ok();
  });
  if (!st.ok()) Event(id, "log", {{"line", "figures: " + st.message()}});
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
    if (job.state != "PENDING") return;  // stopped before it started
    running_[id] = running;
  }
  SetState(id, "RUNNING", "");
  Event(id, "log", {{"line", "started " + job.type + " job"}});
  try {
    const json spec = json::parse(job.spec_json);
    if (job.type == "train") {
      RunTrain(id, spec, *running);
    } else if (job.type == "sweep") {
      RunSweep(id, spec, *running);
    } else {
      RunEvaluate(id, spec, *running);
    }
    const bool stopped = running->stop.load();
    Event(id, "log", {{"line", stopped ? "stopped" : "finished"}});
    SetState(id, stopped ? "STOPPED" : "SUCCEEDED", stopped ? "stop requested" : "");
  } catch (const std::exception& e) {
    const bool stopped = running->stop.load();
    Event(id, "log", {{"line", std::string(stopped ? "stopped: " : "failed: ") + e.what()}});
    SetState(id, stopped ? "STOPPED" : "FAILED", stopped ? "stop requested" : e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  running_.erase(id);
  last_progress_.erase(id);
}

void JobService::RunTrain(const std::string& id, const json& spec, Running& running) {
  TrainJobSpec in = OrFail(ReadTrainJobSpec(spec, limits_));
  const std::string dir = jobs_dir_ + "/" + id;
  const double started = WallClockSeconds();
  TrainingRunHooks hooks;
  hooks.on_episode = [&](const EpisodeLog& e) {
    Event(id, "metric", EpisodeMetric(e));
    Progress(id, e.episode + 1, in.config.episodes, started, e.episode + 1 == in.config.episodes);
  };
  hooks.on_evaluation = [&](const EvaluationLog& v) { Event(id, "metric", EvaluationMetric(v)); };
  hooks.should_stop = [&] { return running.stop.load(); };
  Result<TrainingRunResult> r =
      RunTraining(in.config, std::move(in.map), dir, TrainingStart{}, hooks);
  if (!r.ok()) throw std::runtime_error(r.message());
  for (const char* file : {"config.json", "log.csv", "eval.csv", "policy.pt", "best.pt"})
    AddArtifact(id, file, dir + "/" + file, TrainingFileType(file));
  AddArtifact(id, "checkpoint.pt", dir + "/checkpoint/policy.pt", "application/octet-stream");
  AddFigures(id, dir + "/figures", [&](OffscreenContext& context, const FigureWriter& write) {
    return DrawTrainingFigures(dir, context, 900, 560, write);
  });
  const json result = {{"episodes", r.value().episodes_done},
                       {"parameters", r.value().parameters},
                       {"stopped", r.value().stopped}};
  OrFail(
      FromDatabase(db_.Execute("UPDATE jobs SET result = ?2 WHERE id = ?1", {id, result.dump()})));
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
        Progress(id, sum, work.total, work.started, sum == work.total);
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

void JobService::RecordEvaluation(const std::string& id, const std::string& dir,
                                  const EvaluationResult& evaluation) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const json result = ToJson(evaluation);
  Status st = WriteFileAtomically(dir + "/result.json", result.dump(1) + "\n");
  if (st.ok()) st = WriteFileAtomically(dir + "/table.md", MarkdownTables(evaluation));
  if (st.ok()) st = WriteFileAtomically(dir + "/steps.csv", PerStepCsv(evaluation));
  if (!st.ok()) throw std::runtime_error(st.message());
  AddArtifact(id, "result.json", dir + "/result.json", "application/json");
  AddArtifact(id, "table.md", dir + "/table.md", "text/markdown");
  AddArtifact(id, "steps.csv", dir + "/steps.csv", "text/csv");
  AddFigures(id, dir + "/figures", [&](OffscreenContext& context, const FigureWriter& write) {
    return DrawEvaluationFigures(evaluation, context, 900, 560, write);
  });
}

void JobService::RunEvaluate(const std::string& id, const json& spec, Running& running) {
  EvaluateJobSpec in = OrFail(ReadEvaluateJobSpec(spec, limits_));
  bool ddqn = false;
  for (const std::string& p : in.spec.planners) ddqn |= p == "ddqn";
  in.spec.make_planner = OrFail(policies_.Maker(in.policy, in.spec.map, 0.0, ddqn));
  Result<EvaluationResult> r = EvaluateInShards(id, in.spec, in.shards, running,
                                                {0, EpisodesToRun(in.spec), WallClockSeconds()});
  if (!r.ok()) {
    if (running.stop) return;
    throw std::runtime_error(r.message());
  }
  RecordEvaluation(id, jobs_dir_ + "/" + id, r.value());
  const json result = EvaluationSummary(r.value());
  OrFail(
      FromDatabase(db_.Execute("UPDATE jobs SET result = ?2 WHERE id = ?1", {id, result.dump()})));
}

void JobService::RunSweep(const std::string& id, const json& spec, Running& running) {
  SweepJobSpec in = OrFail(ReadSweepJobSpec(spec, limits_));
  const std::string dir = jobs_dir_ + "/" + id;
  if (Status st = PrepareSweepDir(in.points, dir); !st.ok()) throw std::runtime_error(st.message());
  AddArtifact(id, "sweep.json", dir + "/sweep.json", "application/json");
  const WorkDone work{0, in.TotalWork(), WallClockSeconds()};
  int64_t trained = 0;
  // Every point from the start (the page lists them), each "pending", "running", "done",
  // "stopped" or "failed".
  json points = json::array();
  for (size_t k = 0; k < in.points.size(); ++k)
    points.push_back(
        {{"point", k}, {"values", SettingsToJson(in.points[k].settings)}, {"state", "pending"}});
  const auto record = [&](const json& evaluation) {
    json result = {{"points", points}};
    if (!evaluation.is_null()) result["evaluation"] = evaluation;
    OrFail(FromDatabase(
        db_.Execute("UPDATE jobs SET result = ?2 WHERE id = ?1", {id, result.dump()})));
  };
  for (size_t k = 0; k < in.points.size() && !running.stop; ++k) {
    const TrainingSweepPoint& point = in.points[k];
    const std::string name = "point-" + std::to_string(k);
    Event(id, "log", {{"line", name + ": " + SettingsText(point.settings)}});
    points[k]["state"] = "running";
    record(json());
    std::optional<EvaluationLog> last;
    TrainingRunHooks hooks;
    hooks.on_episode = [&](const EpisodeLog& e) {
      json metric = EpisodeMetric(e);
      metric["point"] = k;
      Event(id, "metric", metric);
      const int64_t done = trained + e.episode + 1;
      Progress(id, done, work.total, work.started, done == work.total);
    };
    hooks.on_evaluation = [&](const EvaluationLog& v) {
      last = v;
      json metric = EvaluationMetric(v);
      metric["point"] = k;
      Event(id, "metric", metric);
    };
    hooks.should_stop = [&] { return running.stop.load(); };
    Result<TrainingRunResult> r = RunSweepPoint(in.points, static_cast<int>(k), dir, hooks);
    if (!r.ok()) {
      points[k]["state"] = "failed";
      record(json());
      throw std::runtime_error(name + ": " + r.message());
    }
    const std::string point_dir = SweepPointDir(dir, static_cast<int>(k));
    for (const char* file : {"config.json", "log.csv", "eval.csv", "policy.pt", "best.pt"})
      AddArtifact(id, name + "/" + file, point_dir + "/" + file, TrainingFileType(file));
    json& entry = points[k];
    entry["state"] = r.value().stopped ? "stopped" : "done";
    entry["episodes"] = r.value().episodes_done;
    if (last)
      entry["last_eval"] = {{"episode", last->episode},
                            {"rmse_100", last->rmse_100},
                            {"wrmse_peaks_100", last->wrmse_peaks_100}};
    trained += point.config.episodes;
    record(json());
  }
  if (running.stop || !in.evaluate) return;
  // Every point's policy under one protocol, beside the heuristics named.
  std::vector<NamedPolicy> named;
  for (size_t k = 0; k < in.points.size(); ++k)
    named.push_back({"ddqn:point-" + std::to_string(k),
                     {SweepPointDir(dir, static_cast<int>(k)) + "/policy.pt"}});
  EvaluationSpec suite = in.evaluate->spec;
  Result<PlannerMaker> maker = PlannersWithPolicies(named, suite.map, 0.0);
  if (!maker.ok()) throw std::runtime_error("evaluate: " + maker.message());
  suite.make_planner = maker.take();
  Event(id, "log", {{"line", "evaluating " + std::to_string(named.size()) + " policies"}});
  Result<EvaluationResult> r = EvaluateInShards(id, suite, in.evaluate->shards, running,
                                                {trained, work.total, work.started});
  if (!r.ok()) {
    if (running.stop) return;
    throw std::runtime_error("evaluate: " + r.message());
  }
  RecordEvaluation(id, dir + "/evaluation", r.value());
  record(EvaluationSummary(r.value()));
}

}  // namespace lakewatch
