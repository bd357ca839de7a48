// What the server remembers of a job it gave to Slurm, stored with the job (its "cluster"
// column) so that a restarted server re-attaches to it: the request, the shared folder,
// Slurm's job id and attempt, Slurm's last state, and how far the folder's files were read.
#pragma once

#include <map>
#include <string>

#include "core/status.h"
#include "jobs/cluster_settings.h"

namespace lakewatch {

struct ClusterRecord {
  ClusterRequest request;
  std::string dir;           // the job's shared folder
  std::string slurm_job_id;  // "" until submitted
  int attempt = 0;           // submissions so far (a time limit resubmits)
  std::string slurm_state, slurm_reason;
  int shards = 1;  // evaluate: tasks of the array
  // Bytes of each file already read (logs, metrics), and the next episode whose metric is
  // sent (a resumed run writes episodes after its checkpoint again).
  std::map<std::string, int64_t> read_bytes;
  int64_t next_episode = 0, next_evaluation = 1;
};

// The record as the jobs table's cluster column holds it (JSON text), and back.
std::string ClusterRecordToJson(const ClusterRecord& record);
Result<ClusterRecord> ClusterRecordFromJson(const std::string& text);

}  // namespace lakewatch
