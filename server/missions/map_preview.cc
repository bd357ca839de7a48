#include "missions/map_preview.h"

#include "core/json_reader.h"
#include "core/map_json.h"
#include "missions/map_upload.h"

namespace lakewatch {

using nlohmann::json;

namespace {

std::string CellText(const Cell& c) {
  return "(" + std::to_string(c.row) + ", " + std::to_string(c.col) + ")";
}

}  // namespace

Result<MapPreview> PreviewMap(const json& body, const std::vector<GridMap>& builtin) {
  if (!body.is_object()) return Status::InvalidArgument("body: expected an object {map, points}");
  LW_RETURN_IF_ERROR(JsonReader(body, "").OnlyKeys({"map", "points"}));
  if (!body.contains("map"))
    return Status::InvalidArgument("map: a built-in map's name or an upload");
  std::optional<GridMap> map;
  if (body["map"].is_string()) {
    for (const GridMap& m : builtin)
      if (m.name() == body["map"].get<std::string>()) map = m;
    if (!map)
      return Status::NotFound("map: no built-in map \"" + body["map"].get<std::string>() + "\"");
  } else {
    Status shape = CheckMapUpload(body["map"]);
    if (!shape.ok()) return Status::InvalidArgument("map." + shape.message());
    // Named as a mission names its upload.
    Result<GridMap> loaded =
        LoadMapUpload(body["map"], body["map"].value("name", std::string("uploaded")));
    if (!loaded.ok()) return Status::InvalidArgument("map: " + loaded.message());
    map = loaded.take();
  }
  MapPreview preview{*map, {}};
  if (!body.contains("points")) return preview;
  const json& points = body["points"];
  if (!points.is_array() || points.size() > 64)
    return Status::InvalidArgument("points: expected at most 64 [lon, lat] pairs");
  for (size_t k = 0; k < points.size(); ++k) {
    const json& p = points[k];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return Status::InvalidArgument("points[" + std::to_string(k) + "]: expected [lon, lat]");
    LocatedPoint located;
    located.clicked = {p[0].get<double>(), p[1].get<double>()};
    if (!preview.map.geo()) {
      located.problem = "map " + preview.map.name() + " has no georeference";
    } else if (const std::optional<Cell> cell = preview.map.CellAt(located.clicked); !cell) {
      located.problem = "off the map: the point is outside map " + preview.map.name();
    } else {
      located.cell = *cell;
      located.water = preview.map.IsWater(*cell);
      located.centre = preview.map.CellCenter(*cell);
      if (!located.water)
        located.problem = "on land: cell " + CellText(*cell) + " is not water; click on the lake";
    }
    preview.points.push_back(located);
  }
  return preview;
}

json ToJson(const MapPreview& preview) {
  const GridMap& map = preview.map;
  json features = json::array();
  if (map.geo())
    for (const Cell& c : map.water_cells()) {
      json ring = json::array();
      for (const LonLat& p : map.geo()->CellSquare(c)) ring.push_back({p.lon, p.lat});
      features.push_back({{"type", "Feature"},
                          {"properties", {{"row", c.row}, {"col", c.col}}},
                          {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
    }
  json points = json::array();
  for (const LocatedPoint& p : preview.points) {
    json j = {{"clicked", {p.clicked.lon, p.clicked.lat}}, {"water", p.water}};
    if (p.cell) j["cell"] = {p.cell->row, p.cell->col};
    if (p.centre) j["centre"] = {p.centre->lon, p.centre->lat};
    if (!p.problem.empty()) j["problem"] = p.problem;
    points.push_back(j);
  }
  json answer = MapSummaryJson(map);
  answer["points"] = points;
  answer["cells"] = {{"type", "FeatureCollection"}, {"features", features}};
  return answer;
}

}  // namespace lakewatch
