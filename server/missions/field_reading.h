// FieldReading: one report of a vehicle on real water -- where it was (lon/lat, or a cell
// of the map's grid), what it measured and when -- checked against the mission's map and
// fleet. A field mission is built from these and nothing else (no ground truth).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api/mission_types.h"
#include "core/cell.h"
#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

// The unit the vehicles measure in and the span the GP's [0, 1] covers:
//   normalized = (value - low) / (high - low)
// (the default is the GP's own scale: normalized contamination in [0, 1]).
struct ValueRange {
  double low = 0.0, high = 1.0;
  std::string unit;  // e.g. "mg/L"; empty: normalized
  double Normalize(double v) const { return (v - low) / (high - low); }
  bool is_default() const { return low == 0.0 && high == 1.0 && unit.empty(); }
};

struct FieldReading {
  int vehicle = -1;             // index among the mission's vehicles
  double time = 0.0;            // the vehicle's clock in seconds; (vehicle, time) names it
  Cell cell;                    // where it was, snapped to the map's grid
  std::optional<LonLat> where;  // as reported, when reported in lon/lat
  double value = 0.0;           // as measured, in the mission's ValueRange
};

// One batch item {"vehicle": name, "lon", "lat" | "cell": [row, col], "value", "time"};
// refuses what is malformed, off the map, on land or from no vehicle of the mission,
// naming the reason.
Result<FieldReading> ParseFieldReading(const nlohmann::json& item, const GridMap& map,
                                       const std::vector<std::string>& vehicle_names,
                                       const ValueRange& range = {});

// The reading as the API shows it, `vehicle_name` its vehicle's.
ReadingView ViewOf(const FieldReading& reading, const std::string& vehicle_name);

// The stored form (ParseFieldReading reads it back to the same reading).
nlohmann::json ToJson(const FieldReading& reading, const std::vector<std::string>& vehicle_names);

}  // namespace lakewatch
