// A mission on the server: one episode of one planner, created from a typed spec, kept
// whole (every step's GP maps) so that any step can be drawn or exported.
//  - simulation mode: advanced step by step or run to its end on a simulated lake;
//    a pure function of the spec, so a restarted server replays its recorded steps.
//  - field mode: no ground truth; the vehicles report readings (FieldReading), each batch
//    folds into fleet steps (Episode::StepTo), and the planner answers the next waypoints
//    (Plan). A pure function of the spec and its event log (readings, plans, retirements),
//    so a restarted server replays the log.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "api/mission_types.h"
#include "core/episode.h"
#include "core/episode_record.h"
#include "core/scenario.h"
#include "missions/field_reading.h"
#include "missions/map_upload.h"
#include "missions/mission_spec.h"
#include "planners/planner.h"
#include "render/episode_frame.h"

namespace lakewatch {

// How one reading of a batch fared.
struct ReadingVerdict {
  enum Kind { kAccepted, kDuplicate, kRefused } kind = kAccepted;
  std::string reason;  // why it was refused
};

// Makes the planner a spec names (the heuristics, or "ddqn" with its policy).
using MissionPlannerMaker = std::function<Result<std::unique_ptr<Planner>>(
    const MissionSpec&, const EnvironmentConfig&, const GridMap&)>;

class Mission {
 public:
  // keep_without_planner: a stored mission whose planner cannot be made any more (its
  // policy deleted) is made anyway, to show its history: it cannot step or plan on
  // (planner_missing() says why) and is rebuilt from its recorded actions.
  static Result<std::unique_ptr<Mission>> Create(const std::string& id, const MissionSpec& spec,
                                                 const MissionPlannerMaker& make_planner,
                                                 bool keep_without_planner = false);
  const std::string& planner_missing() const { return planner_missing_; }  // "": it has one
  // One recorded step again, by the actions it took (a mission whose planner is gone).
  Status ReplayActionsLocked(const std::vector<int>& actions);

  const std::string& id() const { return id_; }
  const MissionSpec& spec() const { return spec_; }
  const GridMap& map() const { return scenario_->map(); }

  // Everything below locks the mission; `lock()` lets a caller hold it across calls
  // (the WebSocket hub sends the backlog and subscribes under it).
  std::unique_lock<std::mutex> lock() const { return std::unique_lock<std::mutex>(mutex_); }
  // The same for a read, which goes ahead of a run's next step: a run stepping back to back
  // lets the reads queued on the lock through first (waiting_readers), so that no read waits
  // much longer than one step.
  std::unique_lock<std::mutex> read_lock() const {
    ++waiting_readers_;
    std::unique_lock<std::mutex> guard(mutex_);
    --waiting_readers_;
    return guard;
  }
  int waiting_readers() const { return waiting_readers_; }
  // About how much memory the mission holds (its steps' maps are most of it), for the
  // service to drop idle missions beyond its budget; read without the lock.
  size_t memory_bytes() const { return memory_bytes_; }

  // Set (under the lock) when a change could not be saved: the service forgets this object
  // and rebuilds the mission from the database on its next use; whatever was read from
  // this object since may be ahead of the database and is read again.
  void MarkStale() { stale_ = true; }
  bool stale() const { return stale_; }

  // One fleet step; refused when the mission is done. Needs the lock held.
  Status StepLocked();
  bool done_locked() const { return episode_->done(); }
  int last_step_locked() const { return static_cast<int>(record_.steps.size()) - 1; }
  // Step t (0 = the start), without maps.
  MissionStep RecordedStepLocked(int t) const;

  // The mission as it is: state READY or FINISHED, agents, the last step's metrics.
  MissionView State() const;
  // Every step from `from` to `to` (without maps): per-step metrics, positions, rewards.
  std::vector<MissionStep> Steps(int from, int to) const;
  // Step t drawn as `request` asks, from the record as it is (no copy of the episode):
  // a field mission's last step with the plan answered for it, if any.
  Result<EpisodeFrame> Frame(int t, const FrameRequest& request) const;
  // What a frame of step t depends on besides the step: "" once it can no longer change
  // (every recorded step of a simulated mission, a field mission's steps before its last),
  // else the mission's revision and whether its plan is drawn (a field mission's last step);
  // nullopt for a step not recorded.
  std::optional<std::string> FrameVersion(int t) const;
  // Trajectories as a GeoJSON FeatureCollection (one LineString per vehicle, lon/lat).
  Result<nlohmann::json> TrajectoriesGeoJson() const;
  // A QGroundControl .plan: one vehicle's waypoints in lon/lat (simulation: its path;
  // field: its next waypoint, from the current plan).
  Result<nlohmann::json> QGroundControlPlan(int vehicle) const;
  Result<nlohmann::json> QGroundControlPlanLocked(int vehicle) const;  // field: after PlanLocked
  // The lake as QGroundControl's geoFence: its outline's polygons as inclusion fences, their
  // holes (islands) as exclusion ones; none for a lake given as a grid.
  nlohmann::json GeoFence() const;
  // The name a vehicle's files go by: a field vehicle's own, else "agent-K".
  std::string VehicleFileName(int vehicle) const;
  // The map at step t (-1: the last) as GeoJSON cells (Polygons) with the GP's mean and
  // std: what a GIS opens.
  Result<nlohmann::json> MapCellsGeoJson(int t) const;

