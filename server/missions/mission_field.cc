// A field mission's event log: readings folded into fleet steps, plans, retirements.
#include <algorithm>
#include <cmath>

#include "core/action.h"
#include "missions/mission.h"

namespace lakewatch {

using nlohmann::json;

void Mission::RecordStepLocked(bool replace_start) {
  StepRecord step = CaptureStep(*episode_, /*with_maps=*/true);
  if (replace_start) {
    record_.steps[0] = std::move(step);
    readings_per_step_[0] = readings_folded_;
  } else {
    record_.steps.push_back(std::move(step));
    readings_per_step_.push_back(readings_folded_);
    CountStepMemory(record_.steps.back());
  }
  if (episode_->done()) FinishRecord(*episode_, record_);
}

std::vector<ReadingVerdict> Mission::AddReadingsLocked(const std::vector<json>& items,
                                                       std::vector<FieldReading>* accepted) {
  LW_CHECK(spec_.field());
  std::vector<ReadingVerdict> verdicts(items.size());
  std::vector<FieldReading> valid;
  std::vector<int> item_of;
  std::set<std::pair<int, double>> in_batch;
  for (size_t k = 0; k < items.size(); ++k) {
    ReadingVerdict& v = verdicts[k];
    Result<FieldReading> r = ParseFieldReading(items[k], map(), vehicle_names_, spec_.value_range);
    if (!r.ok()) {
      v = {ReadingVerdict::kRefused, r.message()};
      continue;
    }
    const FieldReading& reading = r.value();
    const std::pair<int, double> key{reading.vehicle, reading.time};
    if (seen_.count(key) || !in_batch.insert(key).second) {
      v.kind = ReadingVerdict::kDuplicate;  // the same (vehicle, time): taken once
      continue;
    }
    const std::optional<FieldReading>& last = last_reading_[reading.vehicle];
    if (last && reading.time < last->time) {
      v = {ReadingVerdict::kRefused, "time: " + std::to_string(reading.time) +
                                         " is before vehicle " + vehicle_names_[reading.vehicle] +
                                         "'s last reading (" + std::to_string(last->time) +
                                         "): readings of a vehicle come in time order"};
      continue;
    }
    valid.push_back(reading);
    item_of.push_back(static_cast<int>(k));
  }
  FoldLocked(valid, &verdicts, item_of, accepted);
  return verdicts;
}

void Mission::ReplayReadingsLocked(const std::vector<FieldReading>& accepted) {
  std::vector<int> item_of(accepted.size());
  for (size_t k = 0; k < accepted.size(); ++k) item_of[k] = static_cast<int>(k);
  FoldLocked(accepted, nullptr, item_of, nullptr);
}

// The k-th reading (by time) of each vehicle in the batch makes the batch's k-th fleet
// step: the vehicles that report in it move to their reported cells (Episode::StepTo), the
// silent ones stay and take no reading. A vehicle's readings in a row at one cell (a boat
// that sampled several times before moving on) are one step, with their mean as its
// reading and their count, so that it weighs as all of them (SD² / count). Before the first step, a
// vehicle's first reading at its start cell is its start reading (Episode::AddStartReadings), as in
// simulation.
void Mission::FoldLocked(const std::vector<FieldReading>& readings,
                         std::vector<ReadingVerdict>* verdicts, const std::vector<int>& item_of,
                         std::vector<FieldReading>* accepted) {
  const int n = static_cast<int>(vehicle_names_.size());
  // Each vehicle's readings by time, in runs at one cell.
  std::vector<std::vector<std::vector<int>>> runs_of(n);
  {
    std::vector<std::vector<int>> of_vehicle(n);
    for (size_t k = 0; k < readings.size(); ++k)
      of_vehicle[readings[k].vehicle].push_back(static_cast<int>(k));
    for (int v = 0; v < n; ++v) {
      std::vector<int>& ks = of_vehicle[v];
      std::stable_sort(ks.begin(), ks.end(),
                       [&](int a, int b) { return readings[a].time < readings[b].time; });
      for (int k : ks) {
        if (runs_of[v].empty() || !(readings[runs_of[v].back().back()].cell == readings[k].cell))
          runs_of[v].emplace_back();
        runs_of[v].back().push_back(k);
      }
    }
  }
  size_t layers = 0;
  for (const auto& runs : runs_of) layers = std::max(layers, runs.size());
  std::vector<bool> taken(readings.size(), false);
  for (size_t layer = 0; layer < layers; ++layer) {
    if (record_.steps.size() >= max_steps_) {
      // Full: what is left is refused, never half taken (a replay never gets here).
      for (int v = 0; v < n && verdicts; ++v)
        for (size_t run = layer; run < runs_of[v].size(); ++run)
          for (int k : runs_of[v][run])
            (*verdicts)[item_of[k]] = {ReadingVerdict::kRefused,
                                       "the mission holds its most steps (" +
                                           std::to_string(max_steps_) +
                                           "): start a new mission to go on"};
      break;
    }
    std::vector<int> starters;
    std::vector<std::optional<Cell>> moves(n);
    bool any_move = false;
    for (int v = 0; v < n; ++v) {
      if (layer >= runs_of[v].size()) continue;
      const std::vector<int>& run = runs_of[v][layer];
      const FieldReading& r = readings[run.back()];
      const AgentState& agent = episode_->agents()[v];
      if (!agent.active) {
        for (int k : run)
          if (verdicts)
            (*verdicts)[item_of[k]] = {
                ReadingVerdict::kRefused,
                "vehicle " + vehicle_names_[v] +
                    (retired_[v] ? " is retired" : " has spent its budget: its mission is over")};
        continue;
      }
      if (episode_->t() == 0 && !last_reading_[v] && r.cell == agent.position) {
        starters.push_back(v);
      } else {
        moves[v] = r.cell;
        any_move = true;
      }
      double sum = 0.0;
      for (int k : run) {
        sum += spec_.value_range.Normalize(readings[k].value);
        seen_.insert({readings[k].vehicle, readings[k].time});
        taken[k] = true;
      }
      pending_[v] =
          ReportedReading{sum / static_cast<double>(run.size()), static_cast<int>(run.size())};
      last_reading_[v] = r;
      readings_folded_ += static_cast<int>(run.size());
    }
    if (!starters.empty()) {
      episode_->AddStartReadings(starters);
      RecordStepLocked(/*replace_start=*/true);
      ++revision_;
    }
    if (any_move) {
      episode_->StepTo(moves);
      RecordStepLocked(/*replace_start=*/false);
      ++revision_;
    }
    pending_.assign(n, std::nullopt);
  }
  for (size_t k = 0; k < readings.size(); ++k)
    if (taken[k]) {
      readings_.push_back(readings[k]);
      if (accepted) accepted->push_back(readings[k]);
    }
}

FieldPlan Mission::PlanLocked(bool* computed, int horizon, bool* routed) {
  LW_CHECK(spec_.field());
  *computed = false;
  if (routed) *routed = false;
  if (!plan_ || plan_->revision != revision_) {
    *computed = true;
    const EnvironmentConfig& cfg = scenario_->config();
    const std::vector<int> actions =
        episode_->done() ? std::vector<int>(vehicle_names_.size(), -1) : planner_->Act(*episode_);
    FieldPlan plan{id_, episode_->t(), revision_, episode_->done(), cfg.fleet.budget, 1, {}};
    for (size_t i = 0; i < vehicle_names_.size(); ++i) {
      const AgentState& a = episode_->agents()[i];
      VehicleWaypoint& v = plan.vehicles.emplace_back();
      v.name = vehicle_names_[i];
      v.index = static_cast<int>(i);
      v.active = a.active;
      v.retired = retired_[i];
      v.position = PlaceOf(a.position);
      v.distance = a.distance;
      v.budget_left = std::max(0.0, cfg.fleet.budget - a.distance);
      if (a.active && actions[i] >= 0) {
        // The planner's move passed the full safe-action mask (Create sets it), so the
        // destination is water; a fleet boxed in holds position.
        const Cell to = ActionDestination(a.position, actions[i], cfg.fleet.movement_length);
        v.action = actions[i];
        v.waypoint = PlaceOf(map().IsWater(to) ? to : a.position);
      }
    }
    plan_ = plan;
    planned_from_ = planner_->Clone();
    plan_actions_ = actions;
    plan_->horizon = 0;  // routes not drawn yet
  }
  if (plan_->horizon != horizon) {
    RouteLocked(horizon);
    if (routed) *routed = true;
  }
  return *plan_;
}

void Mission::RouteLocked(int horizon) {
  plan_->horizon = horizon;
  for (VehicleWaypoint& v : plan_->vehicles) {
    v.route.clear();
    if (v.action && v.waypoint) v.route.push_back({*v.action, *v.waypoint});
  }
  if (horizon <= 1 || episode_->done()) return;
  // A copy of the mission as it is, rolled forward: each move the planner answers on it
  // is taken (StepTo), and the reading at its cell is the GP's mean there now.
  Episode ahead = *episode_;
  const GridMap& grid = map();
  const Episode* view = &ahead;
  ahead.set_readings([view, &grid](int, const Cell& c) -> std::optional<ReportedReading> {
    return ReportedReading{view->mean_map()[grid.index(c)]};
  });
  std::unique_ptr<Planner> planner = planned_from_->Clone();
  const int step = scenario_->config().fleet.movement_length;
  std::vector<int> actions = plan_actions_;
  for (int h = 0; h < horizon; ++h) {
    if (h > 0) {
      if (ahead.done()) break;
      actions = planner->Act(ahead);
    }
    std::vector<std::optional<Cell>> cells(vehicle_names_.size());
    bool moved = false;
    for (size_t i = 0; i < cells.size(); ++i) {
      const AgentState& a = ahead.agents()[i];
      if (!a.active || actions[i] < 0) continue;
      const Cell to = ActionDestination(a.position, actions[i], step);
      if (!grid.IsWater(to)) continue;  // boxed in: holds position
      cells[i] = to;
      moved = true;
      if (h > 0) plan_->vehicles[i].route.push_back({actions[i], PlaceOf(to)});
    }
    if (!moved) break;
    ahead.StepTo(cells);
  }
}

Status Mission::AddVehicleLocked(const FieldVehicle& vehicle) {
  LW_CHECK(spec_.field());
  const std::string at = "vehicle.";
  if (episode_->done())
    return Status::Conflict("the mission is finished: start a new one to go on with this vehicle");
  if (vehicle_names_.size() >= static_cast<size_t>(kMaxAgents))
    return Status::Conflict("the mission has " + std::to_string(vehicle_names_.size()) +
                            " vehicles, the most a mission takes");
  if (std::find(vehicle_names_.begin(), vehicle_names_.end(), vehicle.name) != vehicle_names_.end())
    return Status::Conflict(at + "name: the mission has a vehicle \"" + vehicle.name +
                            "\" already");
  Result<PlacedVehicle> placed =
      PlaceVehicle(vehicle, map(), spec_.value_range, scenario_->config().fleet, at);
  if (!placed.ok()) return placed.status();
  const Cell cell = placed.value().cell;
  for (size_t i = 0; i < vehicle_names_.size(); ++i)
    if (episode_->agents()[i].active && episode_->agents()[i].position == cell)
      return Status::Conflict(at + "start: cell (" + std::to_string(cell.row) + ", " +
                              std::to_string(cell.col) + ") is where vehicle " + vehicle_names_[i] +
                              " is");
  episode_->AddAgent(cell, placed.value().sd);
  if (planner_) planner_->AgentJoined(*episode_);
  vehicle_names_.push_back(vehicle.name);
  pending_.push_back(std::nullopt);
  last_reading_.push_back(std::nullopt);
  retired_.push_back(false);
  joined_at_.push_back(episode_->t());
  record_.sds.push_back(placed.value().sd);
  // The step the fleet is at, again, with the vehicle at its start: its path starts there.
  record_.steps.back() = CaptureStep(*episode_, /*with_maps=*/true);
  ++revision_;
  return Status::Ok();
}

Status Mission::RetireLocked(int vehicle) {
  LW_CHECK(spec_.field());
  if (vehicle < 0 || vehicle >= static_cast<int>(vehicle_names_.size()))
    return Status::InvalidArgument("no such vehicle");
  if (retired_[vehicle])
    return Status::InvalidArgument("vehicle " + vehicle_names_[vehicle] + " is retired");
  if (!episode_->agents()[vehicle].active)
    return Status::InvalidArgument("vehicle " + vehicle_names_[vehicle] + " has spent its budget");
  episode_->Retire(vehicle);
  retired_[vehicle] = true;
  ++revision_;
  if (episode_->done()) FinishRecord(*episode_, record_);
  return Status::Ok();
}

}  // namespace lakewatch
