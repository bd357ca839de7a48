#include "jobs/job_spec.h"

#include <algorithm>
#include <thread>

#include "api/api_json.h"
#include "common/service_support.h"
#include "core/config_json.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/map_library.h"
#include "evaluation/evaluation_json.h"
#include "planners/planner_factory.h"
#include "rl/training_json.h"

namespace lakewatch {

using nlohmann::json;

namespace {

// The limits a train job is held to, for a config read from `where` ("spec." or
// "spec: sweep point {...}: ").
Status CheckTrainingLimits(const TrainingConfig& config, const JobLimits& limits,
                           const std::string& where) {
  if (config.episodes > limits.max_train_episodes)
    return Status::InvalidArgument(where + "episodes: at most " +
                                   std::to_string(limits.max_train_episodes));
  if (config.replay.capacity > limits.max_replay_capacity)
    return Status::InvalidArgument(where + "replay.capacity: at most " +
                                   std::to_string(limits.max_replay_capacity));
  if (config.environment.num_agents() > 16)
    return Status::InvalidArgument(where + "environment.fleet: at most 16 agents");
  // Its greedy evaluations cost episodes too: bounded as an evaluation job's are.
  if (config.eval_every > 0) {
    const int64_t evaluated =
        static_cast<int64_t>(config.episodes / config.eval_every) * config.eval_episodes;
    if (evaluated > limits.max_evaluation_episodes)
      return Status::InvalidArgument(
          where + "eval: " + std::to_string(config.episodes / config.eval_every) +
          " evaluations of " + std::to_string(config.eval_episodes) +
          " episodes = " + std::to_string(evaluated) + " evaluation episodes, over the limit of " +
          std::to_string(limits.max_evaluation_episodes) + ": evaluate less often or on fewer");
  }
  // A run that cannot learn is refused, not run to a flat curve.
  if (config.episodes <= config.learning_starts)
    return Status::InvalidArgument(
        where + "episodes: " + std::to_string(config.episodes) +
        " is not more than learning_starts (" + std::to_string(config.learning_starts) +
        "): the network would never be updated; give more episodes or an earlier learning_starts");
  if (config.batch_size > config.replay.capacity)
    return Status::InvalidArgument(where + "batch_size: " + std::to_string(config.batch_size) +
                                   " is more than replay.capacity (" +
                                   std::to_string(config.replay.capacity) +
                                   "): a batch could never be drawn");
  return Status::Ok();
}

Result<TrainJobSpec> ReadTrainJobSpec(const json& spec, const JobLimits& limits) {
  if (!spec.is_object()) return Status::InvalidArgument("spec: expected an object");
  TrainJobSpec in;
  in.config.environment.fleet.random_sds =
      true;  // training draws SDs per episode (docs/implementation-notes.md §3)
  Status st = ApplyTrainingJson(spec, in.config);
  if (!st.ok()) return Status::InvalidArgument("spec." + st.message());
  LW_RETURN_IF_ERROR(CheckTrainingLimits(in.config, limits, "spec."));
  Result<GridMap> map = LoadBuiltinMap(in.config.environment.map);
  if (!map.ok()) return Status::InvalidArgument("spec.environment.map: " + map.message());
  in.map = map.take();
  return in;
}

Result<EvaluateJobSpec> ReadEvaluateJobSpec(const json& body, const JobLimits& limits) {
  if (!body.is_object()) return Status::InvalidArgument("spec: expected an object");
  json j = body;
  EvaluateJobSpec in;
  if (j.contains("policy")) {
    if (!j["policy"].is_string()) return Status::InvalidArgument("spec.policy: expected a name");
    in.policy = j["policy"].get<std::string>();
    j.erase("policy");
  }
  if (j.contains("policies")) {
    const json& names = j["policies"];
    if (!in.policy.empty())
      return Status::InvalidArgument("spec.policies: give policy or policies, not both");
    const bool listed = names.is_array() && !names.empty() && names.size() <= 16 &&
                        std::all_of(names.begin(), names.end(), [](const json& n) {
                          return n.is_string() && !n.get<std::string>().empty();
                        });
    if (!listed) return Status::InvalidArgument("spec.policies: expected 1 to 16 policy names");
    for (const json& n : names) {
      const std::string name = n.get<std::string>();
      if (std::find(in.policies.begin(), in.policies.end(), name) != in.policies.end())
        return Status::InvalidArgument("spec.policies: \"" + name + "\" is named twice");
      in.policies.push_back(name);
    }
    j.erase("policies");
  }
  j.erase("$comment");
  in.shards = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (j.contains("shards")) {
    if (!j["shards"].is_number_integer() || j["shards"].get<int>() < 1 ||
        j["shards"].get<int>() > 64)
      return Status::InvalidArgument("spec.shards: expected an integer in [1, 64]");
    in.shards = j["shards"].get<int>();
    j.erase("shards");
  }
  const bool planners_named = j.contains("evaluation") && j["evaluation"].is_object() &&
                              j["evaluation"].contains("planners");
  if (j.contains("evaluation")) {
    Status st = ApplyEvaluationSection(j["evaluation"], in.spec);
    if (!st.ok()) return Status::InvalidArgument("spec.evaluation." + st.message());
    j.erase("evaluation");
  }
  Status st = ApplyJson(j, in.spec.config);
  if (!st.ok()) return Status::InvalidArgument("spec." + st.message());
  if (in.spec.sd_sets.empty()) in.spec.sd_sets = {in.spec.config.fleet.sensor_sds};
  // Every heuristic when none is named; an empty list names none (policies only).
  if (in.spec.planners.empty() && !planners_named) in.spec.planners = PlannerNames();
  for (const std::string& p : in.spec.planners)
    if (const std::string why = UnknownPlanner(p); !why.empty())
      return Status::InvalidArgument("spec.evaluation.planners: " + why);
  if (!in.policies.empty()) {
    if (std::find(in.spec.planners.begin(), in.spec.planners.end(), "ddqn") !=
        in.spec.planners.end())
      return Status::InvalidArgument(
          "spec.evaluation.planners: leave out \"ddqn\" when spec.policies names the "
          "networks: each is its own planner (ddqn:NAME)");
    // First: the first planner is the one every other is paired against.
    std::vector<std::string> networks;
    for (const std::string& name : in.policies) networks.push_back("ddqn:" + name);
    in.spec.planners.insert(in.spec.planners.begin(), networks.begin(), networks.end());
  }
  if (in.spec.planners.empty())
    return Status::InvalidArgument(
        "spec.evaluation.planners: empty: name at least one planner, or policies to compare");
  for (const auto& set : in.spec.sd_sets)
    if (set.empty() || set.size() > 16)
      return Status::InvalidArgument("spec.evaluation.sds_sets: 1 to 16 SDs per fleet");
  const int64_t total = EpisodesToRun(in.spec);
  if (total > limits.max_evaluation_episodes)
    return Status::InvalidArgument(
        "spec.evaluation: fleets x planners x episodes = " + std::to_string(total) +
        " is over the limit of " + std::to_string(limits.max_evaluation_episodes));
  Result<GridMap> map = LoadBuiltinMap(in.spec.config.map);
  if (!map.ok()) return Status::InvalidArgument("spec.map: " + map.message());
  in.spec.map = map.take();
  return in;
}

Result<SweepJobSpec> ReadSweepJobSpec(const json& body, const JobLimits& limits) {
  if (!body.is_object()) return Status::InvalidArgument("spec: expected an object");
  if (Status st = JsonReader(body, "spec").OnlyKeys({"base", "grid", "evaluate"}); !st.ok())
    return st;
  json grid = body;
  grid.erase("evaluate");
  TrainingConfig defaults;
  defaults.environment.fleet.random_sds = true;  // as a train job's
  Result<std::vector<TrainingSweepPoint>> points = ReadTrainingSweep(grid, defaults);
  if (!points.ok()) return points.status().WithContext("spec");
  SweepJobSpec in;
  in.points = points.take();
  if (static_cast<int>(in.points.size()) > limits.max_sweep_points)
    return Status::InvalidArgument("spec.grid: " + std::to_string(in.points.size()) +
                                   " points is over the limit of " +
                                   std::to_string(limits.max_sweep_points));
  for (const TrainingSweepPoint& p : in.points) {
    const std::string where = "spec: sweep point " + SettingsText(p.settings) + ": ";
    LW_RETURN_IF_ERROR(CheckTrainingLimits(p.config, limits, where));
    if (Result<GridMap> map = LoadBuiltinMap(p.config.environment.map); !map.ok())
      return Status::InvalidArgument(where + "environment.map: " + map.message());
  }
  if (!body.contains("evaluate")) return in;
  json evaluate = body["evaluate"];
  if (!evaluate.is_object()) return Status::InvalidArgument("spec.evaluate: expected an object");
  if (evaluate.contains("policy") || evaluate.contains("policies"))
    return Status::InvalidArgument("spec.evaluate: the sweep's own points are its policies");
  // Heuristics only, none unless named: the points are the planners compared.
  bool heuristics_named = evaluate.contains("evaluation") && evaluate["evaluation"].is_object() &&
                          evaluate["evaluation"].contains("planners");
  if (heuristics_named && evaluate["evaluation"]["planners"].empty()) {
    evaluate["evaluation"].erase("planners");  // none: the points alone
    heuristics_named = false;
  }
  Result<EvaluateJobSpec> suite = ReadEvaluateJobSpec(evaluate, limits);
  if (!suite.ok())
    return Status::InvalidArgument("spec.evaluate" +
                                   suite.message().substr(std::string("spec").size()));
  in.evaluate = suite.take();
  std::vector<std::string>& planners = in.evaluate->spec.planners;
  if (!heuristics_named) planners.clear();
  for (const std::string& p : planners)
    if (p == "ddqn")
      return Status::InvalidArgument(
          "spec.evaluate.evaluation.planners: \"ddqn\" is not compared in a sweep: its points "
          "are (as ddqn:point-K)");
  for (size_t k = 0; k < in.points.size(); ++k) {
    const TrainingConfig& c = in.points[k].config;
    if (!c.learner.network.map_agnostic() && c.environment.map != in.evaluate->spec.config.map)
      return Status::InvalidArgument(
          "spec.evaluate.map: point " + std::to_string(k) + " trains a " +
          c.learner.network.architecture + " network on \"" + c.environment.map +
          "\", which plans on that map only: evaluate on it, or train the "
          "map-agnostic \"foveated\" network");
    planners.push_back("ddqn:point-" + std::to_string(k));
  }
  const int64_t evaluated = EpisodesToRun(in.evaluate->spec);
  if (evaluated > limits.max_evaluation_episodes)
    return Status::InvalidArgument(
        "spec.evaluate.evaluation: fleets x (planners + points) x episodes = " +
        std::to_string(evaluated) + " is over the limit of " +
        std::to_string(limits.max_evaluation_episodes));
  return in;
}

}  // namespace

int64_t EpisodesToRun(const EvaluationSpec& spec) {
  return static_cast<int64_t>(spec.sd_sets.size()) * static_cast<int64_t>(spec.planners.size()) *
         spec.episodes;
}

int64_t SweepJobSpec::TotalWork() const {
  int64_t total = 0;
  for (const TrainingSweepPoint& p : points) total += p.config.episodes;
  if (evaluate) total += EpisodesToRun(evaluate->spec);
  return total;
}

JobType TypeOf(const JobSpec& spec) {
  if (std::holds_alternative<TrainJobSpec>(spec)) return JobType::kTrain;
  if (std::holds_alternative<EvaluateJobSpec>(spec)) return JobType::kEvaluate;
  return JobType::kSweep;
}

int64_t TotalWork(const JobSpec& spec) {
  if (const auto* train = std::get_if<TrainJobSpec>(&spec)) return train->config.episodes;
  if (const auto* evaluate = std::get_if<EvaluateJobSpec>(&spec))
    return EpisodesToRun(evaluate->spec);
  return std::get<SweepJobSpec>(spec).TotalWork();
}

namespace {

Result<JobSpec> ReadSpec(JobType type, const json& spec, const JobLimits& limits) {
  switch (type) {
    case JobType::kTrain: {
      Result<TrainJobSpec> in = ReadTrainJobSpec(spec, limits);
      if (!in.ok()) return in.status();
      return JobSpec(in.take());
    }
    case JobType::kEvaluate: {
      Result<EvaluateJobSpec> in = ReadEvaluateJobSpec(spec, limits);
      if (!in.ok()) return in.status();
      return JobSpec(in.take());
    }
    case JobType::kSweep: {
      Result<SweepJobSpec> in = ReadSweepJobSpec(spec, limits);
      if (!in.ok()) return in.status();
      return JobSpec(in.take());
    }
  }
  return Status::Internal("job type out of range");
}

}  // namespace

Result<JobRequest> ReadJobRequest(const std::string& body_json, const JobLimits& limits,
                                  const ClusterSettings& cluster) {
  Result<json> parsed = ParseJson(body_json.empty() ? "{}" : body_json, "body");
  if (!parsed.ok()) return parsed.status().WithReason("invalid_json");
  const json& body = parsed.value();
  if (!body.is_object()) return Status::InvalidArgument("body: expected a JSON object");
  LW_RETURN_IF_ERROR(JsonReader(body, "").OnlyKeys(
      {"type", "spec", "submission_id", "executor", "cluster", "name", "tags", "notes"}));
  const std::optional<JobType> type = body.contains("type") && body["type"].is_string()
                                          ? JobTypeNamed(body["type"].get<std::string>())
                                          : std::nullopt;
  if (!type) return Status::InvalidArgument("type: expected \"train\", \"evaluate\" or \"sweep\"");
  JobRequest request{TrainJobSpec{}, "", "", {}, {}};
  json labels = json::object();
  for (const char* key : {"name", "tags", "notes"})
    if (body.contains(key)) labels[key] = body[key];
  Result<RunLabelsEdit> edit = ReadRunLabelsEdit(labels);
  if (!edit.ok()) return edit.status();
  request.labels = {edit.value().name.value_or(""),
                    edit.value().tags.value_or(std::vector<std::string>{}),
                    edit.value().notes.value_or(""), false};
  if (body.contains("submission_id")) {
    if (!body["submission_id"].is_string() || body["submission_id"].get<std::string>().empty() ||
        body["submission_id"].get<std::string>().size() > 64)
      return Status::InvalidArgument("submission_id: expected a string of 1 to 64 characters");
    request.submission_id = body["submission_id"].get<std::string>();
  }
  // A spec is asked for, never assumed: an empty train spec would start a 60 000-episode run.
  if (!body.contains("spec"))
    return Status::InvalidArgument(
        std::string("spec: required (") +
        (*type == JobType::kTrain      ? "a training config, as configs/train/*.json"
         : *type == JobType::kEvaluate ? "an evaluation suite, as configs/eval/*.json"
                                       : "a training sweep, {\"base\", \"grid\"}") +
        ")");
  const json& spec = body["spec"];
  request.spec_json = spec.dump();
  LW_ASSIGN_OR_RETURN(request.spec, ReadSpec(*type, spec, limits));
  // Where it runs, from the body's two keys alone (not the spec again).
  json where = json::object();
  for (const char* key : {"executor", "cluster"})
    if (body.contains(key)) where[key] = body[key];
  LW_ASSIGN_OR_RETURN(request.where, ReadClusterRequest(where.dump(), *type, cluster));
  return request;
}

Result<JobSpec> ReadJobSpec(JobType type, const std::string& spec_json, const JobLimits& limits) {
  Result<json> spec = ParseJson(spec_json, "spec");
  if (!spec.ok()) return spec.status();
  return ReadSpec(type, spec.value(), limits);
}

}  // namespace lakewatch
