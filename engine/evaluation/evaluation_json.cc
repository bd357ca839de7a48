#include "evaluation/evaluation_json.h"

#include <utility>

#include "core/config_json.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/sweep_grid_json.h"
#include "evaluation/paired_comparison.h"
#include "evaluation/partial_result.h"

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

json IdentityToJson(const RunIdentity& id) {
  return {{"config", ToJson(id.config)},
          {"map",
           {{"name", id.map_name},
            {"rows", id.map_rows},
            {"cols", id.map_cols},
            {"water_hash", std::to_string(id.water_hash)}}},
          {"sd_sets", id.sd_sets},
          {"planners", id.planners},
          {"episodes", id.episodes},
          {"first_episode", id.first_episode}};
}

// Throws json::exception where the document is malformed (the callers name the file).
Result<RunIdentity> IdentityFrom(const json& j) {
  RunIdentity id;
  Status st = ApplyJson(j.at("config"), id.config);
  if (!st.ok()) return st.WithContext("run.config");
  const json& map = j.at("map");
  id.map_name = map.at("name").get<std::string>();
  id.map_rows = map.at("rows").get<int>();
  id.map_cols = map.at("cols").get<int>();
  id.water_hash = std::stoull(map.at("water_hash").get<std::string>());
  id.sd_sets = j.at("sd_sets").get<std::vector<std::vector<double>>>();
  id.planners = j.at("planners").get<std::vector<std::string>>();
  id.episodes = j.at("episodes").get<int>();
  id.first_episode = j.at("first_episode").get<uint64_t>();
  return id;
}

// The keys a result document and a partial result share. Throws json::exception where the
// document is malformed (the callers name the file).
Status ReadCommonKeys(const json& j, const std::string& what, EvaluationResult& r) {
  Status st = ApplyJson(j.at("config"), r.config);
  if (!st.ok()) return st.WithContext(what + ": config");
  r.sd_sets = j.at("sd_sets").get<std::vector<std::vector<double>>>();
  r.planners = j.at("planners").get<std::vector<std::string>>();
  r.threads = j.at("threads").get<int>();
  r.wall_seconds = j.at("wall_seconds").get<double>();
  return Status::Ok();
}

}  // namespace

Status ApplyEvaluationSection(const nlohmann::json& j, EvaluationSpec& spec) {
  JsonReader r(j, "evaluation");
  LW_RETURN_IF_ERROR(r.ExpectObject());
  if (const nlohmann::json* v = r.Find("sds_sets")) {
    if (!v->is_array() || v->empty())
      return Status::InvalidArgument("evaluation.sds_sets: expected [[sd, ...], ...]");
    spec.sd_sets.clear();
    for (const nlohmann::json& set : *v) {
      if (!set.is_array() || set.empty())
        return Status::InvalidArgument("evaluation.sds_sets: expected [[sd, ...], ...]");
      std::vector<double> sds;
      for (const nlohmann::json& x : set) {
        if (!x.is_number()) return Status::InvalidArgument("evaluation.sds_sets: expected numbers");
        sds.push_back(x.get<double>());
      }
      spec.sd_sets.push_back(sds);
    }
  }
  LW_RETURN_IF_ERROR(r.Strings("planners", spec.planners));
  LW_RETURN_IF_ERROR(r.Integer("episodes", spec.episodes, 1, 1000000));
  return r.RejectUnknown();
}

Result<EvaluationSpec> EvaluationSuiteFromJson(nlohmann::json j) {
  EvaluationSpec spec;
  if (j.is_object() && j.contains("evaluation")) {
    Status st = ApplyEvaluationSection(j["evaluation"], spec);
    if (!st.ok()) return st;
    j.erase("evaluation");
  }
  Status st = ApplyJson(j, spec.config);
  if (!st.ok()) return st;
  return spec;
}

Result<EvaluationSpec> LoadEvaluationSuite(const std::string& path) {
  Result<nlohmann::json> read = ReadJsonFile(path, "suite");
  if (!read.ok()) return read.status();
  Result<EvaluationSpec> spec = EvaluationSuiteFromJson(read.take());
  if (!spec.ok()) return Status::InvalidArgument(path + ": " + spec.message());
  return spec;
}

Result<std::vector<SweepPoint>> ExpandSweep(const nlohmann::json& sweep) {
  Result<std::vector<GridPoint>> grid = ExpandGrid(sweep, "SUITE");
  if (!grid.ok()) return grid.status();
  std::vector<SweepPoint> points;
  for (GridPoint& g : grid.value()) {
    Result<EvaluationSpec> spec = EvaluationSuiteFromJson(g.document);
    if (!spec.ok())
      return Status::InvalidArgument("sweep point " + SettingsText(g.settings) + ": " +
                                     spec.message());
    points.push_back({std::move(g.settings), spec.take()});
  }
  return points;
}

