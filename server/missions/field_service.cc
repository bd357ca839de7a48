// MissionService's field routes: readings in (JSON or NDJSON, each judged), plans out, vehicles
// retired, each event saved before it is answered so that a restarted server replays it.
#include <chrono>

#include "common/api_error.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/episode_record_json.h"
#include "core/json_file.h"
#include "missions/mission_service.h"

namespace lakewatch {

using nlohmann::json;

std::shared_ptr<Mission> MissionService::FieldMission(const std::string& id) {
  std::shared_ptr<Mission> m = Get(id);
  if (!m->spec().field())
    throw ApiError::Conflict("mission " + id + " is a simulation: only field missions take " +
                             "readings and plan from them");
  return m;
}

void MissionService::Forget(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  live_.erase(id);
}

void MissionService::SaveFieldEvent(Mission& m, const std::string& kind, const json& body,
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
          {m.id(), static_cast<int64_t>(t), m.StepJsonLocked(t).dump()});
      if (!a.ok()) return a.status();
    }
    Result<int64_t> b =
        db.Execute("UPDATE missions SET steps = ?2, state = ?3 WHERE id = ?1",
                   {m.id(), static_cast<int64_t>(last), std::string(done ? "FINISHED" : "READY")});
    return b.ok() ? Status::Ok() : b.status();
  });
  if (!saved.ok()) {
    Forget(m.id());  // memory is ahead of the database: rebuild from what was saved
    throw ApiError(500, "internal", "database: " + saved.message() + " (nothing was recorded)");
  }
}

json MissionService::AddReadings(const std::string& id, const std::string& body, bool ndjson) {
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
      throw ApiError(400, "invalid_json",
                     read.message() +
                         " (send NDJSON, one reading per line, to have a malformed reading refused "
                         "alone)");
    json parsed = read.take();
    if (!parsed.is_object() || !parsed.contains("readings") || !parsed["readings"].is_array())
      throw ApiError::InvalidParameter(
          "body: expected {\"readings\": [{vehicle, lon, lat, value, "
          "time}, ...]}");
    for (json& item : parsed["readings"]) {
      line_of_item.push_back(count++);
      items.push_back(std::move(item));
    }
  }
  if (count == 0) throw ApiError::InvalidParameter("readings: the batch is empty");
  if (count > kMaxReadingsPerBatch)
    throw ApiError::InvalidParameter("readings: " + std::to_string(count) +
                                     " in one batch is more than " +
                                     std::to_string(kMaxReadingsPerBatch));

  std::shared_ptr<Mission> m = FieldMission(id);
  auto guard = m->lock();
  const int from_t = m->last_step_locked() == 0 ? 0 : m->last_step_locked() + 1;
  std::vector<FieldReading> accepted;
  const std::vector<ReadingVerdict> verdicts = m->AddReadingsLocked(items, &accepted);
  if (!accepted.empty()) {
    json stored = json::array();
    for (const FieldReading& r : accepted) stored.push_back(ToJson(r, m->vehicle_names()));
    SaveFieldEvent(*m, "readings", stored, accepted, from_t);
  }
  std::vector<json> out(count);
  int n_accepted = 0, n_duplicates = 0;
  for (const auto& [index, reason] : malformed)
    out[index] = {{"index", index}, {"status", "refused"}, {"reason", reason}};
  for (size_t k = 0; k < verdicts.size(); ++k) {
    const int index = line_of_item[k];
    const ReadingVerdict& v = verdicts[k];
    out[index] = {{"index", index}};
    if (v.kind == ReadingVerdict::kAccepted) {
      out[index]["status"] = "accepted";
      ++n_accepted;
    } else if (v.kind == ReadingVerdict::kDuplicate) {
      out[index]["status"] = "duplicate";
      ++n_duplicates;
    } else {
      out[index]["status"] = "refused";
      out[index]["reason"] = v.reason;
    }
  }
  const int last = m->last_step_locked();
  for (int t = std::max(from_t, 1); t <= last; ++t)
    publisher_.Publish("missions/" + id,
                       StepMessage(id, m->StepJsonLocked(t), t == last && m->done_locked()));
  publisher_.Publish(
      "missions/" + id,
      json{{"type", "field"}, {"mission", id}, {"revision", m->revision_locked()}, {"t", last}}
          .dump());
  return {{"accepted", n_accepted},
          {"duplicates", n_duplicates},
          {"refused", count - n_accepted - n_duplicates},
          {"items", out},
          {"t", last},
          {"revision", m->revision_locked()},
          {"done", m->done_locked()}};
}

json MissionService::Next(const std::string& id) {
  std::shared_ptr<Mission> m = FieldMission(id);
  auto guard = m->lock();
  bool computed = false;
  json plan = m->PlanLocked(&computed);
  if (computed) {
    SaveFieldEvent(*m, "plan", plan, {}, m->last_step_locked() + 1);
    publisher_.Publish("missions/" + id,
                       json{{"type", "plan"}, {"mission", id}, {"plan", plan}}.dump());
  }
  return plan;
}

json MissionService::Retire(const std::string& id, const std::string& vehicle) {
  std::shared_ptr<Mission> m = FieldMission(id);
  {
    auto guard = m->lock();
    const std::vector<std::string>& names = m->vehicle_names();
    const auto it = std::find(names.begin(), names.end(), vehicle);
    if (it == names.end())
      throw ApiError::NotFound("mission " + id + " has no vehicle \"" + vehicle + "\"");
    Status st = m->RetireLocked(static_cast<int>(it - names.begin()));
    if (!st.ok()) throw ApiError::Conflict(st.message());
    SaveFieldEvent(*m, "retire", {{"vehicle", vehicle}}, {}, m->last_step_locked() + 1);
    publisher_.Publish("missions/" + id, json{{"type", "field"},
                                              {"mission", id},
                                              {"revision", m->revision_locked()},
                                              {"t", m->last_step_locked()}}
                                             .dump());
  }
  return m->State();
}

std::string MissionService::ReadingsCsv(const std::string& id) {
  FieldMission(id);
  const std::vector<SqlRow> rows = RowsOrInternalError(
      db_.Query("SELECT vehicle, time, lon, lat, row, col, value, received FROM field_readings"
                " WHERE mission_id = ?1 ORDER BY event, rowid",
                {id}));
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

json MissionService::VehiclePlan(const std::string& id, int vehicle) {
  std::shared_ptr<Mission> m = Get(id);
  if (!m->spec().field()) {
    Result<json> plan = m->QGroundControlPlan(vehicle);
    if (!plan.ok()) throw ApiError::InvalidParameter(plan.message());
    return plan.value();
  }
  Next(id);
  auto guard = m->lock();
  Result<json> plan = m->QGroundControlPlanLocked(vehicle);
  if (!plan.ok()) throw ApiError::Conflict(plan.message());
  return plan.value();
}

}  // namespace lakewatch
