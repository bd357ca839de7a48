#include "missions/mission.h"

#include <cmath>
#include <set>

#include "core/map_library.h"

namespace lakewatch {

using nlohmann::json;

namespace {

bool ValidToken(const std::string& s, size_t max) {
  if (s.empty() || s.size() > max) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
      return false;
  return s.find("..") == std::string::npos;
}

}  // namespace

Result<MissionSpec> ParseMissionSpec(const json& body) {
  if (!body.is_object()) return Status::Error("body: expected a JSON object");
  static const std::set<std::string> known = {
      "map", "planner", "sds", "seed", "episode", "policy", "epsilon", "config", "submission_id"};
  for (auto it = body.begin(); it != body.end(); ++it)
    if (!known.count(it.key())) return Status::Error(it.key() + ": unknown key");
  MissionSpec spec;
  auto text = [&](const char* key, std::string& out, size_t max) -> Status {
    if (!body.contains(key)) return Status::Ok();
    if (!body[key].is_string() || !ValidToken(body[key].get<std::string>(), max))
      return Status::Error(std::string(key) +
                           ": expected a name of letters, digits, '-', '_' (at most " +
                           std::to_string(max) + ")");
    out = body[key].get<std::string>();
    return Status::Ok();
  };
  auto integer = [&](const char* key, uint64_t& out) -> Status {
    if (!body.contains(key)) return Status::Ok();
    if (!body[key].is_number_integer() ||
        (!body[key].is_number_unsigned() && body[key].get<int64_t>() < 0))
      return Status::Error(std::string(key) + ": expected a non-negative integer");
    out = body[key].get<uint64_t>();
    return Status::Ok();
  };
  for (Status st : {text("map", spec.map, 64), text("planner", spec.planner, 32),
                    text("policy", spec.policy, 64), text("submission_id", spec.submission_id, 64),
                    integer("seed", spec.seed), integer("episode", spec.episode)})
    if (!st.ok()) return st;
  if (body.contains("sds")) {
    const json& s = body["sds"];
    if (!s.is_array() || s.empty() || s.size() > static_cast<size_t>(kMaxAgents))
      return Status::Error("sds: expected 1 to " + std::to_string(kMaxAgents) + " sensor SDs");
    spec.sds.clear();
    for (const json& v : s) {
      if (!v.is_number() || !(v.get<double>() > 0.0 && v.get<double>() <= 1.0))
        return Status::Error("sds: every SD must be a number in (0, 1]");
      spec.sds.push_back(v.get<double>());
    }
  }
  if (body.contains("epsilon")) {
    if (!body["epsilon"].is_number() ||
        !(body["epsilon"].get<double>() >= 0.0 && body["epsilon"].get<double>() <= 1.0))
      return Status::Error("epsilon: expected a number in [0, 1]");
    spec.epsilon = body["epsilon"].get<double>();
  }
  if (body.contains("config")) {
    if (!body["config"].is_object()) return Status::Error("config: expected an object");
    spec.config = body["config"];
  }
  return spec;
}

json ToJson(const MissionSpec& s) {
  json j = {{"map", s.map},         {"planner", s.planner}, {"sds", s.sds},      {"seed", s.seed},
            {"episode", s.episode}, {"epsilon", s.epsilon}, {"config", s.config}};
  if (!s.policy.empty()) j["policy"] = s.policy;
  if (!s.submission_id.empty()) j["submission_id"] = s.submission_id;
  return j;
}

Result<std::unique_ptr<Mission>> Mission::Create(const std::string& id, const MissionSpec& spec,
                                                 const MissionPlannerMaker& make_planner) {
  EnvironmentConfig config;
  Status st = ApplyJson(spec.config, config);
  if (!st.ok()) return Status::Error("config." + st.message());
  config.map = spec.map;
  config.seed = spec.seed;
  config.fleet.sensor_sds = spec.sds;
  config.fleet.random_sds = false;
  Result<GridMap> map = LoadBuiltinMap(spec.map);
  if (!map.ok()) return Status::Error("map: " + map.message());
  Result<Scenario> scenario = Scenario::Create(config, map.take());
  if (!scenario.ok()) return scenario.status();
  std::unique_ptr<Mission> m(new Mission());
  m->id_ = id;
  m->spec_ = spec;
  m->scenario_ = std::make_unique<Scenario>(scenario.take());
  Result<std::unique_ptr<Planner>> planner =
      make_planner(spec, m->scenario_->config(), m->scenario_->map());
  if (!planner.ok()) return Status::Error("planner: " + planner.message());
  m->planner_ = planner.take();
  m->episode_ = std::make_unique<Episode>(*m->scenario_, spec.episode);
  m->planner_->Reset(*m->episode_);
  m->record_ = BeginRecord(*m->episode_, m->planner_->name(), /*with_maps=*/true);
  return m;
}

Status Mission::StepLocked() {
  if (episode_->done()) return Status::Error("the mission is finished");
  episode_->Step(planner_->Act(*episode_));
  record_.steps.push_back(CaptureStep(*episode_, /*with_maps=*/true));
  if (episode_->done()) FinishRecord(*episode_, record_);
  return Status::Ok();
}

json Mission::StepJsonLocked(int t) const { return StepToJson(record_.steps.at(t), false); }

json Mission::State() const {
  auto guard = lock();
  const double budget = scenario_->config().fleet.budget;
  json agents = json::array();
  for (size_t i = 0; i < episode_->agents().size(); ++i) {
    const AgentState& a = episode_->agents()[i];
    agents.push_back({{"index", i},
                      {"sd", a.sd},
                      {"position", {a.position.row, a.position.col}},
                      {"distance", a.distance},
                      {"distance_left", std::max(0.0, budget - a.distance)},
                      {"active", a.active},
                      {"last_reward", a.acted_last ? a.last_reward : 0.0},
                      {"collisions", a.collisions}});
  }
  const StepRecord& last = record_.steps.back();
  return {{"id", id_},
          {"spec", ToJson(spec_)},
          {"state", episode_->done() ? "FINISHED" : "READY"},
          {"t", last.t},
          {"done", episode_->done()},
          {"map", {{"name", map().name()}, {"rows", map().rows()}, {"cols", map().cols()}}},
          {"agents", agents},
          {"metrics", StepToJson(last, false)["metrics"]}};
}

json Mission::Steps(int from, int to) const {
  auto guard = lock();
  json out = json::array();
  const int last = last_step_locked();
  for (int t = std::max(0, from); t <= std::min(to, last); ++t) out.push_back(StepJsonLocked(t));
  return out;
}

Result<json> Mission::FrameSource(int t) const {
  auto guard = lock();
  if (t < 0 || t > last_step_locked())
    return Status::Error("step " + std::to_string(t) + " is outside [0, " +
                         std::to_string(last_step_locked()) + "]");
  json steps = json::array();
  for (int k = 0; k <= t; ++k) steps.push_back(StepToJson(record_.steps[k], k == t));
  return json{{"config", record_.config},
              {"planner", record_.planner},
              {"episode", record_.episode_index},
              {"map", MapToJson(map())},
              {"sds", record_.sds},
              {"ground_truth", record_.ground_truth},
              {"steps", std::move(steps)}};
}

Result<json> Mission::TrajectoriesGeoJson() const {
  auto guard = lock();
  if (!map().geo()) return Status::Error("map " + map().name() + " has no georeference");
  json features = json::array();
  for (size_t a = 0; a < record_.sds.size(); ++a) {
    json coords = json::array();
    for (const StepRecord& s : record_.steps) {
      const LonLat p = *map().CellCenter(s.positions[a]);
      coords.push_back({p.lon, p.lat});
    }
    features.push_back({{"type", "Feature"},
                        {"properties", {{"vehicle", a}, {"sd", record_.sds[a]}, {"mission", id_}}},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}});
  }
  return json{{"type", "FeatureCollection"}, {"features", features}};
}

