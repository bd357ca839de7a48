#include "missions/mission_service.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <future>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "core/json_file.h"
#include "planners/planner_factory.h"

namespace lakewatch {

using nlohmann::json;

namespace {

Status NoMission(const std::string& id) { return Status::NotFound("no mission \"" + id + "\""); }

}  // namespace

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
  return [this](const MissionSpec& s, const EnvironmentConfig& config,
                const GridMap& map) -> Result<std::unique_ptr<Planner>> {
    Result<lakewatch::PlannerMaker> maker =
        policies_.Maker(s.policy, map, s.epsilon, s.planner == "ddqn");
    if (!maker.ok()) return maker.status();
    return maker.value()(s.planner, config);
  };
}

Result<std::shared_ptr<Mission>> MissionService::Get(const std::string& id) {
  if (!IsValidId(id, 'm')) return NoMission(id);
  // The first use of a stored mission loads it (a replay: seconds for a long one); uses that
  // arrive meanwhile wait for that load instead of replaying it again.
  std::unique_lock<std::mutex> lock(mutex_);
  if (auto it = live_.find(id); it != live_.end()) {
    last_used_[id] = ++use_clock_;
    return it->second;
  }
  if (auto pending = loading_.find(id); pending != loading_.end()) {
    const std::shared_future<LoadResult> wait = pending->second;
    lock.unlock();
    return wait.get();
  }
  std::promise<LoadResult> promise;
  loading_[id] = promise.get_future().share();
  lock.unlock();
  const LoadResult loaded = Load(id);
  lock.lock();
  if (loaded.ok()) {
    live_.emplace(id, loaded.value());
    last_used_[id] = ++use_clock_;
    DropIdleLocked();
  }
  loading_.erase(id);
  lock.unlock();
  promise.set_value(loaded);
  return loaded;
}

