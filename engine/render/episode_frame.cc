#include "render/episode_frame.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace lakewatch {

using nlohmann::json;

namespace {

struct LayerName {
  FrameLayer layer;
  const char* name;
  const char* colorbar_label;
};

constexpr std::array<LayerName, 5> kLayers = {{
    {FrameLayer::kTruth, "truth", "ground truth"},
    {FrameLayer::kMean, "mean", "GP mean"},
    {FrameLayer::kUncertainty, "uncertainty", "std / 0.19"},
    {FrameLayer::kKnowledge, "knowledge", "knowledge"},
    {FrameLayer::kRedundancy, "redundancy", "overlap share"},
}};

const LayerName& NameOf(FrameLayer layer) {
  for (const LayerName& n : kLayers)
    if (n.layer == layer) return n;
  return kLayers[1];
}

}  // namespace

Result<FrameRequest> ParseFrameRequest(const std::string& text) {
  FrameRequest request;
  std::string base = text;
  if (const size_t comma = text.find(','); comma != std::string::npos) {
    base = text.substr(0, comma);
    if (text.substr(comma + 1) != "trajectories" || base == "trajectories")
      return Status::Error("stack one layer with trajectories, e.g. uncertainty,trajectories");
    request.trajectories = true;
  }
  if (base == "trajectories") {
    request.trajectories = true;
    return request;
  }
  for (const LayerName& n : kLayers)
    if (base == n.name) {
      request.layer = n.layer;
      return request;
    }
  return Status::Error("\"" + base +
                       "\" is not a layer (truth, mean, uncertainty, knowledge, redundancy, "
                       "trajectories, or L,trajectories)");
}

Result<EpisodeFrame> BuildFrame(const FrameSource& source, const FrameRequest& request) {
  const EpisodeRecord& record = source.record;
  const int last = static_cast<int>(record.steps.size()) - 1;
  const int step = source.step;
  if (step < 0 || step > last)
    return Status::NotFound("step " + std::to_string(step) + " is outside [0, " +
                            std::to_string(last) + "]");
  const StepRecord& at = record.steps[step];
  EpisodeFrame frame;
  MapSnapshot& s = frame.snapshot;
  FrameText& text = frame.text;
  s.rows = source.map.rows();
  s.cols = source.map.cols();
  s.water = source.map.water();
  s.sds = record.sds;

  char buf[160];
  char score[48];
  if (source.readings)
    std::snprintf(score, sizeof score, "%d readings", *source.readings);
  else
    std::snprintf(score, sizeof score, "RMSE %.4f", at.metrics.rmse);
  std::snprintf(buf, sizeof buf, "%s | %s | step %d | %s", source.map.name().c_str(),
                record.planner.empty() ? "?" : record.planner.c_str(), step, score);
  text.title = buf;
  for (double sd : s.sds) {
    std::snprintf(buf, sizeof buf, "SD %.3f", sd);
    text.legend.push_back(buf);
  }
  text.colorbar_label = NameOf(request.layer).colorbar_label;

  auto step_map = [&](const std::vector<float>& own,
                      const std::vector<double>& final_map) -> Result<std::vector<double>> {
    if (!own.empty()) return std::vector<double>(own.begin(), own.end());
    if (step == last && !final_map.empty()) return final_map;
    return Status::Error("step " + std::to_string(step) +
                         " has no maps: record the mission with --step-maps");
  };
  const size_t agents = s.sds.size();
  s.trajectories.assign(agents, {});
  if (request.trajectories) {
    for (int t = 0; t <= step; ++t)
      for (size_t a = 0; a < agents && a < record.steps[t].positions.size(); ++a)
        s.trajectories[a].push_back(record.steps[t].positions[a]);
    if (step == last) s.waypoints = source.waypoints;
  }
  switch (request.layer) {
    case FrameLayer::kTruth:
      if (record.ground_truth.empty()) return Status::Error("this episode has no ground truth");
      s.values = record.ground_truth;
      break;
    case FrameLayer::kMean: {
      Result<std::vector<double>> m = step_map(at.mean, record.final_mean);
      if (!m.ok()) return m.status();
      s.values = m.take();
      break;
    }
    case FrameLayer::kKnowledge: {
      Result<std::vector<double>> k = step_map(at.knowledge, record.final_knowledge);
      if (!k.ok()) return k.status();
      s.values = k.take();
      break;
    }
    case FrameLayer::kUncertainty: {
      Result<std::vector<double>> sd = step_map(at.stddev, record.final_std);
      if (!sd.ok()) return sd.status();
      s.values = sd.take();
      for (double& v : s.values) v = std::clamp(v / source.uncertainty_scale, 0.0, 1.0);
      break;
    }
    case FrameLayer::kRedundancy: {
      // Number of agents whose influence disc covers each cell, over the fleet size.
      const int radius = source.influence_radius;
      s.values.assign(s.water.size(), 0.0);
      for (size_t a = 0; a < agents && a < at.positions.size(); ++a) {
        const int r0 = at.positions[a].row, c0 = at.positions[a].col;
        for (int r = std::max(0, r0 - radius); r <= std::min(s.rows - 1, r0 + radius); ++r)
          for (int c = std::max(0, c0 - radius); c <= std::min(s.cols - 1, c0 + radius); ++c)
            if ((r - r0) * (r - r0) + (c - c0) * (c - c0) <= radius * radius)
              s.values[static_cast<size_t>(r) * s.cols + c] += 1.0 / static_cast<double>(agents);
      }
      s.colormap = &Colormap::Redundancy();
      break;
    }
  }
  return frame;
}

Result<EpisodeFrame> FrameFromEpisode(const json& e, const FrameRequest& request, int step,
                                      const std::string& what) {
  try {
    const json& grid = e.at("map").at("grid");
    const int rows = static_cast<int>(grid.size());
    const int cols = rows > 0 ? static_cast<int>(grid.at(0).size()) : 0;
    std::vector<uint8_t> water;
    for (const json& row : grid) {
      if (static_cast<int>(row.size()) != cols)
        return Status::Error(what + ": not an episode file: map rows differ in length");
      for (const json& v : row) water.push_back(v.get<int>() != 0);
    }
    const GridMap map(e.at("map").at("name").get<std::string>(), rows, cols, std::move(water));

    EpisodeRecord record;
    record.planner = e.value("planner", std::string());
    record.sds = e.at("sds").get<std::vector<double>>();
    const json& steps = e.at("steps");
    const int last = static_cast<int>(steps.size()) - 1;
    if (last < 0) return Status::Error(what + ": not an episode file: it has no steps");
    if (step > last)
      return Status::Error(what + ": step " + std::to_string(step) + " is outside [0, " +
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
    return Status::Error(what + ": not an episode file: " + ex.what());
  }
}

}  // namespace lakewatch