Result<json> Mission::QGroundControlPlan(int vehicle) const {
  auto guard = lock();
  if (!map().geo()) return Status::Error("map " + map().name() + " has no georeference");
  if (vehicle < 0 || vehicle >= static_cast<int>(record_.sds.size()))
    return Status::Error("vehicle: " + std::to_string(vehicle) + " is outside [0, " +
                         std::to_string(record_.sds.size() - 1) + "]");
  // MAV_CMD_NAV_WAYPOINT (16) items in MAV_FRAME_GLOBAL_RELATIVE_ALT (3), altitude 0 on the
  // water; the vehicle is a MAV_TYPE_SURFACE_BOAT (11) on ArduPilot (firmware type 3).
  json items = json::array();
  const LonLat home = *map().CellCenter(record_.steps.front().positions[vehicle]);
  int id = 1;
  for (size_t k = 1; k < record_.steps.size(); ++k) {
    const StepRecord& s = record_.steps[k];
    if (s.actions[vehicle] < 0) continue;  // did not move in this step
    const LonLat p = *map().CellCenter(s.positions[vehicle]);
    items.push_back({{"type", "SimpleItem"},
                     {"command", 16},
                     {"frame", 3},
                     {"autoContinue", true},
                     {"doJumpId", id++},
                     {"params", {0, 0, 0, nullptr, p.lat, p.lon, 0}}});
  }
  return json{
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "Lakewatch"},
      {"mission",
       {{"version", 2},
        {"firmwareType", 3},
        {"vehicleType", 11},
        {"cruiseSpeed", 2},
        {"hoverSpeed", 0},
        {"plannedHomePosition", {home.lat, home.lon, 0}},
        {"items", items}}},
      {"geoFence", {{"version", 2}, {"circles", json::array()}, {"polygons", json::array()}}},
      {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
}

}  // namespace lakewatch
