// A grid of trainings, the same {"base", "grid"} form as evaluation sweeps with a training
// config as the base (seeds may be a grid axis: "environment.seed"). Point k trains into
// DIR/point-K as one `lakewatch train` would; DIR/sweep.json names every point and its
// values. Each point runs alone (a Slurm array task or a job may take one), resumes from its
// own checkpoint when it was interrupted, and returns at once when it is finished, so an
// interrupted sweep run again ends as an uninterrupted one.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "core/sweep_grid.h"
#include "rl/ddqn_trainer.h"
#include "rl/training_run.h"

namespace lakewatch {

// A sweep file is read by training_json.h's ReadTrainingSweep.
struct TrainingSweepPoint {
  GridSettings settings;
  TrainingConfig config;
};

// DIR/point-K.
std::string SweepPointDir(const std::string& dir, int k);

// Writes DIR/sweep.json, or checks that the one there describes these points (a folder
// holds one sweep).
Status PrepareSweepDir(const std::vector<TrainingSweepPoint>& points, const std::string& dir);

// Every finished or interrupted point's policy in a sweep folder: DIR/point-K/policy.pt in
// the order of K (an error when there is none).
Result<std::vector<std::string>> PoliciesInSweepDir(const std::string& dir);

// Trains point k: afresh, or on from DIR/point-K/checkpoint when it has one.
Result<TrainingRunResult> RunSweepPoint(const std::vector<TrainingSweepPoint>& points, int k,
                                        const std::string& dir, const TrainingRunHooks& hooks = {});

}  // namespace lakewatch
