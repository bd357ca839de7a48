#include "render/episode_frame_json.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace lakewatch {

using nlohmann::json;

Result<EpisodeFrame> FrameFromEpisode(const json& e, const FrameRequest& request, int step,
                                      const std::string& what) {
  try {
    const json& grid = e.at("map").at("grid");
    const int rows = static_cast<int>(grid.size());
    const int cols = rows > 0 ? static_cast<int>(grid.at(0).size()) : 0;
    std::vector<uint8_t> water;
    for (const json& row : grid) {
      if (static_cast<int>(row.size()) != cols)
        return Status::InvalidArgument(what + ": not an episode file: map rows differ in length");
      for (const json& v : row) water.push_back(v.get<int>() != 0);
    }
    const GridMap map(e.at("map").at("name").get<std::string>(), rows, cols, std::move(water));

    EpisodeRecord record;
    record.planner = e.value("planner", std::string());
    record.sds = e.at("sds").get<std::vector<double>>();
    const json& steps = e.at("steps");
    const int last = static_cast<int>(steps.size()) - 1;
    if (last < 0) return Status::InvalidArgument(what + ": not an episode file: it has no steps");
    if (step > last)
      return Status::InvalidArgument(what + ": step " + std::to_string(step) + " is outside [0, " +
                                     std::to_string(last) + "]");
    if (step < 0) step = last;
    std::optional<int> readings;
    for (int t = 0; t <= step; ++t) {
      const json& j = steps[t];
      StepRecord& r = record.steps.emplace_back();
      r.t = t;
      for (const json& p : j.at("positions"))
        r.positions.push_back({p[0].get<int>(), p[1].get<int>()});
      if (t != step) continue;
      const json& metrics = j.at("metrics");
      if (metrics.contains("rmse"))
        r.metrics.rmse = metrics["rmse"].get<double>();
      else
        readings = metrics.at("readings").get<int>();
      if (j.contains("mean")) r.mean = j["mean"].get<std::vector<float>>();
      if (j.contains("std")) r.stddev = j["std"].get<std::vector<float>>();
      if (j.contains("knowledge")) r.knowledge = j["knowledge"].get<std::vector<float>>();
    }
    // The final maps belong to the last step of the file only.
    if (step == last && e.contains("final")) {
      const json& f = e["final"];
      record.final_mean = f.value("mean", std::vector<double>());
      record.final_std = f.value("std", std::vector<double>());
      record.final_knowledge = f.value("knowledge", std::vector<double>());
    }
    if (request.layer == FrameLayer::kTruth && e.contains("ground_truth") &&
        !e["ground_truth"].is_null())
      record.ground_truth = e["ground_truth"].get<std::vector<double>>();

    FrameSource source(map, record, step);
    source.readings = readings;
    if (request.layer == FrameLayer::kUncertainty)
      source.uncertainty_scale = e.at("config").at("gp").at("uncertainty_scale").get<double>();
    if (request.layer == FrameLayer::kRedundancy)
      source.influence_radius = e.at("config").at("fleet").at("influence_radius").get<int>();
    if (request.trajectories && step == last && e.contains("waypoints"))
      for (const json& w : e["waypoints"])
        source.waypoints.push_back(
            w.is_null() ? std::nullopt
                        : std::optional<Cell>(Cell{w[0].get<int>(), w[1].get<int>()}));
    Result<EpisodeFrame> frame = BuildFrame(source, request);
    if (!frame.ok()) return frame.status().WithContext(what);
    return frame;
  } catch (const json::exception& ex) {
    return Status::InvalidArgument(what + ": not an episode file: " + ex.what());
  }
}

}  // namespace lakewatch
