#include "missions/mission_spec.h"

#include <cmath>
#include <set>

#include "core/json_file.h"
#include "core/json_reader.h"
#include "missions/map_upload.h"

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
    return Status::InvalidArgument("vehicles: a field mission needs 1 to " +
                                   std::to_string(kMaxAgents) + " vehicles [{name, sd, start}]");
  std::vector<FieldVehicle> out;
  std::set<std::string> names;
  for (size_t i = 0; i < body["vehicles"].size(); ++i) {
    const std::string at = "vehicles[" + std::to_string(i) + "]";
    Result<FieldVehicle> f = ParseFieldVehicle(body["vehicles"][i], at + ".");
    if (!f.ok()) return f.status();
    if (!names.insert(f.value().name).second)
      return Status::InvalidArgument(at + ".name: \"" + f.value().name + "\" is given twice");
    out.push_back(f.take());
  }
  return out;
}

}  // namespace

Result<FieldVehicle> ParseFieldVehicle(const json& v, const std::string& at) {
  if (!v.is_object())
    return Status::InvalidArgument((at.empty() ? "body" : at.substr(0, at.size() - 1)) +
                                   ": expected {name, sd, start}");
  LW_RETURN_IF_ERROR(JsonReader(v, at.empty() ? "" : at.substr(0, at.size() - 1))
                         .OnlyKeys({"name", "sd", "start"}));
  FieldVehicle f;
  if (!v.contains("name") || !v["name"].is_string() ||
      !ValidToken(v["name"].get<std::string>(), 32))
    return Status::InvalidArgument(
        at + "name: expected a name of letters, digits, '-', '_' (at most 32)");
  f.name = v["name"].get<std::string>();
  if (!v.contains("sd") || !v["sd"].is_number() || !(v["sd"].get<double>() > 0.0) ||
      !std::isfinite(v["sd"].get<double>()))
    return Status::InvalidArgument(
        at + "sd: expected the sensor SD, a positive number (in the unit of the readings)");
  f.sd = v["sd"].get<double>();
  const json start = v.value("start", json());
  if (start.is_object() && start.contains("cell")) {
    const std::optional<Cell> cell = JsonCell(start["cell"]);
    if (!cell || start.size() != 1)
      return Status::InvalidArgument(at + "start: expected {\"cell\": [row, col]}");
    f.start_cell = *cell;
  } else if (start.is_object() && start.size() == 2 && start.contains("lon") &&
             start.contains("lat") && start["lon"].is_number() && start["lat"].is_number()) {
    f.start_lonlat = LonLat{start["lon"].get<double>(), start["lat"].get<double>()};
  } else {
    return Status::InvalidArgument(at +
                                   "start: expected {\"lon\", \"lat\"} or {\"cell\": [row, col]}");
  }
  return f;
}

json ToJson(const FieldVehicle& v) {
  const json start = v.start_cell
                         ? json{{"cell", {v.start_cell->row, v.start_cell->col}}}
                         : json{{"lon", v.start_lonlat->lon}, {"lat", v.start_lonlat->lat}};
  return {{"name", v.name}, {"sd", v.sd}, {"start", start}};
}

