#include "core/map_library.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/geo_polygon.h"
#include "core/json_file.h"
#include "core/lake_generator.h"
#include "core/map_json.h"

#ifndef LAKEWATCH_DEFAULT_MAPS_DIR
#define LAKEWATCH_DEFAULT_MAPS_DIR "maps"
#endif

namespace lakewatch {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Maps larger than this are refused: a typo in a cell size must not allocate gigabytes.
constexpr int64_t kMaxCells = 4'000'000;

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot open map file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string StemOf(const std::string& path) { return fs::path(path).stem().string(); }

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Status CheckDeploymentCells(const GridMap& map, const std::string& what) {
  for (size_t i = 0; i < map.deployment_cells().size(); ++i) {
    const Cell& c = map.deployment_cells()[i];
    if (!map.IsWater(c))
      return Status::InvalidArgument(what + ": deployment cell " + std::to_string(i) + " (" +
                                     std::to_string(c.row) + ", " + std::to_string(c.col) +
                                     ") is not a water cell");
  }
  return Status::Ok();
}

}  // namespace

std::string MapsDirectory() {
  if (const char* env = std::getenv("LAKEWATCH_MAPS_DIR"); env && *env) return env;
  return LAKEWATCH_DEFAULT_MAPS_DIR;
}

std::vector<std::string> BuiltinMapNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(MapsDirectory(), ec)) {
    if (entry.path().extension() == ".geojson") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<GridMap> LoadBuiltinMap(const std::string& name) {
  const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (!plain) return Status::InvalidArgument("map \"" + name + "\": not a built-in map name");
  if (IsGeneratedLakeName(name)) return GeneratedLakeByName(name);
  const std::string path = MapsDirectory() + "/" + name + ".geojson";
  if (!fs::exists(path)) {
    std::string known;
    for (const std::string& n : BuiltinMapNames()) known += (known.empty() ? "" : ", ") + n;
    return Status::InvalidArgument(
        "map \"" + name + "\": no such built-in map (known: " +
        (known.empty() ? "none in " + MapsDirectory() : known) +
        "; generated lakes: lake-SEED, holdout-pond, holdout-reservoir, holdout-arms)");
  }
  Result<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseGeoJsonMap(text.value(), name, path);
}

Result<GridMap> LoadMapFile(const std::string& path, double cell_size_m) {
  Result<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  const std::string ext = LowerExtension(path);
  if (ext == ".csv" || ext == ".txt") return ParseGridText(text.value(), StemOf(path), path);
  if (ext == ".pgm") return ParsePgm(text.value(), StemOf(path), path);
  if (ext == ".geojson" || ext == ".json")
    return ParseGeoJsonMap(text.value(), StemOf(path), path, cell_size_m);
  return Status::InvalidArgument(path + ": unknown map format \"" + ext +
                                 "\" (expected .csv, .txt, .pgm, .geojson or .json)");
}

Result<GridMap> ParseGridText(const std::string& text, const std::string& name,
                              const std::string& what) {
  std::vector<uint8_t> water;
  int cols = -1, rows = 0, line_no = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t' || ch == '\r') ch = ' ';
    std::istringstream fields(line);
    std::string token;
    int n = 0;
    while (fields >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || (v != 0.0 && v != 1.0))
        return Status::InvalidArgument(what + ":" + std::to_string(line_no) + ": \"" + token +
                                       "\" is not 0 or 1");
      water.push_back(v == 1.0);
      ++n;
    }
    if (n == 0) continue;  // blank line
    if (cols < 0) cols = n;
    if (n != cols)
      return Status::InvalidArgument(what + ":" + std::to_string(line_no) + ": expected " +
                                     std::to_string(cols) + " values, found " + std::to_string(n));
    ++rows;
    if (static_cast<int64_t>(rows) * cols > kMaxCells)
      return Status::InvalidArgument(what + ": grid larger than " + std::to_string(kMaxCells) +
                                     " cells");
  }
  if (rows == 0) return Status::InvalidArgument(what + ": empty grid");
  GridMap map(name, rows, cols, std::move(water));
  if (map.water_cells().empty())
    return Status::InvalidArgument(what + ": the grid has no water cell");
  return map;
}

Result<GridMap> ParsePgm(const std::string& bytes, const std::string& name,
                         const std::string& what) {
  size_t pos = 0;
  // Reads the next header token, skipping whitespace and '#' comments.
  auto next_token = [&](std::string& tok) {
    tok.clear();
    while (pos < bytes.size()) {
      if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos])))
      tok += bytes[pos++];
    return !tok.empty();
  };
  std::string magic, ws, hs, ms;
  if (!next_token(magic) || (magic != "P2" && magic != "P5"))
    return Status::InvalidArgument(what + ": not a PGM file (expected P2 or P5)");
  if (!next_token(ws) || !next_token(hs) || !next_token(ms))
    return Status::InvalidArgument(what + ": truncated PGM header");
  // Digits only, each bounded before the product is taken (strtol saturates, and a
  // saturated width times a height overflows).
  auto header_number = [](const std::string& tok, long most) {
    if (tok.empty() || tok.size() > 9 || tok.find_first_not_of("0123456789") != std::string::npos)
      return -1L;
    const long v = std::strtol(tok.c_str(), nullptr, 10);
    return v <= most ? v : -1L;
  };
  const long w = header_number(ws, kMaxCells), h = header_number(hs, kMaxCells);
  const long maxval = header_number(ms, 65535);
  if (w <= 0 || h <= 0 || w * h > kMaxCells || maxval <= 0)
    return Status::InvalidArgument(what + ": bad PGM size or maximum value");
  std::vector<uint8_t> water(static_cast<size_t>(w * h));
  if (magic == "P2") {
    std::string tok;
    for (auto& cell : water) {
      if (!next_token(tok)) return Status::InvalidArgument(what + ": truncated PGM pixel data");
      const long v = header_number(tok, maxval);
      if (v < 0)
        return Status::InvalidArgument(what + ": a PGM pixel is not a number from 0 to " +
                                       std::to_string(maxval));
      cell = v * 2 > maxval;
    }
  } else {
    ++pos;  // the single whitespace after maxval
    const size_t bpp = maxval > 255 ? 2 : 1;
    if (bytes.size() < pos + water.size() * bpp)
      return Status::InvalidArgument(what + ": truncated PGM pixel data");
    for (size_t i = 0; i < water.size(); ++i) {
      const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos + i * bpp);
      const long v = bpp == 2 ? (p[0] << 8 | p[1]) : p[0];
      water[i] = v * 2 > maxval;
    }
  }
  GridMap map(name, static_cast<int>(h), static_cast<int>(w), std::move(water));
  if (map.water_cells().empty())
    return Status::InvalidArgument(what + ": the image has no water pixel");
  return map;
}

