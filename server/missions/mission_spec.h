// What a client asks for when it creates a mission (POST /api/v1/missions), typed and
// bounded, and its codec: ParseMissionSpec reads the request body, ToJson writes it back
// (the store keeps it so that a restarted server re-creates the mission).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/cell.h"
#include "core/geo_polygon.h"
#include "core/status.h"
#include "missions/field_reading.h"

namespace lakewatch {

// A vehicle of a field mission: its name (what readings name), sensor SD and start.
struct FieldVehicle {
  std::string name;
  double sd = 0.0;
  std::optional<Cell> start_cell;      // given as a cell ...
  std::optional<LonLat> start_lonlat;  // ... or in lon/lat (snapped on creation)
};

// What a client may ask for (POST /api/v1/missions); bounded so that no request can
// make the server allocate without limit.
struct MissionSpec {
  std::string mode = "simulation";  // or "field"
  std::string map = "ypacarai";     // a built-in map ...
  nlohmann::json map_upload;        // ... or the map itself: {"geojson", "cell_size_m"} or
                                    // {"grid", "georeference"} (null: none)
  std::string planner = "random";
  std::vector<double> sds = {0.007, 0.020, 0.056, 0.091};  // simulation: one per agent
  std::vector<FieldVehicle> vehicles;                      // field: the fleet
  ValueRange value_range;        // field: the readings' unit and span (vehicles' SDs in it too)
  std::optional<double> budget;  // distance budget in cells (else config fleet.budget)
  uint64_t seed = 0;
  uint64_t episode = 0;
  std::string policy;    // ddqn: a bundled policy's name; empty: the default one
  double epsilon = 0.0;  // ddqn: probability of a random fleet step
  nlohmann::json config =
      nlohmann::json::object();  // environment overrides (configs/environment.json keys)
  std::string submission_id;     // optional, for safe retries

  bool field() const { return mode == "field"; }
};

inline constexpr int kMaxAgents = 16;
// The most moves a field plan's route looks ahead (GET .../next?horizon=H).
inline constexpr int kMaxRouteHorizon = 1000;
inline constexpr int kMaxReadingsPerBatch = 10000;
// A mission keeps every step's maps (3 floats a cell) for the inspector: its steps are
// capped so that they fit in this much memory (at least 100, at most 50 000 steps). A
// simulation's budget is refused beyond what those steps can travel; a field mission
// refuses the readings beyond them.
inline constexpr double kMissionStepMemoryBytes = 256.0 * 1024 * 1024;
// The most steps a mission on a map of `cells` cells keeps.
inline size_t MaxMissionSteps(size_t cells) {
  const double steps = kMissionStepMemoryBytes / (3.0 * sizeof(float) * static_cast<double>(cells));
  return static_cast<size_t>(steps < 100.0 ? 100.0 : steps > 50000.0 ? 50000.0 : steps);
}

// Strict: unknown keys, wrong types and out-of-range values are refused, naming the key.
Result<MissionSpec> ParseMissionSpec(const nlohmann::json& body);
nlohmann::json ToJson(const MissionSpec& spec);
// One vehicle {name, sd, start}; `at` prefixes the keys its errors name ("vehicles[2].",
// or "" for a body that is the vehicle).
Result<FieldVehicle> ParseFieldVehicle(const nlohmann::json& vehicle, const std::string& at);
nlohmann::json ToJson(const FieldVehicle& vehicle);

}  // namespace lakewatch
