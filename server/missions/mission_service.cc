#include "missions/mission_service.h"

#include <algorithm>
#include <chrono>

#include "common/api_error.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/json_file.h"
#include "planners/planner_factory.h"

namespace lakewatch {

using nlohmann::json;

void MissionService::CheckId(const std::string& id) {
  if (!IsValidId(id, 'm')) throw ApiError::NotFound("no mission \"" + id + "\"");
}

MissionService::MissionService(Database& db, Publisher& publisher, PolicyCache& policies,
                               MissionLimits limits)
    : db_(db), publisher_(publisher), policies_(policies), limits_(limits) {}

MissionService::~MissionService() {
  stopping_ = true;
  stop_signal_.notify_all();
  std::map<std::string, std::thread> runs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    runs.swap(runs_);
  }
  for (auto& [id, t] : runs)
    if (t.joinable()) t.join();
}

Status MissionService::Init() {
  // A run that was going when the server stopped is simply no longer running.
  Result<int64_t> r = db_.Execute("UPDATE missions SET state = 'READY' WHERE state = 'RUNNING'");
  return r.ok() ? Status::Ok() : r.status();
}

// Missions plan with the heuristics or a named policy from the shared cache.
MissionPlannerMaker MissionService::PlannerMaker() {
  return [this](const MissionSpec& s, const EnvironmentConfig& config, const GridMap& map) {
    return policies_.Maker(s.policy, map, s.epsilon, s.planner == "ddqn")(s.planner, config);
  };
}

std::shared_ptr<Mission> MissionService::Get(const std::string& id) {
  CheckId(id);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = live_.find(id);
    if (it != live_.end()) return it->second;
  }
  const std::vector<SqlRow> rows =
      RowsOrInternalError(db_.Query("SELECT spec, steps FROM missions WHERE id = ?1", {id}));
  if (rows.empty()) throw ApiError::NotFound("no mission \"" + id + "\"");
  Result<MissionSpec> spec = ParseMissionSpec(json::parse(rows[0].Text(0)));
  if (!spec.ok()) throw ApiError(500, "internal", "stored mission " + id + ": " + spec.message());
  Result<std::unique_ptr<Mission>> made = Mission::Create(id, spec.value(), PlannerMaker());
  if (!made.ok()) throw ApiError(500, "internal", "stored mission " + id + ": " + made.message());
  std::shared_ptr<Mission> mission(made.take());
  auto guard = mission->lock();
  if (spec.value().field()) {
    // Replay the log: a field mission is a function of its spec and its events.
    const std::vector<SqlRow> events = RowsOrInternalError(
        db_.Query("SELECT kind, body FROM field_events WHERE mission_id = ?1 ORDER BY seq", {id}));
    for (const SqlRow& e : events) {
      const json body = json::parse(e.Text(1));
      if (e.Text(0) == "readings") {
        std::vector<FieldReading> readings;
        for (const json& item : body) {
          Result<FieldReading> r = ParseFieldReading(item, mission->map(), mission->vehicle_names(),
                                                     mission->spec().value_range);
          if (!r.ok())
            throw ApiError(500, "internal", "stored reading of " + id + ": " + r.message());
          readings.push_back(r.value());
        }
        mission->ReplayReadingsLocked(readings);
      } else if (e.Text(0) == "plan") {
        bool computed = false;
        mission->PlanLocked(&computed);
      } else if (e.Text(0) == "retire") {
        const std::vector<std::string>& names = mission->vehicle_names();
        const auto it = std::find(names.begin(), names.end(), body["vehicle"].get<std::string>());
        if (it == names.end() || !mission->RetireLocked(static_cast<int>(it - names.begin())).ok())
          throw ApiError(500, "internal", "stored retirement of " + id + " does not apply");
      }
    }
  } else {
    // Replay what was recorded: the simulation is a function of the spec.
    for (int64_t k = 0; k < rows[0].Int(1); ++k)
      if (!mission->StepLocked().ok()) break;
  }
  guard.unlock();
  std::lock_guard<std::mutex> lock(mutex_);
  return live_.emplace(id, mission).first->second;
}

bool MissionService::Exists(const std::string& id) {
  if (!IsValidId(id, 'm')) return false;
  Result<std::vector<SqlRow>> r = db_.Query("SELECT 1 FROM missions WHERE id = ?1", {id});
  return r.ok() && !r.value().empty();
}

