#include "missions/mission.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/action.h"
#include "core/config_json.h"
#include "core/episode_record_json.h"
#include "core/json_file.h"
#include "core/map_library.h"

namespace lakewatch {

using nlohmann::json;

Result<Mission::PlacedVehicle> Mission::PlaceVehicle(const FieldVehicle& v, const GridMap& map,
                                                     const ValueRange& range,
                                                     const FleetConfig& fleet,
                                                     const std::string& at) {
  std::optional<Cell> cell = v.start_cell;
  if (v.start_lonlat) {
    if (!map.geo())
      return Status::InvalidArgument(at + "start: map " + map.name() +
                                     " has no georeference: give the start cell");
    cell = map.CellAt(*v.start_lonlat);
    if (!cell)
      return Status::InvalidArgument(at + "start: (lon, lat) is outside map " + map.name());
  }
  if (!map.IsWater(*cell))
    return Status::InvalidArgument(at + "start: cell (" + std::to_string(cell->row) + ", " +
                                   std::to_string(cell->col) + ") is not water on map " +
                                   map.name());
  // The GP works on [0, 1]: the SD in the readings' unit, over the range's span.
  const double sd = v.sd / (range.high - range.low);
  if (!(sd <= 1.0)) {
    std::ostringstream msg;
    msg << at << "sd: " << v.sd << " is more than the value range's span ("
        << range.high - range.low << ")";
    return Status::InvalidArgument(msg.str());
  }
  if (sd < fleet.sd_min || sd > fleet.sd_max) {  // where K(SD) is defined
    std::ostringstream msg;
    msg << at << "sd: " << sd << " is outside [" << fleet.sd_min << ", " << fleet.sd_max << "]"
        << (range.is_default() ? "" : " (the SD over the value range's span)");
    return Status::InvalidArgument(msg.str());
  }
  return PlacedVehicle{*cell, sd};
}

Result<std::unique_ptr<Mission>> Mission::Create(const std::string& id, const MissionSpec& spec,
                                                 const MissionPlannerMaker& make_planner,
                                                 bool keep_without_planner) {
  EnvironmentConfig config;
  // A field mission keeps every reading (a boat logs many in a cell): its readings are
  // fused by precision unless its config says otherwise (docs/field-mode.md).
  if (spec.field()) config.gp.sample_rule = SampleRule::kPrecision;
  Status st = ApplyJson(spec.config, config);
  if (!st.ok()) return Status::InvalidArgument("config." + st.message());
  config.map = spec.map;
  config.seed = spec.seed;
  config.fleet.sensor_sds = spec.sds;
  config.fleet.random_sds = false;
  if (spec.budget) config.fleet.budget = *spec.budget;
  Result<GridMap> loaded = spec.map_upload.is_null() ? LoadBuiltinMap(spec.map)
                                                     : LoadMapUpload(spec.map_upload, spec.map);
  // An upload's errors name their key under "map."; a built-in name's do not.
  if (!loaded.ok())
    return spec.map_upload.is_null() ? loaded.status().WithContext("map") : loaded.status();
  GridMap map = loaded.take();
  if (!spec.field()) {
    // Each step moves a vehicle movement_length cells: the budget's steps must fit.
    const size_t steps = MaxMissionSteps(map.size());
    const double most = static_cast<double>(steps) * config.fleet.movement_length;
    if (config.fleet.budget > most) {
      std::ostringstream msg;
      msg << "budget: " << config.fleet.budget << " cells is over the " << most
          << " that fit on map " << map.name() << " (a mission keeps at most " << steps
          << " steps with their maps)";
      return Status::InvalidArgument(msg.str());
    }
  }
  std::unique_ptr<Mission> m(new Mission());
  if (spec.field()) {
    // The vehicles start where the operator says; the planner's moves always pass the
    // full safe-action mask (no boat is ever sent onto land or onto another's cell).
    config.fleet.sensor_sds.clear();
    config.fleet.deployment_cells.clear();
    for (size_t i = 0; i < spec.vehicles.size(); ++i) {
      const FieldVehicle& v = spec.vehicles[i];
      Result<PlacedVehicle> placed = PlaceVehicle(v, map, spec.value_range, config.fleet,
                                                  "vehicles[" + std::to_string(i) + "].");
      if (!placed.ok()) return placed.status();
      config.fleet.sensor_sds.push_back(placed.value().sd);
      config.fleet.deployment_cells.push_back(placed.value().cell);
      m->vehicle_names_.push_back(v.name);
    }
    config.fleet.deployment = Deployment::kAssigned;
    config.fleet.full_action_mask = true;
  }
  Result<Scenario> scenario = Scenario::Create(config, std::move(map));
  if (!scenario.ok()) return scenario.status();
  m->id_ = id;
  m->spec_ = spec;
  m->scenario_ = std::make_unique<Scenario>(scenario.take());
  Result<std::unique_ptr<Planner>> planner =
      make_planner(spec, m->scenario_->config(), m->scenario_->map());
  if (planner.ok()) {
    m->planner_ = planner.take();
  } else if (keep_without_planner) {
    m->planner_missing_ = "its planner cannot be made any more (" + planner.message() +
                          "): its history is kept, it cannot step on";
  } else {
    return Status::InvalidArgument("planner: " + planner.message());
  }
  if (spec.field()) {
    const size_t n = spec.vehicles.size();
    m->max_steps_ = MaxMissionSteps(m->scenario_->map().size());
    m->pending_.assign(n, std::nullopt);
    m->last_reading_.assign(n, std::nullopt);
    m->retired_.assign(n, false);
    m->joined_at_.assign(n, 0);
    Mission* self = m.get();
    m->episode_ =
        std::make_unique<Episode>(*m->scenario_, spec.episode,
                                  [self](int agent, const Cell&) { return self->pending_[agent]; });
  } else {
    m->episode_ = std::make_unique<Episode>(*m->scenario_, spec.episode);
  }
  if (m->planner_) m->planner_->Reset(*m->episode_);
  m->record_ = BeginRecord(*m->episode_, m->planner_ ? m->planner_->name() : spec.planner,
                           /*with_maps=*/true);
  if (spec.field()) {
    m->record_.ground_truth.clear();  // the drawn field is no lake's: never shown
    m->readings_per_step_.push_back(0);
  }
  // The scenario's ground truth and the episode's maps, a few doubles a cell, and step 0.
  m->memory_bytes_ = m->scenario_->map().size() * 6 * sizeof(double);
  for (const StepRecord& step : m->record_.steps) m->CountStepMemory(step);
  return m;
}

Status Mission::StepLocked() {
  if (spec_.field())
    return Status::InvalidArgument(
        "a field mission moves with its vehicles' readings, not by steps");
  if (episode_->done()) return Status::InvalidArgument("the mission is finished");
  if (!planner_) return Status::InvalidArgument(planner_missing_);
  return ReplayActionsLocked(planner_->Act(*episode_));
}

Status Mission::ReplayActionsLocked(const std::vector<int>& actions) {
  if (spec_.field() || episode_->done() || actions.size() != episode_->agents().size())
    return Status::InvalidArgument("the recorded step does not apply");
  episode_->Step(actions);
  record_.steps.push_back(CaptureStep(*episode_, /*with_maps=*/true));
  CountStepMemory(record_.steps.back());
  if (episode_->done()) FinishRecord(*episode_, record_);
  return Status::Ok();
}

void Mission::CountStepMemory(const StepRecord& step) {
  // The three maps, and the step's per-vehicle vectors and bookkeeping.
  memory_bytes_ +=
      (step.mean.capacity() + step.stddev.capacity() + step.knowledge.capacity()) * sizeof(float) +
      step.positions.size() * 64 + sizeof(StepRecord);
}

MissionStep Mission::RecordedStepLocked(int t) const {
  MissionStep step;
  step.record = WithoutMaps(record_.steps.at(t));
  if (spec_.field()) step.field = FieldMetricsLocked(t);
  return step;
}

// Field mode has no ground truth: what can be said is how much is known, from the GP.
FieldStepMetrics Mission::FieldMetricsLocked(int t) const {
  const StepRecord& s = record_.steps.at(t);
  double sum = 0.0, worst = 0.0;
  for (int i : map().water_indices()) {
    sum += s.stddev[i];
    worst = std::max(worst, static_cast<double>(s.stddev[i]));
  }
  return {readings_per_step_.at(t), sum / static_cast<double>(map().water_indices().size()), worst};
}

MissionView Mission::State() const {
  auto guard = read_lock();
  MissionView v;
  v.budget = scenario_->config().fleet.budget;
  for (size_t i = 0; i < episode_->agents().size(); ++i) {
    const AgentState& a = episode_->agents()[i];
    AgentView& agent = v.agents.emplace_back();
    agent.index = static_cast<int>(i);
    agent.sd = a.sd;
    agent.position = a.position;
    agent.distance = a.distance;
    agent.distance_left = std::max(0.0, v.budget - a.distance);
    agent.active = a.active;
    agent.last_reward = a.acted_last ? a.last_reward : 0.0;
    agent.collisions = a.collisions;
    if (spec_.field()) {
      std::optional<ReadingView> last;
      if (const std::optional<FieldReading>& r = last_reading_[i])
        last = ViewOf(*r, vehicle_names_[i]);
      agent.field = AgentView::Field{vehicle_names_[i], static_cast<bool>(retired_[i]),
                                     PlaceOf(a.position), last, joined_at_[i]};
    }
  }
  v.id = id_;
  v.mode = spec_.mode;
  v.spec_json = ToJson(spec_).dump();
  v.state = episode_->done() ? MissionState::kFinished : MissionState::kReady;
  v.t = record_.steps.back().t;
  v.done = episode_->done();
  if (!v.done && !planner_missing_.empty()) {
    v.ended = "planner_gone";
    v.reason = planner_missing_;
  }
  if (v.done) {
    const FleetConfig& fleet = scenario_->config().fleet;
    if (episode_->total_collisions() > fleet.max_collisions) {
      v.ended = "collision_limit";
      v.reason = "ended on its collision limit: " + std::to_string(episode_->total_collisions()) +
                 " blocked moves, more than the " + std::to_string(fleet.max_collisions) +
                 " allowed";
    } else if (spec_.field() &&
               std::all_of(retired_.begin(), retired_.end(), [](bool r) { return r; })) {
      v.ended = "retired";
      v.reason = "every vehicle was retired";
    } else {
      v.ended = "budget";
      std::ostringstream budget;
      budget << fleet.budget;
      v.reason = "every vehicle spent its budget of " + budget.str() + " cells";
    }
  }
  v.map_name = map().name();
  v.map_rows = map().rows();
  v.map_cols = map().cols();
  v.last = RecordedStepLocked(last_step_locked());
  if (spec_.field()) {
    // The plan answered for the mission as it is now, if one was asked for (reading the
    // state never plans: GET .../next does).
    const bool current = plan_ && plan_->revision == revision_;
    v.field = MissionView::Field{vehicle_names_, static_cast<int>(readings_.size()), revision_,
                                 current ? plan_ : std::nullopt};
  }
  return v;
}

Place Mission::PlaceOf(const Cell& c) const { return {c, map().CellCenter(c)}; }

std::vector<MissionStep> Mission::Steps(int from, int to) const {
  auto guard = read_lock();
  std::vector<MissionStep> out;
  const int last = last_step_locked();
  for (int t = std::max(0, from); t <= std::min(to, last); ++t)
    out.push_back(RecordedStepLocked(t));
  return out;
}

Result<EpisodeFrame> Mission::Frame(int t, const FrameRequest& request) const {
  auto guard = read_lock();
  if (t < 0 || t > last_step_locked())
    return Status::NotFound("step " + std::to_string(t) + " is outside [0, " +
                            std::to_string(last_step_locked()) + "]");
  FrameSource source(map(), record_, t);
  source.uncertainty_scale = scenario_->config().gp.uncertainty_scale;
  source.influence_radius = scenario_->config().fleet.influence_radius;
  if (spec_.field()) {
    source.readings = readings_per_step_.at(t);
    if (t == last_step_locked() && plan_ && plan_->revision == revision_)
      for (const VehicleWaypoint& v : plan_->vehicles)
        source.waypoints.push_back(v.waypoint ? std::optional<Cell>(v.waypoint->cell)
                                              : std::nullopt);
  }
  return BuildFrame(source, request);
}

std::optional<std::string> Mission::FrameVersion(int t) const {
  auto guard = read_lock();
  if (t < 0 || t > last_step_locked()) return std::nullopt;
  if (!spec_.field() || t < last_step_locked()) return "";
  return "r" + std::to_string(revision_) + (plan_ && plan_->revision == revision_ ? "p" : "");
}

}  // namespace lakewatch
