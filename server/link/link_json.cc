#include "link/link_json.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace lakewatch {

using json = nlohmann::json;

namespace {

Result<double> Number(const json& body, const std::string& key, double fallback, double lo,
                      double hi) {
  if (!body.contains(key)) return fallback;
  const json& v = body[key];
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo ||
      v.get<double>() > hi)
    return Status::InvalidArgument("link." + key + ": expected a number in [" + json(lo).dump() +
                                   ", " + json(hi).dump() + "]");
  return v.get<double>();
}

}  // namespace

Result<LinkSettings> LinkSettingsFromJson(const json& body) {
  if (!body.is_object()) return Status::InvalidArgument("link: expected a JSON object");
  static const std::set<std::string> kKeys = {
      "vehicles", "horizon", "replan_s", "lost_after_s", "on_link_loss", "timeout_s", "retries"};
  for (const auto& [key, value] : body.items())
    if (!kKeys.count(key))
      return Status::InvalidArgument("link." + key +
                                     ": unknown key (vehicles, horizon, replan_s, lost_after_s, "
                                     "on_link_loss, timeout_s, retries)");
  LinkSettings s;
  if (!body.contains("vehicles") || !body["vehicles"].is_array() || body["vehicles"].empty())
    return Status::InvalidArgument(
        "link.vehicles: expected [{name, endpoint: udp:HOST:PORT or udpin:HOST:PORT, sensor}]");
  if (body["vehicles"].size() > 16) return Status::InvalidArgument("link.vehicles: at most 16");
  std::set<std::string> names;
  for (const json& v : body["vehicles"]) {
    if (!v.is_object() || !v.contains("name") || !v["name"].is_string() ||
        !v.contains("endpoint") || !v["endpoint"].is_string())
      return Status::InvalidArgument("link.vehicles: each needs a name and an endpoint (strings)");
    for (const auto& [key, value] : v.items())
      if (key != "name" && key != "endpoint" && key != "sensor")
        return Status::InvalidArgument("link.vehicles." + key +
                                       ": unknown key (name, endpoint, sensor)");
    LinkVehicleSpec spec;
    spec.name = v["name"].get<std::string>();
    spec.endpoint = v["endpoint"].get<std::string>();
    if (v.contains("sensor")) {
      if (!v["sensor"].is_string() || v["sensor"].get<std::string>().empty() ||
          v["sensor"].get<std::string>().size() > 10)
        return Status::InvalidArgument(
            "link.vehicles.sensor: a NAMED_VALUE_FLOAT name of 1 to 10 characters");
      spec.sensor = v["sensor"].get<std::string>();
    }
    if (!names.insert(spec.name).second)
      return Status::InvalidArgument("link.vehicles: " + spec.name + " is named twice");
    s.vehicles.push_back(spec);
  }
  Result<double> horizon = Number(body, "horizon", s.horizon, 1, 100);
  if (!horizon.ok()) return horizon.status();
  s.horizon = static_cast<int>(horizon.value());
  Result<double> replan = Number(body, "replan_s", s.replan_s, 0.0, 3600);
  if (!replan.ok()) return replan.status();
  s.replan_s = replan.value();
  Result<double> lost = Number(body, "lost_after_s", s.lost_after_s, 0.5, 600);
  if (!lost.ok()) return lost.status();
  s.lost_after_s = lost.value();
  Result<double> timeout = Number(body, "timeout_s", s.timing.timeout_s, 0.05, 30);
  if (!timeout.ok()) return timeout.status();
  s.timing.timeout_s = timeout.value();
  Result<double> retries = Number(body, "retries", s.timing.retries, 0, 100);
  if (!retries.ok()) return retries.status();
  s.timing.retries = static_cast<int>(retries.value());
  if (body.contains("on_link_loss")) {
    const std::string p =
        body["on_link_loss"].is_string() ? body["on_link_loss"].get<std::string>() : "";
    if (p == "hold")
      s.on_link_loss = LinkLossPolicy::kHold;
    else if (p == "return")
      s.on_link_loss = LinkLossPolicy::kReturn;
    else if (p == "keep")
      s.on_link_loss = LinkLossPolicy::kKeep;
    else
      return Status::InvalidArgument("link.on_link_loss: expected hold, return or keep");
  }
  return s;
}

json ToJson(const LinkSettings& s) {
  json vehicles = json::array();
  for (const LinkVehicleSpec& v : s.vehicles)
    vehicles.push_back({{"name", v.name}, {"endpoint", v.endpoint}, {"sensor", v.sensor}});
  return {{"vehicles", vehicles},
          {"horizon", s.horizon},
          {"replan_s", s.replan_s},
          {"lost_after_s", s.lost_after_s},
          {"on_link_loss", LinkLossPolicyName(s.on_link_loss)},
          {"timeout_s", s.timing.timeout_s},
          {"retries", s.timing.retries}};
}

namespace {
json Points(const std::vector<LonLat>& points) {
  json out = json::array();
  for (const LonLat& p : points) out.push_back({p.lon, p.lat});
  return out;
}
}  // namespace

json ToJson(const FieldLinkView& view) {
  json vehicles = json::array();
  for (const VehicleLinkView& v : view.vehicles) {
    json j = {{"name", v.name},
              {"endpoint", v.endpoint},
              {"sensor", v.sensor},
              {"state", v.state},
              {"heartbeat_age_s", v.heartbeat_age_s < 0 ? json() : json(v.heartbeat_age_s)},
              {"mode", v.mode},
              {"armed", v.armed},
              {"battery_percent", v.battery_percent < 0 ? json() : json(v.battery_percent)},
              {"position", v.position ? json{v.position->lon, v.position->lat} : json()},
              {"current_item", v.current_item < 0 ? json() : json(v.current_item)},
              {"reached_item", v.reached_item < 0 ? json() : json(v.reached_item)},
              {"uploaded", Points(v.uploaded)},
              {"uploading", Points(v.uploading)},
              {"upload",
               {{"state", v.upload_state},
                {"failure", v.upload_failure},
                {"last_failure", v.last_upload_failure}}},
              {"fence", {{"state", v.fence_state}, {"failure", v.fence_failure}}},
              {"readings", v.readings},
              {"uploads_verified", v.uploads_verified},
              {"uploads_failed", v.uploads_failed},
              {"last_command", v.last_command}};
    vehicles.push_back(std::move(j));
  }
  return {{"mission", view.mission},
          {"running", view.running},
          {"failure", view.failure},
          {"settings", ToJson(view.settings)},
          {"vehicles", vehicles},
          {"plans", view.plans},
          {"readings_posted", view.readings_posted},
          {"readings_refused", view.readings_refused},
          {"last_refusal", view.last_refusal},
          {"latency_ms",
           {{"p50", view.latency_p50_ms < 0 ? json() : json(view.latency_p50_ms)},
            {"p95", view.latency_p95_ms < 0 ? json() : json(view.latency_p95_ms)},
            {"samples", view.latency_samples}}}};
}

void AppendReadings(const std::string& vehicle, std::vector<LinkReading> readings, json* out) {
  std::stable_sort(readings.begin(), readings.end(),
                   [](const LinkReading& a, const LinkReading& b) { return a.time < b.time; });
  for (const LinkReading& r : readings)
    out->push_back({{"vehicle", vehicle},
                    {"lon", r.position.lon},
                    {"lat", r.position.lat},
                    {"value", r.value},
                    {"time", r.time}});
}

}  // namespace lakewatch
