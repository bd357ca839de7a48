#include "missions/mission.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/action.h"
#include "core/json_file.h"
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

Result<std::vector<FieldVehicle>> ParseVehicles(const json& body) {
  if (!body.contains("vehicles") || !body["vehicles"].is_array() || body["vehicles"].empty() ||
      body["vehicles"].size() > static_cast<size_t>(kMaxAgents))
    return Status::Error("vehicles: a field mission needs 1 to " + std::to_string(kMaxAgents) +
                         " vehicles [{name, sd, start}]");
  std::vector<FieldVehicle> out;
  std::set<std::string> names;
  for (size_t i = 0; i < body["vehicles"].size(); ++i) {
    const json& v = body["vehicles"][i];
    const std::string at = "vehicles[" + std::to_string(i) + "]";
    if (!v.is_object()) return Status::Error(at + ": expected {name, sd, start}");
    for (auto it = v.begin(); it != v.end(); ++it)
      if (it.key() != "name" && it.key() != "sd" && it.key() != "start")
        return Status::Error(at + "." + it.key() + ": unknown key");
    FieldVehicle f;
    if (!v.contains("name") || !v["name"].is_string() ||
        !ValidToken(v["name"].get<std::string>(), 32))
      return Status::Error(at + ".name: expected a name of letters, digits, '-', '_' (at most 32)");
    f.name = v["name"].get<std::string>();
    if (!names.insert(f.name).second)
      return Status::Error(at + ".name: \"" + f.name + "\" is given twice");
    if (!v.contains("sd") || !v["sd"].is_number() || !(v["sd"].get<double>() > 0.0) ||
        !std::isfinite(v["sd"].get<double>()))
      return Status::Error(at +
                           ".sd: expected the sensor SD, a positive number (in the unit "
                           "of the readings)");
    f.sd = v["sd"].get<double>();
    const json start = v.value("start", json());
    if (start.is_object() && start.contains("cell")) {
      const std::optional<Cell> cell = JsonCell(start["cell"]);
      if (!cell || start.size() != 1)
        return Status::Error(at + ".start: expected {\"cell\": [row, col]}");
      f.start_cell = *cell;
    } else if (start.is_object() && start.size() == 2 && start.contains("lon") &&
               start.contains("lat") && start["lon"].is_number() && start["lat"].is_number()) {
      f.start_lonlat = LonLat{start["lon"].get<double>(), start["lat"].get<double>()};
    } else {
      return Status::Error(at + ".start: expected {\"lon\", \"lat\"} or {\"cell\": [row, col]}");
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace

Result<MissionSpec> ParseMissionSpec(const json& body) {
  if (!body.is_object()) return Status::Error("body: expected a JSON object");
  static const std::set<std::string> known = {
      "mode", "map",     "planner", "sds",     "vehicles", "value_range",  "budget",
      "seed", "episode", "policy",  "epsilon", "config",   "submission_id"};
  for (auto it = body.begin(); it != body.end(); ++it)
    if (!known.count(it.key())) return Status::Error(it.key() + ": unknown key");
  MissionSpec spec;
  if (body.contains("mode")) {
    if (body["mode"] != "simulation" && body["mode"] != "field")
      return Status::Error("mode: expected \"simulation\" or \"field\"");
    spec.mode = body["mode"].get<std::string>();
  }
  if (body.contains("map") && body["map"].is_object()) {
    const json& upload = body["map"];
    if (upload.contains("name") &&
        (!upload["name"].is_string() || !ValidToken(upload["name"].get<std::string>(), 64)))
      return Status::Error("map.name: expected a name of letters, digits, '-', '_' (at most 64)");
    Status st = CheckMapUpload(upload);  // its contents are read by Create
    if (!st.ok()) return st;
    spec.map_upload = body["map"];
    spec.map = spec.map_upload.value("name", std::string("uploaded"));
  }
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
  for (Status st : {spec.map_upload.is_null() ? text("map", spec.map, 64) : Status::Ok(),
                    text("planner", spec.planner, 32), text("policy", spec.policy, 64),
                    text("submission_id", spec.submission_id, 64), integer("seed", spec.seed),
                    integer("episode", spec.episode)})
    if (!st.ok()) return st;
  if (spec.field() && body.contains("sds"))
    return Status::Error("sds: a field mission gives each vehicle's sd under \"vehicles\"");
  if (!spec.field() && body.contains("vehicles"))
    return Status::Error("vehicles: only field missions (\"mode\": \"field\") name vehicles");
  if (!spec.field() && body.contains("value_range"))
    return Status::Error("value_range: only field missions take readings");
  if (body.contains("value_range")) {
    const json& v = body["value_range"];
    if (!v.is_object() || !v.contains("low") || !v.contains("high") || !v["low"].is_number() ||
        !v["high"].is_number() || !std::isfinite(v["low"].get<double>()) ||
        !std::isfinite(v["high"].get<double>()) ||
        !(v["high"].get<double>() > v["low"].get<double>()) ||
        (v.contains("unit") &&
         (!v["unit"].is_string() || v["unit"].get<std::string>().size() > 16)))
      return Status::Error(
          "value_range: expected {\"low\", \"high\" > low, \"unit\" (at most 16 characters)}");
    for (auto it = v.begin(); it != v.end(); ++it)
      if (it.key() != "low" && it.key() != "high" && it.key() != "unit")
        return Status::Error("value_range." + it.key() + ": unknown key");
    spec.value_range.low = v["low"].get<double>();
    spec.value_range.high = v["high"].get<double>();
    spec.value_range.unit = v.value("unit", std::string());
  }
  if (spec.field()) {
    Result<std::vector<FieldVehicle>> vehicles = ParseVehicles(body);
    if (!vehicles.ok()) return vehicles.status();
    spec.vehicles = vehicles.take();
  }
  if (body.contains("budget")) {
    const json& b = body["budget"];
    if (!b.is_number() || !(b.get<double>() > 0.0 && b.get<double>() <= 1e6))
      return Status::Error("budget: expected a distance in cells in (0, 1e6]");
    spec.budget = b.get<double>();
  }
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
  json j = {{"mode", s.mode},    {"map", s.map},         {"planner", s.planner},
            {"seed", s.seed},    {"episode", s.episode}, {"epsilon", s.epsilon},
            {"config", s.config}};
  if (!s.map_upload.is_null()) j["map"] = s.map_upload;
  if (s.field()) {
    json vehicles = json::array();
    for (const FieldVehicle& v : s.vehicles) {
      json start = v.start_cell ? json{{"cell", {v.start_cell->row, v.start_cell->col}}}
                                : json{{"lon", v.start_lonlat->lon}, {"lat", v.start_lonlat->lat}};
      vehicles.push_back({{"name", v.name}, {"sd", v.sd}, {"start", start}});
    }
    j["vehicles"] = vehicles;
    if (!s.value_range.is_default())
      j["value_range"] = {
          {"low", s.value_range.low}, {"high", s.value_range.high}, {"unit", s.value_range.unit}};
  } else {
    j["sds"] = s.sds;
  }
  if (s.budget) j["budget"] = *s.budget;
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
  if (spec.budget) config.fleet.budget = *spec.budget;
  Result<GridMap> loaded = spec.map_upload.is_null() ? LoadBuiltinMap(spec.map)
                                                     : LoadMapUpload(spec.map_upload, spec.map);
  if (!loaded.ok())
    return Status::Error(loaded.message().rfind("map", 0) == 0 ? loaded.message()
                                                               : "map: " + loaded.message());
  GridMap map = loaded.take();
  std::unique_ptr<Mission> m(new Mission());
  if (spec.field()) {
    // The vehicles start where the operator says; the planner's moves always pass the
    // full safe-action mask (no boat is ever sent onto land or onto another's cell).
    config.fleet.sensor_sds.clear();
    config.fleet.deployment_cells.clear();
    for (size_t i = 0; i < spec.vehicles.size(); ++i) {
      const FieldVehicle& v = spec.vehicles[i];
      const std::string at = "vehicles[" + std::to_string(i) + "].start";
      std::optional<Cell> cell = v.start_cell;
      if (v.start_lonlat) {
        if (!map.geo())
          return Status::Error(at + ": map " + map.name() +
                               " has no georeference: give the start cell");
        cell = map.CellAt(*v.start_lonlat);
        if (!cell) return Status::Error(at + ": (lon, lat) is outside map " + map.name());
      }
      if (!map.IsWater(*cell))
        return Status::Error(at + ": cell (" + std::to_string(cell->row) + ", " +
                             std::to_string(cell->col) + ") is not water on map " + map.name());
      // The GP works on [0, 1]: the SD in the readings' unit, over the range's span.
      const double sd = v.sd / (spec.value_range.high - spec.value_range.low);
      if (!(sd <= 1.0))
        return Status::Error("vehicles[" + std::to_string(i) + "].sd: " + std::to_string(v.sd) +
                             " is more than the value range's span");
      if (sd < config.fleet.sd_min || sd > config.fleet.sd_max) {  // where K(SD) is defined
        std::ostringstream msg;
        msg << "vehicles[" << i << "].sd: " << sd << " is outside [" << config.fleet.sd_min << ", "
            << config.fleet.sd_max << "]"
            << (spec.value_range.is_default() ? "" : " (the SD over the value range's span)");
        return Status::Error(msg.str());
      }
      config.fleet.sensor_sds.push_back(sd);
      config.fleet.deployment_cells.push_back(*cell);
      m->vehicle_names_.push_back(v.name);
    }
    config.fleet.deployment = Deployment::kAssigned;
    config.fleet.full_action_mask = true;
  }
  Result<Scenario> scenario = Scenario::Create(config, std::move(map));
  if (!scenario.ok()) return scenario.status();
  m->id_ = id;
  m->spec_ = spec;
  m->scenario_ = std::make_unique<Scenario>(scenario.take());
  Result<std::unique_ptr<Planner>> planner =
      make_planner(spec, m->scenario_->config(), m->scenario_->map());
  if (!planner.ok()) return Status::Error("planner: " + planner.message());
  m->planner_ = planner.take();
  if (spec.field()) {
    const size_t n = spec.vehicles.size();
    m->max_steps_ = static_cast<size_t>(
        std::clamp(kFieldStepMemoryBytes / (3.0 * sizeof(float) * m->scenario_->map().size()),
                   100.0, 50000.0));
    m->pending_.assign(n, std::nullopt);
    m->last_reading_.assign(n, std::nullopt);
    m->retired_.assign(n, false);
    Mission* self = m.get();
    m->episode_ =
        std::make_unique<Episode>(*m->scenario_, spec.episode,
                                  [self](int agent, const Cell&) { return self->pending_[agent]; });
  } else {
    m->episode_ = std::make_unique<Episode>(*m->scenario_, spec.episode);
  }
  m->planner_->Reset(*m->episode_);
  m->record_ = BeginRecord(*m->episode_, m->planner_->name(), /*with_maps=*/true);
  if (spec.field()) {
    m->record_.ground_truth.clear();  // the drawn field is no lake's: never shown
    m->readings_per_step_.push_back(0);
  }
  return m;
}

Status Mission::StepLocked() {
  if (spec_.field())
    return Status::Error("a field mission moves with its vehicles' readings, not by steps");
  if (episode_->done()) return Status::Error("the mission is finished");
  episode_->Step(planner_->Act(*episode_));
  record_.steps.push_back(CaptureStep(*episode_, /*with_maps=*/true));
  if (episode_->done()) FinishRecord(*episode_, record_);
  return Status::Ok();
}

json Mission::StepJsonLocked(int t) const {
  json step = StepToJson(record_.steps.at(t), false);
  if (spec_.field()) step["metrics"] = FieldMetricsLocked(t);
  return step;
}

// Field mode has no ground truth: what can be said is how much is known, from the GP.
json Mission::FieldMetricsLocked(int t) const {
  const StepRecord& s = record_.steps.at(t);
  double sum = 0.0, worst = 0.0;
  for (int i : map().water_indices()) {
    sum += s.stddev[i];
    worst = std::max(worst, static_cast<double>(s.stddev[i]));
  }
  return {{"readings", readings_per_step_.at(t)},
          {"mean_std", sum / static_cast<double>(map().water_indices().size())},
          {"max_std", worst}};
}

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
    if (spec_.field()) {
      json& v = agents.back();
      v["name"] = vehicle_names_[i];
      v["retired"] = static_cast<bool>(retired_[i]);
      v["where"] = PositionJson(a.position);
      v["last_reading"] = last_reading_[i] ? ToJson(*last_reading_[i], vehicle_names_) : json();
    }
  }
  const StepRecord& last = record_.steps.back();
  json state = {{"id", id_},
                {"mode", spec_.mode},
                {"spec", ToJson(spec_)},
                {"state", episode_->done() ? "FINISHED" : "READY"},
                {"t", last.t},
                {"done", episode_->done()},
                {"map", {{"name", map().name()}, {"rows", map().rows()}, {"cols", map().cols()}}},
                {"budget", budget},
                {"agents", agents},
                {"metrics", StepJsonLocked(last_step_locked())["metrics"]}};
  if (spec_.field()) {
    state["readings"] = readings_.size();
    state["revision"] = revision_;
    // The plan answered for the mission as it is now, if one was asked for (reading the
    // state never plans: GET .../next does).
    state["plan"] = plan_revision_ == revision_ ? plan_ : json();
  }
  return state;
}

json Mission::PositionJson(const Cell& c) const {
  json p = {{"cell", {c.row, c.col}}};
  if (const std::optional<LonLat> ll = map().CellCenter(c)) {
    p["lon"] = ll->lon;
    p["lat"] = ll->lat;
  }
  return p;
}

json Mission::Steps(int from, int to) const {
  auto guard = lock();
  json out = json::array();
  const int last = last_step_locked();
  for (int t = std::max(0, from); t <= std::min(to, last); ++t) out.push_back(StepJsonLocked(t));
  return out;
}

Result<EpisodeFrame> Mission::Frame(int t, const FrameRequest& request) const {
  auto guard = lock();
  if (t < 0 || t > last_step_locked())
    return Status::NotFound("step " + std::to_string(t) + " is outside [0, " +
                            std::to_string(last_step_locked()) + "]");
  FrameSource source(map(), record_, t);
  source.uncertainty_scale = scenario_->config().gp.uncertainty_scale;
  source.influence_radius = scenario_->config().fleet.influence_radius;
  if (spec_.field()) {
    source.readings = readings_per_step_.at(t);
    if (t == last_step_locked() && plan_revision_ == revision_)
      for (const json& v : plan_["vehicles"])
        source.waypoints.push_back(
            v["waypoint"].is_null()
                ? std::nullopt
                : std::optional<Cell>(Cell{v["waypoint"]["cell"][0].get<int>(),
                                           v["waypoint"]["cell"][1].get<int>()}));
  }
  return BuildFrame(source, request);
}

std::optional<std::string> Mission::FrameVersion(int t) const {
  auto guard = lock();
  if (t < 0 || t > last_step_locked()) return std::nullopt;
  if (!spec_.field() || t < last_step_locked()) return "";
  return "r" + std::to_string(revision_) + (plan_revision_ == revision_ ? "p" : "");
}

Result<json> Mission::MapCellsGeoJson(int t) const {
  auto guard = lock();
  if (!map().geo()) return Status::Error("map " + map().name() + " has no georeference");
  if (t < 0) t = last_step_locked();
  if (t > last_step_locked())
    return Status::Error("step " + std::to_string(t) + " is outside [0, " +
                         std::to_string(last_step_locked()) + "]");
  const StepRecord& s = record_.steps[t];
  const GeoReference& geo = *map().geo();
  json features = json::array();
  for (const Cell& c : map().water_cells()) {
    // The cell's square, counter-clockwise from its south-west corner (RFC 7946).
    json ring = json::array();
    for (const auto& [dx, dy] : {std::pair<int, int>{0, 1}, {1, 1}, {1, 0}, {0, 0}, {0, 1}}) {
      const LonLat p = geo.FromGrid(c.col + dx, c.row + dy);
      ring.push_back({p.lon, p.lat});
    }
    const int i = map().index(c);
    json properties = {{"row", c.row},
                       {"col", c.col},
                       {"mean", static_cast<double>(s.mean[i])},
                       {"std", static_cast<double>(s.stddev[i])}};
    const ValueRange& range = spec_.value_range;
    if (!range.is_default()) {  // also in the readings' unit
      properties["mean_value"] = range.low + s.mean[i] * (range.high - range.low);
      properties["std_value"] = s.stddev[i] * (range.high - range.low);
      properties["unit"] = range.unit;
    }
    features.push_back({{"type", "Feature"},
                        {"properties", properties},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
  }
  return json{{"type", "FeatureCollection"},
              {"properties", {{"mission", id_}, {"step", t}, {"map", map().name()}}},
              {"features", features}};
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
  return QGroundControlPlanLocked(vehicle);
}

Result<json> Mission::QGroundControlPlanLocked(int vehicle) const {
  if (!map().geo()) return Status::Error("map " + map().name() + " has no georeference");
  if (vehicle < 0 || vehicle >= static_cast<int>(record_.sds.size()))
    return Status::Error("vehicle: " + std::to_string(vehicle) + " is outside [0, " +
                         std::to_string(record_.sds.size() - 1) + "]");
  // MAV_CMD_NAV_WAYPOINT (16) items in MAV_FRAME_GLOBAL_RELATIVE_ALT (3), altitude 0 on the
  // water; the vehicle is a MAV_TYPE_SURFACE_BOAT (11) on ArduPilot (firmware type 3).
  json items = json::array();
  int id = 1;
  auto waypoint = [&](const LonLat& p) {
    items.push_back({{"type", "SimpleItem"},
                     {"command", 16},
                     {"frame", 3},
                     {"autoContinue", true},
                     {"doJumpId", id++},
                     {"params", {0, 0, 0, nullptr, p.lat, p.lon, 0}}});
  };
  LonLat home = *map().CellCenter(record_.steps.front().positions[vehicle]);
  if (spec_.field()) {
    // Where the vehicle should go now: from where it is to its next waypoint.
    home = *map().CellCenter(episode_->agents()[vehicle].position);
    if (plan_revision_ != revision_)
      return Status::Error("no plan for the mission as it is now: GET .../next first");
    const json& next = plan_["vehicles"][vehicle]["waypoint"];
    if (next.is_null())
      return Status::Error("vehicle " + vehicle_names_[vehicle] + " has no next waypoint (" +
                           (retired_[vehicle] ? "retired" : "done") + ")");
    waypoint({next["lon"].get<double>(), next["lat"].get<double>()});
  } else {
    for (size_t k = 1; k < record_.steps.size(); ++k) {
      const StepRecord& s = record_.steps[k];
      if (s.actions[vehicle] < 0) continue;  // did not move in this step
      waypoint(*map().CellCenter(s.positions[vehicle]));
    }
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

// ---- field mode -------------------------------------------------------------------------

void Mission::RecordStepLocked(bool replace_start) {
  StepRecord step = CaptureStep(*episode_, /*with_maps=*/true);
  if (replace_start) {
    record_.steps[0] = std::move(step);
    readings_per_step_[0] = readings_folded_;
  } else {
    record_.steps.push_back(std::move(step));
    readings_per_step_.push_back(readings_folded_);
  }
  if (episode_->done()) FinishRecord(*episode_, record_);
}

std::vector<ReadingVerdict> Mission::AddReadingsLocked(const std::vector<json>& items,
                                                       std::vector<FieldReading>* accepted) {
  LW_CHECK(spec_.field());
  std::vector<ReadingVerdict> verdicts(items.size());
  std::vector<FieldReading> valid;
  std::vector<int> item_of;
  std::set<std::pair<int, double>> in_batch;
  for (size_t k = 0; k < items.size(); ++k) {
    ReadingVerdict& v = verdicts[k];
    Result<FieldReading> r = ParseFieldReading(items[k], map(), vehicle_names_, spec_.value_range);
    if (!r.ok()) {
      v = {ReadingVerdict::kRefused, r.message()};
      continue;
    }
    const FieldReading& reading = r.value();
    const std::pair<int, double> key{reading.vehicle, reading.time};
    if (seen_.count(key) || !in_batch.insert(key).second) {
      v.kind = ReadingVerdict::kDuplicate;  // the same (vehicle, time): taken once
      continue;
    }
    const std::optional<FieldReading>& last = last_reading_[reading.vehicle];
    if (last && reading.time < last->time) {
      v = {ReadingVerdict::kRefused, "time: " + std::to_string(reading.time) +
                                         " is before vehicle " + vehicle_names_[reading.vehicle] +
                                         "'s last reading (" + std::to_string(last->time) +
                                         "): readings of a vehicle come in time order"};
      continue;
    }
    valid.push_back(reading);
    item_of.push_back(static_cast<int>(k));
  }
  FoldLocked(valid, &verdicts, item_of, accepted);
  return verdicts;
}

void Mission::ReplayReadingsLocked(const std::vector<FieldReading>& accepted) {
  std::vector<int> item_of(accepted.size());
  for (size_t k = 0; k < accepted.size(); ++k) item_of[k] = static_cast<int>(k);
  FoldLocked(accepted, nullptr, item_of, nullptr);
}

// The k-th reading (by time) of each vehicle in the batch makes the batch's k-th fleet
// step: the vehicles that report in it move to their reported cells (Episode::StepTo), the
// silent ones stay and take no reading. Before the first step, a vehicle's first reading
// at its start cell is its start reading (Episode::AddStartReadings), as in simulation.
void Mission::FoldLocked(const std::vector<FieldReading>& readings,
                         std::vector<ReadingVerdict>* verdicts, const std::vector<int>& item_of,
                         std::vector<FieldReading>* accepted) {
  const int n = static_cast<int>(vehicle_names_.size());
  std::vector<std::vector<int>> of_vehicle(n);
  for (size_t k = 0; k < readings.size(); ++k) of_vehicle[readings[k].vehicle].push_back(k);
  size_t layers = 0;
  for (std::vector<int>& ks : of_vehicle) {
    std::stable_sort(ks.begin(), ks.end(),
                     [&](int a, int b) { return readings[a].time < readings[b].time; });
    layers = std::max(layers, ks.size());
  }
  std::vector<bool> taken(readings.size(), false);
  for (size_t layer = 0; layer < layers; ++layer) {
    if (record_.steps.size() >= max_steps_) {
      // Full: what is left is refused, never half taken (a replay never gets here).
      for (int v = 0; v < n && verdicts; ++v)
        for (size_t k = layer; k < of_vehicle[v].size(); ++k)
          (*verdicts)[item_of[of_vehicle[v][k]]] = {ReadingVerdict::kRefused,
                                                    "the mission holds its most steps (" +
                                                        std::to_string(max_steps_) +
                                                        "): start a new mission to go on"};
      break;
    }
    std::vector<int> starters;
    std::vector<std::optional<Cell>> moves(n);
    bool any_move = false;
    for (int v = 0; v < n; ++v) {
      if (layer >= of_vehicle[v].size()) continue;
      const int k = of_vehicle[v][layer];
      const FieldReading& r = readings[k];
      const AgentState& agent = episode_->agents()[v];
      if (!agent.active) {
        if (verdicts)
          (*verdicts)[item_of[k]] = {
              ReadingVerdict::kRefused,
              "vehicle " + vehicle_names_[v] +
                  (retired_[v] ? " is retired" : " has spent its budget: its mission is over")};
        continue;
      }
      if (episode_->t() == 0 && !last_reading_[v] && r.cell == agent.position) {
        starters.push_back(v);
      } else {
        moves[v] = r.cell;
        any_move = true;
      }
      pending_[v] = spec_.value_range.Normalize(r.value);
      last_reading_[v] = r;
      seen_.insert({r.vehicle, r.time});
      taken[k] = true;
      ++readings_folded_;
    }
    if (!starters.empty()) {
      episode_->AddStartReadings(starters);
      RecordStepLocked(/*replace_start=*/true);
      ++revision_;
    }
    if (any_move) {
      episode_->StepTo(moves);
      RecordStepLocked(/*replace_start=*/false);
      ++revision_;
    }
    pending_.assign(n, std::nullopt);
  }
  for (size_t k = 0; k < readings.size(); ++k)
    if (taken[k]) {
      readings_.push_back(readings[k]);
      if (accepted) accepted->push_back(readings[k]);
    }
}

json Mission::PlanLocked(bool* computed) {
  LW_CHECK(spec_.field());
  *computed = false;
  if (plan_revision_ == revision_) return plan_;
  *computed = true;
  const EnvironmentConfig& cfg = scenario_->config();
  const std::vector<int> actions =
      episode_->done() ? std::vector<int>(vehicle_names_.size(), -1) : planner_->Act(*episode_);
  json vehicles = json::array();
  for (size_t i = 0; i < vehicle_names_.size(); ++i) {
    const AgentState& a = episode_->agents()[i];
    json v = {{"name", vehicle_names_[i]},
              {"index", i},
              {"active", a.active},
              {"retired", static_cast<bool>(retired_[i])},
              {"position", PositionJson(a.position)},
              {"distance", a.distance},
              {"budget_left", std::max(0.0, cfg.fleet.budget - a.distance)},
              {"waypoint", nullptr}};
    if (a.active && actions[i] >= 0) {
      // The planner's move passed the full safe-action mask (Create sets it), so the
      // destination is water; a fleet boxed in holds position.
      const Cell to = ActionDestination(a.position, actions[i], cfg.fleet.movement_length);
      v["action"] = actions[i];
      v["waypoint"] = PositionJson(map().IsWater(to) ? to : a.position);
    }
    vehicles.push_back(v);
  }
  plan_ = {{"mission", id_},           {"t", episode_->t()},         {"revision", revision_},
           {"done", episode_->done()}, {"budget", cfg.fleet.budget}, {"vehicles", vehicles}};
  plan_revision_ = revision_;
  return plan_;
}

Status Mission::RetireLocked(int vehicle) {
  LW_CHECK(spec_.field());
  if (vehicle < 0 || vehicle >= static_cast<int>(vehicle_names_.size()))
    return Status::Error("no such vehicle");
  if (retired_[vehicle]) return Status::Error("vehicle " + vehicle_names_[vehicle] + " is retired");
  if (!episode_->agents()[vehicle].active)
    return Status::Error("vehicle " + vehicle_names_[vehicle] + " has spent its budget");
  episode_->Retire(vehicle);
  retired_[vehicle] = true;
  ++revision_;
  if (episode_->done()) FinishRecord(*episode_, record_);
  return Status::Ok();
}

}  // namespace lakewatch