Result<GridMap> ParseGeoJsonMap(const std::string& text, const std::string& name,
                                const std::string& what, double cell_size_m) {
  Result<json> parsed = ParseJson(text, what);
  if (!parsed.ok()) return parsed.status();
  const json& j = parsed.value();
  Result<std::vector<GeoPolygon>> polygons = ParseGeoJsonPolygons(j, what);
  if (!polygons.ok()) return polygons.status();

  // Lakewatch's own maps fix their grid in the first feature's properties
  // (or the top-level "properties"); other outlines get a frame around them.
  const json* props = nullptr;
  if (j.contains("properties") && j["properties"].is_object()) props = &j["properties"];
  if (!props && j.value("type", "") == "FeatureCollection" && !j["features"].empty() &&
      j["features"][0].contains("properties") && j["features"][0]["properties"].is_object())
    props = &j["features"][0]["properties"];

  GeoReference geo;
  int rows = 0, cols = 0;
  std::string map_name = name, title;
  std::vector<Cell> deployment;
  try {
    if (props && props->contains("cell_size_m"))
      cell_size_m = (*props)["cell_size_m"].get<double>();
    if (!(cell_size_m > 0.0) || !std::isfinite(cell_size_m))
      return Status::InvalidArgument(what + ": cell size must be positive");
    if (props && props->contains("grid")) {
      const json& g = (*props)["grid"];
      geo.origin_lon = g.at("origin_lon").get<double>();
      geo.origin_lat = g.at("origin_lat").get<double>();
      geo.cell_size_m = cell_size_m;
      rows = g.at("rows").get<int>();
      cols = g.at("cols").get<int>();
      if (rows <= 0 || cols <= 0 || static_cast<int64_t>(rows) * cols > kMaxCells)
        return Status::InvalidArgument(what + ": properties.grid: rows and cols out of range");
    } else {
      FrameAround(polygons.value(), cell_size_m, 2, geo, rows, cols);
      if (static_cast<int64_t>(rows) * cols > kMaxCells)
        return Status::InvalidArgument(what + ": rasterizing at " + std::to_string(cell_size_m) +
                                       " m gives more than " + std::to_string(kMaxCells) +
                                       " cells");
    }
    if (props && props->contains("name")) map_name = (*props)["name"].get<std::string>();
    if (props && props->contains("title")) title = (*props)["title"].get<std::string>();
    if (props && props->contains("deployment_cells")) {
      for (const json& c : (*props)["deployment_cells"])
        deployment.push_back({c.at(0).get<int>(), c.at(1).get<int>()});
    }
  } catch (const json::exception& e) {
    return Status::InvalidArgument(what + ": bad map properties: " + e.what());
  }
  std::vector<uint8_t> water = Rasterize(polygons.value(), geo, rows, cols);
  GridMap map(map_name, rows, cols, std::move(water));
  if (map.water_cells().empty())
    return Status::InvalidArgument(what + ": the outline covers no cell centre at " +
                                   std::to_string(cell_size_m) + " m per cell");
  map.set_geo(geo);
  map.set_title(title);
  map.set_deployment_cells(deployment);
  Status st = CheckDeploymentCells(map, what);
  if (!st.ok()) return st;
  return map;
}

}  // namespace lakewatch

namespace lakewatch {
nlohmann::json MapSummaryJson(const GridMap& map) {
  nlohmann::json cells = nlohmann::json::array();
  for (const Cell& c : map.deployment_cells()) cells.push_back({c.row, c.col});
  nlohmann::json geo = nullptr;
  if (map.geo()) {
    geo = {{"origin_lon", map.geo()->origin_lon},
           {"origin_lat", map.geo()->origin_lat},
           {"cell_size_m", map.geo()->cell_size_m}};
  }
  return {{"name", map.name()},
          {"title", map.title()},
          {"rows", map.rows()},
          {"cols", map.cols()},
          {"water_cells", map.water_cells().size()},
          {"deployment_cells", cells},
          {"georeference", geo}};
}

nlohmann::json MapToJson(const GridMap& map) {
  nlohmann::json grid = nlohmann::json::array();
  for (int r = 0; r < map.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < map.cols(); ++c) row.push_back(map.IsWater({r, c}) ? 1 : 0);
    grid.push_back(std::move(row));
  }
  nlohmann::json out = MapSummaryJson(map);
  out["grid"] = std::move(grid);
  return out;
}
}  // namespace lakewatch
