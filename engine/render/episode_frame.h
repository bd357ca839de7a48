// An episode as a frame to draw: the map, the layer, the trajectories up to a step and
// the frame's words. Typed in the middle (FrameSource → EpisodeFrame); the episode file
// of `lakewatch mission --json` is decoded into the same source at the edge
// (episode_frame_json.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/episode_record.h"
#include "core/grid_map.h"
#include "core/status.h"
#include "render/map_renderer.h"

namespace lakewatch {

enum class FrameLayer { kTruth, kMean, kUncertainty, kKnowledge, kRedundancy };

// What to draw: a layer, with the vehicles' paths over it or not.
struct FrameRequest {
  FrameLayer layer = FrameLayer::kMean;
  bool trajectories = false;
};

// "truth", "mean", "uncertainty", "knowledge", "redundancy"; "trajectories" (the paths over
// the GP mean) or "L,trajectories" (over layer L). Errors name the text, not a flag.
Result<FrameRequest> ParseFrameRequest(const std::string& text);

// Everything a frame is drawn from, borrowed for the call.
struct FrameSource {
  FrameSource(const GridMap& m, const EpisodeRecord& r, int t) : map(m), record(r), step(t) {}
  const GridMap& map;
  const EpisodeRecord& record;  // steps 0..step at least
  int step = 0;
  double uncertainty_scale = 1.0;  // the std layer is std / scale, clipped to [0, 1]
  int influence_radius = 0;        // of the redundancy layer, in cells
  // A field mission has no ground truth, hence no RMSE: its title counts the readings.
  std::optional<int> readings;
  // Field mode: where each vehicle goes next (nullopt: no plan for it); empty: none.
  std::vector<std::optional<Cell>> waypoints;
};

struct EpisodeFrame {
  MapSnapshot snapshot;
  FrameText text;
};

// The GP maps of a step are its own when it kept them, else the record's final maps,
// which only the last recorded step may use.
Result<EpisodeFrame> BuildFrame(const FrameSource& source, const FrameRequest& request);

}  // namespace lakewatch
