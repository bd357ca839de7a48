#include "jobs/cluster_record.h"

#include "core/json_file.h"

namespace lakewatch {

using nlohmann::json;

std::string ClusterRecordToJson(const ClusterRecord& r) {
  return json{{"executor", r.request.executor},
              {"partition", r.request.partition},
              {"account", r.request.account},
              {"time_limit", r.request.time_limit},
              {"cpus_per_task", r.request.cpus_per_task},
              {"actors", r.request.actors},
              {"dir", r.dir},
              {"slurm_job_id", r.slurm_job_id},
              {"attempt", r.attempt},
              {"slurm_state", r.slurm_state},
              {"slurm_reason", r.slurm_reason},
              {"shards", r.shards},
              {"read_bytes", r.read_bytes},
              {"next_episode", r.next_episode},
              {"next_evaluation", r.next_evaluation}}
      .dump();
}

Result<ClusterRecord> ClusterRecordFromJson(const std::string& text) {
  json j;
  LW_ASSIGN_OR_RETURN(j, ParseJson(text, "a job's cluster record"));
  // Written by this server only: a missing or mistyped key is a broken database.
  try {
    ClusterRecord r;
    r.request.executor = j.at("executor").get<std::string>();
    r.request.partition = j.at("partition").get<std::string>();
    r.request.account = j.at("account").get<std::string>();
    r.request.time_limit = j.at("time_limit").get<std::string>();
    r.request.cpus_per_task = j.at("cpus_per_task").get<int>();
    r.request.actors = j.at("actors").get<int>();
    r.dir = j.at("dir").get<std::string>();
    r.slurm_job_id = j.at("slurm_job_id").get<std::string>();
    r.attempt = j.at("attempt").get<int>();
    r.slurm_state = j.at("slurm_state").get<std::string>();
    r.slurm_reason = j.at("slurm_reason").get<std::string>();
    r.shards = j.at("shards").get<int>();
    r.read_bytes = j.at("read_bytes").get<std::map<std::string, int64_t>>();
    r.next_episode = j.at("next_episode").get<int64_t>();
    r.next_evaluation = j.at("next_evaluation").get<int64_t>();
    return r;
  } catch (const json::exception& e) {
    return Status::Internal(std::string("a job's cluster record: ") + e.what());
  }
}

}  // namespace lakewatch
