// The missions resource: create, list, read, step, run to the end, delete, and the
// stream of steps. Missions live in SQLite (their spec, state and every step's record
// without maps); the simulation itself is rebuilt on first use after a restart by
// replaying the recorded number of steps, which gives the same episode exactly.
// Runs go on the service's own threads: never on an HTTP or WebSocket thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "api/list_query.h"
#include "api/page.h"
#include "api/run_labels.h"
#include "common/policy_cache.h"
#include "common/publisher.h"
#include "missions/mission.h"
#include "store/database.h"
#include "store/listing.h"

namespace lakewatch {

struct MissionLimits {
  int max_running = 8;           // missions running to the end at once (429 beyond)
  int max_missions = 10000;      // stored missions (429 beyond: delete some)
  int max_step_delay_ms = 2000;  // the slowest a run may be paced
  // Idle missions (not running, not in use) kept in memory; beyond, the least recently used
  // are dropped and rebuilt from the database when next used.
  size_t max_idle_bytes = size_t{256} << 20;
};

class MissionService {
 public:
  MissionService(Database& db, Publisher& publisher, PolicyCache& policies, MissionLimits limits);
  ~MissionService();  // stops and joins every run
  Status Init();      // creates the tables

  // Each of these fails with a Status that names what was wrong (invalid argument, not
  // found, conflict, exhausted) or the database's failure (I/O).
  Result<MissionView> Create(const MissionSpec& spec, bool* created, const RunLabels& labels = {});
  // A page of the runs table: filters map, planner, policy, state, mode; sorts created,
  // name, planner, map, policy, state, steps, rmse, peak, duration.
  Result<CountedPage<MissionSummary>> List(const ListQuery& query);
  static const ListingColumns& Columns();
  // Its name, tags, notes, archived; the row as the list shows it.
  Result<MissionSummary> Label(const std::string& id, const RunLabelsEdit& edit);
  Result<MissionView> State(const std::string& id);
  Result<std::vector<MissionStep>> Steps(const std::string& id, int from, int to);
  Result<MissionStep> Step(const std::string& id);  // one step, now
  Result<MissionView> Run(const std::string& id,
                          int step_delay_ms);  // to the end, in the background
  // Ends a run after the step in progress (a conflict when none runs); the mission keeps its
  // steps and may run again.
  Result<MissionView> Stop(const std::string& id);
  Status Delete(const std::string& id);

  // Field mode. A batch of readings (a JSON body {"readings": [...]}, or NDJSON: one reading
  // per line, so that one malformed line is refused alone): every accepted reading is in
  // the database before the reply.
  Result<ReadingsReport> AddReadings(const std::string& id, const std::string& body, bool ndjson);
  // Field mode: the plan (PlanLocked) with routes of `horizon` moves, logged when new.
  Result<FieldPlan> Next(const std::string& id, int horizon = 1);
  Result<MissionView> Retire(const std::string& id, const std::string& vehicle);
  // A vehicle {name, sd, start} joins the mission where it is now (Mission::AddVehicleLocked).
  Result<MissionView> AddVehicle(const std::string& id, const nlohmann::json& vehicle);
  // vehicle,time,lon,lat,row,col,value,received (seconds since the epoch).
  Result<std::string> ReadingsCsv(const std::string& id);
  // A vehicle's QGroundControl .plan file (field: its next waypoint, planning if need be).
  // A vehicle's .plan; a field mission's carries its route of `horizon` moves (default:
  // the horizon last asked of .../next).
  Result<std::string> VehiclePlan(const std::string& id, int vehicle,
                                  std::optional<int> horizon = std::nullopt);
  Result<std::shared_ptr<Mission>> Get(const std::string& id);
  bool Exists(const std::string& id);  // a database lookup only: never rebuilds

  // For a subscriber: under the mission's lock, hands every step from `from` on to `send`,
  // then calls `subscribe` (so that no step is missed or repeated), then live steps follow.
  Status WithBacklog(const std::string& id, int from,
                     const std::function<void(const std::string&)>& send,
                     const std::function<void()>& subscribe);

 private:
  // Steps the locked mission once, persists and publishes it.
  Result<MissionStep> StepLocked(Mission& m);
  // The mission, locked, and not stale (Mission::MarkStale): a use that raced a failed save
  // takes the rebuilt one.
  struct LockedMission {
    std::shared_ptr<Mission> mission;
    std::unique_lock<std::mutex> lock;
  };
  Result<LockedMission> Lock(const std::string& id, bool field_only);
  // The mission rebuilt from the database: its spec, then its recorded steps or events.
  Result<std::shared_ptr<Mission>> Load(const std::string& id);
  MissionPlannerMaker PlannerMaker();
  Result<std::shared_ptr<Mission>> FieldMission(const std::string& id);
  // Appends one event to a field mission's log (with the steps it made, from step
  // `from_t`) in one transaction; on failure the live mission is dropped (the next use
  // rebuilds it from what was saved) and the failure returned.
  Status SaveFieldEvent(Mission& m, const std::string& kind, const nlohmann::json& body,
                        const std::vector<FieldReading>& readings, int from_t);
  void Forget(const std::string& id);
  // Tells a field mission's subscribers it changed (readings, a vehicle added or retired);
  // the mission's lock held.
  void PublishFieldChange(const Mission& m);
  bool IsRunning(const std::string& id);
  // Under mutex_: drops the least recently used idle missions beyond max_idle_bytes, and
  // joins the threads of runs that ended.
  void DropIdleLocked();

  Database& db_;
  Publisher& publisher_;
  PolicyCache& policies_;
  MissionLimits limits_;
  std::mutex mutex_;  // guards live_, loading_, runs_
  std::map<std::string, std::shared_ptr<Mission>> live_;
  std::map<std::string, uint64_t> last_used_;  // a tick of use_clock_ per live mission
  uint64_t use_clock_ = 0;
  using LoadResult = Result<std::shared_ptr<Mission>>;
  std::map<std::string, std::shared_future<LoadResult>> loading_;  // loads under way
  std::map<std::string, std::thread> runs_;
  std::map<std::string, bool> running_;
  std::map<std::string, bool> stop_requested_;  // under mutex_
  std::map<std::string, std::string> failed_;   // why a mission's last run failed
  std::map<std::string, int> stopped_at_;       // the step a Stop request ended a run at
  std::atomic<bool> stopping_{false};
  std::condition_variable stop_signal_;
};

}  // namespace lakewatch
