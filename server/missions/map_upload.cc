#include "missions/map_upload.h"

#include <cmath>
#include <set>

#include "core/geo_polygon.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/map_json.h"
#include "core/map_library.h"

namespace lakewatch {

using nlohmann::json;

Status CheckMapUpload(const json& m) {
  LW_RETURN_IF_ERROR(JsonReader(m, "map").OnlyKeys(
      {"name", "geojson", "cell_size_m", "grid", "georeference", "title", "deployment_cells"}));
  if (m.contains("geojson") == m.contains("grid"))
    return Status::InvalidArgument(
        "map: give either \"geojson\" (an outline) or \"grid\" (0/1 rows)");
  if (m.contains("geojson") && !m["geojson"].is_object())
    return Status::InvalidArgument("map.geojson: expected a GeoJSON object");
  if (m.contains("cell_size_m") &&
      (!m["cell_size_m"].is_number() ||
       !(m["cell_size_m"].get<double>() >= 1.0 && m["cell_size_m"].get<double>() <= 100000.0)))
    return Status::InvalidArgument("map.cell_size_m: expected metres in [1, 100000]");
  if (m.contains("grid") && !m["grid"].is_string() && !m["grid"].is_array())
    return Status::InvalidArgument("map.grid: expected CSV text or an array of 0/1 rows");
  return Status::Ok();
}

Result<GridMap> LoadMapUpload(const json& m, const std::string& name) {
  Result<GridMap> map = Status::InvalidArgument("map: nothing to load");
  try {
    if (m.contains("geojson")) {
      // The grid's size is known before rasterizing: refuse a huge one first.
      Result<std::vector<GeoPolygon>> polygons = ParseGeoJsonPolygons(m["geojson"], "map.geojson");
      if (!polygons.ok()) return polygons.status();
      GeoReference frame;
      int rows = 0, cols = 0;
      FrameAround(polygons.value(), m.value("cell_size_m", 250.0), 2, frame, rows, cols);
      if (static_cast<double>(rows) * cols > kMaxUploadedCells)
        return Status::InvalidArgument(
            "map: the outline at " + std::to_string(m.value("cell_size_m", 250.0)) + " m makes " +
            std::to_string(rows) + " x " + std::to_string(cols) + " cells, more than " +
            std::to_string(kMaxUploadedCells) + ": use a coarser cell_size_m");
      map =
          ParseGeoJsonMap(m["geojson"].dump(), name, "map.geojson", m.value("cell_size_m", 250.0));
    } else {
      std::string text;
      if (m["grid"].is_string()) {
        text = m["grid"].get<std::string>();
      } else {
        for (const json& row : m["grid"]) {
          if (!row.is_array())
            return Status::InvalidArgument("map.grid: every row must be an array of 0/1");
          for (size_t c = 0; c < row.size(); ++c) {
            // Compared before narrowing: 4294967297 is not 1.
            if (!row[c].is_number_integer() || row[c].get<int64_t>() < 0 ||
                row[c].get<int64_t>() > 1)
              return Status::InvalidArgument("map.grid: cells must be 0 or 1");
            text += (c ? "," : "") + std::to_string(row[c].get<int>());
          }
          text += "\n";
        }
      }
      map = ParseGridText(text, name, "map.grid");
      if (map.ok() && m.contains("georeference")) {
        const json& g = m["georeference"];
        GeoReference geo;
        if (!g.is_object() || !g.contains("origin_lon") || !g.contains("origin_lat") ||
            !g["origin_lon"].is_number() || !g["origin_lat"].is_number())
          return Status::InvalidArgument(
              "map.georeference: expected {origin_lon, origin_lat, cell_size_m}");
        geo.origin_lon = g["origin_lon"].get<double>();
        geo.origin_lat = g["origin_lat"].get<double>();
        geo.cell_size_m = g.value("cell_size_m", m.value("cell_size_m", 250.0));
        if (!(geo.cell_size_m >= 1.0) || std::abs(geo.origin_lat) > 89.0 ||
            std::abs(geo.origin_lon) > 180.0)
          return Status::InvalidArgument("map.georeference: origin or cell size out of range");
        map.value().set_geo(geo);
      }
    }
  } catch (const json::exception& e) {
    return Status::InvalidArgument(std::string("map: ") + e.what());
  }
  if (!map.ok()) return map.status();
  if (m.contains("title") && m["title"].is_string()) map.value().set_title(m["title"]);
  if (m.contains("deployment_cells")) {
    std::vector<Cell> cells;
    const json& d = m["deployment_cells"];
    if (!d.is_array())
      return Status::InvalidArgument("map.deployment_cells: expected [[row, col], ...]");
    for (const json& c : d) {
      const std::optional<Cell> cell = JsonCell(c);
      if (!cell) return Status::InvalidArgument("map.deployment_cells: expected [[row, col], ...]");
      cells.push_back(*cell);
    }
    map.value().set_deployment_cells(cells);
  }
  if (map.value().size() > kMaxUploadedCells)
    return Status::InvalidArgument("map: " + std::to_string(map.value().rows()) + " x " +
                                   std::to_string(map.value().cols()) + " cells is more than " +
                                   std::to_string(kMaxUploadedCells));
  const int water = static_cast<int>(map.value().water_cells().size());
  if (water == 0) return Status::InvalidArgument("map: the uploaded map has no water cell");
  if (water > kMaxUploadedWaterCells)
    return Status::InvalidArgument("map: " + std::to_string(water) + " water cells is more than " +
                                   std::to_string(kMaxUploadedWaterCells) +
                                   " (the GP predicts on each one): use a coarser cell_size_m");
  return map;
}

}  // namespace lakewatch