nlohmann::json ToJson(const EvaluationResult& r) {
  nlohmann::json results = nlohmann::json::array();
  for (const GroupSummary& g : r.groups) {
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [name, m] : g.metrics) metrics[name] = {{"mean", m.mean}, {"ci95", m.ci95}};
    nlohmann::json series = nlohmann::json::object();
    for (const auto& [name, values] : g.series) {
      std::vector<double> mean, ci;
      for (const MeanCi& m : values) mean.push_back(m.mean), ci.push_back(m.ci95);
      series[name] = {{"mean", mean}, {"ci95", ci}};
    }
    results.push_back({{"planner", g.planner},
                       {"sds", g.sds},
                       {"episodes", g.episodes},
                       {"metrics", metrics},
                       {"series", series},
                       {"per_episode", g.per_episode},
                       {"steps_mean", g.steps_mean},
                       {"land_collisions_mean", g.land_collisions_mean},
                       {"samples_mean", g.samples_mean},
                       {"step_ms_median", g.step_ms_median}});
  }
  json document = {{"config", ToJson(r.config)},     {"sd_sets", r.sd_sets},
                   {"planners", r.planners},         {"threads", r.threads},
                   {"wall_seconds", r.wall_seconds}, {"results", results}};
  const Result<std::vector<PairedDifference>> paired = FirstAgainstEachOther(r);
  if (!paired.ok()) {
    document["paired_error"] = paired.message();
  } else {
    json rows = json::array();
    for (const PairedDifference& p : paired.value())
      rows.push_back({{"sds", p.sds},
                      {"planner", p.planner},
                      {"other", p.other},
                      {"metric", p.metric},
                      {"episodes", p.episodes},
                      {"mean", p.difference.mean},
                      {"ci95", p.difference.ci95},
                      {"lower", p.lower},
                      {"verdict", VerdictName(p.verdict)}});
    document["paired"] = rows;
  }
  return document;
}

Result<EvaluationResult> EvaluationFromJson(const json& j, const std::string& what) {
  try {
    EvaluationResult r;
    LW_RETURN_IF_ERROR(ReadCommonKeys(j, what, r));
    for (const json& g : j.at("results")) {
      GroupSummary s;
      s.planner = g.at("planner").get<std::string>();
      s.sds = g.at("sds").get<std::vector<double>>();
      s.episodes = g.at("episodes").get<int>();
      for (const auto& [name, m] : g.at("metrics").items())
        s.metrics[name] = {m.at("mean").get<double>(), m.at("ci95").get<double>()};
      for (const auto& [name, v] : g.at("series").items()) {
        const std::vector<double> mean = v.at("mean").get<std::vector<double>>();
        const std::vector<double> ci = v.at("ci95").get<std::vector<double>>();
        if (mean.size() != ci.size())
          return Status::InvalidArgument(what + ": series " + name +
                                         ": mean and ci95 differ in length");
        for (size_t k = 0; k < mean.size(); ++k) s.series[name].push_back({mean[k], ci[k]});
      }
      s.per_episode = g.at("per_episode").get<std::map<std::string, std::vector<double>>>();
      s.steps_mean = g.at("steps_mean").get<double>();
      s.land_collisions_mean = g.at("land_collisions_mean").get<double>();
      s.samples_mean = g.at("samples_mean").get<double>();
      s.step_ms_median = g.at("step_ms_median").get<double>();
      r.groups.push_back(std::move(s));
    }
    return r;
  } catch (const json::exception& e) {
    return Status::InvalidArgument(what + ": not an evaluation file (" + e.what() + ")");
  }
}

json PartialToJson(const EvaluationResult& r) {
  json episodes = json::array();
  for (const EpisodeOutcome& e : r.episodes) episodes.push_back(OutcomeJson(e));
  return {{"lakewatch_partial_evaluation", 1},
          {"run", IdentityToJson(r.run)},
          {"shard", {{"index", r.shard_index}, {"count", r.shard_count}}},
          {"config", ToJson(r.config)},
          {"sd_sets", r.sd_sets},
          {"planners", r.planners},
          {"threads", r.threads},
          {"wall_seconds", r.wall_seconds},
          {"episodes", episodes}};
}

Result<EvaluationResult> PartialFromJson(const json& j, const std::string& name) {
  if (!j.is_object() || j.value("lakewatch_partial_evaluation", 0) != 1)
    return Status::InvalidArgument(
        name + ": not a partial evaluation result (lakewatch evaluate --shard)");
  try {
    EvaluationResult r;
    Result<RunIdentity> run = IdentityFrom(j.at("run"));
    if (!run.ok()) return run.status().WithContext(name);
    r.run = run.take();
    r.shard_index = j.at("shard").at("index").get<int>();
    r.shard_count = j.at("shard").at("count").get<int>();
    LW_RETURN_IF_ERROR(ReadCommonKeys(j, name, r));
    for (const json& e : j.at("episodes")) r.episodes.push_back(OutcomeFrom(e));
    return r;
  } catch (const std::exception& e) {
    return Status::InvalidArgument("merge: a partial result is malformed: " +
                                   std::string(e.what()));
  }
}

Result<EvaluationResult> MergePartials(const std::vector<NamedPartial>& parts) {
  std::vector<NamedShard> shards;
  for (const NamedPartial& p : parts) {
    Result<EvaluationResult> shard = PartialFromJson(p.json, p.name);
    if (!shard.ok()) return shard.status();
    shards.push_back({p.name, shard.take()});
  }
  return MergeShards(shards);
}

}  // namespace lakewatch