Result<std::shared_ptr<Mission>> MissionService::Load(const std::string& id) {
  const auto started = std::chrono::steady_clock::now();
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows, FromDatabase(db_.Query("SELECT spec, steps FROM missions WHERE id = ?1", {id})));
  if (rows.empty()) return NoMission(id);
  // A stored record this server cannot use (edited by hand, written by another version) is
  // said as such, a conflict with what is stored: never a 500.
  auto damaged = [&id](const std::string& why) {
    return Status::Conflict("stored mission " + id + " cannot be rebuilt: " + why)
        .WithReason("damaged_record");
  };
  const json stored = json::parse(rows[0].Text(0), nullptr, /*allow_exceptions=*/false);
  if (stored.is_discarded()) return damaged("its spec is not JSON");
  Result<MissionSpec> spec = ParseMissionSpec(stored);
  if (!spec.ok()) return damaged(spec.message());
  // A mission whose planner cannot be made any more (its policy deleted) keeps its history.
  Result<std::unique_ptr<Mission>> made =
      Mission::Create(id, spec.value(), PlannerMaker(), /*keep_without_planner=*/true);
  if (!made.ok()) return damaged(made.message());
  const bool planner = made.value()->planner_missing().empty();
  std::shared_ptr<Mission> mission(made.take());
  auto guard = mission->lock();
  if (spec.value().field()) {
    // Replay the log: a field mission is a function of its spec and its events.
    std::vector<SqlRow> events;
    LW_ASSIGN_OR_RETURN(
        events,
        FromDatabase(db_.Query(
            "SELECT kind, body FROM field_events WHERE mission_id = ?1 ORDER BY seq", {id})));
    for (const SqlRow& e : events) {
      const json body = json::parse(e.Text(1), nullptr, /*allow_exceptions=*/false);
      if (body.is_discarded()) return damaged("a stored field event is not JSON");
      if (e.Text(0) == "readings") {
        std::vector<FieldReading> readings;
        for (const json& item : body) {
          Result<FieldReading> r = ParseFieldReading(item, mission->map(), mission->vehicle_names(),
                                                     mission->spec().value_range);
          if (!r.ok()) return damaged("a stored reading: " + r.message());
          readings.push_back(r.value());
        }
        mission->ReplayReadingsLocked(readings);
      } else if (e.Text(0) == "plan" && planner) {
        bool computed = false;
        mission->PlanLocked(&computed);
      } else if (e.Text(0) == "add") {
        Result<FieldVehicle> vehicle = ParseFieldVehicle(body, "vehicle.");
        if (!vehicle.ok() || !mission->AddVehicleLocked(vehicle.value()).ok())
          return damaged("a stored vehicle does not join");
      } else if (e.Text(0) == "retire") {
        const std::vector<std::string>& names = mission->vehicle_names();
        const auto it = std::find(names.begin(), names.end(), body["vehicle"].get<std::string>());
        if (it == names.end() || !mission->RetireLocked(static_cast<int>(it - names.begin())).ok())
          return damaged("a stored retirement does not apply");
      }
    }
  } else {
    // Replay what was recorded: the simulation is a function of the spec (its planner's
    // state too); without its planner, of the actions it recorded.
    if (planner) {
      for (int64_t k = 0; k < rows[0].Int(1); ++k)
        if (!mission->StepLocked().ok()) break;
    } else {
      std::vector<SqlRow> steps;
      LW_ASSIGN_OR_RETURN(
          steps, FromDatabase(db_.Query("SELECT record FROM mission_steps WHERE mission_id = ?1 AND"
                                        " t >= 1 ORDER BY t",
                                        {id})));
      for (const SqlRow& step : steps) {
        const json record = json::parse(step.Text(0), nullptr, /*allow_exceptions=*/false);
        const json actions =
            record.is_object() ? record.value("actions", json::array()) : json::array();
        if (!actions.is_array() ||
            !mission->ReplayActionsLocked(actions.get<std::vector<int>>()).ok())
          return damaged("a stored step does not apply");
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::fprintf(stderr, "lakewatch: mission %s rebuilt from the database (%d steps) in %.2f s\n",
               id.c_str(), mission->last_step_locked(), seconds);
  return mission;
}

bool MissionService::Exists(const std::string& id) {
  if (!IsValidId(id, 'm')) return false;
  Result<std::vector<SqlRow>> r = db_.Query("SELECT 1 FROM missions WHERE id = ?1", {id});
  return r.ok() && !r.value().empty();
}

Result<MissionView> MissionService::Create(const MissionSpec& spec, bool* created,
                                           const RunLabels& labels) {
  *created = false;
  std::optional<std::string> before;
  LW_ASSIGN_OR_RETURN(before, SubmittedBefore(db_, "missions", spec.submission_id));
  if (before) return State(*before);  // a retry: the same mission
  std::vector<SqlRow> count;
  LW_ASSIGN_OR_RETURN(count, FromDatabase(db_.Query("SELECT COUNT(*) FROM missions")));
  if (count[0].Int(0) >= limits_.max_missions)
    return Status::Exhausted("the server holds " + std::to_string(limits_.max_missions) +
                             " missions: delete some first")
        .WithReason("too_many_missions");
  if (const std::string why = UnknownPlanner(spec.planner); !why.empty())
    return Status::InvalidArgument("planner: " + why);
  const std::string id = NewId('m');
  Result<std::unique_ptr<Mission>> made = Mission::Create(id, spec, PlannerMaker());
  if (!made.ok()) return made.status();
  std::shared_ptr<Mission> mission(made.take());
  const StepMetrics first = mission->Steps(0, 0)[0].record.metrics;
  Result<int64_t> insert = db_.Execute(
      "INSERT INTO missions(id, submission_id, created, spec, state, steps, name, tags, notes,"
      " mode, planner, map, policy, rmse, peak)"
      " VALUES(?1, ?2, ?3, ?4, 'READY', 0, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
      {id, spec.submission_id.empty() ? SqlValue(nullptr) : SqlValue(spec.submission_id),
       WallClockSeconds(), ToJson(spec).dump(), labels.name, StoredTags(labels.tags), labels.notes,
       spec.mode, spec.planner, spec.map, spec.policy,
       spec.field() ? SqlValue(nullptr) : SqlValue(first.rmse),
       spec.field() ? SqlValue(nullptr) : SqlValue(first.wrmse_peaks)});
  if (!insert.ok()) {
    // Two retries raced: the other one's mission stands.
    LW_ASSIGN_OR_RETURN(before, SubmittedBefore(db_, "missions", spec.submission_id));
    if (before) return State(*before);
    return FromDatabase(insert.status());
  }
  LW_RETURN_IF_ERROR(
      FromDatabase(db_.Execute("INSERT INTO mission_steps(mission_id, t, record) VALUES(?1, 0, ?2)",
                               {id, ToJson(mission->Steps(0, 0)[0]).dump()})
                       .status()));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    live_[id] = mission;
    last_used_[id] = ++use_clock_;
    DropIdleLocked();
  }
  *created = true;
  return mission->State();
}

const ListingColumns& MissionService::Columns() {
  static const ListingColumns columns = {
      "missions",
      "seq, id, created, spec, state, steps, name, tags, notes, archived, mode, planner, map, "
      "policy, rmse, peak, first_step, last_step",
      {{"created", "created"},
       {"name", "name COLLATE NOCASE"},
       {"planner", "planner"},
       {"map", "map"},
       {"policy", "policy"},
       {"state", "state"},
       {"steps", "steps"},
       {"rmse", "rmse"},
       {"peak", "peak"},
       {"duration", "last_step - first_step"}},
      {{"map", "map"},
       {"planner", "planner"},
       {"policy", "policy"},
       {"state", "state"},
       {"mode", "mode"}},
      {"id", "name", "notes", "tags", "planner", "map", "policy"}};
  return columns;
}

namespace {

MissionSummary SummaryOfRow(const SqlRow& r) {
  // A row whose spec is not JSON (a damaged record) is still listed, its spec null.
  json spec = json::parse(r.Text(3), nullptr, /*allow_exceptions=*/false);
  if (spec.is_discarded()) spec = json();
  // A list page never carries an uploaded map (up to the body cap, on every page): its
  // name, and where the whole record is.
  if (spec.is_object() && spec["map"].is_object()) {
    const std::string name = spec["map"].value("name", "uploaded");
    spec["map"] = name;
    spec["map_upload"] = {{"href", "/api/v1/missions/" + r.Text(1)}};
  }
  MissionSummary s;
  s.id = r.Text(1);
  s.created = r.Real(2);
  s.spec_json = spec.dump();
  // Written by this server from its name table; one it does not know is shown as failed.
  s.state = MissionStateNamed(r.Text(4)).value_or(MissionState::kFailed);
  s.t = r.Int(5);
  s.labels = {r.Text(6), TagsOfStored(r.Text(7)), r.Text(8), r.Int(9) != 0};
  s.mode = r.Text(10);
  s.planner = r.Text(11);
  s.map = r.Text(12);
  s.policy = r.Text(13);
  auto optional = [&r](size_t i) { return r.IsNull(i) ? std::nullopt : std::optional(r.Real(i)); };
  s.rmse = optional(14);
  s.peak = optional(15);
  s.first_step = optional(16);
  s.last_step = optional(17);
  return s;
}

}  // namespace

Result<CountedPage<MissionSummary>> MissionService::List(const ListQuery& query) {
  Listing listing;
  LW_ASSIGN_OR_RETURN(listing, QueryListing(db_, Columns(), query));
  return CountedPageOf<MissionSummary>(listing, SummaryOfRow);
}

Result<MissionSummary> MissionService::Label(const std::string& id, const RunLabelsEdit& edit) {
  if (!IsValidId(id, 'm') || !Exists(id)) return NoMission(id);
  LW_RETURN_IF_ERROR(FromDatabase(SaveLabels(db_, Columns(), id, edit)));
  std::vector<SqlRow> rows;
  LW_ASSIGN_OR_RETURN(
      rows,
      FromDatabase(db_.Query("SELECT " + Columns().select + " FROM missions WHERE id = ?1", {id})));
  if (rows.empty()) return NoMission(id);  // deleted meanwhile
  return SummaryOfRow(rows[0]);
}

void MissionService::DropIdleLocked() {
  for (auto it = runs_.begin(); it != runs_.end();) {
    // A run that said it ended no longer needs mutex_: joining it here is brief.
    if (!running_[it->first] && it->second.joinable()) {
      it->second.join();
      it = runs_.erase(it);
    } else {
      ++it;
    }
  }
  size_t idle_bytes = 0;
  std::vector<std::pair<uint64_t, std::string>> idle;  // (last use, id)
  for (const auto& [id, mission] : live_) {
    // In use elsewhere (a request, a run) when live_ is not its only holder; no new holder
    // can appear while mutex_ is held.
    if (running_[id] || mission.use_count() > 1) continue;
    idle_bytes += mission->memory_bytes();
    idle.emplace_back(last_used_[id], id);
  }
  std::sort(idle.begin(), idle.end());
  for (const auto& oldest_first : idle) {
    const std::string& id = oldest_first.second;
    if (idle_bytes <= limits_.max_idle_bytes) break;
    idle_bytes -= live_[id]->memory_bytes();
    live_.erase(id);
    last_used_.erase(id);
  }
}

bool MissionService::IsRunning(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = running_.find(id);
  return it != running_.end() && it->second;
}

Result<MissionService::LockedMission> MissionService::Lock(const std::string& id, bool field_only) {
  while (true) {
    std::shared_ptr<Mission> m;
    if (field_only) {
      LW_ASSIGN_OR_RETURN(m, FieldMission(id));
    } else {
      LW_ASSIGN_OR_RETURN(m, Get(id));
    }
    std::unique_lock<std::mutex> guard = m->read_lock();
    if (!m->stale()) return LockedMission{m, std::move(guard)};
  }
}

Result<MissionView> MissionService::State(const std::string& id) {
  MissionView state;
  while (true) {
    std::shared_ptr<Mission> m;
    LW_ASSIGN_OR_RETURN(m, Get(id));
    state = m->State();
    if (!m->stale()) break;  // else it raced a failed save: read the rebuilt mission
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_[id]) {
    state.state = MissionState::kRunning;
  } else if (auto failed = failed_.find(id); failed != failed_.end()) {
    state.state = MissionState::kFailed;
    state.reason = failed->second;
  } else if (auto stopped = stopped_at_.find(id); stopped != stopped_at_.end() && !state.done) {
    state.ended = "stopped";
    state.reason =
        "its run was stopped at step " + std::to_string(stopped->second) + " by a Stop request";
  }
  return state;
}

Result<std::vector<MissionStep>> MissionService::Steps(const std::string& id, int from, int to) {
  while (true) {
    std::shared_ptr<Mission> m;
    LW_ASSIGN_OR_RETURN(m, Get(id));
    std::vector<MissionStep> steps = m->Steps(from, to);
    if (!m->stale()) return steps;  // else it raced a failed save: read the rebuilt mission
  }
}

Result<MissionStep> MissionService::StepLocked(Mission& m) {
  Status st = m.StepLocked();
  if (!st.ok()) return Status::Conflict("mission " + m.id() + ": " + st.message());
  const int t = m.last_step_locked();
  const MissionStep step = m.RecordedStepLocked(t);
  const json encoded = ToJson(step);  // once, for the database and the stream
  const bool done = m.done_locked();
  Status saved = db_.Transaction([&](Database& db) {
    Result<int64_t> a =
        db.Execute("INSERT OR REPLACE INTO mission_steps(mission_id, t, record) VALUES(?1, ?2, ?3)",
                   {m.id(), static_cast<int64_t>(t), encoded.dump()});
    if (!a.ok()) return a.status();
    const StepMetrics& metrics = step.record.metrics;
    Result<int64_t> b = db.Execute(
        "UPDATE missions SET steps = ?2, state = ?3, rmse = ?4, peak = ?5,"
        " first_step = coalesce(first_step, ?6), last_step = ?6 WHERE id = ?1",
        {m.id(), static_cast<int64_t>(t),
         std::string(NameOf(done ? MissionState::kFinished : MissionState::kReady)), metrics.rmse,
         metrics.wrmse_peaks, WallClockSeconds()});
    return b.ok() ? Status::Ok() : b.status();
  });
  if (!saved.ok()) {
    // Memory is a step ahead of the database: the next use rebuilds from what was saved.
    m.MarkStale();
    Forget(m.id());
    return FromDatabase(saved);
  }
  // Visible only once durable.
  publisher_.Publish("missions/" + m.id(), StepMessage(m.id(), encoded, done));
  return step;
}

Result<MissionStep> MissionService::Step(const std::string& id) {
  if (!IsValidId(id, 'm')) return NoMission(id);
  if (IsRunning(id)) return Status::Conflict("mission " + id + " is running");
  LockedMission m;
  LW_ASSIGN_OR_RETURN(m, Lock(id, false));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_at_.erase(id);
  }
  return StepLocked(*m.mission);
}

