#include "rl/training_sweep.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/config_json.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "core/sweep_grid_json.h"
#include "rl/training_json.h"

namespace lakewatch {

namespace fs = std::filesystem;
using nlohmann::json;

Result<std::vector<TrainingSweepPoint>> ReadTrainingSweep(const json& sweep,
                                                          const TrainingConfig& defaults) {
  Result<std::vector<GridPoint>> grid = ExpandGrid(sweep, "TRAINING CONFIG");
  if (!grid.ok()) return grid.status();
  std::vector<TrainingSweepPoint> points;
  for (GridPoint& g : grid.value()) {
    TrainingSweepPoint p{std::move(g.settings), defaults};
    Status st = ApplyTrainingJson(g.document, p.config);
    if (!st.ok()) return st.WithContext("sweep point " + SettingsText(p.settings));
    points.push_back(std::move(p));
  }
  return points;
}

std::string SweepPointDir(const std::string& dir, int k) {
  return dir + "/point-" + std::to_string(k);
}

namespace {

json Describe(const std::vector<TrainingSweepPoint>& points) {
  json all = json::array();
  for (size_t k = 0; k < points.size(); ++k)
    all.push_back({{"point", k},
                   {"dir", "point-" + std::to_string(k)},
                   {"values", SettingsToJson(points[k].settings)},
                   {"config", ToJson(points[k].config)}});
  return {{"points", all}};
}

}  // namespace

Status PrepareSweepDir(const std::vector<TrainingSweepPoint>& points, const std::string& dir) {
  const json described = Describe(points);
  const std::string path = dir + "/sweep.json";
  if (fs::exists(path)) {
    Result<json> there = ReadJsonFile(path, "sweep");
    if (!there.ok()) return there.status();
    if (there.value() != described)
      return Status::Conflict(dir +
                              ": holds another sweep (its sweep.json differs: another file, or "
                              "other --episodes): use another --out");
    return Status::Ok();
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());
  return WriteFileAtomically(path, described.dump(1) + "\n");
}

Result<std::vector<std::string>> PoliciesInSweepDir(const std::string& dir) {
  std::vector<std::pair<int, std::string>> points;
  std::error_code ec;
  for (const fs::directory_entry& d : fs::directory_iterator(dir, ec)) {
    const std::string name = d.path().filename().string();
    if (name.rfind("point-", 0) == 0 && fs::exists(d.path() / "policy.pt"))
      points.push_back({std::atoi(name.c_str() + 6), (d.path() / "policy.pt").string()});
  }
  if (ec) return Status::IoError(dir + ": cannot list: " + ec.message());
  if (points.empty()) return Status::NotFound(dir + " holds no point-K/policy.pt");
  std::sort(points.begin(), points.end());
  std::vector<std::string> paths;
  for (auto& [k, path] : points) paths.push_back(std::move(path));
  return paths;
}

Result<TrainingRunResult> RunSweepPoint(const std::vector<TrainingSweepPoint>& points, int k,
                                        const std::string& dir, const TrainingRunHooks& hooks) {
  if (k < 0 || k >= static_cast<int>(points.size()))
    return Status::InvalidArgument("sweep: point " + std::to_string(k) + " is outside [0, " +
                                   std::to_string(points.size() - 1) + "]");
  const TrainingConfig& config = points[k].config;
  Result<GridMap> map = LoadBuiltinMap(config.environment.map);
  if (!map.ok()) return map.status().WithContext("sweep point " + std::to_string(k));
  const std::string point_dir = SweepPointDir(dir, k);
  TrainingStart start;
  start.resume = fs::exists(point_dir + "/checkpoint/trainer.json");
  return RunTraining(config, map.take(), point_dir, start, hooks);
}

}  // namespace lakewatch