  // ---- field mode (each needs the lock held; refused in simulation mode) ----
  const std::vector<std::string>& vehicle_names() const { return vehicle_names_; }
  int num_vehicles() const { return static_cast<int>(record_.sds.size()); }  // joined ones too
  // Judges each item (ParseFieldReading, duplicates, stale times, vehicles done) and folds
  // the accepted ones into the episode: the k-th reading of each vehicle in the batch
  // (by time) makes the batch's k-th fleet step. `accepted` gets them, in batch order.
  std::vector<ReadingVerdict> AddReadingsLocked(const std::vector<nlohmann::json>& items,
                                                std::vector<FieldReading>* accepted);
  // Folds readings accepted before (a replay after a restart).
  void ReplayReadingsLocked(const std::vector<FieldReading>& accepted);
  // The next waypoint of each active vehicle, from the planner with the safe-action mask;
  // computed once per state of the mission (`*computed` says whether it was now). With a
  // horizon H > 1, each vehicle's route of H moves: the planner rolled forward on a copy
  // of the mission (its own state untouched), the GP's mean standing in for the readings
  // to come, every move through the same safe-action mask.
  // `*routed`: the route was drawn now (a new plan, or another horizon).
  FieldPlan PlanLocked(bool* computed, int horizon = 1, bool* routed = nullptr);
  // The plan answered for the mission as it is now, if any.
  Result<FieldPlan> LastPlanLocked() const {
    if (!plan_ || plan_->revision != revision_) return Status::NotFound("no plan yet");
    return *plan_;
  }
  Status RetireLocked(int vehicle);
  // A vehicle joins the fleet where the mission is now (step t): it reports and is planned
  // from then on; its steps before t have no entry for it (joined_at() says from when).
  // Refused, naming the key ("vehicle.name", "vehicle.start", ...), when its name is
  // taken, its start is not free water, or the mission is finished.
  Status AddVehicleLocked(const FieldVehicle& vehicle);
  // The step each vehicle joined at (0: it started the mission).
  const std::vector<int>& joined_at() const { return joined_at_; }
  int revision_locked() const { return revision_; }
  // Every accepted reading so far, in arrival order.
  const std::vector<FieldReading>& readings_locked() const { return readings_; }

 private:
  Mission() = default;
  // A field vehicle's start cell and its SD on the GP's [0, 1] scale; errors name `at`'s keys.
  struct PlacedVehicle {
    Cell cell;
    double sd = 0.0;
  };
  static Result<PlacedVehicle> PlaceVehicle(const FieldVehicle& v, const GridMap& map,
                                            const ValueRange& range, const FleetConfig& fleet,
                                            const std::string& at);
  void FoldLocked(const std::vector<FieldReading>& readings, std::vector<ReadingVerdict>* verdicts,
                  const std::vector<int>& item_of_reading, std::vector<FieldReading>* accepted);
  void RecordStepLocked(bool replace_start);
  // plan_'s routes for `horizon` moves, from planned_from_ and plan_actions_.
  void RouteLocked(int horizon);
  FieldStepMetrics FieldMetricsLocked(int t) const;
  Place PlaceOf(const Cell& c) const;

  std::string id_;
  MissionSpec spec_;
  std::unique_ptr<Scenario> scenario_;
  std::unique_ptr<Episode> episode_;
  std::unique_ptr<Planner> planner_;  // null when planner_missing_ says why
  std::string planner_missing_;
  EpisodeRecord record_;
  mutable std::mutex mutex_;
  std::atomic<bool> stale_{false};
  mutable std::atomic<int> waiting_readers_{0};
  std::atomic<size_t> memory_bytes_{0};
  void CountStepMemory(const StepRecord& step);

  // Field mode.
  std::vector<std::string> vehicle_names_;
  std::vector<std::optional<ReportedReading>> pending_;  // the readings the episode takes next
  std::vector<FieldReading> readings_;
  std::set<std::pair<int, double>> seen_;  // (vehicle, time) of every accepted reading
  std::vector<std::optional<FieldReading>> last_reading_;  // per vehicle
  std::vector<bool> retired_;
  std::vector<int> joined_at_;
  std::vector<int> readings_per_step_;  // readings in the GP after each recorded step
  size_t max_steps_ = 0;                // MaxMissionSteps of the map
  int readings_folded_ = 0;
  int revision_ = 0;               // bumped by every change of the episode
  std::optional<FieldPlan> plan_;  // for revision plan_->revision
  // The planner as it was right after it answered plan_, and its answer: where routes
  // start from, whatever horizon is asked.
  std::unique_ptr<Planner> planned_from_;
  std::vector<int> plan_actions_;
};

}  // namespace lakewatch
