#include "jobs/job_spec.h"

#include <algorithm>
#include <thread>

#include "common/api_error.h"
#include "common/service_support.h"
#include "core/map_library.h"
#include "planners/planner_factory.h"

namespace lakewatch {

using nlohmann::json;

Result<TrainJobSpec> ReadTrainJobSpec(const json& spec, const JobLimits& limits) {
  if (!spec.is_object()) return Status::Error("spec: expected an object");
  TrainJobSpec in;
  in.config.environment.fleet.random_sds = true;  // training draws SDs per episode (spec §3)
  Status st = ApplyTrainingJson(spec, in.config);
  if (!st.ok()) return Status::Error("spec." + st.message());
  if (in.config.episodes > limits.max_train_episodes)
    return Status::Error("spec.episodes: at most " + std::to_string(limits.max_train_episodes));
  if (in.config.replay.capacity > limits.max_replay_capacity)
    return Status::Error("spec.replay.capacity: at most " +
                         std::to_string(limits.max_replay_capacity));
  if (in.config.environment.num_agents() > 16)
    return Status::Error("spec.environment.fleet: at most 16 agents");
  Result<GridMap> map = LoadBuiltinMap(in.config.environment.map);
  if (!map.ok()) return Status::Error("spec.environment.map: " + map.message());
  in.map = map.take();
  return in;
}

Result<EvaluateJobSpec> ReadEvaluateJobSpec(const json& body, const JobLimits& limits) {
  if (!body.is_object()) return Status::Error("spec: expected an object");
  json j = body;
  EvaluateJobSpec in;
  if (j.contains("policy")) {
    if (!j["policy"].is_string()) return Status::Error("spec.policy: expected a name");
    in.policy = j["policy"].get<std::string>();
    j.erase("policy");
  }
  j.erase("$comment");
  in.shards = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (j.contains("shards")) {
    if (!j["shards"].is_number_integer() || j["shards"].get<int>() < 1 ||
        j["shards"].get<int>() > 64)
      return Status::Error("spec.shards: expected an integer in [1, 64]");
    in.shards = j["shards"].get<int>();
    j.erase("shards");
  }
  if (j.contains("evaluation")) {
    Status st = ApplyEvaluationSection(j["evaluation"], in.spec);
    if (!st.ok()) return Status::Error("spec.evaluation." + st.message());
    j.erase("evaluation");
  }
  Status st = ApplyJson(j, in.spec.config);
  if (!st.ok()) return Status::Error("spec." + st.message());
  if (in.spec.sd_sets.empty()) in.spec.sd_sets = {in.spec.config.fleet.sensor_sds};
  if (in.spec.planners.empty()) in.spec.planners = PlannerNames();
  for (const std::string& p : in.spec.planners)
    if (const std::string why = UnknownPlanner(p); !why.empty())
      return Status::Error("spec.evaluation.planners: " + why);
  for (const auto& set : in.spec.sd_sets)
    if (set.empty() || set.size() > 16)
      return Status::Error("spec.evaluation.sds_sets: 1 to 16 SDs per fleet");
  const int64_t total = static_cast<int64_t>(in.spec.sd_sets.size()) *
                        static_cast<int64_t>(in.spec.planners.size()) * in.spec.episodes;
  if (total > limits.max_evaluation_episodes)
    return Status::Error(
        "spec.evaluation: fleets x planners x episodes = " + std::to_string(total) +
        " is over the limit of " + std::to_string(limits.max_evaluation_episodes));
  Result<GridMap> map = LoadBuiltinMap(in.spec.config.map);
  if (!map.ok()) return Status::Error("spec.map: " + map.message());
  in.spec.map = map.take();
  return in;
}

TrainJobSpec TrainJobSpecOrThrow(const json& spec, const JobLimits& limits) {
  Result<TrainJobSpec> in = ReadTrainJobSpec(spec, limits);
  if (!in.ok()) throw ApiError::InvalidParameter(in.message());
  return in.take();
}

EvaluateJobSpec EvaluateJobSpecOrThrow(const json& spec, const JobLimits& limits) {
  Result<EvaluateJobSpec> in = ReadEvaluateJobSpec(spec, limits);
  if (!in.ok()) throw ApiError::InvalidParameter(in.message());
  return in.take();
}

}  // namespace lakewatch
