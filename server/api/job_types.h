// What the jobs resource answers, typed. A job's spec, result and event bodies are
// documents the database stores as JSON text: they pass through as that text, untouched.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace lakewatch {

// Where a job runs on a cluster, as its executor reports it.
struct ClusterView {
  std::string slurm_job_id;  // "" until submitted
  std::string slurm_state;   // Slurm's own: PENDING, RUNNING, COMPLETED, TIMEOUT, ...
  std::string slurm_reason;  // Slurm's Reason: Resources, Priority, TimeLimit, ...
  int attempt = 0;           // submissions (a job cut by its time limit is resubmitted)
};

struct JobView {
  std::string id;
  std::string type;       // train, evaluate, sweep
  std::string spec_json;  // as submitted
  std::string state;      // PENDING, RUNNING, SUCCEEDED, FAILED, STOPPED
  double created = 0.0;
  std::optional<std::string> submission_id, reason;
  std::optional<double> started, finished;
  int64_t done = 0, total = 0;
  std::optional<double> rate_per_s, eta_s;  // once started and some work is done
  std::optional<std::string> result_json;
  std::string executor = "local";  // local, slurm
  std::optional<ClusterView> cluster;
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
  std::string state;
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
  std::string source;       // job, sweep
  std::string config_json;  // the train spec, or the point's grid values
  std::string metrics_json = "null";
};

}  // namespace lakewatch
