// A frame drawn from an episode file (`lakewatch mission --json`), decoded into the
// typed FrameSource of episode_frame.h.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "render/episode_frame.h"

namespace lakewatch {

// A frame of an episode file (lakewatch mission --json): `step` < 0 means the last;
// `what` names the file in messages.
Result<EpisodeFrame> FrameFromEpisode(const nlohmann::json& e, const FrameRequest& request,
                                      int step, const std::string& what);

}  // namespace lakewatch