json MissionService::Create(const json& body, bool* created) {
  *created = false;
  Result<MissionSpec> parsed = ParseMissionSpec(body);
  if (!parsed.ok()) throw ApiError::InvalidParameter(parsed.message());
  const MissionSpec& spec = parsed.value();
  if (const std::optional<std::string> before =
          SubmittedBefore(db_, "missions", spec.submission_id))
    return State(*before);  // a retry: the same mission
  if (RowsOrInternalError(db_.Query("SELECT COUNT(*) FROM missions"))[0].Int(0) >=
      limits_.max_missions)
    throw ApiError(
        429, "too_many_missions",
        "the server holds " + std::to_string(limits_.max_missions) + " missions: delete some first",
        60);
  if (const std::string why = UnknownPlanner(spec.planner); !why.empty())
    throw ApiError::InvalidParameter("planner: " + why);
  const std::string id = NewId('m');
  Result<std::unique_ptr<Mission>> made = Mission::Create(id, spec, PlannerMaker());
  if (!made.ok()) throw ApiError::InvalidParameter(made.message());
  std::shared_ptr<Mission> mission(made.take());
  Result<int64_t> insert = db_.Execute(
      "INSERT INTO missions(id, submission_id, created, spec, state, steps)"
      " VALUES(?1, ?2, ?3, ?4, 'READY', 0)",
      {id, spec.submission_id.empty() ? SqlValue(nullptr) : SqlValue(spec.submission_id),
       WallClockSeconds(), ToJson(spec).dump()});
  if (!insert.ok()) {
    // Two retries raced: the other one's mission stands.
    if (const std::optional<std::string> before =
            SubmittedBefore(db_, "missions", spec.submission_id))
      return State(*before);
    DoneOrInternalError(insert);
  }
  DoneOrInternalError(
      db_.Execute("INSERT INTO mission_steps(mission_id, t, record) VALUES(?1, 0, ?2)",
                  {id, mission->Steps(0, 0)[0].dump()}));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    live_[id] = mission;
  }
  *created = true;
  return mission->State();
}

json MissionService::List(int limit, const std::string& page_token) {
  const int64_t after = ParsePageToken(page_token);
  const std::vector<SqlRow> rows = RowsOrInternalError(db_.Query(
      "SELECT seq, id, created, spec, state, steps FROM missions WHERE seq > ?1 ORDER BY seq"
      " LIMIT ?2",
      {after, static_cast<int64_t>(limit + 1)}));
  return PageOf(rows, limit, [](const SqlRow& r) {
    json spec = json::parse(r.Text(3));
    // A list page never carries an uploaded map (up to the body cap, on every page): its
    // name, and where the whole record is.
    if (spec["map"].is_object()) {
      const std::string name = spec["map"].value("name", "uploaded");
      spec["map"] = name;
      spec["map_upload"] = {{"href", "/api/v1/missions/" + r.Text(1)}};
    }
    return json{{"id", r.Text(1)},
                {"created", r.Real(2)},
                {"spec", spec},
                {"state", r.Text(4)},
                {"t", r.Int(5)}};
  });
}

bool MissionService::IsRunning(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = running_.find(id);
  return it != running_.end() && it->second;
}

json MissionService::State(const std::string& id) {
  json state = Get(id)->State();
  if (IsRunning(id)) state["state"] = "RUNNING";
  return state;
}

json MissionService::Steps(const std::string& id, int from, int to) {
  return Get(id)->Steps(from, to);
}

std::string MissionService::StepMessage(const std::string& id, const json& step, bool done) {
  return json{{"type", "step"}, {"mission", id}, {"t", step["t"]}, {"done", done}, {"step", step}}
      .dump();
}

json MissionService::StepLocked(Mission& m) {
  Status st = m.StepLocked();
  if (!st.ok()) throw ApiError::Conflict("mission " + m.id() + ": " + st.message());
  const int t = m.last_step_locked();
  const json step = m.StepJsonLocked(t);
  const bool done = m.done_locked();
  Status saved = db_.Transaction([&](Database& db) {
    Result<int64_t> a =
        db.Execute("INSERT OR REPLACE INTO mission_steps(mission_id, t, record) VALUES(?1, ?2, ?3)",
                   {m.id(), static_cast<int64_t>(t), step.dump()});
    if (!a.ok()) return a.status();
    Result<int64_t> b =
        db.Execute("UPDATE missions SET steps = ?2, state = ?3 WHERE id = ?1",
                   {m.id(), static_cast<int64_t>(t), std::string(done ? "FINISHED" : "READY")});
    return b.ok() ? Status::Ok() : b.status();
  });
  if (!saved.ok()) throw ApiError(500, "internal", "database: " + saved.message());
  publisher_.Publish("missions/" + m.id(), StepMessage(m.id(), step, done));
  return step;
}

