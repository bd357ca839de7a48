// Training as JSON: the training configs (configs/train/*.json, config.json beside every
// run) and training sweep files.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "core/status.h"
#include "rl/ddqn_trainer.h"
#include "rl/training_sweep.h"

namespace lakewatch {

// Defaults as in configs/train/*.json; unknown keys and bad values named by path.
Status ApplyTrainingJson(const nlohmann::json& json, TrainingConfig& config);
nlohmann::json ToJson(const TrainingConfig& config);

// {"base": TRAINING CONFIG, "grid": {...}}; every point's config is read strictly
// (ApplyTrainingJson over `defaults`).
Result<std::vector<TrainingSweepPoint>> ReadTrainingSweep(const nlohmann::json& sweep,
                                                          const TrainingConfig& defaults);

}  // namespace lakewatch
