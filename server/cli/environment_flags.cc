#include "cli/environment_flags.h"

#include "core/map_library.h"

namespace lakewatch {

void AddEnvironmentFlags(FlagSet& flags) {
  flags.Add("config", "FILE", "environment config JSON applied over the built-in defaults");
  flags.Add("map", "NAME", "built-in map (ypacarai, acoruna, ...); default: the config's map");
  flags.Add("map-file", "PATH", "map file: 0/1 grid .csv/.txt, .pgm image or .geojson outline");
  flags.Add("cell-size", "METRES", "cell size for rasterizing a GeoJSON outline", "250");
  flags.Add("sds", "a,b,c,...", "sensor SD of each agent (sets the number of agents)");
  flags.Add("seed", "N", "the one seed that drives every random draw");
}

Result<Scenario> ScenarioFromFlags(const FlagSet& flags) {
  EnvironmentConfig config;
  if (flags.Has("config")) {
    Status st = ApplyJsonFile(flags.Get("config"), config);
    if (!st.ok()) return st;
  }
  if (flags.Has("sds")) {
    Result<std::vector<double>> sds = flags.GetDoubleList("sds", 0.0, 10.0);
    if (!sds.ok()) return sds.status();
    config.fleet.sensor_sds = sds.value();
    config.fleet.random_sds = false;
  }
  if (flags.Has("seed")) {
    Result<int64_t> seed = flags.GetInt("seed", 0, INT64_MAX);
    if (!seed.ok()) return seed.status();
    config.seed = static_cast<uint64_t>(seed.value());
  }
  if (flags.Has("map") && flags.Has("map-file"))
    return Status::Error("give either --map or --map-file, not both");
  Result<GridMap> map = Status::Error("no map");
  if (flags.Has("map-file")) {
    Result<double> cell = flags.GetDouble("cell-size", 1.0, 100000.0);
    if (!cell.ok()) return cell.status();
    map = LoadMapFile(flags.Get("map-file"), cell.value());
  } else {
    if (flags.Has("map")) config.map = flags.Get("map");
    map = LoadBuiltinMap(config.map);
  }
  if (!map.ok()) return map.status();
  config.map = map.value().name();
  Status st = Validate(config);
  if (!st.ok()) return st;
  return Scenario::Create(config, map.take());
}

}  // namespace lakewatch
