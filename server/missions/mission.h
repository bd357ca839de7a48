// A mission on the server: one episode of one planner, created from a typed spec,
// advanced step by step or run to its end, kept whole (every step's GP maps) so that
// any step can be drawn or exported. Everything about it is a pure function of the
// spec, so a restarted server rebuilds a mission by replaying its recorded steps.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/episode_record.h"
#include "core/scenario.h"
#include "planners/planner.h"

namespace lakewatch {

// What a client may ask for (POST /api/v1/missions); bounded so that no request can
// make the server allocate without limit.
struct MissionSpec {
  std::string map = "ypacarai";  // a built-in map
  std::string planner = "random";
  std::vector<double> sds = {0.007, 0.020, 0.056, 0.091};  // one per agent
  uint64_t seed = 0;
  uint64_t episode = 0;
  std::string policy;    // ddqn: a bundled policy's name; empty: the default one
  double epsilon = 0.0;  // ddqn: probability of a random fleet step
  nlohmann::json config =
      nlohmann::json::object();  // environment overrides (configs/environment.json keys)
  std::string submission_id;     // optional, for safe retries
};

inline constexpr int kMaxAgents = 16;

// Strict: unknown keys, wrong types and out-of-range values are refused, naming the key.
Result<MissionSpec> ParseMissionSpec(const nlohmann::json& body);
nlohmann::json ToJson(const MissionSpec& spec);

// Makes the planner a spec names (the heuristics, or "ddqn" with its policy).
using MissionPlannerMaker = std::function<Result<std::unique_ptr<Planner>>(
    const MissionSpec&, const EnvironmentConfig&, const GridMap&)>;

class Mission {
 public:
  static Result<std::unique_ptr<Mission>> Create(const std::string& id, const MissionSpec& spec,
                                                 const MissionPlannerMaker& make_planner);

  const std::string& id() const { return id_; }
  const MissionSpec& spec() const { return spec_; }
  const GridMap& map() const { return scenario_->map(); }

  // Everything below locks the mission; `lock()` lets a caller hold it across calls
  // (the WebSocket hub sends the backlog and subscribes under it).
  std::unique_lock<std::mutex> lock() const { return std::unique_lock<std::mutex>(mutex_); }

  // One fleet step; refused when the mission is done. Needs the lock held.
  Status StepLocked();
  bool done_locked() const { return episode_->done(); }
  int last_step_locked() const { return static_cast<int>(record_.steps.size()) - 1; }
  // Step t (0 = the start) as JSON, without maps.
  nlohmann::json StepJsonLocked(int t) const;

  // {"id", "spec", "state": "READY"|"FINISHED", "t", "done", "agents": [...], "metrics"}.
  nlohmann::json State() const;
  // Every step from `from` (without maps): per-step metrics, positions, rewards.
  nlohmann::json Steps(int from, int to) const;
  // The episode record up to step `t`, maps on step t only: what FrameFromEpisode draws.
  Result<nlohmann::json> FrameSource(int t) const;
  // Trajectories as a GeoJSON FeatureCollection (one LineString per vehicle, lon/lat).
  Result<nlohmann::json> TrajectoriesGeoJson() const;
  // A QGroundControl .plan: one vehicle's waypoints in lon/lat.
  Result<nlohmann::json> QGroundControlPlan(int vehicle) const;

 private:
  Mission() = default;
  std::string id_;
  MissionSpec spec_;
  std::unique_ptr<Scenario> scenario_;
  std::unique_ptr<Episode> episode_;
  std::unique_ptr<Planner> planner_;
  EpisodeRecord record_;
  mutable std::mutex mutex_;
};

}  // namespace lakewatch
