#include "cli/environment_flags.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/config_json.h"
#include "core/json_file.h"
#include "core/map_library.h"

namespace lakewatch {

void AddEnvironmentFlags(FlagSet& flags, bool repeated_sds) {
  flags.AddRepeated("config", "FILE",
                    "config JSON applied over the built-in defaults, files in order");
  flags.Add("map", "NAME", "built-in map (ypacarai, acoruna, ...); default: the config's map");
  flags.Add("map-file", "PATH", "map file: 0/1 grid .csv/.txt, .pgm image or .geojson outline");
  flags.Add("cell-size", "METRES", "cell size for rasterizing a GeoJSON outline", "250");
  if (repeated_sds) {
    flags.AddRepeated("sds", "a,b,c,...", "sensor SD of each agent, one fleet per --sds");
  } else {
    flags.Add("sds", "a,b,c,...", "sensor SD of each agent (sets the number of agents)");
  }
  flags.Add("seed", "N", "the one seed that drives every random draw");
}

Result<ResolvedEnvironment> EnvironmentFromFlags(const FlagSet& flags, bool allow_evaluation) {
  ResolvedEnvironment env;
  EnvironmentConfig& config = env.config;
  for (const std::string& path : flags.GetAll("config")) {
    Result<nlohmann::json> read = ReadJsonFile(path, "config");
    if (!read.ok()) return read.status();
    nlohmann::json j = read.take();
    if (j.is_object() && j.contains("evaluation")) {
      if (!allow_evaluation)
        return Status::InvalidArgument(path +
                                       ": \"evaluation\" settings are for lakewatch evaluate");
      if (!j["evaluation"].is_object())
        return Status::InvalidArgument(path + ": evaluation: expected an object");
      if (env.evaluation.is_null()) env.evaluation = nlohmann::json::object();
      env.evaluation.update(j["evaluation"]);
      j.erase("evaluation");
    }
    Status st = ApplyJson(j, config);
    if (!st.ok()) return Status::InvalidArgument(path + ": " + st.message());
  }
  if (flags.Has("sds") && flags.GetAll("sds").size() == 1) {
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
    return Status::InvalidArgument("give either --map or --map-file, not both");
  Result<GridMap> map = Status::InvalidArgument("no map");
  if (flags.Has("map-file")) {
    Result<double> cell = flags.GetDouble("cell-size", 1.0, 100000.0);
    if (!cell.ok()) return cell.status();
    map = LoadMapFile(flags.Get("map-file"), cell.value());
    // A grid file, or a GeoJSON of Lakewatch's own, fixes its cells; a --cell-size they
    // would override is refused, never silently ignored.
    if (map.ok() && flags.Has("cell-size")) {
      const std::string flag = "--cell-size " + flags.Get("cell-size") + ": ";
      if (!map.value().geo())
        return Status::InvalidArgument(flag + flags.Get("map-file") +
                                       " is a grid, whose cells are its own: --cell-size is "
                                       "for GeoJSON outlines");
      if (std::abs(map.value().geo()->cell_size_m - cell.value()) > 1e-9) {
        std::ostringstream fixed;
        fixed << map.value().geo()->cell_size_m;
        return Status::InvalidArgument(
            flag + flags.Get("map-file") + " fixes its own grid of " + fixed.str() +
            " m cells (its properties' cell_size_m): drop --cell-size, or save the outline "
            "without its grid properties to rasterize it at another size");
      }
    }
  } else {
    if (flags.Has("map")) config.map = flags.Get("map");
    map = LoadBuiltinMap(config.map);
  }
  if (!map.ok()) return map.status();
  config.map = map.value().name();
  Status st = Validate(config);
  if (!st.ok()) return st;
  env.map = map.take();
  return env;
}

Result<Scenario> ScenarioFromFlags(const FlagSet& flags) {
  Result<ResolvedEnvironment> env = EnvironmentFromFlags(flags, false);
  if (!env.ok()) return env.status();
  return Scenario::Create(env.value().config, std::move(env.value().map));
}

}  // namespace lakewatch
