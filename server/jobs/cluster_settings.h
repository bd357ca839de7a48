// Where a server's jobs run: on its own cores ("local"), or submitted to a Slurm cluster
// ("slurm") whose nodes see a shared folder and the lakewatch binary. The server's
// settings come from `serve --executor ... --cluster-dir ...` or a cluster config file; a
// job may choose its executor and ask for its own partition, account, time limit, CPUs
// and (train) actors in its POST body's "executor" and "cluster".
#pragma once

#include <string>

#include "api/job_types.h"
#include "core/status.h"

namespace lakewatch {

struct ClusterSettings {
  std::string executor = "local";  // the executor of a job that names none
  std::string dir;                 // the shared folder; empty: no cluster
  std::string binary;              // lakewatch as every node runs it (default: this binary)
  std::string partition, account;  // "" leaves Slurm's defaults
  std::string time_limit;          // Slurm's --time: "MM", "HH:MM:SS", "D-HH"...; "" none
  int cpus_per_task = 1;
  double poll_seconds = 1.0;  // how often scontrol is asked and the folder read
  int max_resubmits = 3;      // a job cut by its time limit is resubmitted this many times
  bool has_cluster() const { return !dir.empty(); }
};

// A cluster config file's text: {"executor", "cluster_dir", "binary", "partition", "account",
// "time_limit", "cpus_per_task", "poll_seconds", "max_resubmits"}, every key optional.
Status ApplyClusterJson(const std::string& json_text, ClusterSettings& settings);

// A time limit as Slurm's --time takes it, or why not.
Status CheckSlurmTimeLimit(const std::string& text, const std::string& where);

// A job's own choice, from its POST body.
struct ClusterRequest {
  std::string executor;            // local, slurm
  std::string partition, account;  // "": the server's
  std::string time_limit;          // "": the server's
  int cpus_per_task = 0;           // 0: the server's
  int actors = 0;                  // train: Ape-X actors beside the learner (0: one process)
};

// A job request body's "executor" and "cluster" against the server's settings; `type` is the
// job's.
Result<ClusterRequest> ReadClusterRequest(const std::string& body_json, JobType type,
                                          const ClusterSettings& settings);

}  // namespace lakewatch
