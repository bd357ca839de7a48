// Training as JSON: the training configs (configs/train/*.json, config.json beside every
// run) and training sweep files.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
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

// A checkpoint's trainer.json: where training was and the config it ran with.
struct TrainerState {
  int episode = 0;
  int64_t fleet_steps = 0;
  std::vector<uint64_t> rng;  // Rng::State(): 6 words
  nlohmann::json config;      // ToJson(TrainingConfig)
};
nlohmann::json ToJson(const TrainerState& state);
// Refuses a damaged state in words that begin with `what` (the file).
Result<TrainerState> TrainerStateFromJson(const nlohmann::json& state, const std::string& what);

}  // namespace lakewatch