Result<MissionView> MissionService::Stop(const std::string& id) {
  std::shared_ptr<Mission> m;
  LW_ASSIGN_OR_RETURN(m, Get(id));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_[id]) return Status::Conflict("mission " + id + " is not running");
    stop_requested_[id] = true;
  }
  stop_signal_.notify_all();
  MissionView state = m->State();
  state.state = MissionState::kStopping;
  return state;
}

Result<MissionView> MissionService::Run(const std::string& id, int step_delay_ms) {
  if (step_delay_ms < 0 || step_delay_ms > limits_.max_step_delay_ms)
    return Status::InvalidArgument("step_delay_ms: expected an integer in [0, " +
                                   std::to_string(limits_.max_step_delay_ms) + "]");
  std::shared_ptr<Mission> m;
  LW_ASSIGN_OR_RETURN(m, Get(id));
  if (m->spec().field())
    return Status::Conflict("mission " + id +
                            " is a field mission: it moves with its vehicles' readings");
  if (!m->planner_missing().empty())
    return Status::Conflict("mission " + id + ": " + m->planner_missing());
  {
    auto guard = m->lock();
    if (m->done_locked()) return Status::Conflict("mission " + id + " is finished");
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (running_[id]) return Status::Conflict("mission " + id + " is already running");
  int running = 0;
  for (const auto& [other, on] : running_) running += on;
  if (running >= limits_.max_running)
    return Status::Exhausted(std::to_string(running) + " missions are running: try again later")
        .WithReason("too_many_runs");
  if (runs_.count(id) && runs_[id].joinable()) runs_[id].join();  // a finished earlier run
  running_[id] = true;
  stop_requested_[id] = false;
  failed_.erase(id);
  stopped_at_.erase(id);
  runs_[id] = std::thread([this, m, id, step_delay_ms]() {
    auto stop_asked = [this, &id] {
      std::lock_guard<std::mutex> asked(mutex_);
      return stopping_.load() || stop_requested_[id];
    };
    while (!stop_asked()) {
      {
        auto guard = m->lock();
        if (m->done_locked()) break;
        // A failed save ends the run as FAILED; the mission keeps what was saved and may
        // run on from there.
        if (Result<MissionStep> step = StepLocked(*m); !step.ok()) {
          std::lock_guard<std::mutex> failed(mutex_);
          failed_[id] = step.message();
          break;
        }
      }
      // The reads that queued during the step go first (bounded: a stream of reads cannot
      // stop the run).
      for (int k = 0; k < 10000 && m->waiting_readers() > 0; ++k) std::this_thread::yield();
      if (step_delay_ms > 0) {
        std::unique_lock<std::mutex> wait(mutex_);
        stop_signal_.wait_for(wait, std::chrono::milliseconds(step_delay_ms),
                              [this, &id] { return stopping_.load() || stop_requested_[id]; });
      }
    }
    const int last_t = [&m] {
      auto guard = m->lock();
      return m->last_step_locked();
    }();
    {
      std::lock_guard<std::mutex> done(mutex_);
      if (stop_requested_[id]) stopped_at_[id] = last_t;
      running_[id] = false;
      // Threads of runs that ended earlier are joined the next time a mission is made or
      // loaded (this one cannot join itself).
    }
    // The page reads the state again (why the run ended) when it hears this.
    if (!stopping_)
      publisher_.Publish("missions/" + id, json{{"type", "state"}, {"mission", id}}.dump());
  });
  lock.unlock();
  MissionView state = m->State();
  state.state = MissionState::kRunning;
  return state;
}

Status MissionService::Delete(const std::string& id) {
  LW_RETURN_IF_ERROR(Get(id).status());  // not found if there is none
  std::thread finished;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_[id]) return Status::Conflict("mission " + id + " is running");
    running_.erase(id);
    failed_.erase(id);
    stopped_at_.erase(id);
    if (runs_.count(id)) {
      finished = std::move(runs_[id]);
      runs_.erase(id);
    }
    live_.erase(id);
    last_used_.erase(id);
  }
  if (finished.joinable()) finished.join();
  return FromDatabase(db_.Transaction([&](Database& db) {
    for (const char* sql : {"DELETE FROM mission_steps WHERE mission_id = ?1",
                            "DELETE FROM field_events WHERE mission_id = ?1",
                            "DELETE FROM field_readings WHERE mission_id = ?1"}) {
      Result<int64_t> a = db.Execute(sql, {id});
      if (!a.ok()) return a.status();
    }
    Result<int64_t> b = db.Execute("DELETE FROM missions WHERE id = ?1", {id});
    return b.ok() ? Status::Ok() : b.status();
  }));
}

Status MissionService::WithBacklog(const std::string& id, int from,
                                   const std::function<void(const std::string&)>& send,
                                   const std::function<void()>& subscribe) {
  LockedMission locked;
  LW_ASSIGN_OR_RETURN(locked, Lock(id, false));
  const Mission& m = *locked.mission;
  const int last = m.last_step_locked();
  // A stream that was cut resumes at most from the step after the last one.
  if (from > last + 1)
    return Status::InvalidArgument("from=" + std::to_string(from) +
                                   " is past the next step of mission " + id + " (" +
                                   std::to_string(last + 1) + ")");
  for (int t = std::max(0, from); t <= last; ++t)
    send(StepMessage(id, m.RecordedStepLocked(t), t == last && m.done_locked()));
  subscribe();
  return Status::Ok();
}

}  // namespace lakewatch
