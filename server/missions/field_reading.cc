#include "missions/field_reading.h"

#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

#include "api/api_json.h"
#include "core/json_file.h"
#include "core/json_reader.h"

namespace lakewatch {

using nlohmann::json;

namespace {

std::string Number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// A finite number under `key`, or the reason it is not one.
Result<double> FiniteNumber(const json& item, const char* key) {
  if (!item.contains(key)) return Status::InvalidArgument(std::string(key) + ": missing");
  const json& v = item[key];
  if (v.is_string() && (v == "NaN" || v == "nan" || v == "Infinity" || v == "-Infinity"))
    return Status::InvalidArgument(std::string(key) + ": " + v.get<std::string>() +
                                   " is not a finite number");
  if (!v.is_number()) return Status::InvalidArgument(std::string(key) + ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) return Status::InvalidArgument(std::string(key) + ": not a finite number");
  return d;
}

}  // namespace

Result<FieldReading> ParseFieldReading(const json& item, const GridMap& map,
                                       const std::vector<std::string>& vehicle_names,
                                       const ValueRange& range) {
  if (!item.is_object())
    return Status::InvalidArgument("expected an object {vehicle, lon, lat, value, time}");
  LW_RETURN_IF_ERROR(
      JsonReader(item, "").OnlyKeys({"vehicle", "lon", "lat", "cell", "value", "time"}));
  FieldReading r;
  if (!item.contains("vehicle") || !item["vehicle"].is_string())
    return Status::InvalidArgument("vehicle: expected the vehicle's name");
  const std::string name = item["vehicle"].get<std::string>();
  for (size_t i = 0; i < vehicle_names.size(); ++i)
    if (vehicle_names[i] == name) r.vehicle = static_cast<int>(i);
  if (r.vehicle < 0)
    return Status::InvalidArgument("vehicle: no vehicle \"" + name + "\" in this mission");

  Result<double> time = FiniteNumber(item, "time");
  if (!time.ok()) return time.status();
  // Seconds of the vehicle's clock, from the mission's start or the epoch: never before 0
  // nor more than a day past the server's clock (1e308 would lock the vehicle out for good,
  // every later reading being "older").
  const double latest =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() +
      86400.0;
  if (time.value() < 0.0 || time.value() > latest)
    return Status::InvalidArgument("time: " + Number(time.value()) +
                                   " is outside [0, now + 1 day] (seconds of the vehicle's clock)");
  r.time = time.value();
  Result<double> value = FiniteNumber(item, "value");
  if (!value.ok()) return value.status();
  r.value = value.value();
  if (r.value < range.low || r.value > range.high)
    return Status::InvalidArgument("value: " + Number(r.value) + " is outside [" +
                                   Number(range.low) + ", " + Number(range.high) + "]" +
                                   (range.unit.empty()
                                        ? " (readings are normalized contamination)"
                                        : " " + range.unit + " (the mission's value_range)"));

  const bool has_lonlat = item.contains("lon") || item.contains("lat");
  std::optional<Cell> from_lonlat;
  if (has_lonlat) {
    Result<double> lon = FiniteNumber(item, "lon");
    if (!lon.ok()) return lon.status();
    Result<double> lat = FiniteNumber(item, "lat");
    if (!lat.ok()) return lat.status();
    if (lon.value() < -180.0 || lon.value() > 180.0 || lat.value() < -90.0 || lat.value() > 90.0)
      return Status::InvalidArgument("lon/lat: (" + Number(lon.value()) + ", " +
                                     Number(lat.value()) + ") is not a position on Earth");
    if (!map.geo())
      return Status::InvalidArgument("lon/lat: map " + map.name() +
                                     " has no georeference: report the cell [row, col]");
    r.where = LonLat{lon.value(), lat.value()};
    from_lonlat = map.CellAt(*r.where);
    if (!from_lonlat)
      return Status::InvalidArgument("off the map: (" + Number(lon.value()) + ", " +
                                     Number(lat.value()) + ") is outside map " + map.name());
    r.cell = *from_lonlat;
  }
  if (item.contains("cell")) {
    const std::optional<Cell> parsed = JsonCell(item["cell"]);
    if (!parsed)
      return Status::InvalidArgument("cell: expected [row, col] of two integers within the map");
    const Cell cell = *parsed;
    if (!map.InBounds(cell))
      return Status::InvalidArgument("off the map: cell (" + std::to_string(cell.row) + ", " +
                                     std::to_string(cell.col) + ") is outside the " +
                                     std::to_string(map.rows()) + " x " +
                                     std::to_string(map.cols()) + " grid");
    if (from_lonlat && !(*from_lonlat == cell))
      return Status::InvalidArgument("cell: (" + std::to_string(cell.row) + ", " +
                                     std::to_string(cell.col) + ") is not the cell of lon/lat (" +
                                     std::to_string(from_lonlat->row) + ", " +
                                     std::to_string(from_lonlat->col) + ")");
    r.cell = cell;
  } else if (!has_lonlat) {
    return Status::InvalidArgument("position: give lon and lat, or cell [row, col]");
  }
  if (!map.IsWater(r.cell))
    return Status::InvalidArgument("on land: cell (" + std::to_string(r.cell.row) + ", " +
                                   std::to_string(r.cell.col) + ") is not water");
  return r;
}

ReadingView ViewOf(const FieldReading& r, const std::string& vehicle_name) {
  return ReadingView{vehicle_name, r.time, r.cell, r.where, r.value};
}

json ToJson(const FieldReading& r, const std::vector<std::string>& vehicle_names) {
  // Stored as the API shows a reading: the one encoder of both.
  return ToJson(ViewOf(r, vehicle_names.at(r.vehicle)));
}

}  // namespace lakewatch
