// What the jobs resource answers, typed. A job's spec, result and event bodies are
// documents the database stores as JSON text: they pass through as that text, untouched.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "api/run_labels.h"

namespace lakewatch {

// What a job does: train one network, evaluate planners, or train a sweep of networks.
enum class JobType { kTrain, kEvaluate, kSweep };
// PENDING -> RUNNING -> SUCCEEDED | FAILED | STOPPED.
enum class JobState { kPending, kRunning, kSucceeded, kFailed, kStopped };

// The one name table of each, as the API, the database and the page write them: "train",
// "evaluate", "sweep"; "PENDING", "RUNNING", "SUCCEEDED", "FAILED", "STOPPED".
const char* NameOf(JobType type);
const char* NameOf(JobState state);
std::optional<JobType> JobTypeNamed(const std::string& name);
std::optional<JobState> JobStateNamed(const std::string& name);
inline bool IsTerminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kStopped;
}

// Where a job runs on a cluster, as its executor reports it.
struct ClusterView {
  std::string slurm_job_id;  // "" until submitted
  std::string slurm_state;   // Slurm's own: PENDING, RUNNING, COMPLETED, TIMEOUT, ...
  std::string slurm_reason;  // Slurm's Reason: Resources, Priority, TimeLimit, ...
  int attempt = 0;           // submissions (a job cut by its time limit is resubmitted)
};

struct JobView {
  std::string id;
  JobType type = JobType::kTrain;
  std::string spec_json;  // as submitted
  JobState state = JobState::kPending;
  double created = 0.0;
  std::optional<std::string> submission_id, reason;
  std::optional<double> started, finished;
  int64_t done = 0, total = 0;
  std::optional<double> rate_per_s, eta_s;  // once started and some work is done
  std::optional<std::string> result_json;
  std::string executor = "local";  // local, slurm
  std::optional<ClusterView> cluster;
  RunLabels labels;
};

// A job's pace: `done` of `total` units since it started at `started` (a server's local jobs
// never resume, and a cluster job works on while the server is down), so rate = done / (now -
// started) and ETA = (total - done) / rate. None before any work is done.
struct JobPace {
  double rate_per_s = 0.0, eta_s = 0.0;
};
inline std::optional<JobPace> PaceOf(int64_t done, int64_t total, double started, double now) {
  if (done <= 0 || now <= started) return std::nullopt;
  const double rate = static_cast<double>(done) / (now - started);
  return JobPace{rate, total > done ? static_cast<double>(total - done) / rate : 0.0};
}

// The answer to a stop: the state the job was in when asked.
struct JobStop {
  std::string id;
  JobState state = JobState::kPending;
};

// One point of a job's curves: a training episode ("train") or a greedy evaluation ("eval"),
// of a sweep's point when `point` is set. Fields a series does not have are empty.
struct JobMetric {
  enum class Series { kTrain, kEval };
  Series series = Series::kTrain;
  int64_t episode = 0;
  double episode_return = 0.0;
  std::optional<double> loss, epsilon, beta, length;  // train
  std::optional<double> actor;                        // train, by an Ape-X actor
  std::optional<double> rmse_100, wrmse_peaks_100;    // eval
  std::optional<int> point;
};

struct JobEvent {
  int64_t seq = 0;
  double time = 0.0;
  std::string body_json;
};

struct ArtifactView {
  std::string id, name, content_type;
  int64_t bytes = 0;
  std::string url;
};

// A policy a train or sweep job made, named for missions and evaluations.
struct TrainedPolicy {
  std::string name;         // the job id, or "<job id>/point-K" for a sweep's point
  std::string title;        // its job's name, when it has one (a sweep point: "NAME point-K")
  std::string source;       // job, sweep
  std::string config_json;  // the train spec, or the point's grid values
  std::string metrics_json = "null";
};

}  // namespace lakewatch
