#include "render/episode_frame.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace lakewatch {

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
      return Status::InvalidArgument(
          "stack one layer with trajectories, e.g. uncertainty,trajectories");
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
  return Status::InvalidArgument(
      "\"" + base +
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
    return Status::InvalidArgument("step " + std::to_string(step) +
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
      if (record.ground_truth.empty())
        return Status::InvalidArgument("this episode has no ground truth");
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
      // Number of agents whose influence disc covers each cell, over the fleet size at this
      // step (a field vehicle that joined later is in no step before).
      const int radius = source.influence_radius;
      s.values.assign(s.water.size(), 0.0);
      for (size_t a = 0; a < agents && a < at.positions.size(); ++a) {
        const int r0 = at.positions[a].row, c0 = at.positions[a].col;
        for (int r = std::max(0, r0 - radius); r <= std::min(s.rows - 1, r0 + radius); ++r)
          for (int c = std::max(0, c0 - radius); c <= std::min(s.cols - 1, c0 + radius); ++c)
            if ((r - r0) * (r - r0) + (c - c0) * (c - c0) <= radius * radius)
              s.values[static_cast<size_t>(r) * s.cols + c] +=
                  1.0 / static_cast<double>(at.positions.size());
      }
      s.colormap = &Colormap::Redundancy();
      break;
    }
  }
  return frame;
}

}  // namespace lakewatch
