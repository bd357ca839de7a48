#include "render/episode_frame.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace lakewatch {

using nlohmann::json;

Result<EpisodeFrame> FrameFromEpisode(const json& e, const std::string& layer, int step,
                                      const std::string& what) {
  EpisodeFrame frame;
  MapSnapshot& s = frame.snapshot;
  FrameText& text = frame.text;
  int last = 0;
  try {
    const json& grid = e.at("map").at("grid");
    s.rows = static_cast<int>(grid.size());
    s.cols = static_cast<int>(grid.at(0).size());
    for (const json& row : grid)
      for (const json& v : row) s.water.push_back(v.get<int>() != 0);
    last = static_cast<int>(e.at("steps").size()) - 1;
    if (step > last)
      return Status::Error(what + ": --step: " + std::to_string(step) + " is outside [0, " +
                           std::to_string(last) + "]");
    if (step < 0) step = last;
    s.sds = e.at("sds").get<std::vector<double>>();
    char buf[160];
    // A field mission has no ground truth, hence no RMSE: its title counts the readings.
    const json& metrics = e["steps"][step]["metrics"];
    char score[48];
    if (metrics.contains("rmse"))
      std::snprintf(score, sizeof score, "RMSE %.4f", metrics["rmse"].get<double>());
    else
      std::snprintf(score, sizeof score, "%d readings", metrics.at("readings").get<int>());
    std::snprintf(buf, sizeof buf, "%s | %s | step %d | %s",
                  e.at("map").at("name").get<std::string>().c_str(),
                  e.value("planner", std::string("?")).c_str(), step, score);
    text.title = buf;
    for (double sd : s.sds) {
      std::snprintf(buf, sizeof buf, "SD %.3f", sd);
      text.legend.push_back(buf);
    }
    // "trajectories" alone draws them over the GP mean; "L,trajectories" over layer L.
    std::string base = layer;
    bool paths = false;
    if (const size_t comma = layer.find(','); comma != std::string::npos) {
      base = layer.substr(0, comma);
      if (layer.substr(comma + 1) != "trajectories" || base == "trajectories")
        return Status::Error(
            what + ": --layer: stack one layer with trajectories, e.g. uncertainty,trajectories");
      paths = true;
    }
    if (base == "trajectories") base = "mean", paths = true;
    const std::map<std::string, std::string> labels = {{"truth", "ground truth"},
                                                       {"mean", "GP mean"},
                                                       {"uncertainty", "std / 0.19"},
                                                       {"knowledge", "knowledge"},
                                                       {"redundancy", "overlap share"}};
    if (!labels.count(base))
      return Status::Error(what + ": --layer: \"" + base + "\" is not a layer");
    text.colorbar_label = labels.at(base);
    // The GP maps of the step: per-step maps when recorded (mission --step-maps), else the
    // final ones, which only the last step may use.
    auto step_map = [&](const char* key, const char* final_key) {
      const json& at = e["steps"][step];
      if (at.contains(key)) return at[key].get<std::vector<double>>();
      if (step != last)
        throw std::runtime_error("step " + std::to_string(step) +
                                 " has no maps: record the mission with --step-maps");
      return e.at("final").at(final_key).get<std::vector<double>>();
    };
    const size_t agents = s.sds.size();
    s.trajectories.assign(agents, {});
    if (paths)
      for (int t = 0; t <= step; ++t)
        for (size_t a = 0; a < agents; ++a) {
          const json& p = e["steps"][t]["positions"][a];
          s.trajectories[a].push_back({p[0].get<int>(), p[1].get<int>()});
        }
    // Field mode: the next waypoints of the last step ([row, col] or null per vehicle).
    if (paths && step == last && e.contains("waypoints"))
      for (const json& w : e["waypoints"])
        s.waypoints.push_back(w.is_null()
                                  ? std::nullopt
                                  : std::optional<Cell>(Cell{w[0].get<int>(), w[1].get<int>()}));
    if (base == "truth") s.values = e.at("ground_truth").get<std::vector<double>>();
    if (base == "mean") s.values = step_map("mean", "mean");
    if (base == "knowledge") s.values = step_map("knowledge", "knowledge");
    if (base == "uncertainty") {
      const double scale = e.at("config").at("gp").at("uncertainty_scale").get<double>();
      s.values = step_map("std", "std");
      for (double& v : s.values) v = std::clamp(v / scale, 0.0, 1.0);
    }
    if (base == "redundancy") {
      // Number of active agents whose influence disc covers each cell, over the fleet size.
      const int radius = e.at("config").at("fleet").at("influence_radius").get<int>();
      s.values.assign(s.water.size(), 0.0);
      for (size_t a = 0; a < agents; ++a) {
        const json& p = e["steps"][step]["positions"][a];
        const int r0 = p[0].get<int>(), c0 = p[1].get<int>();
        for (int r = std::max(0, r0 - radius); r <= std::min(s.rows - 1, r0 + radius); ++r)
          for (int c = std::max(0, c0 - radius); c <= std::min(s.cols - 1, c0 + radius); ++c)
            if ((r - r0) * (r - r0) + (c - c0) * (c - c0) <= radius * radius)
              s.values[static_cast<size_t>(r) * s.cols + c] += 1.0 / agents;
      }
      s.colormap = &Colormap::Redundancy();
    }
  } catch (const json::exception& ex) {
    return Status::Error(what + ": not an episode file: " + ex.what());
  } catch (const std::runtime_error& ex) {
    return Status::Error(what + ": " + ex.what());
  }
  return frame;
}

}  // namespace lakewatch
