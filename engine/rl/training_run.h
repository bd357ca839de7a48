// One training run into an output folder, as `lakewatch train` and the server's
// train jobs both run it: the trainer stepped episode by episode, with
//   DIR/config.json            the resolved training config
//   DIR/log.csv                one line per episode (return, loss, epsilon, beta, length, ...)
//   DIR/eval.csv               the greedy evaluations (every eval.every episodes)
//   DIR/checkpoint/            network, target, optimizer, replay, counters (atomic)
//   DIR/policy.pt              the latest network alone
//   DIR/snapshots/episode_N.pt each evaluated network
//   DIR/best.pt                the evaluated network with the lowest weighted peak RMSE
// Resuming continues from DIR/checkpoint exactly; the logs are appended to.
#pragma once

#include <functional>
#include <string>

#include "core/grid_map.h"
#include "core/status.h"
#include "rl/ddqn_trainer.h"

namespace lakewatch {

struct TrainingRunHooks {
  std::function<void(DdqnTrainer&)> on_start;  // after any resume, before episode one
  std::function<void(const EpisodeLog&)> on_episode;
  std::function<void(const EvaluationLog&)> on_evaluation;
  // Asked between episodes; true ends the run early after a checkpoint.
  std::function<bool()> should_stop;
};

struct TrainingRunResult {
  int episodes_done = 0;
  bool stopped = false;  // should_stop ended it before config.episodes
  int64_t parameters = 0;
};

// How a run starts: afresh, from DIR/checkpoint (resume: everything as it was), or warm
// from a policy file's network (init_policy: the weights only; the optimizer, replay and
// schedules start afresh), e.g. a committed snapshot when the checkpoint is gone.
struct TrainingStart {
  bool resume = false;
  std::string init_policy;
  int torch_threads = 1;  // the learner's intra-op threads (ConfigureTorchForCpu)
};

// A training log (CSV with a header) cut back to the rows whose first column (the episode,
// or the learner's received count) is at most `last`: a resumed run's lines after its
// checkpoint were lost with the run and are written again. A missing file is left alone.
Status KeepLogRowsUpTo(const std::string& path, int last);

// Refuses a folder that already holds a checkpoint unless resuming.
Result<TrainingRunResult> RunTraining(const TrainingConfig& config, GridMap map,
                                      const std::string& dir, const TrainingStart& start,
                                      const TrainingRunHooks& hooks = {});

}  // namespace lakewatch
