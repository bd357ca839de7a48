// Loading maps: the built-in ones in maps/ by name, or any file a user gives:
// a 0/1 grid (CSV, comma or space separated), a PGM image (water where the
// pixel is brighter than half the maximum), or a GeoJSON outline rasterized at
// a cell size.
#pragma once

#include <string>
#include <vector>

#include "core/grid_map.h"
#include "core/status.h"

namespace lakewatch {

// The folder of built-in maps: $LAKEWATCH_MAPS_DIR if set, else the compiled-in path.
std::string MapsDirectory();

// Names of the built-in maps (the *.geojson files in MapsDirectory()), sorted.
std::vector<std::string> BuiltinMapNames();

// A built-in map by name, e.g. "ypacarai".
Result<GridMap> LoadBuiltinMap(const std::string& name);

// A map from a file; the format is chosen by extension (.csv/.txt, .pgm, .geojson/.json).
// `cell_size_m` is used for GeoJSON outlines that do not fix their own grid.
Result<GridMap> LoadMapFile(const std::string& path, double cell_size_m = 250.0);

// Parsers on in-memory text (the file loaders call them; tests use them directly).
// `what` names the source in error messages.
Result<GridMap> ParseGridText(const std::string& text, const std::string& name,
                              const std::string& what);
Result<GridMap> ParsePgm(const std::string& bytes, const std::string& name,
                         const std::string& what);
Result<GridMap> ParseGeoJsonMap(const std::string& text, const std::string& name,
                                const std::string& what, double cell_size_m = 250.0);

}  // namespace lakewatch
