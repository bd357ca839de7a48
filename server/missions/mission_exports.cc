// A mission's exports: its map cells and trajectories as GeoJSON, a vehicle's route as a
// QGroundControl .plan.
#include "core/json_file.h"
#include "core/map_json.h"
#include "core/map_library.h"
#include "missions/mission.h"

namespace lakewatch {

using nlohmann::json;

Result<json> Mission::MapCellsGeoJson(int t) const {
  auto guard = read_lock();
  if (!map().geo()) return Status::InvalidArgument("map " + map().name() + " has no georeference");
  if (t < 0) t = last_step_locked();
  if (t > last_step_locked())
    return Status::InvalidArgument("step " + std::to_string(t) + " is outside [0, " +
                                   std::to_string(last_step_locked()) + "]");
  const StepRecord& s = record_.steps[t];
  const GeoReference& geo = *map().geo();
  json features = json::array();
  for (const Cell& c : map().water_cells()) {
    json ring = json::array();
    for (const LonLat& p : geo.CellSquare(c)) ring.push_back({p.lon, p.lat});
    const int i = map().index(c);
    json properties = {{"row", c.row},
                       {"col", c.col},
                       {"mean", static_cast<double>(s.mean[i])},
                       {"std", static_cast<double>(s.stddev[i])}};
    const ValueRange& range = spec_.value_range;
    if (!range.is_default()) {  // also in the readings' unit
      properties["mean_value"] = range.low + s.mean[i] * (range.high - range.low);
      properties["std_value"] = s.stddev[i] * (range.high - range.low);
      properties["unit"] = range.unit;
    }
    features.push_back({{"type", "Feature"},
                        {"properties", properties},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
  }
  // The whole grid's corners, for a client placing the layer as one image (cell (r, c) is
  // pixel (r, c); the grid is equirectangular: lon and lat are linear in col and row).
  const LonLat north_west = geo.FromGrid(0, 0),
               south_east = geo.FromGrid(map().cols(), map().rows());
  const json grid = {{"rows", map().rows()},
                     {"cols", map().cols()},
                     {"north_west", {north_west.lon, north_west.lat}},
                     {"south_east", {south_east.lon, south_east.lat}}};
  return json{
      {"type", "FeatureCollection"},
      {"properties", {{"mission", id_}, {"step", t}, {"map", map().name()}, {"grid", grid}}},
      {"features", features}};
}

Result<json> Mission::TrajectoriesGeoJson() const {
  auto guard = read_lock();
  if (!map().geo()) return Status::InvalidArgument("map " + map().name() + " has no georeference");
  json features = json::array();
  for (size_t a = 0; a < record_.sds.size(); ++a) {
    // A field vehicle that joined later has no place in the steps before it joined.
    const int from = spec_.field() ? joined_at_[a] : 0;
    json coords = json::array();
    for (size_t t = from; t < record_.steps.size(); ++t) {
      const LonLat p = *map().CellCenter(record_.steps[t].positions[a]);
      coords.push_back({p.lon, p.lat});
    }
    features.push_back(
        {{"type", "Feature"},
         {"properties",
          {{"vehicle", a},
           {"name", spec_.field() ? vehicle_names_[a] : "agent " + std::to_string(a)},
           {"sd", record_.sds[a]},
           {"from_step", from},
           {"mission", id_}}},
         {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}});
  }
  return json{{"type", "FeatureCollection"}, {"features", features}};
}

json Mission::GeoFence() const {
  json polygons = json::array();
  json outline;
  if (spec_.map_upload.is_object() && spec_.map_upload.contains("geojson")) {
    outline = spec_.map_upload["geojson"];
  } else if (spec_.map_upload.is_null()) {
    // A built-in map is an outline file of maps/.
    Result<json> file = ReadJsonFile(MapsDirectory() + "/" + spec_.map + ".geojson", "map");
    if (file.ok()) outline = file.take();
  }
  if (outline.is_null())
    return {{"version", 2}, {"circles", json::array()}, {"polygons", polygons}};
  Result<std::vector<GeoPolygon>> read = ParseGeoJsonPolygons(outline, "map");
  // QGroundControl's vertices are [lat, lon], the ring not closed.
  auto fence = [](const Ring& ring, bool inclusion) {
    json vertices = json::array();
    const size_t n = ring.size() > 1 && ring.front().lon == ring.back().lon &&
                             ring.front().lat == ring.back().lat
                         ? ring.size() - 1
                         : ring.size();
    for (size_t k = 0; k < n; ++k) vertices.push_back({ring[k].lat, ring[k].lon});
    return json{{"inclusion", inclusion}, {"polygon", vertices}, {"version", 1}};
  };
  if (read.ok())
    for (const GeoPolygon& p : read.value()) {
      polygons.push_back(fence(p.outer, true));
      for (const Ring& hole : p.holes) polygons.push_back(fence(hole, false));
    }
  return {{"version", 2}, {"circles", json::array()}, {"polygons", polygons}};
}

std::string Mission::VehicleFileName(int vehicle) const {
  if (spec_.field() && vehicle >= 0 && vehicle < static_cast<int>(vehicle_names_.size()))
    return vehicle_names_[vehicle];
  return "agent-" + std::to_string(vehicle);
}

Result<json> Mission::QGroundControlPlan(int vehicle) const {
  auto guard = read_lock();
  return QGroundControlPlanLocked(vehicle);
}

Result<json> Mission::QGroundControlPlanLocked(int vehicle) const {
  if (!map().geo()) return Status::InvalidArgument("map " + map().name() + " has no georeference");
  if (vehicle < 0 || vehicle >= static_cast<int>(record_.sds.size()))
    return Status::InvalidArgument("vehicle: " + std::to_string(vehicle) + " is outside [0, " +
                                   std::to_string(record_.sds.size() - 1) + "]");
  // MAV_CMD_NAV_WAYPOINT (16) items in MAV_FRAME_GLOBAL_RELATIVE_ALT (3), altitude 0 on the
  // water; the vehicle is a MAV_TYPE_SURFACE_BOAT (11) on ArduPilot (firmware type 3).
  json items = json::array();
  int id = 1;
  auto waypoint = [&](const LonLat& p) {
    items.push_back({{"type", "SimpleItem"},
                     {"command", 16},
                     {"frame", 3},
                     {"autoContinue", true},
                     {"doJumpId", id++},
                     {"params", {0, 0, 0, nullptr, p.lat, p.lon, 0}}});
  };
  // Simulation: the path from its start; field: from where the vehicle is now to its next
  // waypoint (a vehicle that joined later is in no step before it joined).
  const LonLat home = *map().CellCenter(spec_.field() ? episode_->agents()[vehicle].position
                                                      : record_.steps.front().positions[vehicle]);
  if (spec_.field()) {
    if (!plan_ || plan_->revision != revision_)
      return Status::InvalidArgument("no plan for the mission as it is now: GET .../next first");
    const VehicleWaypoint& planned = plan_->vehicles.at(vehicle);
    if (!planned.waypoint || !planned.waypoint->lonlat || planned.route.empty())
      return Status::InvalidArgument("vehicle " + vehicle_names_[vehicle] +
                                     " has no next waypoint (" +
                                     (retired_[vehicle] ? "retired" : "done") + ")");
    // The whole route asked for (GET .../next?horizon=H, or the plan's own horizon).
    for (const RouteMove& move : planned.route) waypoint(*move.to.lonlat);
  } else {
    for (size_t k = 1; k < record_.steps.size(); ++k) {
      const StepRecord& s = record_.steps[k];
      if (s.actions[vehicle] < 0) continue;  // did not move in this step
      waypoint(*map().CellCenter(s.positions[vehicle]));
    }
  }
  return json{{"fileType", "Plan"},
              {"version", 1},
              {"groundStation", "Lakewatch"},
              {"mission",
               {{"version", 2},
                {"firmwareType", 3},
                {"vehicleType", 11},
                {"cruiseSpeed", 2},
                {"hoverSpeed", 0},
                {"plannedHomePosition", {home.lat, home.lon, 0}},
                {"items", items}}},
              {"geoFence", GeoFence()},
              {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
}

}  // namespace lakewatch
