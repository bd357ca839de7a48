#include "core/episode_record.h"

#include <cstdio>

#include "core/config_json.h"
#include "core/episode_record_json.h"
#include "core/map_json.h"

namespace lakewatch {

namespace {
using nlohmann::json;

json MetricsJson(const StepMetrics& m) {
  return {{"mse", m.mse},
          {"rmse", m.rmse},
          {"wmse_peaks", m.wmse_peaks},
          {"wrmse_peaks", m.wrmse_peaks},
          {"r2", m.r2}};
}
}  // namespace

StepRecord CaptureStep(const Episode& episode, bool with_maps) {
  StepRecord s;
  if (with_maps) {
    s.mean.assign(episode.mean_map().begin(), episode.mean_map().end());
    s.stddev.assign(episode.std_map().begin(), episode.std_map().end());
    s.knowledge.assign(episode.knowledge().values().begin(), episode.knowledge().values().end());
  }
  s.t = episode.t();
  for (const AgentState& a : episode.agents()) {
    s.positions.push_back(a.position);
    const bool acted = a.acted_last;
    s.actions.push_back(episode.t() > 0 && acted ? a.last_action : -1);
    s.readings.push_back(a.sampled_last ? std::optional<double>(a.last_reading) : std::nullopt);
    s.rewards.push_back(episode.t() > 0 && acted ? a.last_reward : 0.0);
    s.active.push_back(a.active);
    s.distances.push_back(a.distance);
  }
  s.metrics = episode.metrics();
  s.length_scale = episode.gp().length_scale();
  s.output_scale = episode.gp().output_scale();
  return s;
}

StepRecord WithoutMaps(const StepRecord& step) {
  StepRecord s;
  s.t = step.t;
  s.positions = step.positions;
  s.actions = step.actions;
  s.readings = step.readings;
  s.rewards = step.rewards;
  s.active = step.active;
  s.distances = step.distances;
  s.metrics = step.metrics;
  s.length_scale = step.length_scale;
  s.output_scale = step.output_scale;
  return s;
}

EpisodeRecord BeginRecord(const Episode& episode, const std::string& planner, bool with_maps) {
  EpisodeRecord r;
  r.with_maps = with_maps;
  r.config = episode.config();
  r.planner = planner;
  r.episode_index = episode.episode_index();
  for (const AgentState& a : episode.agents()) r.sds.push_back(a.sd);
  r.ground_truth = episode.ground_truth();
  r.steps.push_back(CaptureStep(episode, with_maps));
  return r;
}

void FinishRecord(const Episode& episode, EpisodeRecord& record) {
  record.final_mean = episode.mean_map();
  record.final_std = episode.std_map();
  record.final_knowledge = episode.knowledge().values();
}

json StepToJson(const StepRecord& s, bool with_maps) {
  json positions = json::array(), readings = json::array();
  for (const Cell& c : s.positions) positions.push_back({c.row, c.col});
  for (const auto& y : s.readings) readings.push_back(y ? json(*y) : json(nullptr));
  json actions = json::array();
  for (int a : s.actions) actions.push_back(a >= 0 ? json(a) : json(nullptr));
  json step = {{"t", s.t},
               {"positions", positions},
               {"actions", actions},
               {"readings", readings},
               {"rewards", s.rewards},
               {"active", s.active},
               {"distances", s.distances},
               {"gp", {{"length_scale", s.length_scale}, {"output_scale", s.output_scale}}},
               {"metrics", MetricsJson(s.metrics)}};
  if (with_maps && !s.mean.empty()) {
    step["mean"] = s.mean;
    step["std"] = s.stddev;
    step["knowledge"] = s.knowledge;
  }
  return step;
}

json ToJson(const EpisodeRecord& r, const GridMap& map) {
  json steps = json::array();
  for (const StepRecord& s : r.steps) steps.push_back(StepToJson(s));
  return {
      {"config", ToJson(r.config)},
      {"planner", r.planner},
      {"episode", r.episode_index},
      {"map", MapToJson(map)},
      {"sds", r.sds},
      {"ground_truth", r.ground_truth},
      {"steps", steps},
      {"final", {{"mean", r.final_mean}, {"std", r.final_std}, {"knowledge", r.final_knowledge}}}};
}

uint64_t Fingerprint(const EpisodeRecord& r) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  auto mix = [&h](const char* text) {
    for (const char* p = text; *p; ++p) h = (h ^ static_cast<unsigned char>(*p)) * 0x100000001b3ULL;
  };
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g;", v);
    mix(buf);
  };
  for (double sd : r.sds) num(sd);
  for (const StepRecord& s : r.steps) {
    std::snprintf(buf, sizeof buf, "t%d|", s.t);
    mix(buf);
    for (size_t i = 0; i < s.positions.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%d,%d,%d,%d|", s.positions[i].row, s.positions[i].col,
                    s.actions[i], static_cast<int>(s.active[i]));
      mix(buf);
      num(s.readings[i].value_or(-1.0));
      num(s.rewards[i]);
    }
    num(s.metrics.rmse);
    num(s.metrics.wrmse_peaks);
    num(s.metrics.r2);
  }
  return h;
}

}  // namespace lakewatch