json MissionService::Step(const std::string& id) {
  std::shared_ptr<Mission> m = Get(id);
  if (IsRunning(id)) throw ApiError::Conflict("mission " + id + " is running");
  auto guard = m->lock();
  return StepLocked(*m);
}

json MissionService::Stop(const std::string& id) {
  std::shared_ptr<Mission> m = Get(id);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_[id]) throw ApiError::Conflict("mission " + id + " is not running");
    stop_requested_[id] = true;
  }
  stop_signal_.notify_all();
  json state = m->State();
  state["state"] = "STOPPING";
  return state;
}

json MissionService::Run(const std::string& id, int step_delay_ms) {
  if (step_delay_ms < 0 || step_delay_ms > limits_.max_step_delay_ms)
    throw ApiError::InvalidParameter("step_delay_ms: expected an integer in [0, " +
                                     std::to_string(limits_.max_step_delay_ms) + "]");
  std::shared_ptr<Mission> m = Get(id);
  if (m->spec().field())
    throw ApiError::Conflict("mission " + id +
                             " is a field mission: it moves with its vehicles' readings");
  {
    auto guard = m->lock();
    if (m->done_locked()) throw ApiError::Conflict("mission " + id + " is finished");
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (running_[id]) throw ApiError::Conflict("mission " + id + " is already running");
  int running = 0;
  for (const auto& [other, on] : running_) running += on;
  if (running >= limits_.max_running)
    throw ApiError(429, "too_many_runs",
                   std::to_string(running) + " missions are running: try again later", 5);
  if (runs_.count(id) && runs_[id].joinable()) runs_[id].join();  // a finished earlier run
  running_[id] = true;
  stop_requested_[id] = false;
  runs_[id] = std::thread([this, m, id, step_delay_ms]() {
    auto stop_asked = [this, &id] {
      std::lock_guard<std::mutex> asked(mutex_);
      return stopping_.load() || stop_requested_[id];
    };
    try {
      while (!stop_asked()) {
        {
          auto guard = m->lock();
          if (m->done_locked()) break;
          StepLocked(*m);
        }
        if (step_delay_ms > 0) {
          std::unique_lock<std::mutex> wait(mutex_);
          stop_signal_.wait_for(wait, std::chrono::milliseconds(step_delay_ms),
                                [this, &id] { return stopping_.load() || stop_requested_[id]; });
        }
      }
    } catch (const ApiError&) {
      // A failed save ends the run; the mission keeps what was saved.
    }
    std::lock_guard<std::mutex> done(mutex_);
    running_[id] = false;
  });
  lock.unlock();
  json state = m->State();
  state["state"] = "RUNNING";
  return state;
}

void MissionService::Delete(const std::string& id) {
  Get(id);  // 404 if there is none
  std::thread finished;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_[id]) throw ApiError::Conflict("mission " + id + " is running");
    running_.erase(id);
    if (runs_.count(id)) {
      finished = std::move(runs_[id]);
      runs_.erase(id);
    }
    live_.erase(id);
  }
  if (finished.joinable()) finished.join();
  Status st = db_.Transaction([&](Database& db) {
    for (const char* sql : {"DELETE FROM mission_steps WHERE mission_id = ?1",
                            "DELETE FROM field_events WHERE mission_id = ?1",
                            "DELETE FROM field_readings WHERE mission_id = ?1"}) {
      Result<int64_t> a = db.Execute(sql, {id});
      if (!a.ok()) return a.status();
    }
    Result<int64_t> b = db.Execute("DELETE FROM missions WHERE id = ?1", {id});
    return b.ok() ? Status::Ok() : b.status();
  });
  if (!st.ok()) throw ApiError(500, "internal", "database: " + st.message());
}

void MissionService::WithBacklog(const std::string& id,
                                 const std::function<void(const std::string&)>& send,
                                 const std::function<void()>& subscribe) {
  std::shared_ptr<Mission> m = Get(id);
  auto guard = m->lock();
  const int last = m->last_step_locked();
  for (int t = 0; t <= last; ++t)
    send(StepMessage(id, m->StepJsonLocked(t), t == last && m->done_locked()));
  subscribe();
}

}  // namespace lakewatch
