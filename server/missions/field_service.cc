// MissionService's field routes: readings in (JSON or NDJSON, each judged), plans out, vehicles
// added and retired, each event saved before it is answered so that a restarted server replays it.
#include <chrono>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/episode_record_json.h"
#include "core/json_file.h"
#include "missions/mission_service.h"

namespace lakewatch {

using nlohmann::json;

Result<std::shared_ptr<Mission>> MissionService::FieldMission(const std::string& id) {
  std::shared_ptr<Mission> m;
  LW_ASSIGN_OR_RETURN(m, Get(id));
  if (!m->spec().field())
    return Status::Conflict("mission " + id + " is a simulation: only field missions take " +
                            "readings and plan from them");
  return m;
}

void MissionService::Forget(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  live_.erase(id);
  last_used_.erase(id);
}

Status MissionService::SaveFieldEvent(Mission& m, const std::string& kind, const json& body,
                                      const std::vector<FieldReading>& readings, int from_t) {
  const int last = m.last_step_locked();
  const bool done = m.done_locked();
  const double now = WallClockSeconds();
  Status saved = db_.Transaction([&](Database& db) -> Status {
    Result<std::vector<SqlRow>> next = db.Query(
        "SELECT COALESCE(MAX(seq), 0) + 1 FROM field_events WHERE mission_id = ?1", {m.id()});
    if (!next.ok()) return next.status();
    const int64_t seq = next.value()[0].Int(0);
    Result<int64_t> e =
        db.Execute("INSERT INTO field_events(mission_id, seq, kind, body) VALUES(?1, ?2, ?3, ?4)",
                   {m.id(), seq, kind, body.dump()});
    if (!e.ok()) return e.status();
    for (const FieldReading& r : readings) {
      Result<int64_t> a = db.Execute(
          "INSERT INTO field_readings(mission_id, vehicle, time, lon, lat, row, col, value,"
          " received, event) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
          {m.id(), m.vehicle_names()[r.vehicle], r.time,
           r.where ? SqlValue(r.where->lon) : SqlValue(nullptr),
           r.where ? SqlValue(r.where->lat) : SqlValue(nullptr), static_cast<int64_t>(r.cell.row),
           static_cast<int64_t>(r.cell.col), r.value, now, seq});
      if (!a.ok()) return a.status();
    }
    for (int t = from_t; t <= last; ++t) {
      Result<int64_t> a = db.Execute(
          "INSERT OR REPLACE INTO mission_steps(mission_id, t, record) VALUES(?1, ?2, ?3)",
          {m.id(), static_cast<int64_t>(t), ToJson(m.RecordedStepLocked(t)).dump()});
      if (!a.ok()) return a.status();
    }
    // A field mission has no truth to score: its step times only.
    Result<int64_t> b = db.Execute(
        "UPDATE missions SET steps = ?2, state = ?3, first_step = coalesce(first_step, ?4),"
        " last_step = ?4 WHERE id = ?1",
        {m.id(), static_cast<int64_t>(last),
         std::string(NameOf(done ? MissionState::kFinished : MissionState::kReady)), now});
    return b.ok() ? Status::Ok() : b.status();
  });
  if (!saved.ok()) {
    // Memory is ahead of the database: the next use rebuilds from what was saved.
    m.MarkStale();
    Forget(m.id());
    return saved.WithContext("database (nothing was recorded)");
  }
  return Status::Ok();
}

void MissionService::PublishFieldChange(const Mission& m) {
  // The page reads the mission again on it (its plan, vehicles and last step).
  publisher_.Publish("missions/" + m.id(), json{{"type", "field"},
                                                {"mission", m.id()},
                                                {"revision", m.revision_locked()},
                                                {"t", m.last_step_locked()}}
                                               .dump());
}

Result<ReadingsReport> MissionService::AddReadings(const std::string& id, const std::string& body,
                                                   bool ndjson) {
  // The items, and for NDJSON the lines that are not JSON at all (refused alone).
  std::vector<json> items;
  std::vector<int> line_of_item;
  std::vector<std::pair<int, std::string>> malformed;
  int count = 0;
  if (ndjson) {
    size_t start = 0;
    while (start < body.size()) {
      size_t end = body.find('\n', start);
      if (end == std::string::npos) end = body.size();
      std::string line = body.substr(start, end - start);
      start = end + 1;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      const int index = count++;
      Result<json> item = ParseJson(line, "line " + std::to_string(index + 1));
      if (item.ok()) {
        items.push_back(item.take());
        line_of_item.push_back(index);
      } else {
        malformed.push_back({index, "malformed JSON: " + item.message()});
      }
    }
  } else {
    Result<json> read = ParseJson(body, "body");
    if (!read.ok())
      return Status::InvalidArgument(
                 read.message() +
                 " (send NDJSON, one reading per line, to have a malformed reading "
                 "refused alone)")
          .WithReason("invalid_json");
    json parsed = read.take();
    if (!parsed.is_object() || !parsed.contains("readings") || !parsed["readings"].is_array())
      return Status::InvalidArgument(
          "body: expected {\"readings\": [{vehicle, lon, lat, value, time}, ...]}");
    for (json& item : parsed["readings"]) {
      line_of_item.push_back(count++);
      items.push_back(std::move(item));
    }
  }
  if (count == 0) return Status::InvalidArgument("readings: the batch is empty");
  if (count > kMaxReadingsPerBatch)
    return Status::InvalidArgument("readings: " + std::to_string(count) +
                                   " in one batch is more than " +
                                   std::to_string(kMaxReadingsPerBatch));

  LockedMission locked;
  LW_ASSIGN_OR_RETURN(locked, Lock(id, true));
  Mission* m = locked.mission.get();
  const int from_t = m->last_step_locked() == 0 ? 0 : m->last_step_locked() + 1;
  std::vector<FieldReading> accepted;
  const std::vector<ReadingVerdict> verdicts = m->AddReadingsLocked(items, &accepted);
  if (!accepted.empty()) {
    json stored = json::array();
    for (const FieldReading& r : accepted) stored.push_back(ToJson(r, m->vehicle_names()));
    LW_RETURN_IF_ERROR(SaveFieldEvent(*m, "readings", stored, accepted, from_t));
  }
  ReadingsReport report;
  report.items.resize(count);
  for (const auto& [index, reason] : malformed) report.items[index] = {index, "refused", reason};
  for (size_t k = 0; k < verdicts.size(); ++k) {
    const int index = line_of_item[k];
    const ReadingVerdict& v = verdicts[k];
    if (v.kind == ReadingVerdict::kAccepted) {
      report.items[index] = {index, "accepted", ""};
      ++report.accepted;
    } else if (v.kind == ReadingVerdict::kDuplicate) {
      report.items[index] = {index, "duplicate", ""};
      ++report.duplicates;
    } else {
      report.items[index] = {index, "refused", v.reason};
    }
  }
  const int last = m->last_step_locked();
  for (int t = std::max(from_t, 1); t <= last; ++t)
    publisher_.Publish("missions/" + id,
                       StepMessage(id, m->RecordedStepLocked(t), t == last && m->done_locked()));
  PublishFieldChange(*m);
  report.refused = count - report.accepted - report.duplicates;
  report.t = last;
  report.revision = m->revision_locked();
  report.done = m->done_locked();
  return report;
}

Result<FieldPlan> MissionService::Next(const std::string& id, int horizon) {
  LockedMission locked;
  LW_ASSIGN_OR_RETURN(locked, Lock(id, true));
  Mission* m = locked.mission.get();
  if (!m->planner_missing().empty())
    return Status::Conflict("mission " + id + ": " + m->planner_missing());
  bool computed = false, routed = false;
  const FieldPlan plan = m->PlanLocked(&computed, horizon, &routed);
  // A new plan is logged (its replay moves the planner on as this did); a new route of the
  // same plan changes nothing to replay, and is only shown.
  if (computed || routed) {
    const json body = ToJson(plan);
    if (computed)
      LW_RETURN_IF_ERROR(SaveFieldEvent(*m, "plan", body, {}, m->last_step_locked() + 1));
    publisher_.Publish("missions/" + id,
                       json{{"type", "plan"}, {"mission", id}, {"plan", body}}.dump());
  }
  return plan;
}

Result<MissionView> MissionService::Retire(const std::string& id, const std::string& vehicle) {
  std::shared_ptr<Mission> m;
  {
    LockedMission locked;
    LW_ASSIGN_OR_RETURN(locked, Lock(id, true));
    m = locked.mission;
    const std::vector<std::string>& names = m->vehicle_names();
    const auto it = std::find(names.begin(), names.end(), vehicle);
    if (it == names.end())
      return Status::NotFound("mission " + id + " has no vehicle \"" + vehicle + "\"");
    Status st = m->RetireLocked(static_cast<int>(it - names.begin()));
    if (!st.ok()) return Status::Conflict(st.message());
    LW_RETURN_IF_ERROR(
        SaveFieldEvent(*m, "retire", {{"vehicle", vehicle}}, {}, m->last_step_locked() + 1));
    PublishFieldChange(*m);
  }
  return m->State();
}

Result<MissionView> MissionService::AddVehicle(const std::string& id, const json& body) {
  std::shared_ptr<Mission> m;
  {
    Result<FieldVehicle> vehicle = ParseFieldVehicle(body, "vehicle.");
    if (!vehicle.ok()) return vehicle.status();
    LockedMission locked;
    LW_ASSIGN_OR_RETURN(locked, Lock(id, true));
    m = locked.mission;
    LW_RETURN_IF_ERROR(m->AddVehicleLocked(vehicle.value()));
    // The step it joins at is saved again, with the vehicle in it.
    LW_RETURN_IF_ERROR(
        SaveFieldEvent(*m, "add", ToJson(vehicle.value()), {}, m->last_step_locked()));
    PublishFieldChange(*m);
  }
  return m->State();
}

Result<std::string> MissionService::ReadingsCsv(const std::string& id) {
  LW_RETURN_IF_ERROR(FieldMission(id).status());
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query("SELECT vehicle, time, lon, lat, row, col, value, received FROM"
                                   " field_readings WHERE mission_id = ?1 ORDER BY event, rowid",
                                   {id})));
  std::string csv = "vehicle,time,lon,lat,row,col,value,received\n";
  char buf[256];
  for (const SqlRow& r : rows) {
    auto real = [&](int k) -> std::string {
      if (r.IsNull(k)) return "";
      std::snprintf(buf, sizeof buf, "%.17g", r.Real(k));
      return buf;
    };
    csv += r.Text(0) + "," + real(1) + "," + real(2) + "," + real(3) + "," +
           std::to_string(r.Int(4)) + "," + std::to_string(r.Int(5)) + "," + real(6) + "," +
           real(7) + "\n";
  }
  return csv;
}

Result<std::string> MissionService::VehiclePlan(const std::string& id, int vehicle,
                                                std::optional<int> horizon) {
  std::shared_ptr<Mission> m;
  LW_ASSIGN_OR_RETURN(m, Get(id));
  if (!m->spec().field()) {
    Result<json> plan = m->QGroundControlPlan(vehicle);
    if (!plan.ok()) return plan.status();
    return plan.value().dump(1);
  }
  if (!horizon) {
    // The route last asked for (GET .../next?horizon=H), unless this asks for another.
    LockedMission peek;
    LW_ASSIGN_OR_RETURN(peek, Lock(id, true));
    Result<FieldPlan> last = peek.mission->LastPlanLocked();
    horizon = last.ok() ? std::max(1, last.value().horizon) : 1;
  }
  LW_RETURN_IF_ERROR(Next(id, *horizon).status());
  LockedMission locked;
  LW_ASSIGN_OR_RETURN(locked, Lock(id, true));
  Result<json> plan = locked.mission->QGroundControlPlanLocked(vehicle);
  if (!plan.ok()) return Status::Conflict(plan.message());
  return plan.value().dump(1);
}

}  // namespace lakewatch
