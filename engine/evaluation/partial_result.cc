#include "evaluation/partial_result.h"

#include <algorithm>
#include <map>
#include <tuple>

namespace lakewatch {

using nlohmann::json;

namespace {

json OutcomeJson(const EpisodeOutcome& e) {
  json metrics = json::array();
  for (const StepMetrics& m : e.metrics)
    metrics.push_back({m.mse, m.rmse, m.wmse_peaks, m.wrmse_peaks, m.r2});
  return {{"set", e.set},
          {"planner", e.planner},
          {"episode", e.episode},
          {"metrics", metrics},
          {"mean_rewards", e.mean_rewards},
          {"active", e.active},
          {"land_collisions", e.land_collisions},
          {"collisions", e.collisions},
          {"samples", e.samples},
          {"accumulated_reward", e.accumulated_reward},
          {"step_ms", e.step_ms}};
}

EpisodeOutcome OutcomeFrom(const json& j) {
  EpisodeOutcome e;
  e.set = j.at("set").get<int>();
  e.planner = j.at("planner").get<int>();
  e.episode = j.at("episode").get<uint64_t>();
  for (const json& m : j.at("metrics")) {
    StepMetrics s;
    s.mse = m.at(0).get<double>();
    s.rmse = m.at(1).get<double>();
    s.wmse_peaks = m.at(2).get<double>();
    s.wrmse_peaks = m.at(3).get<double>();
    s.r2 = m.at(4).get<double>();
    e.metrics.push_back(s);
  }
  e.mean_rewards = j.at("mean_rewards").get<std::vector<double>>();
  e.active = j.at("active").get<std::vector<int>>();
  e.land_collisions = j.at("land_collisions").get<int>();
  e.collisions = j.at("collisions").get<int>();
  e.samples = j.at("samples").get<int>();
  e.accumulated_reward = j.at("accumulated_reward").get<double>();
  e.step_ms = j.at("step_ms").get<std::vector<double>>();
  return e;
}

}  // namespace

json PartialToJson(const EvaluationResult& r) {
  json episodes = json::array();
  for (const EpisodeOutcome& e : r.episodes) episodes.push_back(OutcomeJson(e));
  return {{"lakewatch_partial_evaluation", 1},
          {"run", r.run},
          {"shard", {{"index", r.shard_index}, {"count", r.shard_count}}},
          {"config", r.config},
          {"sd_sets", r.sd_sets},
          {"planners", r.planners},
          {"threads", r.threads},
          {"wall_seconds", r.wall_seconds},
          {"episodes", episodes}};
}

Result<EvaluationResult> MergePartials(const std::vector<NamedPartial>& parts) {
  if (parts.empty()) return Status::Error("merge: no partial results given");
  EvaluationResult merged;
  int count = 0;
  std::map<int, std::string> seen;  // shard index -> the file that holds it
  try {
    for (const NamedPartial& p : parts) {
      const json& j = p.json;
      if (!j.is_object() || j.value("lakewatch_partial_evaluation", 0) != 1)
        return Status::Error(p.name +
                             ": not a partial evaluation result (lakewatch evaluate --shard)");
      const int index = j.at("shard").at("index").get<int>();
      const int n = j.at("shard").at("count").get<int>();
      if (seen.empty()) {
        count = n;
        merged.run = j.at("run");
        merged.config = j.at("config");
        merged.sd_sets = j.at("sd_sets").get<std::vector<std::vector<double>>>();
        merged.planners = j.at("planners").get<std::vector<std::string>>();
        merged.threads = 0;
      } else if (n != count) {
        return Status::Error(p.name + ": shard " + std::to_string(index) + " of " +
                             std::to_string(n) + ", but " + seen.begin()->second + " is of " +
                             std::to_string(count));
      } else if (j.at("run") != merged.run) {
        return Status::Error(p.name + ": a part of another run than " + seen.begin()->second +
                             " (config, map, fleets, planners or episodes differ)");
      }
      if (index < 0 || index >= count)
        return Status::Error(p.name + ": shard index " + std::to_string(index) +
                             " is outside [0, " + std::to_string(count - 1) + "]");
      if (seen.count(index))
        return Status::Error("merge: shard " + std::to_string(index) + " of " +
                             std::to_string(count) + " is given twice: " + seen[index] + " and " +
                             p.name);
      seen[index] = p.name;
      merged.threads += j.at("threads").get<int>();
      merged.wall_seconds = std::max(merged.wall_seconds, j.at("wall_seconds").get<double>());
      for (const json& e : j.at("episodes")) merged.episodes.push_back(OutcomeFrom(e));
    }
  } catch (const json::exception& e) {
    return Status::Error("merge: a partial result is malformed: " + std::string(e.what()));
  }
  std::string missing;
  for (int i = 0; i < count; ++i)
    if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  if (!missing.empty())
    return Status::Error("merge: missing shard(s) " + missing + " of " + std::to_string(count));
  std::sort(merged.episodes.begin(), merged.episodes.end(),
            [](const EpisodeOutcome& a, const EpisodeOutcome& b) {
              return std::tie(a.set, a.planner, a.episode) < std::tie(b.set, b.planner, b.episode);
            });
  // The groups, recomputed from the per-episode values as the unsharded run does.
  EnvironmentConfig config;
  Status st = ApplyJson(merged.config, config);
  if (!st.ok()) return Status::Error("merge: config: " + st.message());
  const int episodes = merged.run.at("episodes").get<int>();
  const size_t planners = merged.planners.size();
  if (merged.episodes.size() != merged.sd_sets.size() * planners * episodes)
    return Status::Error("merge: the parts hold " + std::to_string(merged.episodes.size()) +
                         " episodes, the run has " +
                         std::to_string(merged.sd_sets.size() * planners * episodes));
  for (size_t g = 0; g < merged.sd_sets.size() * planners; ++g) {
    std::vector<const EpisodeOutcome*> members;
    for (int k = 0; k < episodes; ++k) members.push_back(&merged.episodes[g * episodes + k]);
    merged.groups.push_back(Summarize(merged.planners[g % planners], merged.sd_sets[g / planners],
                                      members, config.max_steps()));
  }
  return merged;
}

}  // namespace lakewatch
