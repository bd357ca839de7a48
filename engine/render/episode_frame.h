// An episode file (lakewatch mission --json) as a frame to draw: the map, the layer,
// the trajectories up to a step, and the frame's words. Shared by the render and
// figures commands and the server.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "render/map_renderer.h"

namespace lakewatch {

struct EpisodeFrame {
  MapSnapshot snapshot;
  FrameText text;
};

// `layer`: truth, mean, uncertainty, knowledge, redundancy or trajectories; `step` < 0
// means the last. `what` names the file in messages.
Result<EpisodeFrame> FrameFromEpisode(const nlohmann::json& e, const std::string& layer, int step,
                                      const std::string& what);

}  // namespace lakewatch
