#include "jobs/cluster_settings.h"

#include "core/json_file.h"
#include "core/json_reader.h"

namespace lakewatch {

using nlohmann::json;

Status CheckSlurmTimeLimit(const std::string& text, const std::string& where) {
  // Slurm's forms: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S (digits, at most one '-', two ':').
  const bool digits_only_and_marks = !text.empty() && text.size() <= 16 &&
                                     text.find_first_not_of("0123456789:-") == std::string::npos;
  int dashes = 0, colons = 0;
  for (char c : text) dashes += c == '-', colons += c == ':';
  const bool well_placed =
      digits_only_and_marks && dashes <= 1 && colons <= 2 && text.front() != ':' &&
      text.front() != '-' && text.back() != ':' && text.back() != '-' &&
      text.find("::") == std::string::npos && text.find("-:") == std::string::npos &&
      text.find(":-") == std::string::npos &&
      (dashes == 0 || text.find(':') == std::string::npos || text.find('-') < text.find(':'));
  if (!well_placed)
    return Status::InvalidArgument(
        where + ": \"" + text + "\" is not a Slurm time limit (minutes, HH:MM:SS or D-HH:MM:SS)");
  return Status::Ok();
}

Status ApplyClusterJson(const std::string& json_text, ClusterSettings& s) {
  json j;
  LW_ASSIGN_OR_RETURN(j, ParseJson(json_text, "cluster config"));
  JsonReader r(j, "");
  LW_RETURN_IF_ERROR(r.ExpectObject());
  LW_RETURN_IF_ERROR(r.String("executor", s.executor));
  LW_RETURN_IF_ERROR(r.String("cluster_dir", s.dir));
  LW_RETURN_IF_ERROR(r.String("binary", s.binary));
  LW_RETURN_IF_ERROR(r.String("partition", s.partition));
  LW_RETURN_IF_ERROR(r.String("account", s.account));
  LW_RETURN_IF_ERROR(r.String("time_limit", s.time_limit));
  LW_RETURN_IF_ERROR(r.Integer("cpus_per_task", s.cpus_per_task, 1, 1024));
  LW_RETURN_IF_ERROR(r.Number("poll_seconds", s.poll_seconds, 0.1, 600));
  LW_RETURN_IF_ERROR(r.Integer("max_resubmits", s.max_resubmits, 0, 100));
  LW_RETURN_IF_ERROR(r.RejectUnknown());
  if (s.executor != "local" && s.executor != "slurm")
    return Status::InvalidArgument("executor: expected \"local\" or \"slurm\"");
  if (!s.time_limit.empty()) LW_RETURN_IF_ERROR(CheckSlurmTimeLimit(s.time_limit, "time_limit"));
  return Status::Ok();
}

Result<ClusterRequest> ReadClusterRequest(const std::string& body_json, JobType type,
                                          const ClusterSettings& settings) {
  json body;
  LW_ASSIGN_OR_RETURN(body, ParseJson(body_json.empty() ? "{}" : body_json, "body"));
  if (!body.is_object()) return Status::InvalidArgument("body: expected a JSON object");
  ClusterRequest request;
  request.executor = settings.executor;
  if (body.contains("executor")) {
    if (!body["executor"].is_string() ||
        (body["executor"] != "local" && body["executor"] != "slurm"))
      return Status::InvalidArgument("executor: expected \"local\" or \"slurm\"");
    request.executor = body["executor"].get<std::string>();
  }
  if (request.executor == "slurm" && !settings.has_cluster())
    return Status::InvalidArgument(
        "executor: this server has no cluster (start it with --executor slurm --cluster-dir "
        "DIR, or name a cluster_dir in --cluster-config)");
  if (request.executor == "slurm" && type == JobType::kSweep)
    return Status::InvalidArgument("executor: a sweep runs on the server's own cores (\"local\")");
  if (!body.contains("cluster")) return request;
  if (request.executor != "slurm")
    return Status::InvalidArgument(
        "cluster: only a job run on Slurm (\"executor\": \"slurm\") takes it");
  JsonReader r(body["cluster"], "cluster");
  LW_RETURN_IF_ERROR(r.ExpectObject());
  LW_RETURN_IF_ERROR(r.String("partition", request.partition));
  LW_RETURN_IF_ERROR(r.String("account", request.account));
  LW_RETURN_IF_ERROR(r.String("time_limit", request.time_limit));
  LW_RETURN_IF_ERROR(r.Integer("cpus_per_task", request.cpus_per_task, 1, 1024));
  LW_RETURN_IF_ERROR(r.Integer("actors", request.actors, 0, 256));
  LW_RETURN_IF_ERROR(r.RejectUnknown());
  for (const std::string* name : {&request.partition, &request.account})
    if (name->find_first_not_of(
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
        std::string::npos)
      return Status::InvalidArgument(
          "cluster: a partition or account is letters, digits, _ - . only");
  if (!request.time_limit.empty())
    LW_RETURN_IF_ERROR(CheckSlurmTimeLimit(request.time_limit, "cluster.time_limit"));
  if (request.actors > 0 && type != JobType::kTrain)
    return Status::InvalidArgument("cluster.actors: only a train job has actors");
  return request;
}

}  // namespace lakewatch
