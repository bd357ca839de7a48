// EpisodeRecord: a plain, complete account of one episode, step by step from
// step 0, as `lakewatch mission --json` writes it and later tools (renderer,
// server, evaluation) read it. Nothing here refers back to a live Episode.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/episode.h"

namespace lakewatch {

struct StepRecord {
  int t = 0;
  std::vector<Cell> positions;                  // after the step
  std::vector<int> actions;                     // -1 where the agent did not act (and at t = 0)
  std::vector<std::optional<double>> readings;  // this step's readings, none where not sampled
  std::vector<double> rewards;
  std::vector<bool> active;       // after the step
  std::vector<double> distances;  // after the step
  StepMetrics metrics;
  double length_scale = 0.0;  // GP hyperparameters after this step's fit
  double output_scale = 0.0;
  // The maps after this step, full grid, row-major: clipped GP mean, posterior std and
  // knowledge map K (for drawing any step). Kept when CaptureStep is asked to.
  std::vector<float> mean, stddev, knowledge;
};

struct EpisodeRecord {
  EnvironmentConfig config;  // the resolved configuration
  std::string planner;
  uint64_t episode_index = 0;
  std::vector<double> sds;
  std::vector<double> ground_truth;  // full grid, row-major
  std::vector<StepRecord> steps;
  std::vector<double> final_mean, final_std, final_knowledge;  // full grid, row-major
  bool with_maps = false;                                      // every step carries its maps
};

// The state of the episode right now, as step record t; `with_maps` keeps its maps.
StepRecord CaptureStep(const Episode& episode, bool with_maps = false);
// A copy of `step` without its maps (they are most of its size: three floats a cell).
StepRecord WithoutMaps(const StepRecord& step);

// Starts a record at step 0 (call right after Reset).
EpisodeRecord BeginRecord(const Episode& episode, const std::string& planner,
                          bool with_maps = false);
// Stores the final maps (call when the episode is done).
void FinishRecord(const Episode& episode, EpisodeRecord& record);

// A stable 64-bit fingerprint of the trajectory, readings, rewards and metrics
// (values printed to 9 significant digits), for determinism tests.
uint64_t Fingerprint(const EpisodeRecord& record);

}  // namespace lakewatch
