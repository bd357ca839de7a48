// The missions resource: create, list, read, step, run to the end, delete, and the
// stream of steps. Missions live in SQLite (their spec, state and every step's record
// without maps); the simulation itself is rebuilt on first use after a restart by
// replaying the recorded number of steps, which gives the same episode exactly.
// Runs go on the service's own threads: never on an HTTP or WebSocket thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "common/policy_cache.h"
#include "common/publisher.h"
#include "missions/mission.h"
#include "store/database.h"

namespace lakewatch {

struct MissionLimits {
  int max_running = 8;           // missions running to the end at once (429 beyond)
  int max_missions = 10000;      // stored missions (429 beyond: delete some)
  int max_step_delay_ms = 2000;  // the slowest a run may be paced
};

class MissionService {
 public:
  MissionService(Database& db, Publisher& publisher, PolicyCache& policies, MissionLimits limits);
  ~MissionService();  // stops and joins every run
  Status Init();      // creates the tables

  // Each of these throws ApiError (400, 404, 409, 429) naming what was wrong.
  nlohmann::json Create(const nlohmann::json& body, bool* created);
  nlohmann::json List(int limit, const std::string& page_token);
  nlohmann::json State(const std::string& id);
  nlohmann::json Steps(const std::string& id, int from, int to);
  nlohmann::json Step(const std::string& id);                    // one step, now
  nlohmann::json Run(const std::string& id, int step_delay_ms);  // to the end, in the background
  // Ends a run after the step in progress (409 when none runs); the mission keeps its steps
  // and may run again.
  nlohmann::json Stop(const std::string& id);
  void Delete(const std::string& id);

  // Field mode. A batch of readings (a JSON body {"readings": [...]}, or NDJSON: one reading
  // per line, so that one malformed line is refused alone): every accepted reading is in
  // the database before the reply. Returns {"accepted", "duplicates", "refused", "items":
  // [{"index", "status", "reason"}], "t", "revision"}.
  nlohmann::json AddReadings(const std::string& id, const std::string& body, bool ndjson);
  // The next waypoints (Mission::PlanLocked), recorded when newly planned.
  nlohmann::json Next(const std::string& id);
  nlohmann::json Retire(const std::string& id, const std::string& vehicle);
  // vehicle,time,lon,lat,row,col,value,received (seconds since the epoch).
  std::string ReadingsCsv(const std::string& id);
  // A vehicle's QGroundControl .plan (field: its next waypoint, planning if need be).
  nlohmann::json VehiclePlan(const std::string& id, int vehicle);
  std::shared_ptr<Mission> Get(const std::string& id);
  bool Exists(const std::string& id);  // a database lookup only: never rebuilds

  // For a subscriber: under the mission's lock, hands every step so far to `send`, then
  // calls `subscribe` (so that no step is missed or repeated), then live steps follow.
  void WithBacklog(const std::string& id, const std::function<void(const std::string&)>& send,
                   const std::function<void()>& subscribe);
  static std::string StepMessage(const std::string& id, const nlohmann::json& step, bool done);

 private:
  // A 404 unless `id` has the form of a mission id.
  static void CheckId(const std::string& id);
  // Steps the locked mission once, persists and publishes it.
  nlohmann::json StepLocked(Mission& m);
  MissionPlannerMaker PlannerMaker();
  std::shared_ptr<Mission> FieldMission(const std::string& id);
  // Appends one event to a field mission's log (with the steps it made, from step
  // `from_t`) in one transaction; on failure the live mission is dropped (the next use
  // rebuilds it from what was saved) and a 500 thrown.
  void SaveFieldEvent(Mission& m, const std::string& kind, const nlohmann::json& body,
                      const std::vector<FieldReading>& readings, int from_t);
  void Forget(const std::string& id);
  bool IsRunning(const std::string& id);

  Database& db_;
  Publisher& publisher_;
  PolicyCache& policies_;
  MissionLimits limits_;
  std::mutex mutex_;  // guards live_, runs_
  std::map<std::string, std::shared_ptr<Mission>> live_;
  std::map<std::string, std::thread> runs_;
  std::map<std::string, bool> running_;
  std::map<std::string, bool> stop_requested_;  // under mutex_
  std::atomic<bool> stopping_{false};
  std::condition_variable stop_signal_;
};

}  // namespace lakewatch
