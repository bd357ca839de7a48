#include "core/geo_polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/map_json.h"

namespace lakewatch {

namespace {

using nlohmann::json;

Status ParseRing(const json& j, const std::string& where, Ring& ring) {
  if (!j.is_array() || j.size() < 4)
    return Status::InvalidArgument(where + ": a linear ring needs at least 4 positions");
  for (size_t i = 0; i < j.size(); ++i) {
    const json& p = j[i];
    if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
      return Status::InvalidArgument(where + "[" + std::to_string(i) + "]: expected [lon, lat]");
    const double lon = p[0].get<double>(), lat = p[1].get<double>();
    if (!std::isfinite(lon) || !std::isfinite(lat) || lon < -180 || lon > 180 || lat < -90 ||
        lat > 90)
      return Status::InvalidArgument(where + "[" + std::to_string(i) + "]: not a lon/lat position");
    ring.push_back({lon, lat});
  }
  return Status::Ok();
}

Status ParsePolygon(const json& coords, const std::string& where, GeoPolygon& polygon) {
  if (!coords.is_array() || coords.empty())
    return Status::InvalidArgument(where + ": a Polygon needs at least one ring");
  Status st = ParseRing(coords[0], where + "[0]", polygon.outer);
  if (!st.ok()) return st;
  for (size_t i = 1; i < coords.size(); ++i) {
    Ring hole;
    st = ParseRing(coords[i], where + "[" + std::to_string(i) + "]", hole);
    if (!st.ok()) return st;
    polygon.holes.push_back(std::move(hole));
  }
  return Status::Ok();
}

Status ParseGeometry(const json& g, const std::string& where, std::vector<GeoPolygon>& out) {
  if (!g.is_object() || !g.contains("type") || !g["type"].is_string())
    return Status::InvalidArgument(where + ": expected a GeoJSON geometry with a \"type\"");
  const std::string type = g["type"];
  if (!g.contains("coordinates"))
    return Status::InvalidArgument(where + ": " + type + " without \"coordinates\"");
  const json& coords = g["coordinates"];
  if (type == "Polygon") {
    GeoPolygon p;
    Status st = ParsePolygon(coords, where + ".coordinates", p);
    if (!st.ok()) return st;
    out.push_back(std::move(p));
    return Status::Ok();
  }
  if (type == "MultiPolygon") {
    if (!coords.is_array())
      return Status::InvalidArgument(where + ".coordinates: expected an array");
    for (size_t i = 0; i < coords.size(); ++i) {
      GeoPolygon p;
      Status st = ParsePolygon(coords[i], where + ".coordinates[" + std::to_string(i) + "]", p);
      if (!st.ok()) return st;
      out.push_back(std::move(p));
    }
    return Status::Ok();
  }
  return Status::InvalidArgument(where + ": geometry type " + type +
                                 " is not a Polygon or MultiPolygon");
}

void ToGridRing(const Ring& ring, const GeoReference& geo, std::vector<double>& xs,
                std::vector<double>& ys) {
  xs.resize(ring.size());
  ys.resize(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) geo.ToGrid(ring[i], xs[i], ys[i]);
}

}  // namespace

Result<std::vector<GeoPolygon>> ParseGeoJsonPolygons(const json& j, const std::string& what) {
  std::vector<GeoPolygon> polygons;
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    return Status::InvalidArgument(what + ": not a GeoJSON object (no \"type\")");
  const std::string type = j["type"];
  Status st = Status::Ok();
  if (type == "FeatureCollection") {
    if (!j.contains("features") || !j["features"].is_array())
      return Status::InvalidArgument(what + ": FeatureCollection without \"features\"");
    for (size_t i = 0; i < j["features"].size() && st.ok(); ++i) {
      const json& f = j["features"][i];
      const std::string where = what + ": features[" + std::to_string(i) + "]";
      if (!f.is_object() || !f.contains("geometry"))
        return Status::InvalidArgument(where + ": a Feature needs a \"geometry\"");
      st = ParseGeometry(f["geometry"], where + ".geometry", polygons);
    }
  } else if (type == "Feature") {
    if (!j.contains("geometry"))
      return Status::InvalidArgument(what + ": Feature without \"geometry\"");
    st = ParseGeometry(j["geometry"], what + ": geometry", polygons);
  } else {
    st = ParseGeometry(j, what, polygons);
  }
  if (!st.ok()) return st;
  if (polygons.empty()) return Status::InvalidArgument(what + ": no Polygon or MultiPolygon found");
  return polygons;
}

bool PointInRing(double x, double y, const std::vector<double>& xs, const std::vector<double>& ys) {
  // Crossing number: count edges that straddle the horizontal line through y
  // and cross it to the right of x.
  bool inside = false;
  const size_t n = xs.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    if ((ys[i] > y) != (ys[j] > y)) {
      const double x_cross = xs[j] + (y - ys[j]) * (xs[i] - xs[j]) / (ys[i] - ys[j]);
      if (x < x_cross) inside = !inside;
    }
  }
  return inside;
}

std::vector<uint8_t> Rasterize(const std::vector<GeoPolygon>& polygons, const GeoReference& geo,
                               int rows, int cols) {
  std::vector<uint8_t> water(static_cast<size_t>(rows) * cols, 0);
  std::vector<double> xs, ys;
  for (const GeoPolygon& polygon : polygons) {
    std::vector<uint8_t> inside(water.size(), 0);
    ToGridRing(polygon.outer, geo, xs, ys);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) inside[r * cols + c] = PointInRing(c + 0.5, r + 0.5, xs, ys);
    for (const Ring& hole : polygon.holes) {
      ToGridRing(hole, geo, xs, ys);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
          if (PointInRing(c + 0.5, r + 0.5, xs, ys)) inside[r * cols + c] = 0;
    }
    for (size_t i = 0; i < water.size(); ++i) water[i] |= inside[i];
  }
  return water;
}

void FrameAround(const std::vector<GeoPolygon>& polygons, double cell_size_m, int margin_cells,
                 GeoReference& geo, int& rows, int& cols) {
  double min_lon = std::numeric_limits<double>::infinity(), max_lon = -min_lon;
  double min_lat = min_lon, max_lat = -min_lon;
  for (const GeoPolygon& p : polygons)
    for (const LonLat& q : p.outer) {
      min_lon = std::min(min_lon, q.lon), max_lon = std::max(max_lon, q.lon);
      min_lat = std::min(min_lat, q.lat), max_lat = std::max(max_lat, q.lat);
    }
  GeoReference corner{min_lon, max_lat, cell_size_m};
  double x_max, y_max;
  corner.ToGrid({max_lon, min_lat}, x_max, y_max);
  // Shift the origin margin cells to the north-west.
  geo = corner;
  const LonLat origin = corner.FromGrid(-margin_cells, -margin_cells);
  geo.origin_lon = origin.lon;
  geo.origin_lat = origin.lat;
  // A tolerance keeps an outline that ends exactly on a cell edge from gaining a column.
  cols = static_cast<int>(std::ceil(x_max - 1e-6)) + 2 * margin_cells;
  rows = static_cast<int>(std::ceil(y_max - 1e-6)) + 2 * margin_cells;
}

}  // namespace lakewatch
