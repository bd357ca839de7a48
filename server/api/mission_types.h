// What the missions resource answers, typed: the service builds these, api_json.h writes
// them (the REST answers and the WebSocket messages), nothing in between is JSON.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "api/run_labels.h"
#include "core/cell.h"
#include "core/episode_record.h"
#include "core/grid_map.h"

namespace lakewatch {

// A mission's state: READY (it can step), RUNNING (a run in the background), STOPPING (a stop
// asked, the step in progress finishing), FINISHED (its budget spent), FAILED (its last run).
enum class MissionState { kReady, kRunning, kStopping, kFinished, kFailed };
// The one name table, as the API, the database and the page write them.
const char* NameOf(MissionState state);
std::optional<MissionState> MissionStateNamed(const std::string& name);

// A cell, and its centre in lon/lat where the map is georeferenced.
struct Place {
  Cell cell;
  std::optional<LonLat> lonlat;
};

// Field mode has no ground truth: what is known, from the GP.
struct FieldStepMetrics {
  int readings = 0;  // in the GP after the step
  double mean_std = 0.0, max_std = 0.0;
};

// One recorded step, without its maps.
struct MissionStep {
  StepRecord record;
  std::optional<FieldStepMetrics> field;  // field mode: replaces the record's metrics
};

// A vehicle's reading as the API shows it: who, when, where (snapped to a cell, and in
// lon/lat when reported so) and what it measured, in the mission's unit.
struct ReadingView {
  std::string vehicle;
  double time = 0.0;
  Cell cell;
  std::optional<LonLat> where;
  double value = 0.0;
};

struct AgentView {
  int index = 0;
  double sd = 0.0;
  Cell position;
  double distance = 0.0, distance_left = 0.0;
  bool active = false;
  double last_reward = 0.0;
  int collisions = 0;
  struct Field {
    std::string name;
    bool retired = false;
    Place where;
    std::optional<ReadingView> last_reading;
    int joined_at = 0;  // the step it joined the mission at (0: it started it)
  };
  std::optional<Field> field;
};

// A field mission's next waypoints, one per vehicle, for one state of the mission.
// One move of a route: the action and the cell it leads to.
struct RouteMove {
  int action = 0;
  Place to;
};
struct VehicleWaypoint {
  std::string name;
  int index = 0;
  bool active = false, retired = false;
  Place position;
  double distance = 0.0, budget_left = 0.0;
  std::optional<int> action;
  std::optional<Place> waypoint;  // none: the vehicle is done
  // The next `horizon` moves, the first to `waypoint` (fewer when the budget ends first).
  std::vector<RouteMove> route;
};
struct FieldPlan {
  std::string mission;
  int t = 0;
  int revision = 0;
  bool done = false;
  double budget = 0.0;
  int horizon = 1;  // moves planned ahead
  std::vector<VehicleWaypoint> vehicles;
};

struct MissionView {
  std::string id;
  std::string mode;       // simulation, field
  std::string spec_json;  // the spec as the mission keeps it
  MissionState state = MissionState::kReady;
  // Why it is where it is, in words: FINISHED (budget spent, the collision limit, every
  // vehicle retired), FAILED (its last run's failure), READY after a stopped run.
  std::string reason;
  // FINISHED: budget, collision_limit or retired; READY after a stop: stopped; else empty.
  std::string ended;
  int t = 0;
  bool done = false;
  std::string map_name;
  int map_rows = 0, map_cols = 0;
  double budget = 0.0;
  std::vector<AgentView> agents;
  MissionStep last;  // its metrics are the mission's
  struct Field {
    std::vector<std::string> vehicle_names;
    int readings = 0;
    int revision = 0;
    std::optional<FieldPlan> plan;  // answered for the mission as it is now, if asked for
  };
  std::optional<Field> field;
};

// A row of the missions list: never the uploaded map itself (a link to the mission); what
// the runs table shows, sorts and filters by.
struct MissionSummary {
  std::string id;
  double created = 0.0;
  std::string spec_json;  // the stored spec, an uploaded map replaced by its name
  MissionState state = MissionState::kReady;
  int64_t t = 0;
  RunLabels labels;
  std::string mode, planner, map, policy;
  std::optional<double> rmse, peak;             // after its last step (simulations)
  std::optional<double> first_step, last_step;  // when they were taken (epoch seconds)
};

// How each reading of a batch fared.
struct ReadingOutcome {
  int index = 0;
  std::string status;  // accepted, duplicate, refused
  std::string reason;  // refused: why
};
struct ReadingsReport {
  int accepted = 0, duplicates = 0, refused = 0;
  std::vector<ReadingOutcome> items;
  int t = 0;
  int revision = 0;
  bool done = false;
};

}  // namespace lakewatch