Result<MissionSpec> ParseMissionSpec(const json& body) {
  if (!body.is_object()) return Status::InvalidArgument("body: expected a JSON object");
  LW_RETURN_IF_ERROR(JsonReader(body, "").OnlyKeys(
      {"mode", "map", "planner", "sds", "vehicles", "value_range", "budget", "seed", "episode",
       "policy", "epsilon", "config", "submission_id"}));
  MissionSpec spec;
  if (body.contains("mode")) {
    if (body["mode"] != "simulation" && body["mode"] != "field")
      return Status::InvalidArgument("mode: expected \"simulation\" or \"field\"");
    spec.mode = body["mode"].get<std::string>();
  }
  if (body.contains("map") && body["map"].is_object()) {
    const json& upload = body["map"];
    if (upload.contains("name") &&
        (!upload["name"].is_string() || !ValidToken(upload["name"].get<std::string>(), 64)))
      return Status::InvalidArgument(
          "map.name: expected a name of letters, digits, '-', '_' (at most 64)");
    Status st = CheckMapUpload(upload);  // its contents are read by Create
    if (!st.ok()) return st;
    spec.map_upload = body["map"];
    spec.map = spec.map_upload.value("name", std::string("uploaded"));
  }
  auto text = [&](const char* key, std::string& out, size_t max) -> Status {
    if (!body.contains(key)) return Status::Ok();
    if (!body[key].is_string() || !ValidToken(body[key].get<std::string>(), max))
      return Status::InvalidArgument(std::string(key) +
                                     ": expected a name of letters, digits, '-', '_' (at most " +
                                     std::to_string(max) + ")");
    out = body[key].get<std::string>();
    return Status::Ok();
  };
  auto integer = [&](const char* key, uint64_t& out) -> Status {
    if (!body.contains(key)) return Status::Ok();
    if (!body[key].is_number_integer() ||
        (!body[key].is_number_unsigned() && body[key].get<int64_t>() < 0))
      return Status::InvalidArgument(std::string(key) + ": expected a non-negative integer");
    out = body[key].get<uint64_t>();
    return Status::Ok();
  };
  // A policy is a name, or a sweep job's point: "<job id>/point-K".
  auto policy = [&]() -> Status {
    if (!body.contains("policy")) return Status::Ok();
    const std::string name = body["policy"].is_string() ? body["policy"].get<std::string>() : "";
    const size_t slash = name.find('/');
    if (name.size() > 64 || !ValidToken(name.substr(0, slash), 64) ||
        (slash != std::string::npos && !ValidToken(name.substr(slash + 1), 64)))
      return Status::InvalidArgument(
          "policy: expected a policy's name (letters, digits, '-', '_', at most 64; a sweep's "
          "point as \"<job id>/point-K\"): see GET /api/v1/policies");
    spec.policy = name;
    return Status::Ok();
  };
  for (Status st :
       {spec.map_upload.is_null() ? text("map", spec.map, 64) : Status::Ok(),
        text("planner", spec.planner, 32), policy(), text("submission_id", spec.submission_id, 64),
        integer("seed", spec.seed), integer("episode", spec.episode)})
    if (!st.ok()) return st;
  if (spec.field() && body.contains("sds"))
    return Status::InvalidArgument(
        "sds: a field mission gives each vehicle's sd under \"vehicles\"");
  if (!spec.field() && body.contains("vehicles"))
    return Status::InvalidArgument(
        "vehicles: only field missions (\"mode\": \"field\") name vehicles");
  if (!spec.field() && body.contains("value_range"))
    return Status::InvalidArgument("value_range: only field missions take readings");
  if (body.contains("value_range")) {
    const json& v = body["value_range"];
    if (!v.is_object() || !v.contains("low") || !v.contains("high") || !v["low"].is_number() ||
        !v["high"].is_number() || !std::isfinite(v["low"].get<double>()) ||
        !std::isfinite(v["high"].get<double>()) ||
        !(v["high"].get<double>() > v["low"].get<double>()) ||
        (v.contains("unit") &&
         (!v["unit"].is_string() || v["unit"].get<std::string>().size() > 16)))
      return Status::InvalidArgument(
          "value_range: expected {\"low\", \"high\" > low, \"unit\" (at most 16 characters)}");
    LW_RETURN_IF_ERROR(JsonReader(v, "value_range").OnlyKeys({"low", "high", "unit"}));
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
      return Status::InvalidArgument("budget: expected a distance in cells in (0, 1e6]");
    spec.budget = b.get<double>();
  }
  if (body.contains("sds")) {
    const json& s = body["sds"];
    if (!s.is_array() || s.empty() || s.size() > static_cast<size_t>(kMaxAgents))
      return Status::InvalidArgument("sds: expected 1 to " + std::to_string(kMaxAgents) +
                                     " sensor SDs");
    spec.sds.clear();
    for (const json& v : s) {
      if (!v.is_number() || !(v.get<double>() > 0.0 && v.get<double>() <= 1.0))
        return Status::InvalidArgument("sds: every SD must be a number in (0, 1]");
      spec.sds.push_back(v.get<double>());
    }
  }
  if (body.contains("epsilon")) {
    if (!body["epsilon"].is_number() ||
        !(body["epsilon"].get<double>() >= 0.0 && body["epsilon"].get<double>() <= 1.0))
      return Status::InvalidArgument("epsilon: expected a number in [0, 1]");
    spec.epsilon = body["epsilon"].get<double>();
  }
  if (body.contains("config")) {
    if (!body["config"].is_object()) return Status::InvalidArgument("config: expected an object");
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
    for (const FieldVehicle& v : s.vehicles) vehicles.push_back(ToJson(v));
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

}  // namespace lakewatch
